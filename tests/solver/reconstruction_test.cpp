// Linear reconstruction: reproduces linear functions exactly, keeps D0 cracks as jumps, and
// locates points on the right polygon.
#include <catch2/catch.hpp>

#include <random>

#include "core/geometry.h"
#include "core/scene.h"
#include "io/scene_obj.h"
#include "mesher/mesher.h"
#include "solver/reconstruction.h"

using namespace dmesh;
using namespace dmesh::geo;

namespace {

DiscontinuityMesh cubeOnFloor() {
    Diagnostics diag;
    const Scene scene =
        loadScene(std::string(DMESH_SCENES_DIR) + "/cube-on-floor/cube-on-floor.obj", diag);
    return meshScene(scene, MeshOptions{}, diag);
}

}  // namespace

TEST_CASE("linear reconstruction reproduces a linear function anywhere on the mesh", "[solver]") {
    const auto m = cubeOnFloor();
    auto f = [](const Vec3d& p) { return Vec3d{2 * p[0] + 3 * p[2] + 1, p[1] - p[0], 0.5}; };
    std::vector<Vec3d> values(m.nodes.size());
    for (size_t i = 0; i < m.nodes.size(); ++i) values[i] = f(m.vertices[m.nodes[i].vertex]);
    const Reconstruction rec(m, values);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0, 1);
    int located = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        // A random point of a random triangle, located again from its position alone.
        const int t = int(rng() % m.triangles.size());
        const auto& tri = m.triangles[t];
        double b1 = U(rng), b2 = U(rng);
        if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
        const Vec3d& a = m.vertices[m.nodes[tri.node[0]].vertex];
        const Vec3d& b = m.vertices[m.nodes[tri.node[1]].vertex];
        const Vec3d& c = m.vertices[m.nodes[tri.node[2]].vertex];
        const Vec3d p = add(a, add(mul(sub(b, a), b1), mul(sub(c, a), b2)));
        const auto v = rec.at(tri.polygon, p);
        REQUIRE(v.has_value());
        ++located;
        for (int k = 0; k < 3; ++k) CHECK((*v)[k] == Approx(f(p)[k]).margin(1e-9));
    }
    CHECK(located == 2000);
    // Off the polygon's plane, or outside it: nothing.
    int floor = -1;
    for (size_t p = 0; p < m.polygons.size(); ++p)
        if (m.polygons[p].name == "floor") floor = int(p);
    REQUIRE(floor >= 0);
    CHECK_FALSE(rec.at(floor, {0, 0.5, 0}).has_value());
    CHECK_FALSE(rec.at(floor, {7, 0, 0}).has_value());
    CHECK(rec.at(floor, {3, 0, 3}).has_value());
}

TEST_CASE("reconstruction keeps D0 cracks as jumps and has a constant mode", "[solver]") {
    const auto m = cubeOnFloor();
    // Value 1 on hidden triangles' nodes, 0 elsewhere: a crack keeps the two apart.
    std::vector<Vec3d> values(m.nodes.size(), Vec3d{0, 0, 0});
    for (const auto& t : m.triangles)
        if (t.hidden)
            for (int k : t.node) values[k] = {1, 1, 1};
    int mixed = 0;
    for (const auto& t : m.triangles) {
        double s = 0;
        for (int k : t.node) s += values[k][0];
        if (s != 0 && s != 3) ++mixed;  // a triangle whose corners disagree would smear
    }
    CHECK(mixed == 0);
    for (size_t i = 0; i < m.nodes.size(); ++i) values[i] = {double(i % 7), 0, 0};
    const Reconstruction constant(m, values, ReconstructionMode::Constant);
    const auto& t = m.triangles[5];
    const double mean = (values[t.node[0]][0] + values[t.node[1]][0] + values[t.node[2]][0]) / 3;
    CHECK(constant.at(5, 0.9, 0.05)[0] == Approx(mean).epsilon(1e-15));
    const Reconstruction linear(m, values);
    CHECK(linear.at(5, 1, 0)[0] == values[t.node[1]][0]);
    CHECK(linear.at(5, 0, 1)[0] == values[t.node[2]][0]);
    CHECK(linear.at(5, 0, 0)[0] == values[t.node[0]][0]);
}

TEST_CASE("locate finds corners and edge midpoints and rejects points just outside", "[solver]") {
    const auto m = cubeOnFloor();
    auto f = [](const Vec3d& p) { return Vec3d{2 * p[0] + 3 * p[2] + 1, p[1] - p[0], 0.5}; };
    std::vector<Vec3d> values(m.nodes.size());
    for (size_t i = 0; i < m.nodes.size(); ++i) values[i] = f(m.vertices[m.nodes[i].vertex]);
    const Reconstruction rec(m, values);
    auto pos = [&](int node) -> const Vec3d& { return m.vertices[m.nodes[node].vertex]; };
    int points = 0, located = 0;
    for (const auto& tri : m.triangles)
        for (int k = 0; k < 3; ++k) {
            // A corner (often in a neighbouring grid cell of the triangles around it) and the
            // midpoint of an edge: both lie on two triangles or more, and f is continuous.
            const Vec3d& a = pos(tri.node[k]);
            const Vec3d& b = pos(tri.node[(k + 1) % 3]);
            for (const Vec3d& p : {a, mul(add(a, b), 0.5)}) {
                ++points;
                const auto loc = rec.locate(tri.polygon, p);
                if (!loc) continue;
                ++located;
                CHECK(m.triangles[loc->triangle].polygon == tri.polygon);
                const Vec3d v = rec.at(loc->triangle, loc->b1, loc->b2);
                for (int c = 0; c < 3; ++c) CHECK(v[c] == Approx(f(p)[c]).margin(1e-9));
            }
        }
    CHECK(located == points);
    // A hint changes nothing but the work: the right triangle, a neighbour that does not hold
    // the point, a triangle of another polygon or none give the same location.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(0, 1);
    int same = 0;
    for (int trial = 0; trial < 500; ++trial) {
        const int t = int(rng() % m.triangles.size());
        const auto& tri = m.triangles[t];
        double b1 = U(rng), b2 = U(rng);
        if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
        const Vec3d& a = pos(tri.node[0]);
        const Vec3d p =
            add(a, add(mul(sub(pos(tri.node[1]), a), b1), mul(sub(pos(tri.node[2]), a), b2)));
        const auto plain = rec.locate(tri.polygon, p);
        REQUIRE(plain);
        bool all = true;
        for (int hint : {t, int((t + 1) % m.triangles.size()), int(rng() % m.triangles.size())}) {
            const auto h = rec.locate(tri.polygon, p, 1e-9, hint);
            all &= h && h->triangle == plain->triangle && h->b1 == plain->b1 && h->b2 == plain->b2;
        }
        same += all;
    }
    CHECK(same == 500);
    // The floor is the square [-5, 5]^2 at y = 0: a point 1e-12 outside its edge is on it within
    // rounding, one 1e-6 outside is not.
    int floor = -1;
    for (size_t p = 0; p < m.polygons.size(); ++p)
        if (m.polygons[p].name == "floor") floor = int(p);
    REQUIRE(floor >= 0);
    CHECK(rec.locate(floor, {5 + 1e-12, 0, 1.25}).has_value());
    CHECK_FALSE(rec.locate(floor, {5 + 1e-6, 0, 1.25}).has_value());
    CHECK_FALSE(rec.locate(floor, {1.25, 0, -5 - 1e-6}).has_value());
}
