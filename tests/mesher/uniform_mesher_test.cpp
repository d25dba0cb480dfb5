// The uniform-grid baseline: exact cover of every polygon, the node budget, the grid on a unit
// square, non-convex polygons, orientation, edge types, and the exact mesher's polygon list.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "common/test_support.h"
#include "core/geometry.h"
#include "io/scene_obj.h"
#include "mesher/mesher.h"
#include "study/uniform_mesher.h"

using namespace dmesh;

namespace {

using geo::cross;
using geo::dot;
using geo::norm;
using geo::sub;

using dmesh::test::scenePath;

std::string fixture(const std::string& name) {
    return std::string(DMESH_FIXTURES_DIR) + "/uniform/" + name;
}

const Vec3d& corner(const DiscontinuityMesh& m, const MeshTriangle& t, int c) {
    return m.vertices[m.nodes[t.node[c]].vertex];
}
/// Area-weighted normal (twice the area times the unit normal) of a triangle.
Vec3d triangleNormal(const DiscontinuityMesh& m, const MeshTriangle& t) {
    return cross(sub(corner(m, t, 1), corner(m, t, 0)), sub(corner(m, t, 2), corner(m, t, 0)));
}
double perimeter(const MeshPolygon& p) {
    double l = 0;
    for (size_t i = 0; i < p.outline.size(); ++i)
        l += norm(sub(p.outline[(i + 1) % p.outline.size()], p.outline[i]));
    return l;
}

/// What every uniform mesh must satisfy, per polygon; counts the failures.
struct Checks {
    int areaMismatches = 0;      ///< triangle areas do not sum to the polygon's (1e-9 rel.)
    int wrongOrientation = 0;    ///< triangle normal . polygon normal <= 0
    int degenerate = 0;          ///< zero-area triangle or a repeated node
    int foreignNodes = 0;        ///< a triangle corner whose node belongs to another polygon
    int boundaryMismatches = 0;  ///< Boundary edge lengths do not sum to the perimeter
    int edgeTypeErrors = 0;      ///< Boundary on a shared edge, Refinement on a lone one
    int overusedEdges = 0;       ///< an edge of three or more triangles of the polygon
    int missingCorners = 0;      ///< an outline corner that is no node's vertex
    int hidden = 0;              ///< hidden triangles (there must be none)
};

Checks check(const DiscontinuityMesh& m) {
    Checks c;
    std::vector<int> polygonOfNode(m.nodes.size(), -1);
    for (size_t n = 0; n < m.nodes.size(); ++n) polygonOfNode[n] = m.nodes[n].polygon;
    for (size_t pi = 0; pi < m.polygons.size(); ++pi) {
        const MeshPolygon& p = m.polygons[pi];
        double area = 0, boundary = 0;
        std::map<std::pair<int, int>, std::vector<EdgeType>> edges;
        std::set<int> vertices;
        for (int ti = p.firstTriangle; ti < p.firstTriangle + p.triangleCount; ++ti) {
            const MeshTriangle& t = m.triangles[ti];
            if (t.polygon != int(pi)) ++c.foreignNodes;
            if (t.hidden) ++c.hidden;
            const Vec3d n = triangleNormal(m, t);
            area += 0.5 * norm(n);
            if (!(dot(n, p.normal) > 0)) ++c.wrongOrientation;
            if (!(norm(n) > 0) || t.node[0] == t.node[1] || t.node[1] == t.node[2] ||
                t.node[2] == t.node[0])
                ++c.degenerate;
            for (int k = 0; k < 3; ++k) {
                if (polygonOfNode[t.node[k]] != int(pi)) ++c.foreignNodes;
                vertices.insert(m.nodes[t.node[k]].vertex);
                const int a = t.node[k], b = t.node[(k + 1) % 3];
                edges[std::minmax(a, b)].push_back(t.edge[k]);
                if (t.edge[k] == EdgeType::Boundary)
                    boundary += norm(sub(corner(m, t, k), corner(m, t, (k + 1) % 3)));
            }
        }
        if (std::abs(area - p.area) > 1e-9 * p.area) ++c.areaMismatches;
        if (std::abs(boundary - perimeter(p)) > 1e-9 * perimeter(p)) ++c.boundaryMismatches;
        for (const auto& [e, types] : edges) {
            if (types.size() > 2) ++c.overusedEdges;
            const EdgeType want = types.size() == 1 ? EdgeType::Boundary : EdgeType::Refinement;
            for (EdgeType t : types)
                if (t != want) ++c.edgeTypeErrors;
        }
        for (const Vec3d& q : p.outline) {
            bool found = false;
            for (int v : vertices) found = found || m.vertices[v] == q;
            if (!found) ++c.missingCorners;
        }
    }
    return c;
}

void requireValid(const DiscontinuityMesh& m) {
    const Checks c = check(m);
    CHECK(c.areaMismatches == 0);
    CHECK(c.wrongOrientation == 0);
    CHECK(c.degenerate == 0);
    CHECK(c.foreignNodes == 0);
    CHECK(c.boundaryMismatches == 0);
    CHECK(c.edgeTypeErrors == 0);
    CHECK(c.overusedEdges == 0);
    CHECK(c.missingCorners == 0);
    CHECK(c.hidden == 0);
    CHECK(m.curves.empty());
    CHECK(m.stats.nodes == int(m.nodes.size()));
    CHECK(m.stats.triangles == int(m.triangles.size()));
    CHECK(m.stats.vertices == int(m.vertices.size()));
    CHECK(m.stats.polygons == int(m.polygons.size()));
    CHECK(m.stats.receivers + m.stats.lights == m.stats.polygons);
    // Every node is used, and positions are unique.
    std::vector<int> uses(m.nodes.size(), 0);
    for (const MeshTriangle& t : m.triangles)
        for (int n : t.node) ++uses[n];
    CHECK(std::count(uses.begin(), uses.end(), 0) == 0);
    std::set<Vec3d> unique(m.vertices.begin(), m.vertices.end());
    CHECK(unique.size() == m.vertices.size());
    // Triangles of each polygon are contiguous and cover the list.
    int next = 0;
    for (const MeshPolygon& p : m.polygons) {
        CHECK(p.firstTriangle == next);
        next += p.triangleCount;
    }
    CHECK(next == int(m.triangles.size()));
}

DiscontinuityMesh meshFile(const std::string& path, const UniformMeshOptions& opt) {
    Diagnostics diag;
    Scene scene = loadScene(path, diag);
    return uniformMesh(scene, opt, diag);
}

}  // namespace

TEST_CASE("uniform mesh covers every polygon of every shipped scene exactly", "[mesher][uniform]") {
    for (const char* name :
         {"cube-on-floor", "cornell-box", "boxes-100", "wall-light-leak", "panel-shadow-leak"}) {
        for (long target : {5000L, 50000L}) {
            INFO(name << " at " << target << " nodes");
            UniformMeshOptions opt;
            opt.targetNodes = target;
            DiscontinuityMesh m = meshFile(scenePath(name), opt);
            REQUIRE(!m.polygons.empty());
            requireValid(m);
        }
    }
}

TEST_CASE("uniform mesh: the node count is within 5% of the target on the Cornell box",
          "[mesher][uniform]") {
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cornell-box"), diag);
    for (long target : {1000L, 4000L, 20000L}) {
        INFO("target " << target);
        UniformMeshOptions opt;
        opt.targetNodes = target;
        DiscontinuityMesh m = uniformMesh(scene, opt, diag);
        CHECK(std::abs(double(m.nodes.size()) - double(target)) <= 0.05 * double(target));
        CHECK(m.stats.nodes == int(m.nodes.size()));
    }
}

TEST_CASE("uniform mesh: a unit square with h = 0.25 is a 4 x 4 grid of right triangles",
          "[mesher][uniform]") {
    UniformMeshOptions opt;
    opt.elementSize = 0.25;
    DiscontinuityMesh m = meshFile(fixture("unit-square.obj"), opt);
    REQUIRE(m.polygons.size() == 2);
    const MeshPolygon& sq = m.polygons[0];
    REQUIRE(sq.name == "square");
    CHECK(sq.area == 1.0);
    CHECK(sq.normal == Vec3d{0, 1, 0});
    CHECK(sq.triangleCount == 32);
    int nodes = 0;
    for (const MeshNode& n : m.nodes) nodes += n.polygon == 0;
    CHECK(nodes == 25);
    int boundary = 0, refinement = 0, rightAngles = 0, exactArea = 0;
    std::set<Vec3d> positions;
    for (int ti = 0; ti < sq.triangleCount; ++ti) {
        const MeshTriangle& t = m.triangles[ti];
        exactArea += 0.5 * norm(triangleNormal(m, t)) == 1.0 / 32;
        for (int k = 0; k < 3; ++k) {
            boundary += t.edge[k] == EdgeType::Boundary;
            refinement += t.edge[k] == EdgeType::Refinement;
            const Vec3d& a = corner(m, t, k);
            positions.insert(a);
            if (dot(sub(corner(m, t, (k + 1) % 3), a), sub(corner(m, t, (k + 2) % 3), a)) == 0)
                ++rightAngles;
        }
    }
    CHECK(exactArea == 32);
    CHECK(rightAngles == 32);
    CHECK(boundary == 16);  // the perimeter over h
    CHECK(refinement == 32 * 3 - 16);
    // The grid points are exactly the multiples of h.
    std::set<Vec3d> grid;
    for (int i = 0; i <= 4; ++i)
        for (int j = 0; j <= 4; ++j) grid.insert({0.25 * i, 0.0, 0.25 * j});
    CHECK(positions == grid);
    requireValid(m);
}

TEST_CASE("uniform mesh: non-convex polygons are covered exactly", "[mesher][uniform]") {
    SECTION("an L, grid-aligned") {
        UniformMeshOptions opt;
        opt.elementSize = 0.25;
        DiscontinuityMesh m = meshFile(fixture("l-shape.obj"), opt);
        REQUIRE(m.polygons[0].name == "l_shape");
        CHECK(m.polygons[0].area == Approx(3.0).epsilon(1e-15));
        requireValid(m);
        // Every grid point inside or on the L is a node, and no point outside is.
        std::set<Vec3d> positions;
        for (const MeshNode& n : m.nodes)
            if (n.polygon == 0) positions.insert(m.vertices[n.vertex]);
        int gridNodes = 0;
        for (int i = 0; i <= 8; ++i)
            for (int j = 0; j <= 8; ++j)
                if (i <= 4 || j <= 4) gridNodes += positions.count({0.25 * i, 0.0, 0.25 * j});
        CHECK(gridNodes == 65);
        for (const Vec3d& p : positions) CHECK_FALSE((p[0] > 1 && p[2] > 1));
    }
    SECTION("an L at spacings that do not divide it") {
        for (double h : {0.3, 0.17, 0.77, 1.3, 5.0}) {
            INFO("h = " << h);
            UniformMeshOptions opt;
            opt.elementSize = h;
            requireValid(meshFile(fixture("l-shape.obj"), opt));
        }
    }
    SECTION("a U in a tilted plane with a straight corner") {
        for (double h : {0.25, 0.1, 0.61, 3.0}) {
            INFO("h = " << h);
            UniformMeshOptions opt;
            opt.elementSize = h;
            DiscontinuityMesh m = meshFile(fixture("u-tilted.obj"), opt);
            CHECK(m.polygons[0].area == Approx(4.5).epsilon(1e-12));
            requireValid(m);  // includes the straight corner as a node
        }
    }
}

TEST_CASE("uniform mesh: triangles are counter-clockwise from the front on every scene",
          "[mesher][uniform]") {
    UniformMeshOptions opt;
    opt.targetNodes = 20000;
    DiscontinuityMesh m = meshFile(scenePath("cornell-box"), opt);
    int wrong = 0, degenerate = 0;
    for (const MeshTriangle& t : m.triangles) {
        const Vec3d n = triangleNormal(m, t);
        wrong += !(dot(n, m.polygons[t.polygon].normal) > 0);
        degenerate += !(norm(n) > 0);
    }
    CHECK(wrong == 0);
    CHECK(degenerate == 0);
    CHECK(m.triangles.size() > 30000);
}

TEST_CASE("uniform mesh: the polygon list is the exact mesher's", "[mesher][uniform]") {
    for (const std::string& path :
         {scenePath("cornell-box"), scenePath("cube-on-floor"), fixture("degenerate.obj")}) {
        INFO(path);
        Diagnostics diagExact, diagUniform;
        Scene scene = loadScene(path, diagExact);
        MeshOptions exactOpt;
        exactOpt.checkInvariants = false;
        DiscontinuityMesh exact = meshScene(scene, exactOpt, diagExact);
        UniformMeshOptions opt;
        opt.targetNodes = 2000;
        DiscontinuityMesh uni = uniformMesh(scene, opt, diagUniform);
        REQUIRE(uni.polygons.size() == exact.polygons.size());
        for (size_t i = 0; i < exact.polygons.size(); ++i) {
            const MeshPolygon &a = exact.polygons[i], &b = uni.polygons[i];
            INFO("polygon " << i << " " << a.name);
            CHECK(b.face == a.face);
            CHECK(b.name == a.name);
            CHECK(b.light == a.light);
            CHECK(b.material == a.material);
            CHECK(b.outline == a.outline);
            CHECK(b.area == Approx(a.area).epsilon(1e-12));
            CHECK(dot(a.normal, b.normal) == Approx(1.0).epsilon(1e-12));
        }
        CHECK(uni.stats.receivers == exact.stats.receivers);
        CHECK(uni.stats.lights == exact.stats.lights);
        CHECK(uni.materials.size() == exact.materials.size());
        // The same warnings about faces (the exact mesher may warn about more).
        for (const std::string& w : diagUniform.warnings)
            CHECK(std::count(diagExact.warnings.begin(), diagExact.warnings.end(), w) == 1);
    }
}

TEST_CASE("uniform mesh: the Cornell box's left wall is split, zero-area faces are dropped",
          "[mesher][uniform]") {
    {
        Diagnostics diag;
        Scene scene = loadScene(scenePath("cornell-box"), diag);
        UniformMeshOptions opt;
        opt.targetNodes = 1000;
        DiscontinuityMesh m = uniformMesh(scene, opt, diag);
        int leftWall = 0;
        for (const MeshPolygon& p : m.polygons) leftWall += p.name == "left_wall";
        CHECK(leftWall == 2);
        CHECK(m.polygons.size() == 17);  // 15 quads and the left wall's 2 triangles
        REQUIRE(diag.warnings.size() == 1);
        CHECK(diag.warnings[0].find("face is not planar; split into 2 triangles") !=
              std::string::npos);
    }
    {
        Diagnostics diag;
        Scene scene = loadScene(fixture("degenerate.obj"), diag);
        UniformMeshOptions opt;
        opt.elementSize = 0.5;
        DiscontinuityMesh m = uniformMesh(scene, opt, diag);
        std::vector<std::string> names;
        for (const MeshPolygon& p : m.polygons) names.push_back(p.name);
        CHECK(names == std::vector<std::string>{"floor", "bent", "bent", "light"});
        REQUIRE(diag.warnings.size() == 2);
        CHECK(diag.warnings[0].find("degenerate.obj:16: warning: face of zero area dropped") !=
              std::string::npos);
        CHECK(diag.warnings[1].find("degenerate.obj:23: warning: face is not planar") !=
              std::string::npos);
        requireValid(m);
    }
}

TEST_CASE("uniform mesh: option errors and the node bound", "[mesher][uniform]") {
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cornell-box"), diag);
    UniformMeshOptions opt;
    CHECK_THROWS_AS(uniformMesh(scene, opt, diag), LimitError);  // both 0
    opt.targetNodes = 3 * 17 - 1;
    CHECK_THROWS_AS(uniformMesh(scene, opt, diag), LimitError);  // below 3 per polygon
    opt.targetNodes = 3 * 17;  // allowed, but 15 quads have 4 corners: out of reach
    CHECK_THROWS_AS(uniformMesh(scene, opt, diag), LimitError);
    opt.targetNodes = kUniformMaxNodes + 1;
    CHECK_THROWS_AS(uniformMesh(scene, opt, diag), LimitError);
    opt = {};
    opt.elementSize = -1;
    CHECK_THROWS_AS(uniformMesh(scene, opt, diag), LimitError);
    opt.elementSize = 0.05;  // ~ 6e8 nodes on the Cornell box (millimetres)
    CHECK_THROWS_WITH(uniformMesh(scene, opt, diag), Catch::Contains("50000000"));
    // Larger than the scene: a polygon is its corners, plus the points where the grid lines
    // through its first corner cross it.
    opt.elementSize = 1e9;
    DiscontinuityMesh m = uniformMesh(scene, opt, diag);
    CHECK(m.nodes.size() >= 15 * 4 + 2 * 3);
    CHECK(m.nodes.size() <= 15 * 4 + 2 * 3 + 2 * 17);
    requireValid(m);
}

TEST_CASE("uniform mesh: an explicit element size wins over the target", "[mesher][uniform]") {
    UniformMeshOptions opt;
    opt.elementSize = 0.25;
    opt.targetNodes = 1000000;
    DiscontinuityMesh m = meshFile(fixture("unit-square.obj"), opt);
    CHECK(m.polygons[0].triangleCount == 32);
}
