// Triangulated surfaces are surfaces: edge-adjacent, exactly coplanar faces of one material and
// orientation are meshed as one polygon (exact_scene.cpp), so that splitting a scene's quads
// into triangles, or re-meshing dmesh's own export, gives the curves of the original scene.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "io/mesh_obj_writer.h"
#include "io/scene_obj.h"
#include "mesher/mesher_internal.h"

namespace fs = std::filesystem;
using namespace dmesh;

namespace {

std::string scenePath(const std::string& name) {
    return std::string(DMESH_SCENES_DIR) + "/" + name + "/" + name + ".obj";
}

struct TempDir {
    fs::path path;
    TempDir() {
        static int counter = 0;
        path = fs::temp_directory_path() /
               ("dmesh-merge-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string write(const std::string& name, const std::string& text) const {
        std::ofstream(path / name) << text;
        return (path / name).string();
    }
};

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// One face to write: vertex indices into the scene's positions, and the input face whose
/// material and group it takes.
struct OutFace {
    int source;
    std::vector<int> vertices;
};

/// Writes the faces as OBJ (every position of the scene, in order, so that welded ids stay the
/// same) with an MTL of the scene's materials, named m0, m1, ...
std::string writeScene(const fs::path& dir, const Scene& scene, const std::vector<OutFace>& faces) {
    std::ofstream mtl(dir / "scene.mtl");
    for (size_t m = 0; m < scene.materials.size(); ++m) {
        const Material& mat = scene.materials[m];
        mtl << "newmtl m" << m << "\nKd " << number(mat.kd[0]) << ' ' << number(mat.kd[1]) << ' '
            << number(mat.kd[2]) << "\n";
        if (mat.emits())
            mtl << "Ke " << number(mat.ke[0]) << ' ' << number(mat.ke[1]) << ' '
                << number(mat.ke[2]) << "\n";
    }
    const fs::path objPath = dir / "scene.obj";
    std::ofstream obj(objPath);
    obj << "mtllib scene.mtl\n";
    for (const Vec3d& p : scene.positions)
        obj << "v " << number(p[0]) << ' ' << number(p[1]) << ' ' << number(p[2]) << "\n";
    for (const OutFace& f : faces) {
        const Face& src = scene.faces[f.source];
        obj << "g " << scene.faceName(size_t(f.source)) << "\nusemtl m" << src.material << "\nf";
        for (int v : f.vertices) obj << ' ' << v + 1;
        obj << "\n";
    }
    return objPath.string();
}

/// Exactly planar (as the exact scene decides it).
bool planar(const Scene& scene, const Face& face) {
    std::vector<exact::Point3> pts;
    for (int v : face.vertices) pts.push_back(exact::toExact(scene.positions[v]));
    for (size_t i = 2; i < pts.size(); ++i)
        if (!CGAL::collinear(pts[0], pts[1], pts[i])) {
            for (const auto& p : pts)
                if (!CGAL::coplanar(pts[0], pts[1], pts[i], p)) return false;
            return true;
        }
    return true;
}

enum class Split {
    Fan,     ///< each polygon a fan from its first vertex
    Rotated  ///< a fan from its second vertex: quads along their other diagonal
};

/// Every planar face of more than three vertices split into triangles; non-planar faces as they
/// are (the mesher fans them itself; another diagonal would change their shape).
std::vector<OutFace> triangulated(const Scene& scene, Split how) {
    std::vector<OutFace> out;
    for (size_t f = 0; f < scene.faces.size(); ++f) {
        std::vector<int> ring = scene.faces[f].vertices;
        if (ring.size() == 3 || !planar(scene, scene.faces[f])) {
            out.push_back({int(f), ring});
            continue;
        }
        if (how == Split::Rotated) std::rotate(ring.begin(), ring.begin() + 1, ring.end());
        for (size_t i = 1; i + 1 < ring.size(); ++i)
            out.push_back({int(f), {ring[0], ring[i], ring[i + 1]}});
    }
    return out;
}

/// Equal up to where the ring starts.
bool sameRing(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b) {
    if (a.size() != b.size()) return false;
    for (size_t k = 0; k < a.size(); ++k) {
        bool same = true;
        for (size_t i = 0; i < a.size() && same; ++i) same = a[(i + k) % a.size()] == b[i];
        if (same) return true;
    }
    return false;
}

/// Total curve length per type (scene units, from the exported doubles).
std::map<EdgeType, double> curveLengths(const DiscontinuityMesh& m) {
    std::map<EdgeType, double> len{
        {EdgeType::D0, 0}, {EdgeType::EV, 0}, {EdgeType::VE, 0}, {EdgeType::EEE, 0}};
    for (const MeshCurve& c : m.curves)
        for (size_t i = 0; i + 1 < c.vertices.size(); ++i) {
            const Vec3d& a = m.vertices[c.vertices[i]];
            const Vec3d& b = m.vertices[c.vertices[i + 1]];
            len[c.type] += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                     (a[2] - b[2]) * (a[2] - b[2]));
        }
    return len;
}

/// Curves generated by a flat edge, or by a vertex that is no corner of the surface: must be none.
int curvesFromFlatGenerators(const exact::ExactMeshing& m) {
    const exact::ExactScene& s = m.scene;
    int bad = 0;
    for (const auto& rm : m.meshes)
        for (const auto& c : rm->curves()) {
            for (int e : {c.gen.occluderEdge, c.gen.occluderEdge2, c.gen.occluderEdge3})
                bad += e >= 0 && s.edges[e].flat && !isFacePlane(c);
            bad += c.gen.occluderVertex >= 0 && !s.corner[c.gen.occluderVertex];
        }
    return bad;
}

}  // namespace

TEST_CASE("triangulated scenes mesh as their polygons: same curves, about the same triangles",
          "[mesher][merge]") {
    const std::string name = GENERATE(as<std::string>{}, "cube-on-floor", "cornell-box", "table");
    const Split how = GENERATE(Split::Fan, Split::Rotated);
    INFO(name << (how == Split::Fan ? " fan" : " other diagonal"));
    TempDir tmp;
    Diagnostics diag;
    const Scene scene = loadScene(scenePath(name), diag);
    MeshInvariants inv;
    const DiscontinuityMesh quads = meshScene(scene, MeshOptions{}, diag, &inv);
    REQUIRE(inv.ok());

    const std::vector<OutFace> faces = triangulated(scene, how);
    Diagnostics diagTri;
    const Scene tri = loadScene(writeScene(tmp.path, scene, faces), diagTri);
    REQUIRE(tri.faces.size() == faces.size());
    CHECK(tri.faces.size() > scene.faces.size() + 5);  // the scene really is triangulated
    MeshInvariants invTri;
    const DiscontinuityMesh tris = meshScene(tri, MeshOptions{}, diagTri, &invTri);
    CHECK(invTri.ok());

    // The same polygons, each made of the triangles of one input face.
    REQUIRE(tris.polygons.size() == quads.polygons.size());
    for (size_t p = 0; p < quads.polygons.size(); ++p) {
        INFO("polygon " << p << " " << quads.polygons[p].name);
        CHECK(tris.polygons[p].name == quads.polygons[p].name);
        CHECK(tris.polygons[p].area == Approx(quads.polygons[p].area).epsilon(1e-12));
        CHECK(sameRing(tris.polygons[p].outline, quads.polygons[p].outline));
        // A planar face came back as its triangles, merged; a non-planar one as the mesher's fan.
        const int source = quads.polygons[p].face;
        const size_t pieces =
            planar(scene, scene.faces[source])
                ? size_t(std::count_if(faces.begin(), faces.end(),
                                       [&](const OutFace& f) { return f.source == source; }))
                : 1;
        CHECK(tris.polygons[p].faces.size() == pieces);
    }
    const auto lq = curveLengths(quads), lt = curveLengths(tris);
    for (EdgeType t : {EdgeType::D0, EdgeType::EV, EdgeType::VE, EdgeType::EEE}) {
        INFO(edgeTypeName(t) << ": " << lq.at(t) << " against " << lt.at(t));
        CHECK(lt.at(t) == Approx(lq.at(t)).epsilon(1e-9));
    }
    CHECK(lq.at(EdgeType::D0) > 0);
    CHECK(lq.at(EdgeType::EV) > 0);
    CHECK(lq.at(EdgeType::VE) > 0);
    CHECK(tris.curves.size() == quads.curves.size());
    CHECK(double(tris.triangles.size()) <= 1.2 * double(quads.triangles.size()));
    CHECK(double(tris.triangles.size()) >= double(quads.triangles.size()) / 1.2);
}

TEST_CASE("re-meshing dmesh's own export gives back the scene's polygons and curves",
          "[mesher][merge]") {
    // The export is one triangle per face, in one group per polygon (and _hidden groups for the
    // covered parts), with nodes repeated along D0 cracks (the loader welds equal coordinates)
    // and mesh vertices along every polygon edge.
    TempDir tmp;
    Diagnostics diag;
    const Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    MeshInvariants inv;
    const DiscontinuityMesh first = meshScene(scene, MeshOptions{}, diag, &inv);
    REQUIRE(inv.ok());
    const std::string path = (tmp.path / "mesh.obj").string();
    writeMeshObj(first, path, &inv);
    Diagnostics diagBack;
    const Scene back = loadScene(path, diagBack);
    CHECK(back.faces.size() + size_t(first.stats.hiddenTriangles) >= first.triangles.size());
    CHECK(back.faces.size() > 1000);

    auto exactBack = exact::meshExact(back, MeshOptions{}, diagBack);
    // Floor, six cube faces and the light, each with its own name, and nothing else.
    REQUIRE(exactBack->scene.polygons.size() == first.polygons.size());
    CHECK(curvesFromFlatGenerators(*exactBack) == 0);
    MeshInvariants invBack;
    const DiscontinuityMesh second = meshScene(back, MeshOptions{}, diagBack, &invBack);
    CHECK(invBack.ok());
    REQUIRE(second.polygons.size() == first.polygons.size());
    for (size_t p = 0; p < first.polygons.size(); ++p) {
        INFO("polygon " << p << " " << first.polygons[p].name);
        // A polygon covered all over (the cube's bottom) has only its NAME_hidden group.
        CHECK((second.polygons[p].name == first.polygons[p].name ||
               second.polygons[p].name == first.polygons[p].name + "_hidden"));
        CHECK(second.polygons[p].area == Approx(first.polygons[p].area).epsilon(1e-12));
        CHECK(sameRing(second.polygons[p].outline, first.polygons[p].outline));
        CHECK(second.polygons[p].faces.size() > 1);
    }
    const auto l1 = curveLengths(first), l2 = curveLengths(second);
    for (EdgeType t : {EdgeType::D0, EdgeType::EV, EdgeType::VE, EdgeType::EEE}) {
        INFO(edgeTypeName(t) << ": " << l1.at(t) << " against " << l2.at(t));
        CHECK(l2.at(t) == Approx(l1.at(t)).epsilon(1e-9));
    }
    // The cost follows the mesh: the second run has about the first run's curves and triangles.
    CHECK(second.curves.size() <= 2 * first.curves.size());
    CHECK(second.triangles.size() <= 2 * first.triangles.size());
    CHECK(2 * second.triangles.size() >= first.triangles.size());
}

namespace {

const char* kMtl =
    "newmtl light\nKd 0 0 0\nKe 10 10 10\n"
    "newmtl white\nKd 0.7 0.7 0.7\n"
    "newmtl red\nKd 0.7 0.1 0.1\n";

/// A floor of two 2 x 2 squares side by side at y = 0 (x from -2 to 2, z from -1 to 1) under a
/// plate that casts a shadow on both, lit from above. `left` and `right` are the two floor faces.
std::string twoQuadScene(const TempDir& dir, const std::string& left, const std::string& right) {
    dir.write("s.mtl", kMtl);
    return dir.write("s.obj",
                     "mtllib s.mtl\n"
                     "v -2 0 -1\nv -2 0 1\nv 0 0 1\nv 0 0 -1\nv 2 0 1\nv 2 0 -1\n" +
                         left + right +
                         "g plate\nusemtl white\n"
                         "v -1 1 -0.5\nv -1 1 0.5\nv 1 1 0.5\nv 1 1 -0.5\n"
                         "f 7 8 9 10\n"
                         "g light\nusemtl light\n"
                         "v -0.5 3 -0.5\nv 0.5 3 -0.5\nv 0.5 3 0.5\nv -0.5 3 0.5\n"
                         "f 11 12 13 14\n");
}

}  // namespace

TEST_CASE("coplanar faces of different materials or opposite orientations are not merged",
          "[mesher][merge]") {
    TempDir tmp;
    Diagnostics diag;
    // One material: one floor polygon (the shared edge x = 0 disappears).
    const Scene same = loadScene(twoQuadScene(tmp, "g floor\nusemtl white\nf 1 2 3 4\n",
                                              "g floor2\nusemtl white\nf 4 3 5 6\n"),
                                 diag);
    auto one = exact::meshExact(same, MeshOptions{}, diag);
    REQUIRE(one->scene.polygons.size() == 3);
    CHECK(one->scene.polygons[0].faces == std::vector<int>{0, 1});
    CHECK(one->scene.polygons[0].vertices.size() == 4);  // (0, 0, +-1) are straight: removed
    CHECK(one->scene.polygonName(0) == "floor");

    // Two materials: two polygons; their shared edge is flat (no silhouette, no generator).
    const Scene two = loadScene(twoQuadScene(tmp, "g floor\nusemtl white\nf 1 2 3 4\n",
                                             "g floor2\nusemtl red\nf 4 3 5 6\n"),
                                diag);
    auto split = exact::meshExact(two, MeshOptions{}, diag);
    REQUIRE(split->scene.polygons.size() == 4);
    const exact::ExactScene& s = split->scene;
    int flat = 0;
    for (const auto& e : s.edges) flat += e.flat;
    CHECK(flat == 1);
    for (const auto& e : s.edges)
        if (e.flat) {
            const exact::Point3 light(0, 3, 0);
            CHECK_FALSE(exact::isSilhouette(s, e, {&light}));
            CHECK_FALSE(s.corner[e.a]);  // (0, 0, +-1): inside the floor's straight sides
            CHECK_FALSE(s.corner[e.b]);
        }
    CHECK(curvesFromFlatGenerators(*split) == 0);
    // The same curves on the floor as the single polygon's, split at x = 0.
    const DiscontinuityMesh m1 = meshScene(same, MeshOptions{}, diag);
    MeshInvariants inv;
    const DiscontinuityMesh m2 = meshScene(two, MeshOptions{}, diag, &inv);
    CHECK(inv.ok());
    const auto l1 = curveLengths(m1), l2 = curveLengths(m2);
    for (EdgeType t : {EdgeType::D0, EdgeType::EV, EdgeType::VE}) {
        INFO(edgeTypeName(t) << ": " << l1.at(t) << " against " << l2.at(t));
        CHECK(l2.at(t) == Approx(l1.at(t)).epsilon(1e-9));
    }
    CHECK(l1.at(EdgeType::EV) > 0);
    CHECK(l1.at(EdgeType::VE) > 0);

    // Opposite orientations (the right square faces down): not merged, and the edge is not flat.
    const Scene flipped = loadScene(twoQuadScene(tmp, "g floor\nusemtl white\nf 1 2 3 4\n",
                                                 "g floor2\nusemtl white\nf 4 6 5 3\n"),
                                    diag);
    auto opp = exact::meshExact(flipped, MeshOptions{}, diag);
    REQUIRE(opp->scene.polygons.size() == 4);
    int flatOpp = 0;
    for (const auto& e : opp->scene.edges) flatOpp += e.flat;
    CHECK(flatOpp == 0);
}

TEST_CASE("a triangulated floor with a hole is cut into two hole-free polygons",
          "[mesher][merge]") {
    // A 3 x 3 floor of unit cells, each split into two triangles, without the centre cell, where
    // a pillar stands; lit from above. The ring of 16 triangles is one surface with a hole: it
    // becomes two simple polygons joined by flat cut edges.
    TempDir tmp;
    tmp.write("s.mtl", kMtl);
    std::string obj = "mtllib s.mtl\n";
    for (int j = 0; j <= 3; ++j)
        for (int i = 0; i <= 3; ++i)
            obj += "v " + std::to_string(i - 1.5) + " 0 " + std::to_string(j - 1.5) + "\n";
    auto id = [](int i, int j) { return std::to_string(1 + i + 4 * j); };
    obj += "g floor\nusemtl white\n";
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            if (i == 1 && j == 1) continue;
            // Counter-clockwise seen from +y: (i, j) -> (i, j+1) -> (i+1, j+1) -> (i+1, j).
            obj += "f " + id(i, j) + " " + id(i, j + 1) + " " + id(i + 1, j + 1) + "\n";
            obj += "f " + id(i, j) + " " + id(i + 1, j + 1) + " " + id(i + 1, j) + "\n";
        }
    obj +=
        "g pillar\nusemtl white\n"
        "v -0.5 0 -0.5\nv 0.5 0 -0.5\nv 0.5 0 0.5\nv -0.5 0 0.5\n"
        "v -0.5 1 -0.5\nv 0.5 1 -0.5\nv 0.5 1 0.5\nv -0.5 1 0.5\n"
        "f 21 24 23 22\nf 17 21 22 18\nf 20 19 23 24\nf 17 20 24 21\nf 18 22 23 19\n"
        "g light\nusemtl light\nv -0.5 3 -0.5\nv 0.5 3 -0.5\nv 0.5 3 0.5\nv -0.5 3 0.5\n"
        "f 25 26 27 28\n";
    Diagnostics diag;
    const Scene scene = loadScene(tmp.write("s.obj", obj), diag);
    REQUIRE(scene.faces.size() == 16 + 5 + 1);
    auto m = exact::meshExact(scene, MeshOptions{}, diag);
    const exact::ExactScene& s = m->scene;
    std::vector<int> floor;
    for (size_t p = 0; p < s.polygons.size(); ++p)
        if (s.polygonName(int(p)) == "floor") floor.push_back(int(p));
    REQUIRE(floor.size() == 2);
    exact::FT area = 0;
    size_t faces = 0;
    for (int p : floor) {
        const auto& o = s.polygons[p].outline;
        area += CGAL::abs(CGAL::polygon_area_2(o.begin(), o.end(), exact::K()));
        faces += s.polygons[p].faces.size();
        CHECK(CGAL::is_simple_2(o.begin(), o.end(), exact::K()));
    }
    CHECK(area == 8);
    CHECK(faces == 16);
    int flat = 0;
    for (const auto& e : s.edges) flat += e.flat;
    CHECK(flat == 2);  // the fewest cuts that open a ring: two
    CHECK(curvesFromFlatGenerators(*m) == 0);
    MeshInvariants inv;
    const DiscontinuityMesh mesh = meshScene(scene, MeshOptions{}, diag, &inv);
    CHECK(inv.ok());
    CHECK(mesh.stats.curvesEV > 0);
}

TEST_CASE(
    "faces that touch at a vertex only, or meet at a T-junction, merge only where they "
    "share an edge",
    "[mesher][merge]") {
    TempDir tmp;
    tmp.write("s.mtl", kMtl);
    const std::string light =
        "g light\nusemtl light\nv -0.5 3 -0.5\nv 0.5 3 -0.5\nv 0.5 3 0.5\nv -0.5 3 0.5\n";
    Diagnostics diag;
    // Two squares touching at the origin: two polygons.
    const Scene corner = loadScene(
        tmp.write(
            "c.obj",
            "mtllib s.mtl\nv -1 0 -1\nv -1 0 0\nv 0 0 0\nv 0 0 -1\nv 0 0 1\nv 1 0 1\nv 1 0 0\n"
            "g floor\nusemtl white\nf 1 2 3 4\nf 3 5 6 7\n" +
                light + "f 8 9 10 11\n"),
        diag);
    CHECK(exact::buildExactScene(corner, diag).polygons.size() == 3);
    // A T-junction: the right square's left side has a vertex at (0, 0, 0) that the left square
    // lacks. That vertex is straight (no other edge there), so it goes, and the squares merge.
    const Scene tee = loadScene(
        tmp.write(
            "t.obj",
            "mtllib s.mtl\nv -2 0 -1\nv -2 0 1\nv 0 0 1\nv 0 0 -1\nv 2 0 1\nv 2 0 -1\nv 0 0 0\n"
            "g floor\nusemtl white\nf 1 2 3 4\nf 4 7 3 5 6\n" +
                light + "f 8 9 10 11\n"),
        diag);
    const exact::ExactScene s = exact::buildExactScene(tee, diag);
    REQUIRE(s.polygons.size() == 2);
    CHECK(s.polygons[0].vertices.size() == 4);
    CHECK(s.polygons[0].faces == std::vector<int>{0, 1});
}

TEST_CASE("the fan of a non-planar face merges back where its triangles are coplanar",
          "[mesher][merge]") {
    // A pentagon whose first four corners lie in y = 0 and whose fifth rises to y = 1: its fan
    // from the first corner has two triangles in y = 0 (one quad again) and one tilted.
    TempDir tmp;
    tmp.write("s.mtl", kMtl);
    Diagnostics diag;
    const Scene scene = loadScene(
        tmp.write("f.obj",
                  "mtllib s.mtl\nv 0 0 0\nv 0 0 2\nv 2 0 2\nv 2 0 0\nv -1 1 -1\n"
                  "g bent\nusemtl white\nf 1 2 3 4 5\n"
                  "g light\nusemtl light\nv 0 3 0\nv 1 3 0\nv 1 3 1\nv 0 3 1\nf 6 7 8 9\n"),
        diag);
    const exact::ExactScene s = exact::buildExactScene(scene, diag);
    REQUIRE(s.polygons.size() == 3);
    CHECK(s.polygons[0].vertices == std::vector<int>{0, 1, 2, 3});
    CHECK(s.polygons[1].vertices == std::vector<int>{0, 3, 4});
    CHECK(s.polygons[0].faces == std::vector<int>{0});
    CHECK(s.polygonName(0) == "bent");
    CHECK(diag.warnings.size() == 1);  // the face is not planar; split into 3 triangles
}
