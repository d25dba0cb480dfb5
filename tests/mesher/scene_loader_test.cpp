// Tests of the OBJ/MTL loader: every error with its exact line, warnings, welding, scenes.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/test_support.h"
#include "core/scene.h"
#include "io/scene_obj.h"

namespace fs = std::filesystem;
using namespace dmesh;

namespace {

const std::string kBad = std::string(DMESH_FIXTURES_DIR) + "/bad/";
const std::string kScenes = std::string(DMESH_SCENES_DIR) + "/";

/// A fresh temporary folder, removed with its contents at the end of the test.
using dmesh::test::TempDir;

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
                 "malformed vertex: expected x y z [w] [r g b], found 2 numbers");
    requireError(kBad + "vertex-nan.obj", 3, "non-finite vertex coordinate 'nan'");
    requireError(kBad + "vertex-overflow.obj", 4, "non-finite vertex coordinate '1e999'");
    TempDir dir;
    requireError(dir.write("inf.obj", "v 0 0 0\nv 1 0 -inf\n"), 2, "non-finite");
    requireError(dir.write("five.obj", "v 0 0 0 1 2\n"), 1,
                 "expected x y z [w] [r g b], found 5 numbers");
    requireError(dir.write("eight.obj", "v 0 0 0 1 2 3 4 5\n"), 1,
                 "expected x y z [w] [r g b], found 8 numbers");
    requireError(dir.write("colour.obj", "v 0 0 0 1 x 1\n"), 1,
                 "malformed vertex: 'x' is not a number");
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
    requireError(dir.write("elf.obj", std::string("\x7f"
                                                  "ELF\x02\x01\x01\0\0\0",
                                                  10)),
                 1, "binary data, not an OBJ file");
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
    requireError(kBad + "kd-negative.obj", 7, "material 'bad': Kd -0.2 is negative");
    requireError(kBad + "ke-negative.obj", 4, "material 'bad': Ke -1 is negative");
    requireError(kBad + "kd-nan.obj", 5, "material 'bad': Kd nan is not finite");
    Diagnostics diag;
    try {
        loadScene(kBad + "kd-negative.obj", diag);
        FAIL("no SceneError");
    } catch (const SceneError& e) {
        CHECK(e.where().file == kBad + "kd-negative.mtl");
    }
    TempDir dir;
    const std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
    dir.write("m.mtl", "newmtl m\nKe 1 1 abc\n");
    requireError(dir.write("m.obj", obj), 2, "material 'm': Ke: 'abc' is not a number");
    dir.write("m.mtl", "newmtl m\nKd 0.5 0.5\n");
    requireError(dir.write("m.obj", obj), 2, "Kd needs 1 or 3 numbers");
    dir.write("m.mtl", "newmtl m\nKd 0.5 inf 0.5\n");
    requireError(dir.write("m.obj", obj), 2, "material 'm': Kd inf is not finite");
    dir.write("m.mtl", "newmtl m\nKe 1e999\n");
    requireError(dir.write("m.obj", obj), 2, "material 'm': Ke 1e999 is not finite");
    dir.write("m.mtl", "# a bad Kd before any newmtl is still bad\nKd -1\n");
    requireError(dir.write("m.obj", obj), 2, "before any newmtl: Kd -1 is negative");
}

TEST_CASE("loader accepts Kd in [0, 1] and clamps Kd above 1 with one warning", "[scene]") {
    TempDir dir;
    const std::string mtl = dir.write("k.mtl",
                                      "newmtl white\nKd 1.000 1.000 1.000\n"
                                      "newmtl black\nKd 0 0 0\n"
                                      "newmtl bright\nKd 1.2 0.5 3\n"
                                      "newmtl grey\nKd 1.5\n"
                                      "newmtl lamp\nKd 0.25\nKe 1e300 2 0\n");
    const std::string path =
        dir.write("k.obj",
                  "mtllib k.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\n"
                  "usemtl white\nf 1 2 3\nusemtl black\nf 1 2 4\nusemtl bright\nf 1 3 4\n"
                  "usemtl grey\nf 2 3 4\nusemtl lamp\nf 1 2 5\n");
    Diagnostics diag;
    std::vector<std::string> printed;
    diag.sink = [&](const std::string& w) { printed.push_back(w); };
    const Scene scene = loadScene(path, diag);
    REQUIRE(scene.faces.size() == 5);
    auto kd = [&](size_t f) { return scene.materials[scene.faces[f].material].kd; };
    CHECK(kd(0) == Vec3d{1, 1, 1});
    CHECK(kd(1) == Vec3d{0, 0, 0});
    CHECK(kd(2) == Vec3d{1, 0.5, 1});
    CHECK(kd(3) == Vec3d{1, 1, 1});
    CHECK(kd(4) == Vec3d{0.25, 0.25, 0.25});
    CHECK(scene.materials[scene.faces[4].material].ke == Vec3d{1e300, 2, 0});  // doubles
    REQUIRE(diag.warnings.size() == 2);
    CHECK(diag.warnings[0] == mtl +
                                  ":6: warning: material 'bright': Kd 1.2 0.5 3 is above 1: "
                                  "clamped to 1");
    CHECK(diag.warnings[1] == mtl +
                                  ":8: warning: material 'grey': Kd 1.5 is above 1: clamped "
                                  "to 1");
    CHECK(printed == diag.warnings);  // printed once each
    // The same MTL named twice is read once: no second warning.
    Diagnostics again;
    loadScene(dir.write("k2.obj",
                        "mtllib k.mtl\nmtllib k.mtl k.mtl\nv 0 0 0\nv 1 0 0\n"
                        "v 0 1 0\nv 0 0 1\nusemtl lamp\nf 1 2 3\nusemtl bright\n"
                        "f 1 2 4\n"),
              again);
    CHECK(again.warnings.size() == 2);
}

TEST_CASE("loader ignores MTL statements it does not use, without a word", "[scene]") {
    TempDir dir;
    dir.write("all.mtl",
              "# every statement of the MTL format and its extensions, and one unknown\n"
              "newmtl m\nKa 1 1 1\nKd 0.25 0.5 0.75\nKs 0.5 0.5 0.5\nKe 0 0 0\nNs 96\n"
              "Ni 1.45\nd 1\nTr 0\nTf 1 1 1\nillum 2\nmap_Ka a.png\nmap_Kd -o 0 0 0 d e.png\n"
              "map_Ks s.png\nmap_Ns n.png\nmap_d d.png\nmap_Bump -bm 1 b.png\nbump b.png\n"
              "disp d.png\ndecal c.png\nrefl -type sphere r.png\nPr 0.5\nPm 0\nPs 0\nPc 0\n"
              "Pcr 0.03\naniso 0\nanisor 0\nnorm n.png\nsharpness 60\nmap_Pr r.png\nKm 0.05\n"
              "Ka spectral file.rfl\nfrobnicate 1 2 3\n\tKd\t0.25 0.5 0.75  \r\n"
              "newmtl lamp\nKe 4 4 4\n");
    const std::string path =
        dir.write("all.obj",
                  "mtllib all.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nusemtl m\nf 1 2 3\n"
                  "usemtl lamp\nf 1 2 4\n");
    Diagnostics diag;
    const Scene scene = loadScene(path, diag);
    CHECK(diag.warnings.empty());
    REQUIRE(scene.faces.size() == 2);
    CHECK(scene.materials[scene.faces[0].material].kd == Vec3d{0.25, 0.5, 0.75});
    CHECK(scene.materials[scene.faces[1].material].ke == Vec3d{4, 4, 4});
    // Spectral and CIE XYZ colours cannot be used: a warning, and the statement is skipped.
    dir.write("all.mtl", "newmtl m\nKd spectral file.rfl\nnewmtl lamp\nKe 1 1 1\n");
    Diagnostics spectral;
    const Scene s2 = loadScene(path, spectral);
    REQUIRE(spectral.warnings.size() == 1);
    CHECK(spectral.warnings[0] == (dir.path / "all.mtl").string() +
                                      ":2: warning: material 'm': Kd spectral is not supported; "
                                      "the statement is ignored");
    CHECK(s2.materials[s2.faces[0].material].kd == Vec3d{0.5, 0.5, 0.5});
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
                                 "f 1 2 3\n"              // face0: no names
                                 "o box\nf 1 2 4\n"       // box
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
                                 "f 1 2 3 4\n"      // line 7: kept
                                 "f 3 4 1 2\n"      // rotation of line 7
                                 "f 4 3 2 1\n"      // reversed
                                 "v 1 1 0\n"        // welds with vertex 3
                                 "f 1 2 5 4\n"      // same vertices after welding
                                 "f 1 1 2 2 3 1\n"  // collapses to 1 2 3: kept
                                 "f 1 2 2 1\n"      // collapses to 1 2: degenerate
                                 "f 1 2 5\n");      // duplicate of line 12 after welding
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
    CHECK(countWarnings(diag,
                        ":13: warning: degenerate face (fewer than 3 distinct vertices) "
                        "dropped") == 1);
    CHECK(countWarnings(diag,
                        ":14: warning: duplicate face (same vertices as the face at line "
                        "12) dropped") == 1);
}

TEST_CASE("loader keeps a repeated face of another material: two surfaces in contact", "[scene]") {
    // A box's bottom on a floor, or a light set into a ceiling, meshed alike in a mesh export:
    // the same vertices, either way round, with another material.
    TempDir dir;
    dir.write("l.mtl", std::string(kLightMtl) + "newmtl white\nKd 0.5 0.5 0.5\n");
    std::string path = dir.write("contact.obj",
                                 "mtllib l.mtl\n"
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\n"
                                 "usemtl white\nf 1 2 3\n"    // line 6: kept
                                 "usemtl light\nf 3 2 1\n"    // line 8: other material: kept
                                 "f 2 3 1\n"                  // line 9: repeats line 8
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
    CHECK(countWarnings(diag,
                        ":9: warning: duplicate face (same vertices as the face at line 8) "
                        "dropped") == 1);
    CHECK(countWarnings(diag,
                        ":11: warning: duplicate face (same vertices as the face at line "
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

TEST_CASE("loader reads the OBJ that Blender, 3ds Max and Maya write", "[scene]") {
    // room.obj: a UTF-8 BOM, CRLF line ends, tabs and trailing spaces, vt/vn and the face forms
    // v/vt/vn, v//vn and negative indices, o/g/s/mg/l/p, mtllib with two files and mtllib of
    // a file whose name has a space, a pentagon written over two lines with `\`, a UTF-8 name;
    // the MTL files carry every statement these exporters write, Kd 1 and a Kd above 1.
    const std::string dir = std::string(DMESH_FIXTURES_DIR) + "/exporters/";
    Diagnostics diag;
    const Scene scene = loadScene(dir + "room.obj", diag);
    REQUIRE(diag.warnings.size() == 1);
    CHECK(diag.warnings[0] == dir +
                                  "max.mtl:8: warning: material 'wire_028089177': Kd 1.2 0.5 "
                                  "0.25 is above 1: clamped to 1");
    REQUIRE(scene.positions.size() == 21);
    REQUIRE(scene.faces.size() == 9);
    REQUIRE(scene.materials.size() == 5);  // default, Floor, White, wire_028089177, lambert2SG
    CHECK(scene.positions[0] == Vec3d{-5, 0, 5});
    CHECK(scene.positions[4] == Vec3d{-0.5, 0, -0.5});
    CHECK(scene.positions[12] == Vec3d{1, 3, 0});
    CHECK(scene.positions[19] == Vec3d{0, 3, -4});

    struct Expected {
        int line;
        std::vector<int> vertices;
        const char* name;
        const char* material;
    };
    const std::vector<Expected> expected = {{17, {0, 1, 3, 2}, "Floor", "Floor"},
                                            {52, {4, 5, 6, 7}, "Box001", "wire_028089177"},
                                            {53, {8, 11, 10, 9}, "Box001", "wire_028089177"},
                                            {54, {4, 8, 9, 5}, "Box001", "wire_028089177"},
                                            {55, {7, 6, 10, 11}, "Box001", "wire_028089177"},
                                            {56, {4, 7, 11, 8}, "Box001", "wire_028089177"},
                                            {57, {5, 9, 10, 6}, "Box001", "wire_028089177"},
                                            {70, {12, 13, 14, 15}, "pPlane1", "lambert2SG"},
                                            {79, {16, 17, 18, 19, 20}, "W\xc3\xa4ll", "White"}};
    for (size_t f = 0; f < expected.size(); ++f) {
        INFO("face " << f);
        CHECK(scene.faces[f].where.line == expected[f].line);
        CHECK(scene.faces[f].vertices == expected[f].vertices);
        CHECK(scene.faceName(f) == expected[f].name);
        CHECK(scene.materials[scene.faces[f].material].name == expected[f].material);
    }
    auto material = [&](size_t f) { return scene.materials[scene.faces[f].material]; };
    CHECK(sameColour(material(0).kd, {0.8, 0.8, 0.8}));
    CHECK(material(1).kd == Vec3d{1, 0.5, 0.25});
    CHECK(material(7).ke == Vec3d{10, 10, 10});
    CHECK(material(7).kd == Vec3d{0, 0, 0});
    CHECK(material(8).kd == Vec3d{1, 1, 1});
    size_t lights = 0;
    for (size_t f = 0; f < scene.faces.size(); ++f) lights += material(f).emits();
    CHECK(lights == 1);
}

TEST_CASE("loader joins lines continued with a backslash", "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    const std::string path = dir.write("c.obj",
                                       "mtllib l.mtl\nusemtl light\n"
                                       "v 0 0 \\\n0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                       "f 1 \\\r\n  2 \\ \n 3 \\  # a comment\n 4\n"
                                       "# a comment ending in a backslash \\\n"
                                       "v 5 5 5\n"
                                       "f 1 2 \\\n x\n");  // a statement keeps its first line
    Diagnostics diag;
    try {
        loadScene(path, diag);
        FAIL("no SceneError");
    } catch (const SceneError& e) {
        CHECK(e.where().line == 14);
        CHECK(e.message() == "malformed face vertex 'x'");
    }
    const std::string ok = dir.write("d.obj",
                                     "mtllib l.mtl\nusemtl light\n"
                                     "v 0 0 \\\n0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "f 1 \\\r\n  2 \\ \n 3 \\  # a comment\n 4\n"
                                     "# a comment ending in a backslash \\\n"
                                     "v 5 5 5\nf 1 2 5 \\");  // `\` on the last line
    Diagnostics diag2;
    const Scene scene = loadScene(ok, diag2);
    CHECK(diag2.warnings.empty());
    REQUIRE(scene.faces.size() == 2);
    CHECK(scene.positions[0] == Vec3d{0, 0, 0});
    CHECK(scene.positions[4] == Vec3d{5, 5, 5});
    CHECK(scene.faces[0].vertices == std::vector<int>{0, 1, 2, 3});
    CHECK(scene.faces[0].where.line == 8);
    CHECK(scene.faces[1].where.line == 14);
}

TEST_CASE("loader names UTF-16 files as such", "[scene]") {
    TempDir dir;
    // "v" in UTF-16 big and little endian, as Windows tools save "Unicode" text.
    requireError(dir.write("be.obj", std::string("\xFE\xFF\0v\0 \0"
                                                 "0",
                                                 8)),
                 1, "UTF-16 text; dmesh reads ASCII or UTF-8 OBJ files: save it as UTF-8");
    requireError(dir.write("le.obj", std::string("\xFF\xFEv\0 \0"
                                                 "0\0",
                                                 8)),
                 1, "UTF-16 text");
    dir.write("u.mtl", std::string("\xFF\xFEn\0e\0", 6));
    requireError(dir.write("u.obj", "mtllib u.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), 1,
                 "UTF-16 text; dmesh reads ASCII or UTF-8 MTL files");
}

TEST_CASE("loader keeps # inside names and reads vertex colours", "[scene]") {
    TempDir dir;
    dir.write("m.mtl", "newmtl wood#2\nKd 0.25\nnewmtl wood#3 # a comment\nKe 1 1 1\n");
    const std::string path = dir.write("m.obj",
                                       "mtllib m.mtl\n"
                                       "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0.5 0.5 0.5 \n"
                                       "v 0 0 1 1 0.2 0.3 0.4 #comment\n"
                                       "usemtl wood#2\nf 1 2 3\nusemtl wood#3\nf 1 2 4\n");
    Diagnostics diag;
    const Scene scene = loadScene(path, diag);
    CHECK(diag.warnings.empty());
    REQUIRE(scene.positions.size() == 4);
    CHECK(scene.positions[3] == Vec3d{0, 0, 1});
    REQUIRE(scene.faces.size() == 2);
    CHECK(scene.materials[scene.faces[0].material].name == "wood#2");
    CHECK(scene.materials[scene.faces[0].material].kd == Vec3d{0.25, 0.25, 0.25});
    CHECK(scene.materials[scene.faces[1].material].name == "wood#3");
    CHECK(scene.materials[scene.faces[1].material].emits());
}

TEST_CASE("loader finds MTL files: several per line, spaces, backslashes, after usemtl",
          "[scene]") {
    TempDir dir;
    fs::create_directories(dir.path / "mat");
    dir.write("a.mtl", "newmtl a\nKd 0.25\n");
    dir.write("b.mtl", "newmtl b\nKd 0.75\n");
    dir.write("my materials.mtl", "newmtl c\nKe 1 1 1\n");
    dir.write("mat/d.mtl", "newmtl d\nKd 0.125\n");
    dir.write("late.mtl", "newmtl late\nKd 1\n");
    // Material names keep inner spaces and lose the outer ones (3ds Max writes
    // "newmtl Material name with many, many spaces " and "usemtl ... spaces   ").
    dir.write("e.mtl", "newmtl  many  spaces \nKd 0.0625\n");
    const std::string path =
        dir.write("m.obj",
                  "mtllib a.mtl b.mtl\nmtllib my materials.mtl\nmtllib .\\mat\\d.mtl\n"
                  "mtllib e.mtl\n"
                  "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nv 2 2 2\n"
                  "usemtl a\nf 1 2 3\nusemtl b\nf 1 2 4\nusemtl c\nf 1 3 4\nusemtl d\nf 2 3 4\n"
                  "usemtl late\nf 1 2 5\nusemtl many spaces   \nf 1 2 6\n"
                  "mtllib late.mtl\n");
    Diagnostics diag;
    const Scene scene = loadScene(path, diag);
    CHECK(diag.warnings.empty());
    REQUIRE(scene.faces.size() == 6);
    const std::vector<std::string> names = {"a", "b", "c", "d", "late", "many spaces"};
    const std::vector<double> kd = {0.25, 0.75, 0.5, 0.125, 1, 0.0625};
    for (size_t f = 0; f < names.size(); ++f) {
        INFO(names[f]);
        CHECK(scene.materials[scene.faces[f].material].name == names[f]);
        CHECK(scene.materials[scene.faces[f].material].kd[2] == kd[f]);
    }
}

TEST_CASE("loader warns once per unknown material, at its first usemtl", "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    const std::string path = dir.write("u.obj",
                                       "mtllib l.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                       "usemtl Default\nf 1 2 3\nusemtl light\nf 1 2 4\n"
                                       "usemtl Default\nf 1 3 4\nusemtl Default\nf 2 3 4\n");
    Diagnostics diag;
    const Scene scene = loadScene(path, diag);
    REQUIRE(diag.warnings.size() == 1);
    CHECK(diag.warnings[0] ==
          path + ":6: warning: unknown material 'Default', default material used");
    REQUIRE(scene.faces.size() == 4);
    CHECK(scene.faces[0].material == 0);
    CHECK(scene.faces[2].material == 0);
    CHECK(scene.faces[3].material == 0);
    CHECK(scene.materials[scene.faces[1].material].name == "light");
}

TEST_CASE("loader keeps a face written around twice once and drops other non-simple faces",
          "[scene]") {
    TempDir dir;
    dir.write("l.mtl", kLightMtl);
    const std::string v =
        "mtllib l.mtl\nusemtl light\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "v -1 -1 0\nv -1 0 0\n";
    // A square written around three times (assimp's box_longline.obj does this 117 times).
    Diagnostics diag;
    const Scene scene = loadScene(dir.write("a.obj", v + "f 1 2 3 4 1 2 3 4 1 2 3 4\n"), diag);
    REQUIRE(scene.faces.size() == 1);
    CHECK(scene.faces[0].vertices == std::vector<int>{0, 1, 2, 3});
    REQUIRE(diag.warnings.size() == 1);
    CHECK(diag.warnings[0] == (dir.path / "a.obj").string() +
                                  ":9: warning: face goes around its vertices 3 times: "
                                  "kept once");
    // A figure eight through vertex 1, and a square with a hole joined by a bridge edge (as
    // assimp's concave_polygon.obj): neither has one orientation. Dropped, the rest kept.
    const std::string hole =
        "v 0.25 0.25 0\nv 0.25 0.75 0\nv 0.75 0.75 0\nv 0.75 0.25 0\n"
        "f 1 2 3 4 1 7 8 9 10 7\n";
    Diagnostics diag2;
    const Scene b = loadScene(dir.write("b.obj", v + "f 1 2 3 1 5 6\nf 5 6 1\n" + hole), diag2);
    REQUIRE(b.faces.size() == 1);
    CHECK(b.faces[0].vertices == std::vector<int>{4, 5, 0});
    REQUIRE(diag2.warnings.size() == 2);
    const std::string dropped =
        ": warning: face is not a simple polygon (it passes through a vertex more than once, as "
        "a polygon with a hole or a figure eight does): dropped; split it into simple faces";
    CHECK(diag2.warnings[0] == (dir.path / "b.obj").string() + ":9" + dropped);
    CHECK(diag2.warnings[1] == (dir.path / "b.obj").string() + ":15" + dropped);
    requireError(dir.write("c.obj", v + hole), 0, "no faces left (1 dropped: see the warnings)");
}

TEST_CASE("loader explains files of lines and points only", "[scene]") {
    TempDir dir;
    requireError(dir.write("l.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\np 1\n"), 0,
                 "no faces (its `l` lines and `p` points have no area to mesh)");
    requireError(dir.write("n.obj", "v 1 2. 3.1+e2\n"), 1,
                 "malformed vertex: '3.1+e2' is not a number");
}

// Debian's assimp-testmodels package: every OBJ of it either loads or fails with its line.
// The cases it showed are reproduced above without the package (vertex colours, UTF-16, a
// face written around 117 times, material names with spaces, Kd 1, files of lines or points).
TEST_CASE("assimp's OBJ test models load or fail with their line", "[scene][assimp]") {
    const std::string root = "/usr/share/assimp/models/";
    if (!fs::is_directory(root + "OBJ")) {
        WARN("skipped: " << root << "OBJ not found (Debian package assimp-testmodels)");
        return;
    }
    struct Expected {
        const char* file;
        long faces;         ///< -1: fails
        int line;           ///< of the failure
        const char* error;  ///< start of the message
    };
    const std::vector<Expected> all = {
        {"OBJ/WusonOBJ.obj", 3732, 0, ""},
        {"OBJ/box.obj", 6, 0, ""},
        {"OBJ/box_UTF16BE.obj", -1, 1, "UTF-16 text"},
        {"OBJ/box_longline.obj", 6, 0, ""},
        {"OBJ/box_mat_with_spaces.obj", 6, 0, ""},
        {"OBJ/box_without_lineending.obj", 6, 0, ""},
        {"OBJ/concave_polygon.obj", -1, 0, "no faces left (1 dropped"},  // a hole
        {"OBJ/cube_mtllib_after_g.obj", 12, 0, ""},
        {"OBJ/cube_usemtl.obj", 12, 0, ""},
        {"OBJ/cube_with_vertexcolors.obj", 12, 0, ""},
        {"OBJ/cube_with_vertexcolors_uni.obj", 12, 0, ""},
        {"OBJ/empty_mat.obj", 256, 0, ""},
        {"OBJ/multiple_spaces.obj", 1, 0, ""},
        {"OBJ/number_formats.obj", -1, 11, "malformed vertex: '3.1+e2' is not a number"},
        {"OBJ/point_cloud.obj", -1, 0, "no faces"},
        // Three faces (lines 5556-5558, "Wall-out") repeat three "Base" faces the other way
        // round: surfaces in contact, kept.
        {"OBJ/regr01.obj", 2710, 0, ""},
        {"OBJ/regr_3429812.obj", 3, 0, ""},
        {"OBJ/space_in_material_name.obj", -1, 0, "no faces left (1 dropped"},  // a hole
        {"OBJ/spider.obj", 1312, 0, ""},
        {"OBJ/testline.obj", -1, 0, "no faces (its `l` lines"},
        {"OBJ/testmixed.obj", 6, 0, ""},
        {"OBJ/testpoints.obj", -1, 0, "no faces (its `l` lines"},
        {"invalid/empty.obj", -1, 0, "no faces"},
        {"invalid/malformed.obj", -1, 23, "vertex index 12 is out of range"},
        {"invalid/malformed2.obj", -1, 23, "face with fewer than 3 vertices (0)"}};
    LoadOptions options;
    options.requireLight = false;  // none of them has a light
    for (const Expected& e : all) {
        INFO(e.file);
        if (!fs::exists(root + e.file)) continue;
        Diagnostics diag;
        try {
            const Scene scene = loadScene(root + e.file, diag, options);
            CHECK(long(scene.faces.size()) == e.faces);
        } catch (const SceneError& err) {
            INFO(err.what());
            CHECK(e.faces == -1);
            CHECK(err.where().line == e.line);
            CHECK(err.message().rfind(e.error, 0) == 0);
        }
    }
    // Their materials: Kd 1 (cube_usemtl, regr_3429812), names with spaces, texture maps with
    // Windows paths (spider) load without a warning.
    Diagnostics diag;
    const Scene box = loadScene(root + "OBJ/box_mat_with_spaces.obj", diag, options);
    CHECK(diag.warnings.empty());
    CHECK(box.materials[box.faces[0].material].name == "Material name with many, many spaces");
    CHECK(sameColour(box.materials[box.faces[0].material].kd, {0.2, 0.2, 0.2}));
    const Scene cube = loadScene(root + "OBJ/cube_usemtl.obj", diag, options);
    CHECK(cube.materials[cube.faces[2].material].kd == Vec3d{1, 1, 1});
    Diagnostics spiderDiag;
    const Scene spider = loadScene(root + "OBJ/spider.obj", spiderDiag, options);
    CHECK(spider.materials.size() == 6);
    CHECK(countWarnings(spiderDiag, "degenerate face") == spiderDiag.warnings.size());
}
