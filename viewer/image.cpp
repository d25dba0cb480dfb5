// Images of the viewer: PNG and EXR output, the sRGB transfer function, and the 2D drawing of
// the overlays (a built-in 5x7 bitmap font, filled boxes, a false-colour map).
#include "viewer/image.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/srgb.h"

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

/// A temporary output file: listed in pendingOutputs() (see atomic_file.h) while it exists,
/// removed unless renamed into place by moveTo().
struct TempFile {
    std::string path;
    bool keep = false;
    explicit TempFile(std::string p) : path(std::move(p)) {
        std::lock_guard<std::mutex> lock(outputMutex());
        pendingOutputs().insert(path);
    }
    ~TempFile() {
        std::lock_guard<std::mutex> lock(outputMutex());
        if (!keep) std::remove(path.c_str());
        pendingOutputs().erase(path);
    }
    /// Renames the file to `target`; false (errno set) on failure.
    bool moveTo(const std::string& target) {
        std::lock_guard<std::mutex> lock(outputMutex());
        keep = std::rename(path.c_str(), target.c_str()) == 0;
        return keep;
    }
};

// ---------------------------------------------------------------------------------------------
// PNG and EXR encoders. dmesh writes these two formats itself (with zlib) rather than through
// OpenImageIO: linking OpenImageIO loads some 250 shared libraries (OpenCV, FFmpeg, GDAL, ...)
// into every dmesh process, which cost 0.25 s and 130 MB before any work, in every command.

void putBigEndian32(std::string& out, std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out += char((v >> s) & 0xff);
}

template <class T>
void putLittleEndian(std::string& out, T v) {
    static_assert(sizeof(T) <= 8, "integers and floats only");
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));  // x86 and ARM are little-endian; checked below
    out.append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

bool littleEndianHost() {
    const std::uint32_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

/// zlib's deflate of `data` at level 6 (the same bytes for the same input: no time stamps).
std::string zlibCompress(const std::string& data) {
    uLongf size = compressBound(uLong(data.size()));
    std::string out(size, '\0');
    if (compress2(reinterpret_cast<Bytef*>(&out[0]), &size,
                  reinterpret_cast<const Bytef*>(data.data()), uLong(data.size()), 6) != Z_OK)
        throw std::runtime_error("zlib compress2 failed");
    out.resize(size);
    return out;
}

void pngChunk(std::string& out, const char* type, const std::string& data) {
    putBigEndian32(out, std::uint32_t(data.size()));
    const size_t start = out.size();
    out.append(type, 4);
    out += data;
    const uLong crc =
        crc32(0L, reinterpret_cast<const Bytef*>(out.data() + start), uInt(out.size() - start));
    putBigEndian32(out, std::uint32_t(crc));
}

/// An 8-bit RGB PNG of `rgb` (3 bytes a pixel, rows from the top). Each row gets the filter
/// (none, sub, up, average, Paeth) whose output has the smallest sum of absolute values, the
/// usual heuristic (PNG specification, 12.8).
std::string encodePng(int width, int height, const std::vector<std::uint8_t>& rgb) {
    const size_t stride = size_t(width) * 3;
    std::string filtered;
    filtered.reserve((stride + 1) * height);
    std::vector<std::uint8_t> zero(stride, 0), candidate(stride), best(stride);
    for (int y = 0; y < height; ++y) {
        const std::uint8_t* row = &rgb[y * stride];
        const std::uint8_t* up = y > 0 ? &rgb[(y - 1) * stride] : zero.data();
        long bestCost = -1;
        int bestFilter = 0;
        for (int filter = 0; filter < 5; ++filter) {
            long cost = 0;
            for (size_t i = 0; i < stride; ++i) {
                const int a = i >= 3 ? row[i - 3] : 0, b = up[i], c = i >= 3 ? up[i - 3] : 0;
                int predicted = 0;
                if (filter == 1) predicted = a;
                if (filter == 2) predicted = b;
                if (filter == 3) predicted = (a + b) / 2;
                if (filter == 4) {
                    const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b),
                              pc = std::abs(p - c);
                    predicted = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
                }
                candidate[i] = std::uint8_t(row[i] - predicted);
                cost += std::abs(int(std::int8_t(candidate[i])));
            }
            if (bestCost < 0 || cost < bestCost) {
                bestCost = cost;
                bestFilter = filter;
                best.swap(candidate);
            }
        }
        filtered += char(bestFilter);
        filtered.append(reinterpret_cast<const char*>(best.data()), stride);
    }
    std::string out = "\x89PNG\r\n\x1a\n";
    std::string header;
    putBigEndian32(header, std::uint32_t(width));
    putBigEndian32(header, std::uint32_t(height));
    header += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, no interlace
    pngChunk(out, "IHDR", header);
    pngChunk(out, "IDAT", zlibCompress(filtered));
    pngChunk(out, "IEND", "");
    return out;
}

void exrAttribute(std::string& out, const char* name, const char* type, const std::string& value) {
    out += name;
    out += '\0';
    out += type;
    out += '\0';
    putLittleEndian(out, std::int32_t(value.size()));
    out += value;
}

/// A scanline OpenEXR file of 32-bit float channels B, G, R (OpenEXR 2 file layout), ZIP
/// compressed in blocks of 16 lines as OpenEXR does it: bytes split into even and odd halves,
/// differenced, deflated; a block that does not shrink is stored as it is.
std::string encodeExr(const Image& image) {
    if (!littleEndianHost()) throw std::runtime_error("EXR writer: big-endian host");
    const int w = image.width, h = image.height;
    std::string out("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);  // magic, version 2
    std::string channels;
    for (const char* name : {"B", "G", "R"}) {  // in alphabetical order, as EXR requires
        channels += name;
        channels += '\0';
        putLittleEndian(channels, std::int32_t(2));  // FLOAT
        channels += std::string(4, '\0');            // pLinear, reserved
        putLittleEndian(channels, std::int32_t(1));  // x sampling
        putLittleEndian(channels, std::int32_t(1));  // y sampling
    }
    channels += '\0';
    std::string window;
    for (int v : {0, 0, w - 1, h - 1}) putLittleEndian(window, std::int32_t(v));
    std::string one, centre;
    putLittleEndian(one, 1.0f);
    putLittleEndian(centre, 0.0f);
    putLittleEndian(centre, 0.0f);
    exrAttribute(out, "channels", "chlist", channels);
    exrAttribute(out, "compression", "compression", std::string(1, '\x03'));  // ZIP, 16 lines
    exrAttribute(out, "dataWindow", "box2i", window);
    exrAttribute(out, "displayWindow", "box2i", window);
    exrAttribute(out, "lineOrder", "lineOrder", std::string(1, '\0'));  // increasing y
    exrAttribute(out, "pixelAspectRatio", "float", one);
    exrAttribute(out, "screenWindowCenter", "v2f", centre);
    exrAttribute(out, "screenWindowWidth", "float", one);
    out += '\0';

    const int linesPerBlock = 16;
    const int blocks = (h + linesPerBlock - 1) / linesPerBlock;
    const size_t tableAt = out.size();
    out.append(size_t(blocks) * 8, '\0');
    std::string raw, split;
    for (int b = 0; b < blocks; ++b) {
        const std::uint64_t offset = out.size();
        std::memcpy(&out[tableAt + size_t(b) * 8], &offset, 8);
        raw.clear();
        const int y0 = b * linesPerBlock, y1 = std::min(h, y0 + linesPerBlock);
        for (int y = y0; y < y1; ++y)
            for (int c = 2; c >= 0; --c)  // B, G, R
                for (int x = 0; x < w; ++x) putLittleEndian(raw, image.at(x, y)[c]);
        split.assign(raw.size(), '\0');
        const size_t half = (raw.size() + 1) / 2;
        for (size_t i = 0; i < raw.size(); ++i) split[i % 2 ? half + i / 2 : i / 2] = raw[i];
        for (size_t i = split.size() - 1; i > 0; --i)
            split[i] = char(std::uint8_t(split[i]) - std::uint8_t(split[i - 1]) + 128);
        std::string data = zlibCompress(split);
        if (data.size() >= raw.size()) data = raw;
        putLittleEndian(out, std::int32_t(y0));
        putLittleEndian(out, std::int32_t(data.size()));
        out += data;
    }
    return out;
}

}  // namespace

float srgbDecode(float encoded) { return float(srgbDecode(double(encoded))); }

float srgbEncode(float linear) { return float(srgbEncode(double(clamp01(linear)))); }

void writeImage(const std::string& path, const Image& image, const ToneMap& tone) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    const std::string ext = lowerExtension(target);
    if (ext != ".exr" && ext != ".png")
        throw OutputError(
            "cannot write " + path + ": unsupported image format " +
            (ext.empty() ? "(no extension)" : "\"" + target.extension().string() + "\"") +
            " (use .png or .exr)");
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * image.height)
        throw OutputError("cannot write " + path + ": empty or inconsistent image");

    std::string bytes;
    if (ext == ".exr") {
        bytes = encodeExr(image);
    } else {
        const float gain = float(std::exp2(tone.exposure));
        std::vector<std::uint8_t> rgb(image.pixels.size() * 3);
        for (size_t i = 0; i < image.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c)
                rgb[3 * i + c] = std::uint8_t(
                    std::lround(255.0f * srgbEncode(clamp01(image.pixels[i][c] * gain))));
        bytes = encodePng(image.width, image.height, rgb);
    }
    TempFile temp((target.parent_path() /
                   ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + ext))
                      .string());
    auto fail = [&](const char* reason) {
        return OutputError("cannot write " + path + ": " + reason);
    };
    std::FILE* file = std::fopen(temp.path.c_str(), "wb");
    if (!file) throw fail(std::strerror(errno));
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
    const int writeErrno = errno;
    if (std::fclose(file) != 0 || !written) throw fail(std::strerror(written ? errno : writeErrno));
    if (!temp.moveTo(path)) throw fail(std::strerror(errno));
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
    static const float kStops[8][3] = {{0x00, 0x00, 0x00}, {0x28, 0x0b, 0x54}, {0x65, 0x15, 0x6e},
                                       {0x9f, 0x2a, 0x63}, {0xd4, 0x48, 0x42}, {0xf5, 0x7d, 0x15},
                                       {0xfa, 0xc1, 0x27}, {0xfc, 0xff, 0xa4}};
    const double s = (std::isnan(t) ? 0.0 : std::clamp(t, 0.0, 1.0)) * 7;
    const int k = std::min(int(s), 6);
    const float f = float(s - k);
    Rgb out;
    for (int c = 0; c < 3; ++c)
        out[c] = srgbDecode((kStops[k][c] * (1 - f) + kStops[k + 1][c] * f) / 255.0f);
    return out;
}

}  // namespace dmesh
