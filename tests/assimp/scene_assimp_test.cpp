// Tests of the Assimp scene reader and of scenes from several files: a glTF copy of the Cornell
// box (written by obj_to_gltf.py, with a node transform that its vertex data undoes) loads as
// the OBJ does; glTF materials (emissive strength, textures); real models of Debian's
// assimp-testmodels; bad files; merging files.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/test_support.h"
#include "core/scene.h"
#include "core/srgb.h"
#include "io/scene_assimp.h"
#include "io/scene_load.h"
#include "io/scene_obj.h"

namespace fs = std::filesystem;
using namespace dmesh;

namespace {

const std::string kCornell = std::string(DMESH_SCENES_DIR) + "/cornell-box/cornell-box.obj";
const std::string kModels = std::string(DMESH_ASSIMP_MODELS_DIR) + "/";
const std::string kLight = std::string(DMESH_FIXTURES_DIR) + "/assimp/light.obj";

using dmesh::test::TempDir;

/// Runs the converter: OBJ -> glTF (.gltf + .bin, or .glb), with extra arguments.
std::string convert(const std::string& obj, const std::string& out, const std::string& extra = "") {
    const std::string cmd =
        "python3 '" + std::string(DMESH_OBJ_TO_GLTF) + "' '" + obj + "' '" + out + "' " + extra;
    REQUIRE(std::system(cmd.c_str()) == 0);
    return out;
}

bool near(const Vec3d& a, const Vec3d& b, double rel) {
    for (int k = 0; k < 3; ++k)
        if (std::abs(a[k] - b[k]) > rel * std::max(1.0, std::abs(b[k]))) return false;
    return true;
}

bool sameColour(const Vec3d& actual, const Vec3d& expected) {
    for (int c = 0; c < 3; ++c)
        if (actual[c] != Approx(expected[c]).epsilon(1e-6).margin(1e-12)) return false;
    return true;
}

const Material* findMaterial(const Scene& s, const std::string& name) {
    for (const Material& m : s.materials)
        if (m.name == name) return &m;
    return nullptr;
}

size_t countWarnings(const Diagnostics& diag, const std::string& text) {
    return size_t(std::count_if(diag.warnings.begin(), diag.warnings.end(),
                                [&](const auto& w) { return w.find(text) != std::string::npos; }));
}

/// `glTF` is the OBJ scene with every face split into a triangle fan, in order, at the same
/// positions (to 1e-6 relative) and with the same orientation (each triangle's vertex cycle, from
/// any start), with the same group, material name, Kd and Ke.
void requireSameScene(const Scene& obj, const Scene& gltf) {
    size_t triangles = 0;
    for (const Face& f : obj.faces) triangles += f.vertices.size() - 2;
    REQUIRE(gltf.faces.size() == triangles);
    CHECK(gltf.positions.size() == obj.positions.size());  // welded alike
    size_t t = 0;
    for (const Face& f : obj.faces)
        for (size_t k = 1; k + 1 < f.vertices.size(); ++k, ++t) {
            const Face& g = gltf.faces[t];
            INFO("OBJ face at line " << f.where.line << ", triangle " << k);
            REQUIRE(g.vertices.size() == 3);
            const int expected[3] = {f.vertices[0], f.vertices[k], f.vertices[k + 1]};
            int start = 0;
            while (start < 3 &&
                   !near(gltf.positions[g.vertices[start]], obj.positions[expected[0]], 1e-6))
                ++start;
            REQUIRE(start < 3);
            for (int c = 0; c < 3; ++c)
                CHECK(near(gltf.positions[g.vertices[(start + c) % 3]], obj.positions[expected[c]],
                           1e-6));
            CHECK(g.group == f.group);
            const Material& mo = obj.materials[f.material];
            const Material& mg = gltf.materials[g.material];
            CHECK(mg.name == mo.name);
            CHECK(sameColour(mg.kd, mo.kd));
            CHECK(sameColour(mg.ke, mo.ke));
        }
}

}  // namespace

TEST_CASE("a glTF copy of the Cornell box loads as the OBJ", "[assimp]") {
    TempDir dir;
    Diagnostics diagObj;
    const Scene obj = loadScene(kCornell, diagObj);
    for (const char* name : {"cornell.gltf", "cornell.glb"}) {
        SECTION(name) {
            const std::string path = convert(kCornell, dir.file(name));
            Diagnostics diag;
            const Scene gltf = loadScenes({path}, diag);
            CHECK(gltf.path == path);
            requireSameScene(obj, gltf);
            // Ke 17 12 4 is written as emissiveFactor 1 12/17 4/17 and emissiveStrength 17.
            const Material* light = findMaterial(gltf, "light");
            REQUIRE(light);
            CHECK(light->ke[0] == Approx(17).epsilon(1e-6));
            CHECK(light->ke[1] == Approx(12).epsilon(1e-6));
            CHECK(light->ke[2] == Approx(4).epsilon(1e-6));
            CHECK(diag.warnings.empty());
        }
    }
}

TEST_CASE("a glTF node that mirrors keeps the faces' fronts", "[assimp]") {
    // Under a transform of negative determinant glTF's triangles are clockwise: the reader
    // reverses them, so that the mirrored copy (its triangles written clockwise) is the OBJ.
    TempDir dir;
    Diagnostics diagObj, diag;
    const Scene obj = loadScene(kCornell, diagObj);
    requireSameScene(obj, loadScenes({convert(kCornell, dir.file("m.glb"), "--mirror")}, diag));
}

TEST_CASE("glTF node transforms are composed in double precision", "[assimp]") {
    // The root matrix turns by 90 degrees and translates by (100, -50, 25): the vertex data of
    // the floor (y = 0 in the OBJ) is at y = 50; exact in float, so the floor is exactly at 0.
    TempDir dir;
    Diagnostics diag;
    const Scene s = loadAssimpScene(convert(kCornell, dir.file("c.gltf")), diag);
    bool sawFloor = false;
    for (const Face& f : s.faces)
        if (f.group == "floor") {
            sawFloor = true;
            for (int v : f.vertices) CHECK(s.positions[v][1] == 0.0);
        }
    CHECK(sawFloor);
    // (552.8, 0, 0) is stored as local (25, 50, 452.8) in float: back to 552.8 within float
    // rounding of 452.8 (about 3e-5), and exactly 0 in z.
    const Vec3d corner{552.8, 0, 0};
    const auto it = std::find_if(s.positions.begin(), s.positions.end(),
                                 [&](const Vec3d& p) { return near(p, corner, 1e-7); });
    REQUIRE(it != s.positions.end());
    CHECK((*it)[2] == 0.0);
}

TEST_CASE("a glTF emissive strength multiplies the emissive factor", "[assimp]") {
    TempDir dir;
    dir.write("lamp.mtl", "newmtl lamp\nKd 0.2 0.4 0.6\nKe 3 6 1.5\n");
    const std::string obj =
        dir.write("lamp.obj",
                  "mtllib lamp.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl lamp\nf 1 2 3 4\n");
    Diagnostics diag;
    const Scene s = loadScenes({convert(obj, dir.file("lamp.glb"))}, diag);
    const Material* m = findMaterial(s, "lamp");
    REQUIRE(m);
    // emissiveFactor (0.5, 1, 0.25) times emissiveStrength 6.
    CHECK(sameColour(m->ke, {3, 6, 1.5}));
    CHECK(sameColour(m->kd, {0.2, 0.4, 0.6}));
    CHECK(s.faces.size() == 2);
}

TEST_CASE("a texture-only glTF base colour is the mean of its texels", "[assimp]") {
    TempDir dir;
    // The converter's 2x2 texture: 255 128 0, 0 255 0, 64 0 255, 255 255 255 (sRGB).
    auto lin = [](int v) { return srgbDecode(v / 255.0); };
    const Vec3d mean{(lin(255) + lin(0) + lin(64) + lin(255)) / 4,
                     (lin(128) + lin(255) + lin(0) + lin(255)) / 4,
                     (lin(0) + lin(0) + lin(255) + lin(255)) / 4};
    for (const char* name : {"t.gltf", "t.glb"}) {  // a PNG file beside it; embedded
        SECTION(name) {
            Diagnostics diag;
            const Scene s =
                loadScenes({convert(kCornell, dir.file(name), "--texture white")}, diag);
            const Material* white = findMaterial(s, "white");
            REQUIRE(white);
            CHECK(sameColour(white->kd, mean));
            CHECK(countWarnings(diag, "material 'white': base colour texture") == 1);
            CHECK(countWarnings(diag, "the mean over its 4 pixels") == 1);
            const Material* red = findMaterial(s, "red");  // untextured: its factor
            REQUIRE(red);
            CHECK(sameColour(red->kd, {0.63, 0.065, 0.05}));
        }
    }
    SECTION("a texture that cannot be read") {
        const std::string path = convert(kCornell, dir.file("m.gltf"), "--texture white");
        fs::remove(dir.file("m.png"));
        Diagnostics diag;
        const Scene s = loadScenes({path}, diag);
        const Material* white = findMaterial(s, "white");
        REQUIRE(white);
        CHECK(sameColour(white->kd, {0.5, 0.5, 0.5}));  // the stated default, factor 1
        CHECK(countWarnings(diag, "cannot be read") == 1);
    }
}

TEST_CASE("real models of assimp-testmodels load", "[assimp]") {
    struct Case {
        const char* path;
        size_t minFaces;
    };
    for (const Case& c : {Case{"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", 12},
                          Case{"glTF2/BoxTextured-glTF/BoxTextured.gltf", 12},
                          Case{"glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", 1000},
                          Case{"Collada/duck.dae", 2000}, Case{"PLY/cube.ply", 6}}) {
        INFO(c.path);
        Diagnostics diag;
        LoadOptions noLight;
        noLight.requireLight = false;
        const Scene s = loadScenes({kModels + c.path}, diag, noLight);
        CHECK(s.faces.size() >= c.minFaces);
        for (const Vec3d& p : s.positions)
            CHECK((std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])));
        for (const Material& m : s.materials)
            for (double v : m.kd) CHECK((v >= 0 && v <= 1));
        // Without a light of their own they need a second file.
        Diagnostics diag2;
        CHECK_THROWS_AS(loadScenes({kModels + c.path}, diag2), SceneError);
        Diagnostics diag3;
        const Scene lit = loadScenes({kModels + c.path, kLight}, diag3);
        CHECK(lit.faces.size() == s.faces.size() + 1);
    }
    // BoxTextured's base colour is its CesiumLogoFlat texture: a mean, with a warning.
    Diagnostics diag;
    const Scene box =
        loadScenes({kModels + "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", kLight}, diag);
    const Material* texture = findMaterial(box, "Texture");
    REQUIRE(texture);
    CHECK(countWarnings(diag, "material 'Texture': base colour texture '*0'") == 1);
    CHECK(texture->kd[0] > 0.05);
    CHECK(texture->kd[0] < 0.95);
}

TEST_CASE("files Assimp cannot read are scene errors naming the file", "[assimp]") {
    TempDir dir;
    auto requireError = [](const std::string& path, const std::string& text) {
        Diagnostics diag;
        try {
            loadScenes({path}, diag);
            FAIL("no SceneError for " << path);
        } catch (const SceneError& e) {
            INFO(e.what());
            CHECK(e.where().file == path);
            CHECK(std::string(e.what()).find(path + ": ") == 0);
            CHECK(e.message().find(text) != std::string::npos);
        }
    };
    requireError(dir.write("corrupt.glb", std::string("glTF\x02\0\0\0\x40\0\0\0garbage", 19)),
                 "cannot read the model: ");
    requireError(dir.write("noise.fbx", "this is not a model\n"), "cannot read the model: ");
    requireError(dir.file("missing.glb"), "cannot open: No such file or directory");
    requireError(kModels + "glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "non-finite");
}

TEST_CASE("several files merge into one scene", "[assimp]") {
    TempDir dir;
    dir.write("box.mtl", "newmtl white\nKd 0.8 0.8 0.8\n");
    const std::string box = dir.write("box.obj",
                                      "mtllib box.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 1 0\n"
                                      "v 0 1 0\nf 1 2 3 4\n");
    dir.write("lamp.mtl", "newmtl white\nKd 0.3 0.3 0.3\nKe 5 5 5\n");
    const std::string lamp = dir.write("lamp.obj",
                                       "mtllib lamp.mtl\nusemtl white\nv 0 0 2\nv 0 1 2\n"
                                       "v 1 1 2\nv 1 0 2\nv 0 0 0\nf 1 2 3 4\n");
    SECTION("positions, faces and materials") {
        Diagnostics diag;
        const Scene s = loadScenes({box, lamp}, diag);
        CHECK(s.path == box + " + " + lamp);
        REQUIRE(s.faces.size() == 2);
        CHECK(s.positions.size() == 8);  // (0, 0, 0) of the lamp file is welded to the box's
        REQUIRE(s.materials.size() == 3);
        CHECK(s.materials[0].name == "default");
        CHECK(s.materials[1].name == "white");
        CHECK(s.materials[2].name == "white@lamp");  // unique per file
        CHECK(s.faces[0].material == 1);
        CHECK(s.faces[1].material == 2);
        CHECK(sameColour(s.materials[2].ke, {5, 5, 5}));
        CHECK(s.faces[1].vertices == std::vector<int>{4, 5, 6, 7});
        CHECK(s.faces[1].where.file == lamp);
        CHECK(s.faces[1].where.line == 8);
    }
    SECTION("the light may come from any file") {
        Diagnostics diag;
        try {
            loadScenes({box}, diag);
            FAIL("no SceneError without a light");
        } catch (const SceneError& e) {
            CHECK(e.message().find("no light") != std::string::npos);
        }
        CHECK_NOTHROW(loadScenes({box, lamp}, diag));
        CHECK_NOTHROW(loadScenes({lamp, box}, diag));
        const std::string dark = dir.write("dark.obj", "v 5 5 5\nv 6 5 5\nv 6 6 5\nf 1 2 3\n");
        try {
            loadScenes({box, dark}, diag);
            FAIL("no SceneError without a light");
        } catch (const SceneError& e) {
            CHECK(e.where().file == box + " + " + dark);
            CHECK(e.message().find("no light") != std::string::npos);
        }
    }
    SECTION("a file given twice is an error") {
        Diagnostics diag;
        try {
            loadScenes({box, lamp, (dir.path / "." / "box.obj").string()}, diag);
            FAIL("no SceneError for a file given twice");
        } catch (const SceneError& e) {
            CHECK(e.where().file == (dir.path / "." / "box.obj").string());
            CHECK(e.message() == "is the same file as " + box + " (each scene file is given once)");
        }
    }
    SECTION("errors of the second file name the second file") {
        const std::string bad = dir.write("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
        Diagnostics diag;
        try {
            loadScenes({box, bad}, diag);
            FAIL("no SceneError for " << bad);
        } catch (const SceneError& e) {
            CHECK(e.where().file == bad);
            CHECK(e.where().line == 3);
        }
        const std::string corrupt = dir.write("corrupt.glb", "glTF garbage");
        try {
            loadScenes({box, corrupt}, diag);
            FAIL("no SceneError for " << corrupt);
        } catch (const SceneError& e) {
            CHECK(e.where().file == corrupt);
        }
    }
}

TEST_CASE("the reader is chosen by the extension in any case", "[assimp]") {
    CHECK(isObjScenePath("a/b.obj"));
    CHECK(isObjScenePath("B.OBJ"));
    CHECK(isObjScenePath("c.Obj"));
    CHECK_FALSE(isObjScenePath("d.glb"));
    CHECK_FALSE(isObjScenePath("obj"));
    TempDir dir;
    const std::string upper = convert(kCornell, dir.file("CORNELL.GLB"));
    Diagnostics diag;
    CHECK(loadScenes({upper}, diag).faces.size() == 32);
    // An OBJ named .OBJ goes to dmesh's reader: its errors have line numbers.
    const std::string bad = dir.write("BAD.OBJ", "v 0 0 0\nv 1 0 x\n");
    try {
        loadScenes({bad}, diag);
        FAIL("no SceneError");
    } catch (const SceneError& e) {
        CHECK(e.where().line == 2);
    }
}
