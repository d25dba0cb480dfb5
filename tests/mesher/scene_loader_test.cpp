// Tests of the OBJ/MTL loader: every error with its exact line, warnings, welding, scenes.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "mesher/scene.h"

namespace fs = std::filesystem;
using namespace dmesh;

namespace {

const std::string kBad = std::string(DMESH_FIXTURES_DIR) + "/bad/";
const std::string kScenes = std::string(DMESH_SCENES_DIR) + "/";

/// A fresh temporary folder, removed with its contents at the end of the test.
struct TempDir {
    fs::path path;
    TempDir() {
        static int counter = 0;
        path = fs::temp_directory_path() /
               ("dmesh-scene-loader-test-" + std::to_string(getpid()) + "-" +
                std::to_string(counter++));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    /// Writes `text` to `name` in the folder and returns its path.
    std::string write(const std::string& name, const std::string& text) const {
        std::ofstream out(path / name, std::ios::binary);
        out << text;
        return (path / name).string();
    }
};

/// Loads `path` expecting a SceneError at `line` whose message contains `text`.
void requireError(const std::string& path, int line, const std::string& text,
                  const LoadOptions& options = {}) {
    Diagnostics diag;
    try {
        loadScene(path, diag, options);
        FAIL("no SceneError for " << path);
    } catch (const SceneError& e) {
        INFO(e.what());
        CHECK(e.where().line == line);
        CHECK(e.message().find(text) != std::string::npos);
        CHECK(std::string(e.what()).find(e.where().str() + ": ") == 0);
    }
}

/// The number of warnings containing `text`.
size_t countWarnings(const Diagnostics& diag, const std::string& text) {
    size_t n = 0;
    for (const auto& w : diag.warnings) n += w.find(text) != std::string::npos;
    return n;
}

/// Kd/Ke equal to `expected` up to float rounding: tinyobjloader::tinyobjloader is the
/// float build of tinyobj (real_t = float); the double build is tinyobjloader_double.
bool sameColour(const Vec3d& actual, const Vec3d& expected) {
    for (int c = 0; c < 3; ++c)
        if (actual[c] != Approx(expected[c]).epsilon(1e-6)) return false;
    return true;
}

const char* kLightMtl = "newmtl light\nKd 0 0 0\nKe 1 2 3\n";

}  // namespace

TEST_CASE("loader reports malformed vertices with their line", "[scene]") {
    requireError(kBad + "malformed-vertex.obj", 4, "malformed vertex: 'abc' is not a number");
    requireError(kBad + "vertex-too-few-numbers.obj", 3,
                 "malformed vertex: expected 3 or 4 numbers, found 2");
    requireError(kBad + "vertex-nan.obj", 3, "non-finite vertex coordinate 'nan'");
    requireError(kBad + "vertex-overflow.obj", 4, "non-finite vertex coordinate '1e999'");
    TempDir dir;
    requireError(dir.write("inf.obj", "v 0 0 0\nv 1 0 -inf\n"), 2, "non-finite");
    requireError(dir.write("five.obj", "v 0 0 0 1 2\n"), 1, "expected 3 or 4 numbers, found 5");
}

TEST_CASE("loader reports bad faces with their line", "[scene]") {
    requireError(kBad + "face-index-zero.obj", 5, "vertex index 0 is invalid");
    requireError(kBad + "face-index-zero.obj", 5, "(3 vertices defined so far)");
    requireError(kBad + "face-index-out-of-range.obj", 6,
                 "vertex index 4 is out of range (3 vertices defined so far)");
    requireError(kBad + "face-negative-index-out-of-range.obj", 5,
                 "vertex index -4 is out of range (3 vertices defined so far)");
    requireError(kBad + "face-two-vertices.obj", 5, "face with fewer than 3 vertices");
    requireError(kBad + "face-malformed-vertex.obj", 6, "malformed face vertex '1/x'");
    TempDir dir;
    const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    requireError(dir.write("a.obj", v + "f 1/1/1/1 2 3\n"), 4, "malformed face vertex");
    requireError(dir.write("b.obj", v + "f 1/ 2 3\n"), 4, "malformed face vertex '1/'");
    requireError(dir.write("c.obj", v + "f 1// 2 3\n"), 4, "malformed face vertex '1//'");
}

TEST_CASE("loader rejects files without faces", "[scene]") {
    requireError(kBad + "empty.obj", 0, "no faces");
    requireError(kBad + "no-faces.obj", 0, "no faces");
    TempDir dir;  // every face degenerate: nothing is left
    requireError(dir.write("d.obj", "v 0 0 0\nv 1 0 0\nf 1 2 1\n"), 0, "no faces");
}

TEST_CASE("loader rejects binary data with its line", "[scene]") {
    TempDir dir;
    requireError(dir.write("elf.obj", std::string("\x7f" "ELF\x02\x01\x01\0\0\0", 10)), 1,
                 "binary data, not an OBJ file");
    const char nul[] = "v 0 0 0\nv 1 0 0\nv 0 1\0 0\n";
    requireError(dir.write("nul.obj", std::string(nul, sizeof nul - 1)), 3,
                 "binary data, not an OBJ file");
}

TEST_CASE("loader reports missing and unreadable files at line 0", "[scene]") {
    requireError(kBad + "does-not-exist.obj", 0, "cannot open: No such file or directory");
    requireError(kBad, 0, "is a directory, not a file");
    requireError(std::string(DMESH_FIXTURES_DIR) + "/bad", 0, "is a directory, not a file");
    // An unreadable (chmod 000) file is not tested: the tests run as root, who can read it,
    // so such a test could not fail.
}

TEST_CASE("loader rejects bad Kd and Ke with the MTL line", "[scene]") {
    requireError(kBad + "kd-too-large.obj", 7, "material 'bad': Kd 1.2 is outside [0, 1)");
    requireError(kBad + "kd-one.obj", 4, "material 'bad': Kd 1 is outside [0, 1)");
    requireError(kBad + "ke-negative.obj", 4, "material 'bad': Ke -1 is negative");
    requireError(kBad + "kd-nan.obj", 5, "material 'bad': Kd nan is not finite");
    Diagnostics diag;
    try {
        loadScene(kBad + "kd-too-large.obj", diag);
    } catch (const SceneError& e) {
        CHECK(e.where().file == kBad + "kd-too-large.mtl");
    }
    TempDir dir;
    const std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
    dir.write("m.mtl", "newmtl m\nKe 1 1 abc\n");
    requireError(dir.write("m.obj", obj), 2, "material 'm': Ke: 'abc' is not a number");
    dir.write("m.mtl", "newmtl m\nKd 0.5 0.5\n");
    requireError(dir.write("m.obj", obj), 2, "Kd needs 1 or 3 numbers");
}

TEST_CASE("loader requires a light unless told otherwise", "[scene]") {
    TempDir dir;
    dir.write("dark.mtl", "newmtl grey\nKd 0.5 0.5 0.5\n");
    std::string path =
        dir.write("dark.obj", "mtllib dark.mtl\nusemtl grey\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    requireError(path, 0, "no light: no face has a material with Ke > 0");
    Diagnostics diag;
    LoadOptions options;
    options.requireLight = false;
    Scene scene = loadScene(path, diag, options);
    CHECK(scene.faces.size() == 1);
    CHECK(diag.warnings.empty());
}

TEST_CASE("loader welds equal coordinates and resolves negative indices", "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    // Two quads sharing an edge, written with their own vertices; -0 equals 0.
    std::string path = dir.write("weld.obj",
                                 "mtllib l.mtl\r\n"
                                 "usemtl light\r\n"
                                 "v 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\n"
                                 "f 1/1 2/2 3/3 4/4\r\n"
                                 "v 1 -0.0 0\r\nv 2 0 0\r\nv 2 1 0\r\nv 1 1 -0\r\n"
                                 "f -4//1 -3//1 -2//1 -1//1\r\n"
                                 "v 9 9 9 1.0\r\n");  // unused, with w: fine
    Diagnostics diag;
    Scene scene = loadScene(path, diag);
    CHECK(diag.warnings.empty());
    REQUIRE(scene.positions.size() == 7);
    REQUIRE(scene.faces.size() == 2);
    CHECK(scene.faces[0].vertices == std::vector<int>{0, 1, 2, 3});
    CHECK(scene.faces[1].vertices == std::vector<int>{1, 4, 5, 2});
    CHECK(scene.positions[1] == Vec3d{1, 0, 0});
    CHECK(!std::signbit(scene.positions[1][1]));
    CHECK(scene.positions[6] == Vec3d{9, 9, 9});
    CHECK(scene.faces[1].where.line == 12);
    CHECK(scene.faces[1].where.file == path);
    CHECK(scene.path == path);
}

TEST_CASE("loader keeps object and group names", "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    std::string path = dir.write("names.obj",
                                 "mtllib l.mtl\nusemtl light\n"
                                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                 "f 1 2 3\n"           // face0: no names
                                 "o box\nf 1 2 4\n"    // box
                                 "g lid  top\nf 1 3 4\n"  // group with two names
                                 "o other\nf 2 3 4\n");   // `o` ends the group
    Diagnostics diag;
    Scene scene = loadScene(path, diag);
    REQUIRE(scene.faces.size() == 4);
    CHECK(scene.faces[1].object == "box");
    CHECK(scene.faces[2].object == "box");
    CHECK(scene.faces[2].group == "lid top");
    CHECK(scene.faces[3].group.empty());
    CHECK(scene.faceName(0) == "face0");
    CHECK(scene.faceName(1) == "box");
    CHECK(scene.faceName(2) == "lid top");
    CHECK(scene.faceName(3) == "other");
}

TEST_CASE("loader assigns materials from usemtl", "[scene]") {
    TempDir dir;
    fs::create_directories(dir.path / "sub" / "mat");
    dir.write("sub/mat/a.mtl",
              "# two materials\nnewmtl red\nKd 0.63 0.065 0.05\n\n"
              "newmtl lamp\nKd 0.78\nKe 17 12 4\n");
    dir.write("sub/b.mtl", "newmtl grey\nKd 0.25 0.25 0.25\n");
    std::string path = dir.write("sub/m.obj",
                                 "mtllib mat/a.mtl b.mtl\n"  // relative to the OBJ's folder
                                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                 "f 1 2 3\n"
                                 "usemtl red\nf 1 2 4\n"
                                 "usemtl lamp\nf 1 3 4\n"
                                 "usemtl grey\nf 2 3 4\n");
    Diagnostics diag;
    Scene scene = loadScene(path, diag);
    CHECK(diag.warnings.empty());
    REQUIRE(scene.materials.size() == 4);
    CHECK(scene.materials[0].name == "default");
    CHECK(scene.materials[0].kd == Vec3d{0.5, 0.5, 0.5});
    CHECK(!scene.materials[0].emits());
    REQUIRE(scene.faces.size() == 4);
    CHECK(scene.faces[0].material == 0);
    const Material& red = scene.materials[scene.faces[1].material];
    CHECK(red.name == "red");
    CHECK(sameColour(red.kd, {0.63, 0.065, 0.05}));
    CHECK(red.ke == Vec3d{0, 0, 0});
    const Material& lamp = scene.materials[scene.faces[2].material];
    CHECK(lamp.name == "lamp");
    CHECK(sameColour(lamp.kd, {0.78, 0.78, 0.78}));  // one Kd number: grey
    CHECK(lamp.ke == Vec3d{17, 12, 4});
    CHECK(lamp.emits());
    CHECK(sameColour(scene.materials[scene.faces[3].material].kd, {0.25, 0.25, 0.25}));
}

TEST_CASE("loader warns about missing MTL files and unknown materials", "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    std::string path = dir.write("w.obj",
                                 "mtllib missing.mtl\n"
                                 "mtllib l.mtl\n"
                                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                 "usemtl light\nf 1 2 3\n"
                                 "usemtl nosuch\nf 1 2 4\n");
    Diagnostics diag;
    std::vector<std::string> printed;
    diag.sink = [&](const std::string& w) { printed.push_back(w); };
    Scene scene = loadScene(path, diag);
    REQUIRE(diag.warnings.size() == 2);
    CHECK(printed == diag.warnings);
    CHECK(diag.warnings[0].find(path + ":1: warning: MTL file") == 0);
    CHECK(countWarnings(diag, "No such file or directory; default material used") == 1);
    CHECK(diag.warnings[1] ==
          path + ":9: warning: unknown material 'nosuch', default material used");
    REQUIRE(scene.faces.size() == 2);
    CHECK(scene.materials[scene.faces[0].material].name == "light");
    CHECK(scene.faces[1].material == 0);
}

TEST_CASE("loader drops duplicate and degenerate faces with a warning", "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    std::string path = dir.write("dup.obj",
                                 "mtllib l.mtl\nusemtl light\n"
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                 "f 1 2 3 4\n"     // line 7: kept
                                 "f 3 4 1 2\n"     // rotation of line 7
                                 "f 4 3 2 1\n"     // reversed
                                 "v 1 1 0\n"       // welds with vertex 3
                                 "f 1 2 5 4\n"     // same vertices after welding
                                 "f 1 1 2 2 3 1\n" // collapses to 1 2 3: kept
                                 "f 1 2 2 1\n"     // collapses to 1 2: degenerate
                                 "f 1 2 5\n");     // duplicate of line 12 after welding
    Diagnostics diag;
    Scene scene = loadScene(path, diag);
    REQUIRE(scene.faces.size() == 2);
    CHECK(scene.faces[0].where.line == 7);
    CHECK(scene.faces[1].where.line == 12);
    CHECK(scene.faces[1].vertices == std::vector<int>{0, 1, 2});
    REQUIRE(diag.warnings.size() == 5);
    for (int line : {8, 9, 11})
        CHECK(countWarnings(diag, ":" + std::to_string(line) +
                                      ": warning: duplicate face (same vertices as the face at "
                                      "line 7) dropped") == 1);
    CHECK(countWarnings(diag, ":13: warning: degenerate face (fewer than 3 distinct vertices) "
                              "dropped") == 1);
    CHECK(countWarnings(diag, ":14: warning: duplicate face (same vertices as the face at line "
                              "12) dropped") == 1);
}

TEST_CASE("loader keeps a repeated face of another material: two surfaces in contact",
          "[scene]") {
    // A box's bottom on a floor, or a light set into a ceiling, meshed alike in a mesh export:
    // the same vertices, either way round, with another material.
    TempDir dir;
    dir.write("l.mtl", std::string(kLightMtl) + "newmtl white\nKd 0.5 0.5 0.5\n");
    std::string path = dir.write("contact.obj",
                                 "mtllib l.mtl\n"
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\n"
                                 "usemtl white\nf 1 2 3\n"    // line 6: kept
                                 "usemtl light\nf 3 2 1\n"    // line 8: other material: kept
                                 "f 2 3 1\n"                   // line 9: repeats line 8
                                 "usemtl white\nf 3 1 2\n"    // line 11: repeats line 6
                                 "v 0 0 1\nf 1 2 4\n"         // line 13: other vertices
                                 "usemtl light\nf 2 4 1\n");  // line 15: other material: kept
    Diagnostics diag;
    Scene scene = loadScene(path, diag);
    REQUIRE(scene.faces.size() == 4);
    CHECK(scene.faces[0].where.line == 6);
    CHECK(scene.faces[1].where.line == 8);
    CHECK(scene.faces[2].where.line == 13);
    CHECK(scene.faces[3].where.line == 15);
    CHECK(scene.faces[0].material != scene.faces[1].material);
    REQUIRE(diag.warnings.size() == 2);
    CHECK(countWarnings(diag, ":9: warning: duplicate face (same vertices as the face at line 8) "
                              "dropped") == 1);
    CHECK(countWarnings(diag, ":11: warning: duplicate face (same vertices as the face at line "
                              "6) dropped") == 1);
}

TEST_CASE("loader ignores known keywords and warns once per unknown one", "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    std::string path = dir.write("k.obj",
                                 "# comment\n\n   \t\nmtllib l.mtl\nusemtl light\n"
                                 "v 0 0 0 # trailing comment\nv 1 0 0\nv 0 1 0\n"
                                 "vt 0 0\nvn 0 0 1\nvp 0.5\ns off\nl 1 2\np 1\n"
                                 "cstype bezier\ndeg 3\ncstype bspline\n"
                                 "f 1 2 3\n");
    Diagnostics diag;
    Scene scene = loadScene(path, diag);
    CHECK(scene.faces.size() == 1);
    REQUIRE(diag.warnings.size() == 2);
    CHECK(diag.warnings[0] == path + ":15: warning: unknown keyword 'cstype' ignored");
    CHECK(diag.warnings[1] == path + ":16: warning: unknown keyword 'deg' ignored");
}

TEST_CASE("shipped scenes load with the expected faces and lights", "[scene]") {
    struct Expected {
        const char* path;
        size_t faces, lights, positions;
    };
    for (const Expected& e : {Expected{"cube-on-floor/cube-on-floor.obj", 8, 1, 16},
                              Expected{"cornell-box/cornell-box.obj", 16, 1, 28},
                              Expected{"boxes-100/boxes-100.obj", 602, 1, 808}}) {
        INFO(e.path);
        Diagnostics diag;
        Scene scene = loadScene(kScenes + e.path, diag);
        CHECK(diag.warnings.empty());
        CHECK(scene.faces.size() == e.faces);
        CHECK(scene.positions.size() == e.positions);
        size_t lights = 0;
        for (const Face& f : scene.faces) lights += scene.materials[f.material].emits();
        CHECK(lights == e.lights);
        for (size_t f = 0; f < scene.faces.size(); ++f) CHECK(scene.faces[f].material != 0);
    }
    Diagnostics diag;
    Scene cornell = loadScene(kScenes + "cornell-box/cornell-box.obj", diag);
    REQUIRE(cornell.faces.size() == 16);
    CHECK(cornell.faceName(2) == "light");
    const Material& light = cornell.materials[cornell.faces[2].material];
    CHECK(light.ke == Vec3d{17, 12, 4});
    CHECK(sameColour(light.kd, {0.78, 0.78, 0.78}));
    CHECK(cornell.materials[cornell.faces[5].material].name == "red");
    CHECK(cornell.faceName(5) == "left_wall");
    CHECK(cornell.faceName(15) == "tall_block");
}

TEST_CASE("diagnostics keep every distinct warning once and stop printing past a bound",
          "[scene]") {
    Diagnostics diag;
    std::vector<std::string> printed;
    diag.sink = [&](const std::string& s) { printed.push_back(s); };
    const size_t n = Diagnostics::kMaxPrinted + 500;
    for (size_t i = 0; i < n; ++i) {
        diag.warn({"scene.obj", int(i + 1)}, "face has fewer than three distinct vertices");
        diag.warn({"scene.obj", int(i + 1)}, "face has fewer than three distinct vertices");
    }
    CHECK(diag.warnings.size() == n);
    REQUIRE(printed.size() == Diagnostics::kMaxPrinted + 1);
    CHECK(printed.front() == "scene.obj:1: warning: face has fewer than three distinct vertices");
    CHECK(printed.back().find("the rest are not printed") != std::string::npos);
}
