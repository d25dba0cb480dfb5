// The whole mesher on the shipped scenes: invariants, D0 footprint, cracks, export, determinism.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/test_support.h"
#include "io/mesh_obj_writer.h"
#include "io/scene_obj.h"
#include "mesher/mesher_internal.h"

namespace fs = std::filesystem;
using namespace dmesh;

namespace {

using dmesh::test::scenePath;
using dmesh::test::TempDir;

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int polygonNamed(const exact::ExactMeshing& m, const std::string& name) {
    for (size_t i = 0; i < m.scene.polygons.size(); ++i)
        if (m.scene.polygonName(int(i)) == name) return int(i);
    return -1;
}

/// The position of a node's vertex.
const Vec3d& vertex(const DiscontinuityMesh& m, int node) {
    return m.vertices[m.nodes[node].vertex];
}

double length2(const Vec3d& a, const Vec3d& b) {
    return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
           (a[2] - b[2]) * (a[2] - b[2]);
}

/// The corner i of a triangle whose edge (i, i + 1) is its longest.
int longestEdge(const DiscontinuityMesh& m, const MeshTriangle& tri) {
    int longest = 0;
    for (int i = 1; i < 3; ++i)
        if (length2(vertex(m, tri.node[i]), vertex(m, tri.node[(i + 1) % 3])) >
            length2(vertex(m, tri.node[longest]), vertex(m, tri.node[(longest + 1) % 3])))
            longest = i;
    return longest;
}

}  // namespace

TEST_CASE("cube on floor: four D0 segments form the footprint, its inside is hidden", "[mesher]") {
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    MeshOptions opt;
    auto m = exact::meshExact(scene, opt, diag);
    const int floor = polygonNamed(*m, "floor");
    REQUIRE(floor >= 0);
    const exact::ReceiverMesh& rm = *m->meshes[floor];
    const auto& proj = m->scene.polygons[floor].proj;

    std::vector<const exact::Curve*> d0;
    for (const auto& c : rm.curves())
        if (c.type == EdgeType::D0) d0.push_back(&c);
    REQUIRE(d0.size() == 4);
    // The end points are exactly the four bottom corners of the cube, each used twice.
    std::map<std::pair<double, double>, int> corners;
    for (const auto* c : d0)
        for (const auto& p : {c->points.front(), c->points.back()}) {
            const exact::Point3 q = proj.lift(p);
            CHECK(q.y() == 0);
            CHECK(CGAL::abs(q.x()) == exact::FT(0.5));
            CHECK(CGAL::abs(q.z()) == exact::FT(0.5));
            corners[{CGAL::to_double(q.x()), CGAL::to_double(q.z())}]++;
        }
    CHECK(corners.size() == 4);
    for (const auto& [k, n] : corners) CHECK(n == 2);

    // Each D0 curve is a chain of constrained mesh edges.
    const auto& cdt = rm.cdt();
    for (size_t k = 0; k < rm.curves().size(); ++k) {
        if (rm.curves()[k].type != EdgeType::D0) continue;
        auto cid = rm.curveConstraint(k);
        exact::CdtPlus::Vertex_handle prev;
        int pieces = 0;
        for (auto it = cdt.vertices_in_constraint_begin(cid);
             it != cdt.vertices_in_constraint_end(cid); ++it) {
            if (prev != exact::CdtPlus::Vertex_handle()) {
                exact::CdtPlus::Face_handle fh;
                int i;
                REQUIRE(cdt.is_edge(prev, *it, fh, i));
                CHECK(fh->is_constrained(i));
                ++pieces;
            }
            prev = *it;
        }
        CHECK(pieces >= 1);
    }
    // Hidden faces are exactly the faces inside the footprint.
    int hidden = 0, inside = 0;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        if (!f->info().inReceiver) continue;
        const exact::Point3 c = proj.lift(
            CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()));
        const bool in = CGAL::abs(c.x()) < exact::FT(0.5) && CGAL::abs(c.z()) < exact::FT(0.5);
        inside += in;
        hidden += f->info().hidden;
        CHECK(f->info().hidden == in);
    }
    CHECK(hidden > 0);
    CHECK(hidden == inside);
}

TEST_CASE("cube on floor: the mesh is cracked along D0 curves", "[mesher]") {
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    DiscontinuityMesh mesh = meshScene(scene, MeshOptions{}, diag);
    int floor = -1;
    for (size_t i = 0; i < mesh.polygons.size(); ++i)
        if (mesh.polygons[i].name == "floor") floor = int(i);
    REQUIRE(floor >= 0);
    // Per floor vertex: its nodes and the corners that use them.
    std::map<int, std::map<int, int>> cornersOfNode;  // vertex -> node -> corners
    const MeshPolygon& fp = mesh.polygons[floor];
    for (int t = fp.firstTriangle; t < fp.firstTriangle + fp.triangleCount; ++t)
        for (int n : mesh.triangles[t].node) cornersOfNode[mesh.nodes[n].vertex][n]++;
    int footprintCorners = 0, d0Interior = 0;
    for (const auto& [v, nodes] : cornersOfNode) {
        const Vec3d& p = mesh.vertices[v];
        const bool onX = std::abs(std::abs(p[0]) - 0.5) == 0 && std::abs(p[2]) <= 0.5;
        const bool onZ = std::abs(std::abs(p[2]) - 0.5) == 0 && std::abs(p[0]) <= 0.5;
        const bool corner = std::abs(p[0]) == 0.5 && std::abs(p[2]) == 0.5;
        if (corner) {
            // End point of D0 curves: every triangle corner is its own node.
            ++footprintCorners;
            for (const auto& [n, k] : nodes) CHECK(k == 1);
            CHECK(nodes.size() >= 2);
        } else if (onX || onZ) {
            // Inside a D0 curve: one node on each side.
            ++d0Interior;
            CHECK(nodes.size() == 2);
        } else {
            CHECK(nodes.size() == 1);
        }
    }
    CHECK(footprintCorners == 4);
    CHECK(d0Interior >= 4);
}

TEST_CASE(
    "every shipped scene: exact areas, curves on edges, no degenerate triangle, no "
    "T-junction, angle bound",
    "[mesher]") {
    const std::string name =
        GENERATE(as<std::string>{}, "cube-on-floor", "cornell-box", "boxes-100", "wall-light-leak",
                 "panel-shadow-leak", "eee-bars", "overlapping-shadows", "table");
    INFO(name);
    Diagnostics diag;
    Scene scene = loadScene(scenePath(name), diag);
    MeshInvariants inv;
    DiscontinuityMesh mesh = meshScene(scene, MeshOptions{}, diag, &inv);
    CHECK(inv.areaMismatches == 0);
    CHECK(inv.curvesNotOnEdges == 0);
    CHECK(inv.degenerateTriangles == 0);
    CHECK(inv.tJunctions == 0);
    CHECK(inv.ok());
    REQUIRE(inv.visibleTriangles > 0);
    // Delaunay refinement guarantees 20 degrees away from small input angles; triangles next to
    // small input angles, and vertices forced by a touching polygon's mesh, are excused. CGAL's
    // cluster handling leaves a few more near clusters of constraints: allow 0.5%.
    const int unexcused = inv.smallAngleTriangles - inv.smallAngleExcused;
    CHECK(unexcused <= 0.005 * inv.visibleTriangles);
    // After rounding to double, no triangle is degenerate either.
    for (const auto& t : mesh.triangles) {
        const Vec3d& a = mesh.vertices[mesh.nodes[t.node[0]].vertex];
        const Vec3d& b = mesh.vertices[mesh.nodes[t.node[1]].vertex];
        const Vec3d& c = mesh.vertices[mesh.nodes[t.node[2]].vertex];
        const Vec3d u{b[0] - a[0], b[1] - a[1], b[2] - a[2]},
            v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const Vec3d n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                      u[0] * v[1] - u[1] * v[0]};
        const Vec3d& fn = mesh.polygons[t.polygon].normal;
        // Counter-clockwise from the front: the geometric normal agrees with the polygon's.
        CHECK(n[0] * fn[0] + n[1] * fn[1] + n[2] * fn[2] > 0);
    }
    // Triangle areas (double) add up to the polygon areas.
    for (const auto& p : mesh.polygons) {
        double sum = 0;
        for (int t = p.firstTriangle; t < p.firstTriangle + p.triangleCount; ++t) {
            const auto& tr = mesh.triangles[t];
            const Vec3d& a = mesh.vertices[mesh.nodes[tr.node[0]].vertex];
            const Vec3d& b = mesh.vertices[mesh.nodes[tr.node[1]].vertex];
            const Vec3d& c = mesh.vertices[mesh.nodes[tr.node[2]].vertex];
            const Vec3d u{b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            sum += 0.5 * std::sqrt(std::pow(u[1] * v[2] - u[2] * v[1], 2) +
                                   std::pow(u[2] * v[0] - u[0] * v[2], 2) +
                                   std::pow(u[0] * v[1] - u[1] * v[0], 2));
        }
        CHECK(sum == Approx(p.area).epsilon(1e-9));
    }
}

TEST_CASE(
    "Cornell box: non-planar left wall split with a warning at its line; light D0 on the "
    "ceiling",
    "[mesher]") {
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cornell-box"), diag);
    auto m = exact::meshExact(scene, MeshOptions{}, diag);
    bool warned = false;
    for (const auto& w : diag.warnings)
        warned |= w.find("cornell-box.obj:61: warning: face is not planar") != std::string::npos;
    CHECK(warned);
    CHECK(m->scene.polygons.size() == 17);  // 16 faces, the left wall in two triangles
    const int ceiling = polygonNamed(*m, "ceiling");
    REQUIRE(ceiling >= 0);
    int d0 = 0;
    for (const auto& c : m->meshes[ceiling]->curves()) d0 += c.type == EdgeType::D0;
    CHECK(d0 == 4);  // the coplanar light's outline
    // Every floor contact of the two blocks: 4 + 4 D0 segments.
    const int floor = polygonNamed(*m, "floor");
    int floorD0 = 0;
    for (const auto& c : m->meshes[floor]->curves()) floorD0 += c.type == EdgeType::D0;
    CHECK(floorD0 == 8);
}

TEST_CASE("export: OBJ, MTL and JSON are written, load back, and are deterministic", "[mesher]") {
    TempDir tmp;
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cornell-box"), diag);
    MeshInvariants inv;
    DiscontinuityMesh a = meshScene(scene, MeshOptions{}, diag, &inv);
    DiscontinuityMesh b = meshScene(scene, MeshOptions{}, diag, &inv);
    fs::create_directories(tmp.path / "a");
    fs::create_directories(tmp.path / "b");
    const fs::path pa = tmp.path / "a" / "m.obj", pb = tmp.path / "b" / "m.obj";
    writeMeshObj(a, pa.string(), &inv);
    writeMeshObj(b, pb.string(), &inv);
    REQUIRE(fs::exists(tmp.path / "a" / "m.mtl"));
    REQUIRE(fs::exists(tmp.path / "a" / "m.json"));
    CHECK(readFile(pa) == readFile(pb));
    const std::string json = readFile(tmp.path / "a" / "m.json");
    CHECK(json.find("\"t_junctions\": 0") != std::string::npos);
    CHECK(json.find("\"ok\": true") != std::string::npos);
    // The OBJ loads back as a scene: one face per triangle, the light kept.
    Diagnostics diag2;
    Scene back = loadScene(pa.string(), diag2);
    CHECK(back.faces.size() <= a.triangles.size());
    CHECK(back.faces.size() >= a.triangles.size() - size_t(a.stats.hiddenTriangles));
    int lights = 0;
    for (const auto& f : back.faces) lights += back.materials[f.material].emits();
    CHECK(lights > 0);
    // Curves are `l` lines in groups by type, each after a line naming its generators.
    const std::string obj = readFile(pa);
    CHECK(obj.find("occluder_edge ") != std::string::npos);
    CHECK(obj.find("\ng d0\n#@curve polygon ") != std::string::npos);
    CHECK(obj.find("\ng ev\n#@curve polygon ") != std::string::npos);
    CHECK(obj.find("\ng ve\n#@curve polygon ") != std::string::npos);
}

TEST_CASE("export into a missing folder fails with OutputError and leaves nothing", "[mesher]") {
    TempDir tmp;
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    DiscontinuityMesh mesh = meshScene(scene, MeshOptions{}, diag);
    const fs::path out = tmp.path / "missing" / "m.obj";
    CHECK_THROWS_AS(writeMeshObj(mesh, out.string(), nullptr), OutputError);
    CHECK(fs::is_empty(tmp.path));
}

TEST_CASE("resource bounds stop the mesher with LimitError", "[mesher]") {
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    MeshOptions opt;
    opt.maxCurves = 5;
    CHECK_THROWS_AS(meshScene(scene, opt, diag), LimitError);
    opt = MeshOptions{};
    opt.maxVertices = 50;
    CHECK_THROWS_AS(meshScene(scene, opt, diag), LimitError);
}

TEST_CASE("every stage reports progress and stops when the callback throws", "[mesher]") {
    // --time-limit works through the progress callback: a stage that never reports cannot be
    // stopped. Every stage of meshScene and writeMeshObj must report, and a throw from any of
    // them must end the run there, with no file written.
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    MeshOptions opt;
    std::map<std::string, int> reports;
    MeshInvariants inv;
    DiscontinuityMesh mesh = meshScene(scene, opt, diag, &inv, [&](const char* stage, double f) {
        ++reports[stage];
        CHECK(f >= 0);
        CHECK(f <= 1);
    });
    const std::vector<std::string> stages = {"exact scene",   "contacts",   "events",
                                             "triangulation", "refinement", "exchange",
                                             "invariants",    "nodes"};
    for (const std::string& s : stages) {
        INFO(s);
        CHECK(reports[s] >= 1);
    }
    CHECK(reports["events"] >= 2 * mesh.stats.receivers);  // per light and after clipping
    CHECK(reports.size() == stages.size());
    // The stages' seconds are all reported (and none is negative).
    const MeshStats& st = mesh.stats;
    for (double t :
         {st.secondsExactScene, st.secondsContacts, st.secondsEvents, st.secondsTriangulation,
          st.secondsRefinement, st.secondsExchange, st.secondsInvariants, st.secondsNodes})
        CHECK(t >= 0);
    CHECK(st.secondsInvariants > 0);
    CHECK(st.secondsNodes > 0);
    for (const std::string& s : stages) {
        INFO(s);
        std::string stoppedIn;
        CHECK_THROWS_AS(meshScene(scene, opt, diag, &inv,
                                  [&](const char* stage, double) {
                                      if (stage == s) {
                                          stoppedIn = stage;
                                          throw LimitError("stop");
                                      }
                                  }),
                        LimitError);
        CHECK(stoppedIn == s);
    }
    // Writing: a finer mesh of the cube has more than 4096 OBJ lines, so "write" reports.
    TempDir tmp;
    const std::string out = (tmp.path / "m.obj").string();
    opt.maxEdgeRelative = 0.025;
    mesh = meshScene(scene, opt, diag, &inv);
    REQUIRE(mesh.nodes.size() + mesh.triangles.size() > 4096);
    int writes = 0;
    writeMeshObj(mesh, out, &inv, [&](const char* stage, double) {
        CHECK(std::string(stage) == "write");
        ++writes;
    });
    CHECK(writes == int((mesh.nodes.size() + mesh.triangles.size() + mesh.curves.size()) / 4096));
    const std::string json = readFile(tmp.path / "m.json");
    for (const char* key : {"\"load\"", "\"exchange\"", "\"invariants\"", "\"nodes\"", "\"write\""})
        CHECK(json.find(key) != std::string::npos);
    fs::remove_all(tmp.path);
    fs::create_directories(tmp.path);
    CHECK_THROWS_AS(
        writeMeshObj(mesh, out, &inv, [&](const char*, double) { throw LimitError("stop"); }),
        LimitError);
    CHECK(fs::is_empty(tmp.path));
}

TEST_CASE("degenerate configurations mesh with every exact invariant", "[mesher]") {
    // penetrate: a box sinking through the floor; facetoface: two boxes sharing a face;
    // boxinbox: a box pushed into another; lighttouch: a box whose top touches the light;
    // collinear: an occluder whose edges are collinear with the light's in projection;
    // vertexinlight: a box reaching up into the light's plane.
    struct Case {
        const char* name;
        int d0;  // D0 curves over all polygons
    };
    // coplanaroverlap: a second floor quad under a box, coplanar with the floor; planethroughlight:
    // a wall whose plane cuts the light; vertexonly: a pyramid touching the floor at its apex and
    // tiles sharing one corner; sliver: triangles with angles below 0.01 degrees; bigcoords: the
    // scene 1e6 from the origin with a 1e-3 box (d0 -1: any count).
    const Case c = GENERATE(Case{"penetrate", 8}, Case{"facetoface", 7}, Case{"boxinbox", 12},
                            Case{"lighttouch", 4}, Case{"collinear", 0}, Case{"vertexinlight", 0},
                            Case{"coplanaroverlap", -1}, Case{"planethroughlight", -1},
                            Case{"vertexonly", -1}, Case{"sliver", -1}, Case{"bigcoords", -1});
    INFO(c.name);
    Diagnostics diag;
    Scene scene =
        loadScene(std::string(DMESH_FIXTURES_DIR) + "/degenerate/" + c.name + ".obj", diag);
    MeshInvariants inv;
    DiscontinuityMesh mesh = meshScene(scene, MeshOptions{}, diag, &inv);
    CHECK(inv.ok());
    CHECK(inv.tJunctions == 0);
    if (c.d0 >= 0) CHECK(mesh.stats.curvesD0 == c.d0);
    CHECK(mesh.stats.curvesEV > 0);
    // Sliver input: curves meet at angles below 0.01 degrees, refinement stops at its step budget
    // (with a warning) and the angle bound cannot hold; the exact invariants still do.
    if (std::string(c.name) != "sliver")
        CHECK(inv.smallAngleTriangles - inv.smallAngleExcused <= 0.005 * inv.visibleTriangles);
}

TEST_CASE("fuzzer findings: tiny scenes whose refinement blew up or hung", "[mesher][fuzz]") {
    // Found by tests/fuzz/fuzz_mesher (scenes decoded to OBJ in tests/fixtures/fuzz/), meshed
    // with the fuzz target's options. hang: a circumcentre that Delaunay refinement placed just
    // outside the receiver, next to a boundary vertex, started a cascade of exact points whose
    // bit size grew by half at every step (one predicate then took hours). blowup-*: two curves
    // leave one point at a tiny angle (0.003 degrees), or run a tiny distance apart; CGAL's
    // Delaunay_mesher_2 made them conforming first and needed 17,390 and 34,755 triangles. The
    // refinement with a size floor gives 176, 349 and 210. Each mesh must keep every exact
    // invariant; triangle counts are bounded to catch a regression towards the old behaviour.
    struct Case {
        const char* name;
        size_t maxTriangles;
    };
    const Case c = GENERATE(Case{"refine-hang-exact-bit-growth", 500},
                            Case{"refine-blowup-minimize-crash", 1000},
                            Case{"refine-blowup-near-coincident-curves", 1000});
    INFO(c.name);
    Diagnostics diag;
    Scene scene = loadScene(std::string(DMESH_FIXTURES_DIR) + "/fuzz/" + c.name + ".obj", diag);
    MeshOptions opt;
    opt.maxEdgeRelative = 0.2;
    opt.maxVertices = 20000;
    opt.maxCurves = 2000;
    MeshInvariants inv;
    DiscontinuityMesh mesh = meshScene(scene, opt, diag, &inv);
    CHECK(inv.ok());
    CHECK(inv.tJunctions == 0);
    CHECK(inv.smallAngleTriangles == inv.smallAngleExcused);
    CHECK(mesh.triangles.size() > 100);
    CHECK(mesh.triangles.size() < c.maxTriangles);
}

TEST_CASE("refinement reports progress inside a polygon and a throwing callback stops it",
          "[mesher][fuzz]") {
    // Progress (and so --time-limit) is reported inside each polygon's refinement, every 256
    // steps, not only between polygons: a fine size bound makes each polygon take thousands.
    Diagnostics diag;
    Scene scene =
        loadScene(std::string(DMESH_FIXTURES_DIR) + "/fuzz/refine-hang-exact-bit-growth.obj", diag);
    MeshOptions opt;
    opt.maxEdgeRelative = 0.01;
    int refinementReports = 0;
    DiscontinuityMesh mesh = meshScene(scene, opt, diag, nullptr, [&](const char* stage, double) {
        if (std::string(stage) == "refinement") ++refinementReports;
    });
    CHECK(refinementReports > int(mesh.polygons.size()) + 2);
    // A callback that throws from its second call on, as the CLI's time limit does, stops the
    // refinement there: each thread stops at its next report, long before the end.
    std::atomic<int> calls{0};
    CHECK_THROWS_AS(meshScene(scene, opt, diag, nullptr,
                              [&](const char* stage, double) {
                                  if (std::string(stage) == "refinement" && ++calls >= 2)
                                      throw LimitError("stop");
                              }),
                    LimitError);
    CHECK(calls >= 2);
    CHECK(calls <= 2 + 8);
    CHECK(calls < refinementReports);
}

TEST_CASE("a light's own plane cutting a receiver is a D1 curve", "[mesher][exact]") {
    // panel-shadow-leak: the light at y = 2.9 faces down; the wall (z = 0) rises to y = 3, so
    // the wall above y = 2.9 sees the light from behind.
    Diagnostics diag;
    const Scene scene = loadScene(scenePath("panel-shadow-leak"), diag);
    const auto m = exact::meshExact(scene, MeshOptions{}, diag);
    const int wall = polygonNamed(*m, "wall");
    const int light = polygonNamed(*m, "light");
    REQUIRE(wall >= 0);
    REQUIRE(light >= 0);
    int horizons = 0;
    const auto& rm = *m->meshes[wall];
    const auto& poly = m->scene.polygons[wall];
    for (const auto& c : rm.curves()) {
        if (c.type != EdgeType::EV || c.gen.lightVertex != -1 || c.gen.occluder != -1) continue;
        ++horizons;
        CHECK(c.gen.light == light);
        CHECK(c.gen.occluder == -1);
        for (const auto& p : c.points) {
            const exact::Point3 q = poly.proj.lift(p);
            CHECK(q.y() == exact::FT(2.9));  // exactly on the light's plane (the input double)
            CHECK(q.z() == 0);
        }
        // Across the whole wall: x from -2 to 2.
        REQUIRE(c.points.size() >= 2);
        const auto a = poly.proj.lift(c.points.front()), b = poly.proj.lift(c.points.back());
        CHECK(CGAL::abs(a.x() - b.x()) == 4);
    }
    CHECK(horizons == 1);
    // The cube-on-floor receivers are all below its light: no such curve.
    const auto cube =
        exact::meshExact(loadScene(scenePath("cube-on-floor"), diag), MeshOptions{}, diag);
    int none = 0;
    for (const auto& rmesh : cube->meshes)
        for (const auto& c : rmesh->curves())
            none += c.type == EdgeType::EV && c.gen.lightVertex == -1 && c.gen.occluder == -1;
    CHECK(none == 0);
}

TEST_CASE("points inserted after meshing keep every exact invariant", "[mesher][exact]") {
    Diagnostics diag;
    const Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    RefinableMesh rm(scene, MeshOptions{}, diag);
    const DiscontinuityMesh before = rm.plain();
    int floor = -1;
    for (size_t p = 0; p < before.polygons.size(); ++p)
        if (before.polygons[p].name == "floor") floor = int(p);
    REQUIRE(floor >= 0);
    std::vector<std::pair<int, Vec3d>> pts;
    // Centroids of 50 visible floor triangles (inserted), a point under the cube (hidden: skipped),
    // a point outside the floor and a vertex of the mesh (skipped).
    int taken = 0;
    for (const auto& t : before.triangles) {
        if (t.polygon != floor || t.hidden || taken == 50) continue;
        Vec3d c{0, 0, 0};
        for (int k : t.node)
            for (int i = 0; i < 3; ++i) c[i] += before.vertices[before.nodes[k].vertex][i] / 3;
        pts.push_back({floor, c});
        ++taken;
    }
    // Centroids of the rounded corners: nearly all fall strictly inside their exact triangle.
    const int inserted = rm.insertPoints(pts);
    CHECK(inserted >= 45);
    const std::vector<std::pair<int, Vec3d>> skipped{
        {floor, {0.1, 0, 0.1}},  // under the cube: hidden
        {floor, {7, 0, 0}},      // outside the floor
        {floor, {1.0, 0, 7}},    // outside too
        {floor, {-5, 0, -5}}};   // a corner: a vertex already
    CHECK(rm.insertPoints(skipped) == 0);
    const DiscontinuityMesh after = rm.plain();
    // One vertex each (nodes may change by more: at D0 end points every corner is a node).
    CHECK(after.vertices.size() == before.vertices.size() + size_t(inserted));
    const MeshInvariants inv = rm.invariants();
    CHECK(inv.ok());
    CHECK(inv.tJunctions == 0);
    CHECK(inv.areaMismatches == 0);
}

TEST_CASE("a point that encroaches a long curve segment splits the curve at its midpoint",
          "[mesher][exact]") {
    Diagnostics diag;
    const Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    RefinableMesh rm(scene, MeshOptions{}, diag);
    const DiscontinuityMesh before = rm.plain();
    // A visible floor triangle whose longest edge is a critical curve (EV or VE), and one whose
    // longest edge is not a constraint.
    int curveTri = -1, plainTri = -1, curveEdge = -1;
    for (size_t t = 0; t < before.triangles.size(); ++t) {
        const MeshTriangle& tri = before.triangles[t];
        if (tri.hidden || before.polygons[tri.polygon].name != "floor") continue;
        const int longest = longestEdge(before, tri);
        const EdgeType type = tri.edge[longest];
        if (curveTri < 0 && (type == EdgeType::EV || type == EdgeType::VE)) {
            curveTri = int(t);
            curveEdge = longest;
        }
        if (plainTri < 0 && type == EdgeType::Refinement) plainTri = int(t);
    }
    REQUIRE(curveTri >= 0);
    REQUIRE(plainTri >= 0);
    const MeshTriangle& ct = before.triangles[curveTri];
    const Vec3d& a = vertex(before, ct.node[curveEdge]);
    const Vec3d& b = vertex(before, ct.node[(curveEdge + 1) % 3]);
    const Vec3d& c = vertex(before, ct.node[(curveEdge + 2) % 3]);
    const Vec3d mid{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
    // Just inside the triangle, close to the curve's midpoint: in its diametral circle.
    const Vec3d near{mid[0] + 0.01 * (c[0] - mid[0]), mid[1] + 0.01 * (c[1] - mid[1]),
                     mid[2] + 0.01 * (c[2] - mid[2])};
    const MeshTriangle& pt = before.triangles[plainTri];
    Vec3d centre{0, 0, 0};
    for (int k : pt.node)
        for (int i = 0; i < 3; ++i) centre[i] += vertex(before, k)[i] / 3;
    const int floor = ct.polygon;
    REQUIRE(rm.insertPoints({{floor, near}, {floor, centre}}) == 2);
    const DiscontinuityMesh after = rm.plain();
    CHECK(after.vertices.size() == before.vertices.size() + 2);
    auto has = [&](const Vec3d& x, double tol) {
        for (const Vec3d& v : after.vertices)
            if (length2(v, x) <= tol * tol) return true;
        return false;
    };
    CHECK(has(mid, 1e-12));        // the curve was split at its midpoint
    CHECK_FALSE(has(near, 1e-9));  // not at the point asked for
    CHECK(has(centre, 1e-12));     // an ordinary point goes where it is asked
    // The two halves are curve edges of the same type.
    int halves = 0;
    for (const MeshTriangle& t : after.triangles)
        for (int i = 0; i < 3; ++i)
            if (t.polygon == floor && t.edge[i] == ct.edge[curveEdge] &&
                (length2(vertex(after, t.node[i]), mid) < 1e-24 ||
                 length2(vertex(after, t.node[(i + 1) % 3]), mid) < 1e-24))
                ++halves;
    CHECK(halves == 4);  // two halves, each seen from the triangles on both sides
    const MeshInvariants inv = rm.invariants();
    CHECK(inv.ok());
    CHECK(inv.tJunctions == 0);
}

TEST_CASE("a point that encroaches a boundary edge or D0 curve splits it on both polygons",
          "[mesher][exact]") {
    Diagnostics diag;
    // A table: its legs are long and thin, so their triangles' longest edges are the legs' edges.
    const Scene scene = loadScene(scenePath("table"), diag);
    RefinableMesh rm(scene, MeshOptions{}, diag);
    const DiscontinuityMesh before = rm.plain();
    // The first visible triangle of `polygonName` whose longest edge is of type `type` and lies
    // on the line where the polygon meets another one: a leg's vertical edge (`crease`), or
    // the floor's y = 0 under a leg.
    auto find = [&](const std::string& polygonName, EdgeType type, bool crease, int& edge) {
        for (size_t t = 0; t < before.triangles.size(); ++t) {
            const MeshTriangle& tri = before.triangles[t];
            if (tri.hidden || before.polygons[tri.polygon].name != polygonName) continue;
            const int longest = longestEdge(before, tri);
            const Vec3d& a = vertex(before, tri.node[longest]);
            const Vec3d& b = vertex(before, tri.node[(longest + 1) % 3]);
            const bool onLine = crease ? a[0] == b[0] && a[2] == b[2] : a[1] == 0 && b[1] == 0;
            if (tri.edge[longest] == type && onLine) {
                edge = longest;
                return int(t);
            }
        }
        return -1;
    };
    int creaseEdge = -1, footEdge = -1;
    const int creaseTri = find("leg2", EdgeType::Boundary, true, creaseEdge);
    const int footTri = find("floor", EdgeType::D0, false, footEdge);
    REQUIRE(creaseTri >= 0);
    REQUIRE(footTri >= 0);
    // Just inside each triangle, next to the midpoint of its longest edge.
    auto nearMid = [&](int t, int edge, Vec3d& mid) {
        const MeshTriangle& tri = before.triangles[t];
        const Vec3d& a = vertex(before, tri.node[edge]);
        const Vec3d& b = vertex(before, tri.node[(edge + 1) % 3]);
        const Vec3d& c = vertex(before, tri.node[(edge + 2) % 3]);
        Vec3d near;
        for (int i = 0; i < 3; ++i) {
            mid[i] = (a[i] + b[i]) / 2;
            near[i] = mid[i] + 0.01 * (c[i] - mid[i]);
        }
        return near;
    };
    Vec3d creaseMid, footMid;
    const Vec3d creaseNear = nearMid(creaseTri, creaseEdge, creaseMid);
    const Vec3d footNear = nearMid(footTri, footEdge, footMid);
    REQUIRE(rm.insertPoints({{before.triangles[creaseTri].polygon, creaseNear},
                             {before.triangles[footTri].polygon, footNear}},
                            true) == 2);
    const DiscontinuityMesh after = rm.plain();
    // The polygons with a visible triangle cornered at x.
    auto polygonsAt = [&](const Vec3d& x) {
        std::set<int> out;
        for (const MeshTriangle& t : after.triangles)
            for (int k : t.node)
                if (!t.hidden && length2(vertex(after, k), x) < 1e-24) out.insert(t.polygon);
        return out;
    };
    // The crease's midpoint is a vertex of both faces of the leg along it, the footprint's of
    // the floor and of the leg's face standing on it; the points asked for are not vertices.
    CHECK(polygonsAt(creaseMid).size() == 2);
    CHECK(polygonsAt(footMid).size() == 2);
    CHECK(polygonsAt(footMid).count(before.triangles[footTri].polygon) == 1);
    CHECK(polygonsAt(creaseNear).empty());
    CHECK(polygonsAt(footNear).empty());
    const MeshInvariants inv = rm.invariants();
    CHECK(inv.ok());
    CHECK(inv.tJunctions == 0);
    CHECK(inv.areaMismatches == 0);
}

TEST_CASE("a shadow boundary inside a nearer object's full shadow is not in the mesh",
          "[mesher][exact]") {
    Diagnostics diag;
    const Scene scene =
        loadScene(std::string(DMESH_FIXTURES_DIR) + "/visibility/hidden-shadow.obj", diag);
    auto curvesOf = [&](bool clip, double& removed, bool cull = false) {
        MeshOptions opt;
        opt.clipHidden = clip;
        opt.cullShadowed = cull;
        const auto m = exact::meshExact(scene, opt, diag);
        const int floor = polygonNamed(*m, "floor");
        const int small = polygonNamed(*m, "small");
        const int plate = polygonNamed(*m, "plate");
        REQUIRE(floor >= 0);
        REQUIRE(small >= 0);
        REQUIRE(plate >= 0);
        int fromSmall = 0, fromPlate = 0;
        for (const auto& c : m->meshes[floor]->curves()) {
            fromSmall += c.gen.occluder == small;
            fromPlate += c.gen.occluder == plate;
        }
        removed = m->stats.curveLengthRemoved;
        return std::make_pair(fromSmall, fromPlate);
    };
    double removedOff = 0, removedOn = 0;
    const auto off = curvesOf(false, removedOff);
    const auto on = curvesOf(true, removedOn);
    CHECK(off.first > 0);            // without clipping the small square's curves are there
    CHECK(on.first == 0);            // with it, none of them
    CHECK(on.second == off.second);  // the plate's own shadow boundaries stay
    CHECK(on.second > 0);
    CHECK(removedOff == 0);
    CHECK(removedOn > 0);
    // The plate hides the small square's edges and vertices from the whole light: the events
    // leave them out, so the clipping has none of its curves to remove.
    double removedCulled = 0;
    const auto culled = curvesOf(true, removedCulled, true);
    CHECK(culled.first == 0);
    CHECK(culled.second == on.second);
    CHECK(removedCulled < removedOn);
}

TEST_CASE("mesh size follows the curves: no refinement cascade", "[mesher][size]") {
    // The bound of the size criterion: at most twice the triangles of the same receivers
    // refined to the same longest edge with no curves, plus 30 per curve polyline segment as
    // computed. Delaunay refinement that makes every constrained segment conforming first
    // (CGAL's Delaunay_mesher_2) went far past it where curves nearly coincide: boxes-100 had
    // 122,284 vertices.
    const std::string name =
        GENERATE(as<std::string>{}, "cube-on-floor", "cornell-box", "boxes-100", "wall-light-leak",
                 "panel-shadow-leak", "eee-bars", "overlapping-shadows", "table");
    INFO(name);
    Diagnostics diag;
    Scene scene = loadScene(scenePath(name), diag);
    MeshOptions bare;
    bare.curves = false;
    bare.checkInvariants = false;
    const DiscontinuityMesh plain = meshScene(scene, bare, diag);
    CHECK(plain.stats.curveSegments == 0);
    MeshInvariants inv;
    const DiscontinuityMesh mesh = meshScene(scene, MeshOptions{}, diag, &inv);
    const long bound = 2L * long(plain.triangles.size()) + 30L * mesh.stats.curveSegments;
    INFO("triangles " << mesh.triangles.size() << ", no curves " << plain.triangles.size()
                      << ", curve segments " << mesh.stats.curveSegments << ", bound " << bound);
    CHECK(mesh.stats.curveSegments > 0);
    CHECK(long(mesh.triangles.size()) <= bound);
    CHECK(inv.ok());
    // The angle bound holds except below the size floor and at small input angles.
    CHECK(inv.smallAngleTriangles - inv.smallAngleExcused <= 0.005 * inv.visibleTriangles);
}

TEST_CASE("the mesh does not depend on the number of threads", "[mesher][threads]") {
    // cube-on-floor: a polygon hidden in part by another (covers) and shared vertices
    // exchanged along contacts, both looked up in box trees.
    const std::string name =
        GENERATE(as<std::string>{}, "table", "eee-bars", "cornell-box", "cube-on-floor");
    INFO(name);
    TempDir dir;
    std::string objs[3];
    for (int threads : {1, 2, 3}) {
        Diagnostics diag;
        Scene scene = loadScene(scenePath(name), diag);
        MeshOptions opt;
        opt.threads = threads;
        MeshInvariants inv;
        const DiscontinuityMesh mesh = meshScene(scene, opt, diag, &inv);
        CHECK(mesh.stats.threads == threads);
        CHECK(inv.ok());
        fs::create_directories(dir.path / std::to_string(threads));
        const fs::path out = dir.path / std::to_string(threads) / "mesh.obj";  // same mtllib
        writeMeshObj(mesh, out.string(), &inv);
        objs[threads - 1] = readFile(out);
    }
    REQUIRE(objs[0].size() > 1000);
    CHECK(objs[0] == objs[1]);
    CHECK(objs[0] == objs[2]);
}
