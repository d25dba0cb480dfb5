// The mesher's OBJ export read back by the solver: exact round trips on shipped scenes, and
// every input error with its file:line.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/test_support.h"
#include "core/scene.h"
#include "io/mesh_obj_reader.h"
#include "io/mesh_obj_writer.h"
#include "io/scene_obj.h"
#include "mesher/mesher.h"

namespace fs = std::filesystem;
using namespace dmesh;

namespace {

using dmesh::test::scenePath;
using dmesh::test::TempDir;

std::string fixture(const std::string& name) {
    return std::string(DMESH_FIXTURES_DIR) + "/bad-mesh/" + name;
}

std::string pointStr(const Vec3d& p) {
    std::ostringstream s;
    s.precision(17);
    s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
    return s.str();
}

/// The curves in the order the export writes them: grouped by type (d0, ev, ve, eee), each
/// group in mesh order.
std::vector<MeshCurve> curvesInExportOrder(const std::vector<MeshCurve>& curves) {
    std::vector<MeshCurve> out;
    for (EdgeType t : {EdgeType::D0, EdgeType::EV, EdgeType::VE, EdgeType::EEE})
        for (const auto& c : curves)
            if (c.type == t) out.push_back(c);
    return out;
}

/// Meshes a scene (a shipped scene's name, or an OBJ path), exports it, reads the export back
/// and compares everything exactly. Mismatches are counted per kind (one assertion each) with
/// the first one described.
void checkRoundTrip(const std::string& name) {
    Diagnostics diag;
    const Scene scene =
        loadScene(name.find('/') == std::string::npos ? scenePath(name) : name, diag);
    const DiscontinuityMesh a = meshScene(scene, MeshOptions{}, diag);
    TempDir tmp;
    const std::string obj = (tmp.path / "mesh.obj").string();
    writeMeshObj(a, obj, nullptr);
    Diagnostics readDiag;
    const DiscontinuityMesh b = readMeshObj(obj, readDiag);
    INFO(name);
    // A scene read from a mesh export has the loader's default material and the export's own
    // "default" too, so exporting it again names "default" twice: the reader warns, and that is
    // all it may warn about.
    std::vector<std::string> warnings;
    for (const std::string& w : readDiag.warnings)
        if (w.find("material 'default' defined again") == std::string::npos) warnings.push_back(w);
    INFO("first warning: " << (warnings.empty() ? "" : warnings[0]));
    CHECK(warnings.empty());

    // Materials: same order, exact doubles.
    REQUIRE(b.materials.size() == a.materials.size());
    int materialMismatches = 0;
    for (size_t i = 0; i < a.materials.size(); ++i)
        materialMismatches +=
            a.materials[i].kd != b.materials[i].kd || a.materials[i].ke != b.materials[i].ke;
    CHECK(materialMismatches == 0);

    // Nodes: count, position and polygon; vertices: the same distinct positions.
    REQUIRE(b.nodes.size() == a.nodes.size());
    CHECK(b.vertices.size() == a.vertices.size());
    int nodeMismatches = 0;
    for (size_t i = 0; i < a.nodes.size(); ++i)
        nodeMismatches += a.vertices[a.nodes[i].vertex] != b.vertices[b.nodes[i].vertex] ||
                          a.nodes[i].polygon != b.nodes[i].polygon;
    CHECK(nodeMismatches == 0);

    // Triangles: nodes, polygon, hidden flag, edge types.
    REQUIRE(b.triangles.size() == a.triangles.size());
    int nodeOrderMismatches = 0, triangleMismatches = 0, edgeMismatches = 0;
    std::map<std::pair<int, int>, int> edgeConfusion;  // (written, read) -> count
    std::string firstEdgeMismatch;
    for (size_t t = 0; t < a.triangles.size(); ++t) {
        const MeshTriangle &ta = a.triangles[t], &tb = b.triangles[t];
        nodeOrderMismatches += ta.node != tb.node;
        triangleMismatches += ta.polygon != tb.polygon || ta.hidden != tb.hidden;
        for (int k = 0; k < 3; ++k) {
            if (ta.edge[k] == tb.edge[k]) continue;
            ++edgeMismatches;
            ++edgeConfusion[{int(ta.edge[k]), int(tb.edge[k])}];
            if (firstEdgeMismatch.empty())
                firstEdgeMismatch =
                    "triangle " + std::to_string(t) + " edge " + std::to_string(k) + " from " +
                    pointStr(a.vertices[a.nodes[ta.node[k]].vertex]) + " to " +
                    pointStr(a.vertices[a.nodes[ta.node[(k + 1) % 3]].vertex]) + ": written " +
                    edgeTypeName(ta.edge[k]) + ", read " + edgeTypeName(tb.edge[k]);
        }
    }
    CHECK(nodeOrderMismatches == 0);
    CHECK(triangleMismatches == 0);
    INFO("first edge type mismatch: " << firstEdgeMismatch);
    CHECK(edgeMismatches == 0);

    // Polygons.
    REQUIRE(b.polygons.size() == a.polygons.size());
    int polygonMismatches = 0, normalMismatches = 0, areaMismatches = 0;
    double worstNormal = 0, worstArea = 0;
    for (size_t p = 0; p < a.polygons.size(); ++p) {
        const MeshPolygon &pa = a.polygons[p], &pb = b.polygons[p];
        polygonMismatches += pa.face != pb.face || pa.faces != pb.faces || pa.light != pb.light ||
                             pa.material != pb.material || pa.outline != pb.outline ||
                             pa.firstTriangle != pb.firstTriangle ||
                             pa.triangleCount != pb.triangleCount;
        double dn = 0;
        for (int k = 0; k < 3; ++k) dn = std::max(dn, std::abs(pa.normal[k] - pb.normal[k]));
        worstNormal = std::max(worstNormal, dn);
        normalMismatches += !(dn <= 1e-12);
        const double da = std::abs(pa.area - pb.area) / pa.area;
        worstArea = std::max(worstArea, da);
        areaMismatches += !(da <= 1e-9);
    }
    CHECK(polygonMismatches == 0);
    INFO("largest normal difference " << worstNormal << ", largest relative area difference "
                                      << worstArea);
    CHECK(normalMismatches == 0);
    CHECK(areaMismatches == 0);

    // Curves: in export order, type, receiver, generators and vertex positions.
    const std::vector<MeshCurve> ca = curvesInExportOrder(a.curves);
    REQUIRE(b.curves.size() == ca.size());
    int curveMismatches = 0;
    for (size_t i = 0; i < ca.size(); ++i) {
        const MeshCurve &x = ca[i], &y = b.curves[i];
        bool same =
            x.type == y.type && x.receiver == y.receiver && x.gen.light == y.gen.light &&
            x.gen.lightVertex == y.gen.lightVertex && x.gen.lightEdge == y.gen.lightEdge &&
            x.gen.occluder == y.gen.occluder && x.gen.occluderVertex == y.gen.occluderVertex &&
            x.gen.occluderEdge == y.gen.occluderEdge && x.vertices.size() == y.vertices.size();
        for (size_t k = 0; same && k < x.vertices.size(); ++k)
            same = a.vertices[x.vertices[k]] == b.vertices[y.vertices[k]];
        curveMismatches += !same;
    }
    CHECK(curveMismatches == 0);

    // Counts.
    CHECK(b.stats.polygons == a.stats.polygons);
    CHECK(b.stats.lights == a.stats.lights);
    CHECK(b.stats.receivers == a.stats.receivers);
    CHECK(b.stats.nodes == a.stats.nodes);
    CHECK(b.stats.vertices == a.stats.vertices);
    CHECK(b.stats.triangles == a.stats.triangles);
    CHECK(b.stats.hiddenTriangles == a.stats.hiddenTriangles);
}

/// The message of the MeshFileError that reading `name` throws ("" if none).
std::string readError(const std::string& name) {
    Diagnostics diag;
    try {
        readMeshObj(fixture(name), diag);
    } catch (const MeshFileError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("mesh export round trip: cube on floor", "[solver][mesh_reader]") {
    checkRoundTrip("cube-on-floor");
}

TEST_CASE("mesh export round trip: Cornell box", "[solver][mesh_reader]") {
    checkRoundTrip("cornell-box");
}

TEST_CASE("mesh export round trip: a mesh export meshed again, every polygon merged from faces",
          "[solver][mesh_reader]") {
    // dmesh's export of cube-on-floor as a scene: each polygon of the new mesh is the union of
    // the exported triangles of one polygon, listed in its #@faces line.
    Diagnostics diag;
    const DiscontinuityMesh first =
        meshScene(loadScene(scenePath("cube-on-floor"), diag), MeshOptions{}, diag);
    TempDir tmp;
    const std::string scene = (tmp.path / "scene.obj").string();
    writeMeshObj(first, scene, nullptr);
    const DiscontinuityMesh second = meshScene(loadScene(scene, diag), MeshOptions{}, diag);
    REQUIRE(second.polygons.size() == 8);
    size_t faces = 0;
    for (const MeshPolygon& p : second.polygons) {
        CHECK(p.faces.size() > 1);
        CHECK(p.faces.front() == p.face);
        faces += p.faces.size();
    }
    CHECK(faces == first.triangles.size());
    checkRoundTrip(scene);
}

TEST_CASE("a hand-written mesh export: nodes, vertices, cracks and edge types",
          "[solver][mesh_reader]") {
    Diagnostics diag;
    const DiscontinuityMesh m = readMeshObj(fixture("valid.obj"), diag);
    CHECK(diag.warnings.empty());
    REQUIRE(m.materials.size() == 2);
    CHECK(m.materials[0].name == "white");
    CHECK(m.materials[0].kd == Vec3d{0.75, 0.75, 0.75});
    CHECK(m.materials[1].ke == Vec3d{10, 10, 10});
    CHECK(m.nodes.size() == 9);
    CHECK(m.vertices.size() == 7);  // the crack's two nodes at each end share a vertex
    CHECK(m.nodes[0].vertex == m.nodes[3].vertex);
    CHECK(m.nodes[2].vertex == m.nodes[4].vertex);
    REQUIRE(m.polygons.size() == 2);
    const MeshPolygon& floor = m.polygons[0];
    CHECK(floor.name == "floor");
    CHECK(floor.material == 0);
    CHECK_FALSE(floor.light);
    CHECK(floor.outline.size() == 4);
    CHECK(floor.normal == Vec3d{0, 0, 1});
    CHECK(floor.area == 1.0);
    CHECK(floor.firstTriangle == 0);
    CHECK(floor.triangleCount == 2);
    CHECK(floor.faces == std::vector<int>{0});  // no #@faces line: its one face
    const MeshPolygon& light = m.polygons[1];
    CHECK(light.name == "light");
    CHECK(light.light);
    CHECK(light.material == 1);
    CHECK(light.normal == Vec3d{0, 0, -1});
    CHECK(light.area == 0.5);
    REQUIRE(m.triangles.size() == 3);
    CHECK_FALSE(m.triangles[0].hidden);
    CHECK(m.triangles[1].hidden);
    using E = EdgeType;
    CHECK(m.triangles[0].edge == std::array<E, 3>{E::Boundary, E::Boundary, E::D0});
    CHECK(m.triangles[1].edge == std::array<E, 3>{E::D0, E::Boundary, E::Boundary});
    CHECK(m.triangles[2].edge == std::array<E, 3>{E::Boundary, E::Boundary, E::Boundary});
    REQUIRE(m.curves.size() == 1);
    CHECK(m.curves[0].type == E::D0);
    CHECK(m.curves[0].receiver == 0);
    CHECK(m.curves[0].gen.occluder == 1);
    CHECK(m.curves[0].vertices == std::vector<int>{m.nodes[0].vertex, m.nodes[2].vertex});
    CHECK(m.stats.polygons == 2);
    CHECK(m.stats.lights == 1);
    CHECK(m.stats.receivers == 1);
    CHECK(m.stats.triangles == 3);
    CHECK(m.stats.hiddenTriangles == 1);
    CHECK(m.stats.curvesD0 == 1);
}

TEST_CASE("bad mesh exports are rejected with file:line", "[solver][mesh_reader]") {
    struct Case {
        const char* file;
        const char* where;
        const char* phrase;
    };
    const Case cases[] = {
        {"malformed-number.obj", "malformed-number.obj:4:", "malformed number '0x'"},
        {"vertex-nan.obj", "vertex-nan.obj:4:", "non-finite number 'nan'"},
        {"index-out-of-range.obj", "index-out-of-range.obj:17:", "node index 30 is out of range"},
        {"index-zero.obj", "index-zero.obj:17:", "node index 0 is invalid"},
        {"index-negative.obj", "index-negative.obj:17:", "relative (negative) node index"},
        {"face-quad.obj", "face-quad.obj:17:", "triangles only"},
        {"face-before-polygon.obj",
         "face-before-polygon.obj:12:", "faces must follow a #@polygon line"},
        {"no-outline.obj", "no-outline.obj:12:", "no #@outline line"},
        {"outline-two-corners.obj", "outline-two-corners.obj:13:", "needs at least 3"},
        {"unknown-material.obj", "unknown-material.obj:16:", "usemtl 'marble'"},
        {"curve-bad-polygon.obj",
         "curve-bad-polygon.obj:29:", "curve on polygon 5, which does not exist"},
        {"node-two-polygons.obj",
         "node-two-polygons.obj:27:", "node 3 is used by polygon 0 and polygon 1"},
        {"missing-mtl.obj", "missing-mtl.obj:2:", "cannot open"},
        {"bad-kd.obj", "bad-kd.mtl:2:", "malformed number 'abc'"},
        {"curve-without-l.obj", "curve-without-l.obj:29:", "not followed by its `l` line"},
        {"faces-first.obj", "faces-first.obj:14:", "starts with face 1, not its face 0"},
        {"faces-count.obj", "faces-count.obj:14:", "announces 3 faces and lists 2"},
    };
    for (const Case& c : cases) {
        INFO(c.file);
        const std::string message = readError(c.file);
        CHECK_THAT(message, Catch::Contains(c.where) && Catch::Contains(c.phrase));
    }
    // A scene, not its mesh: the message says what to do.
    Diagnostics diag;
    CHECK_THROWS_WITH(readMeshObj(scenePath("cube-on-floor"), diag),
                      Catch::Contains("cube-on-floor.obj:6: not a dmesh mesh export") &&
                          Catch::Contains("mesh the scene with `dmesh mesh` first"));
    CHECK_THAT(readError("does-not-exist.obj"), Catch::Contains("does-not-exist.obj: cannot open"));
}

TEST_CASE("the mesh's MTL may have Kd 1, not above", "[solver][mesh_reader]") {
    // The scene loader clamps Kd to [0, 1], so dmesh mesh writes Kd 1 for white materials.
    TempDir tmp;
    fs::copy_file(fixture("valid.obj"), tmp.path / "valid.obj");
    std::ofstream(tmp.path / "mesh.mtl") << "newmtl white\nKd 1 1 1\n\nnewmtl light\nKd 0 0 0\n"
                                            "Ke 10 10 10\n";
    Diagnostics diag;
    const DiscontinuityMesh m = readMeshObj((tmp.path / "valid.obj").string(), diag);
    REQUIRE(!m.materials.empty());
    CHECK(m.materials[0].kd == Vec3d{1, 1, 1});
    std::ofstream(tmp.path / "mesh.mtl") << "newmtl white\nKd 1 1.5 1\n";
    CHECK_THROWS_WITH(readMeshObj((tmp.path / "valid.obj").string(), diag),
                      Catch::EndsWith("mesh.mtl:2: material 'white': Kd 1.5 is outside [0, 1]"));
}

TEST_CASE("a node no triangle uses is a warning, not an error", "[solver][mesh_reader]") {
    Diagnostics diag;
    const DiscontinuityMesh m = readMeshObj(fixture("unused-node.obj"), diag);
    CHECK(m.nodes.size() == 10);
    CHECK(m.nodes[9].polygon == -1);
    REQUIRE(diag.warnings.size() == 1);
    CHECK_THAT(diag.warnings[0], Catch::Contains("unused-node.obj:12: warning: 1 node(s) not "
                                                 "used by any triangle"));
}

// Regression: welding near vertices left nodes without triangles, which the export cannot carry
// (their polygon is unknown). ~25 s, so run it by its tag: solver_test "[mesh_reader_slow]".
TEST_CASE("mesh export round trip: boxes-100, where welding collapses triangles",
          "[.][mesh_reader_slow]") {
    checkRoundTrip("boxes-100");
}
