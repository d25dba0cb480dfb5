// Images of the viewer: OpenImageIO input and output, the sRGB transfer function, and the 2D
// drawing of the overlays (a built-in 5x7 bitmap font, filled boxes, a false-colour map).
#include "viewer/image.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "mesher/error.h"

namespace dmesh {

namespace {

// ---------------------------------------------------------------------------------------------
// The font: every printable ASCII character (32..126) as 5 columns by 7 rows, '#' for ink.
// Glyphs stand side by side in blocks of eight, one space between them; the first string of a
// block lists its characters, in code order. Lower-case letters have no descenders (g, j, p, q,
// y sit on the baseline) so that every glyph fits the 7 rows; drawn text advances 6 pixels a
// character (5 of glyph, 1 of spacing) and has no spacing after the last one.

constexpr int kGlyphW = 5, kGlyphH = 7, kAdvance = kGlyphW + 1;
constexpr int kFirstChar = 32, kLastChar = 126, kGlyphCount = kLastChar - kFirstChar + 1;

struct GlyphBlock {
    const char* chars;
    const char* rows[kGlyphH];
};

// clang-format off
const GlyphBlock kFontSheet[] = {
    {" !\"#$%&'",
     "..... ..#.. .#.#. .#.#. ..#.. ##... .##.. ..#..",
     "..... ..#.. .#.#. .#.#. .#### ##..# #..#. ..#..",
     "..... ..#.. .#.#. ##### #.#.. ...#. #.#.. .#...",
     "..... ..#.. ..... .#.#. .###. ..#.. .#... .....",
     "..... ..#.. ..... ##### ..#.# .#... #.#.# .....",
     "..... ..... ..... .#.#. ####. #..## #..#. .....",
     "..... ..#.. ..... .#.#. ..#.. ...## .##.# ....."},
    {"()*+,-./",
     "...#. .#... ..... ..... ..... ..... ..... .....",
     "..#.. ..#.. ..#.. ..#.. ..... ..... ..... ....#",
     ".#... ...#. #.#.# ..#.. ..... ..... ..... ...#.",
     ".#... ...#. .###. ##### ..... ##### ..... ..#..",
     ".#... ...#. #.#.# ..#.. .##.. ..... ..... .#...",
     "..#.. ..#.. ..#.. ..#.. ..#.. ..... .##.. #....",
     "...#. .#... ..... ..... .#... ..... .##.. ....."},
    {"01234567",
     ".###. ..#.. .###. ##### ...#. ##### ..##. #####",
     "#...# .##.. #...# ...#. ..##. #.... .#... ....#",
     "#..## ..#.. ....# ..#.. .#.#. ####. #.... ...#.",
     "#.#.# ..#.. ...#. ...#. #..#. ....# ####. ..#..",
     "##..# ..#.. ..#.. ....# ##### ....# #...# .#...",
     "#...# ..#.. .#... #...# ...#. #...# #...# .#...",
     ".###. .###. ##### .###. ...#. .###. .###. .#..."},
    {"89:;<=>?",
     ".###. .###. ..... ..... ...#. ..... .#... .###.",
     "#...# #...# .##.. .##.. ..#.. ..... ..#.. #...#",
     "#...# #...# .##.. .##.. .#... ##### ...#. ....#",
     ".###. .#### ..... ..... #.... ..... ....# ...#.",
     "#...# ....# .##.. .##.. .#... ##### ...#. ..#..",
     "#...# ...#. .##.. ..#.. ..#.. ..... ..#.. .....",
     ".###. .##.. ..... .#... ...#. ..... .#... ..#.."},
    {"@ABCDEFG",
     ".###. .###. ####. .###. ###.. ##### ##### .###.",
     "#...# #...# #...# #...# #..#. #.... #.... #...#",
     "....# #...# #...# #.... #...# #.... #.... #....",
     ".##.# ##### ####. #.... #...# ####. ####. #.###",
     "#.#.# #...# #...# #.... #...# #.... #.... #...#",
     "#.#.# #...# #...# #...# #..#. #.... #.... #...#",
     ".###. #...# ####. .###. ###.. ##### #.... .####"},
    {"HIJKLMNO",
     "#...# .###. ..### #...# #.... #...# #...# .###.",
     "#...# ..#.. ...#. #..#. #.... ##.## #...# #...#",
     "#...# ..#.. ...#. #.#.. #.... #.#.# ##..# #...#",
     "##### ..#.. ...#. ##... #.... #.#.# #.#.# #...#",
     "#...# ..#.. ...#. #.#.. #.... #...# #..## #...#",
     "#...# ..#.. #..#. #..#. #.... #...# #...# #...#",
     "#...# .###. .##.. #...# ##### #...# #...# .###."},
    {"PQRSTUVW",
     "####. .###. ####. .#### ##### #...# #...# #...#",
     "#...# #...# #...# #.... ..#.. #...# #...# #...#",
     "#...# #...# #...# #.... ..#.. #...# #...# #...#",
     "####. #...# ####. .###. ..#.. #...# #...# #.#.#",
     "#.... #.#.# #.#.. ....# ..#.. #...# #...# #.#.#",
     "#.... #..#. #..#. ....# ..#.. #...# .#.#. #.#.#",
     "#.... .##.# #...# ####. ..#.. .###. ..#.. .#.#."},
    {"XYZ[\\]^_",
     "#...# #...# ##### .###. ..... .###. ..#.. .....",
     "#...# #...# ....# .#... #.... ...#. .#.#. .....",
     ".#.#. #...# ...#. .#... .#... ...#. #...# .....",
     "..#.. .#.#. ..#.. .#... ..#.. ...#. ..... .....",
     ".#.#. ..#.. .#... .#... ...#. ...#. ..... .....",
     "#...# ..#.. #.... .#... ....# ...#. ..... .....",
     "#...# ..#.. ##### .###. ..... .###. ..... #####"},
    {"`abcdefg",
     ".#... ..... #.... ..... ....# ..... ..##. .....",
     "..#.. ..... #.... ..... ....# ..... .#..# .####",
     "...#. .###. #.##. .###. .##.# .###. .#... #...#",
     "..... ....# ##..# #.... #..## #...# ###.. .####",
     "..... .#### #...# #.... #...# ##### .#... ....#",
     "..... #...# #...# #...# #...# #.... .#... #...#",
     "..... .#### ####. .###. .#### .###. .#... .###."},
    {"hijklmno",
     "#.... ..#.. ...#. #.... .##.. ..... ..... .....",
     "#.... ..... ..... #.... ..#.. ..... ..... .....",
     "#.##. .##.. ..##. #..#. ..#.. ##.#. #.##. .###.",
     "##..# ..#.. ...#. #.#.. ..#.. #.#.# ##..# #...#",
     "#...# ..#.. ...#. ##... ..#.. #.#.# #...# #...#",
     "#...# ..#.. #..#. #.#.. ..#.. #...# #...# #...#",
     "#...# .###. .##.. #..#. .###. #...# #...# .###."},
    {"pqrstuvw",
     "..... ..... ..... ..... .#... ..... ..... .....",
     "..... ..... ..... ..... .#... ..... ..... .....",
     "####. .##.# #.##. .###. ###.. #...# #...# #...#",
     "#...# #..## ##..# #.... .#... #...# #...# #...#",
     "####. .#### #.... .###. .#... #...# #...# #.#.#",
     "#.... ....# #.... ....# .#..# #..## .#.#. #.#.#",
     "#.... ....# #.... ####. ..##. .##.# ..#.. .#.#."},
    {"xyz{|}~",
     "..... ..... ..... ...#. ..#.. .#... .....",
     "..... ..... ..... ..#.. ..#.. ..#.. .....",
     "#...# #...# ##### ..#.. ..#.. ..#.. .#...",
     ".#.#. #...# ...#. .#... ..#.. ...#. #.#.#",
     "..#.. .#### ..#.. ..#.. ..#.. ..#.. ...#.",
     ".#.#. ....# .#... ..#.. ..#.. ..#.. .....",
     "#...# .###. ##### ...#. ..#.. .#... ....."},
};
// clang-format on

/// One bit per pixel: bit (4 - x) of rows[y] is the pixel in column x, row y.
struct Glyph {
    std::uint8_t rows[kGlyphH] = {};
    bool ink(int x, int y) const { return (rows[y] >> (kGlyphW - 1 - x)) & 1; }
};

/// The sheet above as bitmaps, indexed by code - 32. A malformed sheet is a bug of this file,
/// caught by the first drawText of any test.
const std::array<Glyph, kGlyphCount>& font() {
    static const std::array<Glyph, kGlyphCount> glyphs = [] {
        std::array<Glyph, kGlyphCount> out{};
        int next = kFirstChar;
        for (const GlyphBlock& block : kFontSheet) {
            const int n = int(std::strlen(block.chars));
            for (int i = 0; i < n; ++i) {
                if (block.chars[i] != next) throw std::logic_error("font sheet out of order");
                for (int y = 0; y < kGlyphH; ++y) {
                    const char* row = block.rows[y];
                    if (int(std::strlen(row)) != n * kAdvance - 1)
                        throw std::logic_error("font sheet row of the wrong length");
                    std::uint8_t bits = 0;
                    for (int x = 0; x < kGlyphW; ++x) {
                        const char c = row[i * kAdvance + x];
                        if (c != '#' && c != '.') throw std::logic_error("font sheet: bad pixel");
                        bits = std::uint8_t(bits << 1 | (c == '#'));
                    }
                    out[next - kFirstChar].rows[y] = bits;
                }
                ++next;
            }
        }
        if (next != kLastChar + 1) throw std::logic_error("font sheet incomplete");
        return out;
    }();
    return glyphs;
}

// ---------------------------------------------------------------------------------------------

float clamp01(float v) { return v > 0 ? (v < 1 ? v : 1) : 0; }  // NaN -> 0

float srgbDecode(float encoded) {
    return encoded <= 0.04045f ? encoded / 12.92f
                               : float(std::pow((encoded + 0.055) / 1.055, 2.4));
}

std::string lowerExtension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

/// Fills [x, x+w) x [y, y+h) clipped to the image; 64-bit so that no sum overflows.
void fillClipped(Image& image, long long x, long long y, long long w, long long h, Rgb colour) {
    const long long x0 = std::max(x, 0LL), y0 = std::max(y, 0LL);
    const long long x1 = std::min<long long>(image.width, x + w);
    const long long y1 = std::min<long long>(image.height, y + h);
    for (long long yy = y0; yy < y1; ++yy)
        for (long long xx = x0; xx < x1; ++xx) image.at(int(xx), int(yy)) = colour;
}

/// Removes the temporary file unless released (after the rename).
struct TempFile {
    std::string path;
    bool keep = false;
    ~TempFile() {
        if (!keep) std::remove(path.c_str());
    }
};

std::string oiioError(const std::string& own, const char* fallback) {
    std::string global = OIIO::geterror();
    std::string message = !own.empty() ? own : global;
    while (!message.empty() && std::isspace(static_cast<unsigned char>(message.back())))
        message.pop_back();
    return message.empty() ? fallback : message;
}

}  // namespace

float srgbEncode(float linear) {
    const float v = clamp01(linear);
    return v <= 0.0031308f ? 12.92f * v : float(1.055 * std::pow(double(v), 1 / 2.4) - 0.055);
}

void writeImage(const std::string& path, const Image& image, const ToneMap& tone) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    const std::string ext = lowerExtension(target);
    if (ext != ".exr" && ext != ".png")
        throw OutputError("cannot write " + path + ": unsupported image format " +
                          (ext.empty() ? "(no extension)"
                                       : "\"" + target.extension().string() + "\"") +
                          " (use .png or .exr)");
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * image.height)
        throw OutputError("cannot write " + path + ": empty or inconsistent image");

    // The temporary name keeps the real extension last: OpenImageIO picks the format from it.
    TempFile temp;
    temp.path = (target.parent_path() / ("." + target.filename().string() + ".tmp" +
                                         std::to_string(::getpid()) + ext))
                    .string();
    // OpenImageIO's messages name the temporary file; name the file the caller asked for.
    auto fail = [&](std::string reason) {
        for (size_t at; (at = reason.find(temp.path)) != std::string::npos;)
            reason.replace(at, temp.path.size(), path);
        return OutputError("cannot write " + path + ": " + reason);
    };

    static_assert(sizeof(Rgb) == 3 * sizeof(float), "pixels are written as packed floats");
    auto out = OIIO::ImageOutput::create(temp.path);
    if (!out) throw fail(oiioError("", "no OpenImageIO writer"));
    // The same image must give the same bytes. OpenImageIO's PNG writer adds nothing that varies
    // when the spec has no attributes; its EXR writer stamps the time (capDate) unless the spec
    // gives a DateTime, so give an empty one.
    bool ok;
    if (ext == ".exr") {
        OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT);
        spec.attribute("DateTime", "");
        if (!out->open(temp.path, spec)) throw fail(oiioError(out->geterror(), "open failed"));
        ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
    } else {
        const float gain = float(std::exp2(tone.exposure));
        std::vector<std::uint8_t> bytes(image.pixels.size() * 3);
        for (size_t i = 0; i < image.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c)
                bytes[3 * i + c] = std::uint8_t(
                    std::lround(255.0f * srgbEncode(clamp01(image.pixels[i][c] * gain))));
        OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
        if (!out->open(temp.path, spec)) throw fail(oiioError(out->geterror(), "open failed"));
        ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    }
    if (!ok) {
        const std::string reason = oiioError(out->geterror(), "write failed");
        out->close();
        throw fail(reason);
    }
    if (!out->close()) throw fail(oiioError(out->geterror(), "close failed"));
    out.reset();
    if (std::rename(temp.path.c_str(), path.c_str()) != 0) throw fail(std::strerror(errno));
    temp.keep = true;
}

Image readImage(const std::string& path) {
    auto fail = [&](const std::string& reason) {
        return SceneError(SourceLocation{path, 0}, "cannot read image: " + reason);
    };
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw fail(oiioError("", "no OpenImageIO reader"));
    const OIIO::ImageSpec& spec = in->spec();
    const int w = spec.width, h = spec.height, n = spec.nchannels;
    if (w <= 0 || h <= 0 || n <= 0) throw fail("empty image");
    std::vector<float> data(size_t(w) * h * n);
    if (!in->read_image(0, 0, 0, n, OIIO::TypeDesc::FLOAT, data.data()))
        throw fail(oiioError(in->geterror(), "read failed"));
    // Integer pixels (PNG) hold display codes: sRGB-decode them. Float pixels (EXR) are linear.
    const bool encoded = !spec.format.is_floating_point();
    in->close();

    Image image(w, h);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        const float* p = &data[i * n];
        Rgb rgb = n >= 3 ? Rgb{p[0], p[1], p[2]} : Rgb{p[0], p[0], p[0]};  // grey: 1 or 2 ch.
        if (encoded)
            for (float& v : rgb) v = srgbDecode(v);
        image.pixels[i] = rgb;
    }
    return image;
}

Image exposeForDisplay(const Image& linear, double exposure) {
    const float gain = float(std::exp2(exposure));
    Image out = linear;
    for (Rgb& p : out.pixels)
        for (float& v : p) v = clamp01(v * gain);
    return out;
}

int textHeight(int scale) { return kGlyphH * std::max(scale, 1); }

int textWidth(const std::string& text, int scale) {
    if (text.empty()) return 0;
    return (kAdvance * int(text.size()) - 1) * std::max(scale, 1);
}

void drawText(Image& image, int x, int y, const std::string& text, Rgb colour, int scale) {
    const long long s = std::max(scale, 1);
    const auto& glyphs = font();
    long long left = x;
    for (char ch : text) {
        if (left >= image.width) break;  // the rest is beyond the right edge
        int code = static_cast<unsigned char>(ch);
        if (code < kFirstChar || code > kLastChar) code = '?';
        const Glyph& g = glyphs[code - kFirstChar];
        for (int gy = 0; gy < kGlyphH; ++gy)
            for (int gx = 0; gx < kGlyphW; ++gx)
                if (g.ink(gx, gy)) fillClipped(image, left + gx * s, y + gy * s, s, s, colour);
        left += kAdvance * s;
    }
}

void fillRect(Image& image, int x, int y, int w, int h, Rgb colour) {
    fillClipped(image, x, y, w, h, colour);
}

Rgb falseColour(double t) {
    // matplotlib's "inferno" at 8 evenly spaced points (sRGB codes), with the first made pure
    // black. Interpolating the codes (as matplotlib does) and then decoding to linear keeps the
    // look of inferno once the image is written sRGB-encoded; the luminance increases strictly.
    static const float kStops[8][3] = {
        {0x00, 0x00, 0x00}, {0x28, 0x0b, 0x54}, {0x65, 0x15, 0x6e}, {0x9f, 0x2a, 0x63},
        {0xd4, 0x48, 0x42}, {0xf5, 0x7d, 0x15}, {0xfa, 0xc1, 0x27}, {0xfc, 0xff, 0xa4}};
    const double s = (std::isnan(t) ? 0.0 : std::clamp(t, 0.0, 1.0)) * 7;
    const int k = std::min(int(s), 6);
    const float f = float(s - k);
    Rgb out;
    for (int c = 0; c < 3; ++c)
        out[c] = srgbDecode((kStops[k][c] * (1 - f) + kStops[k + 1][c] * f) / 255.0f);
    return out;
}

}  // namespace dmesh
