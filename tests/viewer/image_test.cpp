// Images of the viewer: EXR and PNG files (read back through OpenImageIO, a reader that is not
// dmesh's own), the sRGB curve, the bitmap font, boxes and the false-colour map.
#include "viewer/image.h"
#include "viewer/image_read.h"

#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "common/test_support.h"
#include "core/error.h"

namespace fs = std::filesystem;
using namespace dmesh;

namespace {

/// A fresh empty folder, removed with everything in it at the end of the test.
using dmesh::test::TempDir;

std::string bytesOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int code8(float linear) { return int(std::lround(255.0f * srgbEncode(linear))); }

float luminance(const Rgb& c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

/// A small image whose values cover 0, tiny, mid, 1 and beyond, different in each channel.
Image testImage() {
    Image image(7, 5);
    const float values[] = {0.0f,  1e-6f,  0.0031308f, 0.01f, 0.18f, 0.2140f, 0.5f,
                            0.73f, 0.999f, 1.0f,       1.5f,  3.75f, 1000.0f, 65504.0f};
    int k = 0;
    for (Rgb& p : image.pixels)
        for (float& v : p) {
            v = values[k % 14] * (k % 3 == 2 ? 1.0f : 0.5f);
            ++k;
        }
    return image;
}

int countInk(const Image& image, const Rgb& ink) {
    int n = 0;
    for (const Rgb& p : image.pixels) n += p == ink;
    return n;
}

}  // namespace

TEST_CASE("srgbEncode follows IEC 61966-2-1", "[viewer]") {
    CHECK(srgbEncode(0.0f) == 0.0f);
    CHECK(srgbEncode(1.0f) == Approx(1.0f).margin(1e-6));
    CHECK(srgbEncode(0.5f) == Approx(0.735357f).margin(1e-5));
    CHECK(srgbEncode(0.002f) == Approx(0.02584f).margin(1e-6));  // the linear toe: 12.92 v
    CHECK(srgbEncode(0.0031308f) == Approx(0.0404500f).margin(1e-5));
    CHECK(srgbEncode(-1.0f) == 0.0f);
    CHECK(srgbEncode(2.0f) == Approx(1.0f).margin(1e-6));
    CHECK(code8(0.5f) == 188);
    CHECK(code8(0.2158605f) == 128);
    CHECK(code8(0.2158604f * 0.99f) == 127);
}

TEST_CASE("EXR round trip is exact, values above 1 included", "[viewer]") {
    TempDir dir;
    const Image image = testImage();
    const std::string path = dir.file("image.exr");
    writeImage(path, image, ToneMap{3.0});  // exposure is ignored for EXR
    const Image back = readImage(path);
    REQUIRE(back.width == image.width);
    REQUIRE(back.height == image.height);
    int exact = 0;
    for (size_t i = 0; i < image.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) exact += back.pixels[i][c] == image.pixels[i][c];
    CHECK(exact == int(image.pixels.size()) * 3);
    CHECK(back.at(0, 0)[0] == 0.0f);
    CHECK(back.at(0, 0)[2] == 0.0031308f);
    CHECK(dir.entries() == std::vector<std::string>{"image.exr"});
}

TEST_CASE("PNG round trip is exact to the 8-bit sRGB code", "[viewer]") {
    TempDir dir;
    Image image(256, 2);
    for (int x = 0; x < 256; ++x) {
        const float v = x / 255.0f;
        image.at(x, 0) = {v, v * v, std::sqrt(v)};
        image.at(x, 1) = {v * 4 - 2, -v, 2 + v};  // clamped on both sides
    }
    const std::string path = dir.file("ramp.png");
    writeImage(path, image);
    const Image back = readImage(path);
    REQUIRE(back.width == 256);
    REQUIRE(back.height == 2);
    int same = 0;
    for (size_t i = 0; i < image.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) same += code8(back.pixels[i][c]) == code8(image.pixels[i][c]);
    CHECK(same == int(image.pixels.size()) * 3);
    CHECK(back.at(0, 0)[0] == 0.0f);
    CHECK(back.at(255, 0)[0] == Approx(1.0f).margin(1e-6));
    CHECK(back.at(0, 1)[1] == 0.0f);                        // -0 clamped to black
    CHECK(back.at(10, 1)[2] == Approx(1.0f).margin(1e-6));  // > 1 clamped to white
    // Within half an 8-bit step of the original, once encoded.
    CHECK(std::abs(srgbEncode(back.at(128, 0)[0]) - srgbEncode(128 / 255.0f)) <= 0.5f / 255);
}

TEST_CASE("PNG exposure scales by 2^stops before encoding", "[viewer]") {
    TempDir dir;
    const std::string path = dir.file("exposed.png");
    writeImage(path, Image(3, 2, {0.25f, 0.125f, 1.0f}), ToneMap{1.0});
    const Image back = readImage(path);
    CHECK(code8(back.at(2, 1)[0]) == code8(0.5f));
    CHECK(code8(back.at(2, 1)[0]) == 188);
    CHECK(code8(back.at(0, 0)[1]) == code8(0.25f));
    CHECK(code8(back.at(0, 0)[2]) == 255);

    writeImage(path, Image(1, 1, {1.0f, 0.5f, 4.0f}), ToneMap{-1.0});
    const Image darker = readImage(path);
    CHECK(code8(darker.at(0, 0)[0]) == 188);
    CHECK(code8(darker.at(0, 0)[1]) == code8(0.25f));
    CHECK(code8(darker.at(0, 0)[2]) == 255);
    CHECK(dir.entries() == std::vector<std::string>{"exposed.png"});
}

TEST_CASE("image writes are byte-identical from run to run", "[viewer]") {
    TempDir dir;
    const Image image = testImage();
    writeImage(dir.file("a.png"), image);
    writeImage(dir.file("b.png"), image);
    const std::string a = bytesOf(dir.file("a.png"));
    CHECK(a.size() > 8);
    CHECK(a == bytesOf(dir.file("b.png")));
    writeImage(dir.file("a.exr"), image);
    writeImage(dir.file("b.exr"), image);
    const std::string exr = bytesOf(dir.file("a.exr"));
    CHECK(exr == bytesOf(dir.file("b.exr")));
    // Two writes within a second would agree even with a time stamp: look for one. (OpenImageIO
    // stamps EXR files with the time unless DateTime is given; writeImage gives it empty.)
    const std::regex stamp("[0-9]{4}:[0-9]{2}:[0-9]{2}");
    CHECK_FALSE(std::regex_search(exr, stamp));
    CHECK_FALSE(std::regex_search(a, stamp));
    // The extension's case does not matter.
    writeImage(dir.file("c.PNG"), image);
    CHECK(bytesOf(dir.file("c.PNG")) == a);
}

TEST_CASE("writeImage throws OutputError and leaves nothing behind", "[viewer]") {
    TempDir dir;
    const Image image(4, 4, {0.5f, 0.5f, 0.5f});

    SECTION("a missing folder") {
        const std::string path = dir.file("missing/image.png");
        CHECK_THROWS_AS(writeImage(path, image), OutputError);
        CHECK_THROWS_WITH(writeImage(path, image),
                          Catch::StartsWith("cannot write " + path + ": "));
        CHECK_THROWS_AS(writeImage(dir.file("missing/image.exr"), image), OutputError);
        CHECK_THROWS_WITH(writeImage(path, image), !Catch::Contains(".tmp"));
    }
    SECTION("an unsupported extension") {
        const std::string path = dir.file("image.jpg2");
        CHECK_THROWS_AS(writeImage(path, image), OutputError);
        CHECK_THROWS_WITH(
            writeImage(path, image),
            Catch::StartsWith("cannot write " + path + ": unsupported image format \".jpg2\"") &&
                Catch::EndsWith("(use .png or .exr)"));
        CHECK_THROWS_AS(writeImage(dir.file("image"), image), OutputError);
        CHECK_THROWS_AS(writeImage(dir.file("image.jpg"), image), OutputError);
    }
    SECTION("a folder in the way: the rename fails after the temporary file is written") {
        fs::create_directory(dir.path / "taken.png");
        fs::create_directory(dir.path / "taken.png" / "inside");
        CHECK_THROWS_AS(writeImage(dir.file("taken.png"), image), OutputError);
        CHECK(dir.entries() == std::vector<std::string>{"taken.png"});
        return;
    }
    CHECK(dir.entries().empty());
}

TEST_CASE("readImage throws ImageFileError naming the path", "[viewer]") {
    TempDir dir;
    const std::string missing = dir.file("missing.png");
    CHECK_THROWS_AS(readImage(missing), ImageFileError);
    CHECK_THROWS_WITH(readImage(missing), Catch::StartsWith(missing + ": cannot read image: "));
    try {
        readImage(missing);
    } catch (const ImageFileError& e) {
        CHECK(e.where().file == missing);
        CHECK(e.where().line == 0);
    }
    const std::string garbage = dir.file("garbage.png");
    std::ofstream(garbage) << "not an image\n";
    CHECK_THROWS_AS(readImage(garbage), ImageFileError);
}

TEST_CASE("exposeForDisplay scales and clamps", "[viewer]") {
    const Image out = exposeForDisplay(Image(2, 1, {0.25f, 0.75f, -1.0f}), 1.0);
    CHECK(out.at(1, 0) == Rgb{0.5f, 1.0f, 0.0f});
    CHECK(exposeForDisplay(Image(1, 1, {0.5f, 2.0f, 8.0f}), -2.0).at(0, 0) ==
          Rgb{0.125f, 0.5f, 1.0f});
}

TEST_CASE("text metrics: 5x7 glyphs, 1 pixel between characters", "[viewer]") {
    CHECK(textWidth("10%", 2) == 34);
    CHECK(textWidth("10%") == 17);
    CHECK(textWidth("A") == 5);
    CHECK(textWidth("") == 0);
    CHECK(textHeight() == 7);
    CHECK(textHeight(2) == 14);
    CHECK(textHeight(3) == 21);
}

TEST_CASE("drawText draws exactly the ink of the glyph", "[viewer]") {
    // The glyph of "1", copied from the font sheet of viewer/image.cpp.
    const char* const one[7] = {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."};
    const Rgb ink{1.0f, 0.5f, 0.25f}, paper{0.0f, 0.0f, 0.1f};

    SECTION("scale 1") {
        Image image(12, 12, paper);
        drawText(image, 3, 2, "1", ink);
        int expected = 0, wrong = 0;
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 12; ++x) {
                const bool inBox = x >= 3 && x < 8 && y >= 2 && y < 9;
                const bool want = inBox && one[y - 2][x - 3] == '#';
                expected += want;
                wrong += image.at(x, y) != (want ? ink : paper);
            }
        CHECK(expected == 10);
        CHECK(wrong == 0);
        CHECK(countInk(image, ink) == 10);
    }
    SECTION("scale 3") {
        Image image(20, 25, paper);
        drawText(image, 1, 1, "1", ink, 3);
        int wrong = 0;
        for (int y = 0; y < 25; ++y)
            for (int x = 0; x < 20; ++x) {
                const bool inBox = x >= 1 && x < 16 && y >= 1 && y < 22;
                const bool want = inBox && one[(y - 1) / 3][(x - 1) / 3] == '#';
                wrong += image.at(x, y) != (want ? ink : paper);
            }
        CHECK(wrong == 0);
        CHECK(countInk(image, ink) == 90);
    }
    SECTION("clipped at every border") {
        Image image(4, 5, paper);
        drawText(image, -2, -3, "1", ink);  // rows 3..6, columns 2..4 of the glyph are inside
        int expected = 0;
        for (int y = 3; y < 7; ++y)
            for (int x = 2; x < 5; ++x) expected += one[y][x] == '#';
        CHECK(countInk(image, ink) == expected);
        CHECK(image.at(0, 3) == ink);                 // the foot's middle, glyph (2, 6)
        drawText(image, -1998, 3, "111", ink, 1000);  // the stem's top on (2..3, 3..4)
        drawText(image, 1 << 30, 1 << 30, "1", ink, 1 << 20);
        drawText(image, -(1 << 30), 0, "11111111", ink, 1 << 20);
        CHECK(countInk(image, ink) == expected + 4);
    }
    SECTION("a second character starts 6 pixels on") {
        Image image(11, 7, paper);
        drawText(image, 0, 0, "11", ink);
        CHECK(countInk(image, ink) == 20);
        for (int y = 0; y < 7; ++y) CHECK(image.at(5, y) == paper);
        CHECK(image.at(8, 0) == ink);
    }
}

TEST_CASE("every printable character has its own glyph", "[viewer]") {
    const Rgb ink{1, 1, 1};
    std::set<std::vector<bool>> seen;
    int blank = 0;
    for (int c = 32; c <= 126; ++c) {
        Image image(7, 9);
        drawText(image, 1, 1, std::string(1, char(c)), ink);
        std::vector<bool> bits;
        int outside = 0;
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 7; ++x) {
                const bool on = image.at(x, y) == ink;
                if (x >= 1 && x < 6 && y >= 1 && y < 8)
                    bits.push_back(on);
                else
                    outside += on;
            }
        CHECK(outside == 0);
        blank += std::count(bits.begin(), bits.end(), true) == 0;
        seen.insert(bits);
    }
    CHECK(blank == 1);  // the space
    CHECK(seen.size() == 95);

    // Characters outside printable ASCII are drawn as '?'.
    Image question(5, 7), tab(5, 7), high(5, 7);
    drawText(question, 0, 0, "?", ink);
    drawText(tab, 0, 0, "\t", ink);
    drawText(high, 0, 0, "\xE9", ink);
    CHECK(tab.pixels == question.pixels);
    CHECK(high.pixels == question.pixels);
    CHECK(countInk(question, ink) > 0);
}

TEST_CASE("fillRect clips to the image", "[viewer]") {
    const Rgb red{1, 0, 0};
    Image image(6, 4);
    fillRect(image, -3, -2, 5, 4, red);  // covers x 0..1, y 0..1
    CHECK(countInk(image, red) == 4);
    CHECK(image.at(1, 1) == red);
    CHECK(image.at(2, 1) != red);
    fillRect(image, 4, 2, 100, 100, red);  // x 4..5, y 2..3
    CHECK(countInk(image, red) == 8);
    CHECK(image.at(5, 3) == red);
    fillRect(image, 0, 0, 0, 4, red);
    fillRect(image, 0, 0, 6, -1, red);
    fillRect(image, 6, 0, 3, 3, red);
    fillRect(image, 0, -5, 6, 5, red);
    CHECK(countInk(image, red) == 8);
    fillRect(image, -(1 << 30), -(1 << 30), 1 << 30, 1 << 30, red);  // ends just before (0, 0)
    CHECK(countInk(image, red) == 8);
    fillRect(image, 2147483000, 0, 2147483000, 4, red);
    fillRect(image, -100, -100, 1000, 1000, red);
    CHECK(countInk(image, red) == 24);
}

TEST_CASE("falseColour goes from black to pale yellow, brighter all the way", "[viewer]") {
    CHECK(falseColour(0) == Rgb{0, 0, 0});
    CHECK(falseColour(-1) == Rgb{0, 0, 0});
    const Rgb top = falseColour(1);
    CHECK(falseColour(7) == top);
    CHECK(top[0] > 0.95f);
    CHECK(top[1] > 0.95f);
    CHECK(top[2] > 0.3f);
    CHECK(top[2] < top[1]);  // yellowish, not white
    auto increasingSteps = [](int samples) {
        int n = 0;
        for (int i = 1; i < samples; ++i)
            n += luminance(falseColour(i / (samples - 1.0))) >
                 luminance(falseColour((i - 1) / (samples - 1.0)));
        return n;
    };
    CHECK(increasingSteps(11) == 10);
    CHECK(increasingSteps(1001) == 1000);
    float brightest = 0;
    for (int i = 0; i <= 1000; ++i)
        brightest = std::max(brightest, luminance(falseColour(i / 1000.0)));
    CHECK(brightest == luminance(top));
    for (int i = 0; i <= 20; ++i)
        for (float v : falseColour(i / 20.0)) CHECK((v >= 0 && v <= 1));
    // Mid-scale is reddish-magenta, as in inferno.
    const Rgb mid = falseColour(0.5);
    CHECK(mid[0] > mid[1]);
    CHECK(mid[0] > mid[2]);
}
