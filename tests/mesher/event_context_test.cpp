// The filters of the event computation against the exact tests they stand for: sides of input
// vertices, segment-polygon crossings, the box tree's segment traversal, and the poll hook.
#include <catch2/catch.hpp>

#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <random>
#include <stdexcept>

#include "common/test_support.h"
#include "io/scene_obj.h"
#include "mesher/critical_curves.h"
#include "mesher/event_context.h"
#include "mesher/mesher_internal.h"

using namespace dmesh;
using namespace dmesh::exact;

namespace {

using dmesh::test::scenePath;

/// The exact test the filter stands for (the one in critical_curves.cpp).
bool crossesExactly(const Polygon& poly, const Point3& a, const Point3& b) {
    const auto sa = poly.plane.oriented_side(a), sb = poly.plane.oriented_side(b);
    if (sa == CGAL::ON_ORIENTED_BOUNDARY || sb == CGAL::ON_ORIENTED_BOUNDARY || sa == sb)
        return false;
    auto inter = CGAL::intersection(poly.plane, Segment3(a, b));
    const Point3* p = inter ? boost::get<Point3>(&*inter) : nullptr;
    return p && CGAL::bounded_side_2(poly.outline.begin(), poly.outline.end(),
                                     poly.proj.project(*p), K()) == CGAL::ON_BOUNDED_SIDE;
}

/// Counts of a filter's answers against the exact ones.
struct Tally {
    long decided = 0, unknown = 0, wrong = 0;
};
void tally(Decided d, bool exact, Tally& t) {
    if (d == Decided::Unknown) {
        ++t.unknown;
        return;
    }
    ++t.decided;
    t.wrong += (d == Decided::Yes) != exact;
}

/// A scene with a non-convex face whose first three vertices turn the other way from the face
/// (the orientation sign must come out negative there), a face whose first three vertices are
/// collinear, and a light.
Scene awkwardScene() {
    Scene scene;
    scene.path = "test.obj";
    scene.materials.push_back(Material{"default"});
    Material light{"light"};
    light.kd = {0, 0, 0};
    light.ke = {1, 1, 1};
    scene.materials.push_back(light);
    auto face = [&](std::vector<Vec3d> pts, int material) {
        Face f;
        for (const auto& p : pts) {
            f.vertices.push_back(int(scene.positions.size()));
            scene.positions.push_back(p);
        }
        f.material = material;
        f.where = {"test.obj", int(scene.faces.size()) + 1};
        scene.faces.push_back(f);
    };
    // A notched rectangle at y = 0 facing +y; its second corner (the notch) is reflex.
    face({{-1, 0, 3}, {0, 0, 1}, {1, 0, 3}, {1, 0, -2}, {-1, 0, -2}}, 0);
    // A square at y = 1 facing -y with a vertex in the middle of its first edge.
    face({{-2, 1, -2}, {0, 1, -2}, {2, 1, -2}, {2, 1, 2}, {-2, 1, 2}}, 0);
    face({{-0.5, 3, -0.5}, {-0.5, 3, 0.5}, {0.5, 3, 0.5}, {0.5, 3, -0.5}}, 1);
    return scene;
}

}  // namespace

TEST_CASE("filtered sides of input vertices equal Epeck's plane tests", "[mesher][events]") {
    long pairs = 0, mismatches = 0, zeros = 0;
    auto check = [&](const ExactScene& s) {
        const EventContext cx(s);
        for (size_t p = 0; p < s.polygons.size(); ++p)
            for (size_t v = 0; v < s.points.size(); ++v) {
                const int want = side(s.polygons[p], s.points[v]);
                mismatches += cx.side(int(p), int(v)) != want;
                zeros += want == 0;
                ++pairs;
            }
    };
    Diagnostics diag;
    const Scene awkward = awkwardScene();
    const ExactScene sa = buildExactScene(awkward, diag);
    REQUIRE(sa.polygons.size() == 3);
    check(sa);
    // The notched face's first three corners turn clockwise seen from its front.
    CHECK(EventContext(sa).filter(0).triSign == -1);
    CHECK_FALSE(EventContext(sa).filter(0).convex);
    CHECK(EventContext(sa).filter(1).convex);
    for (const char* name : {"cornell-box", "table", "eee-bars"}) {
        const Scene scene = loadScene(scenePath(name), diag);
        check(buildExactScene(scene, diag));
    }
    CHECK(mismatches == 0);
    CHECK(pairs > 2000);
    CHECK(zeros > 400);  // vertices on planes (the hard case) are well represented
}

TEST_CASE("filtered segment-polygon crossings agree with the exact test", "[mesher][events]") {
    Diagnostics diag;
    const Scene scene = loadScene(scenePath("table"), diag);
    const ExactScene s = buildExactScene(scene, diag);
    const EventContext cx(s);
    std::mt19937 rng(12345);
    std::uniform_int_distribution<int> pick(0, int(s.points.size()) - 1);
    Tally t;
    long crossings = 0;
    for (int i = 0; i < 400; ++i) {
        // End points: input vertices, and constructed points (thirds of two vertices), so that
        // both exact leaves and lazy constructions are filtered.
        const Point3& p = s.points[pick(rng)];
        const Point3& q = s.points[pick(rng)];
        const Point3& r = s.points[pick(rng)];
        const Point3 a = i % 2 ? p : p + (q - p) / 3;
        const Point3 b = r;
        if (a == b) continue;
        const IvPoint ia = approxPoint(a), ib = approxPoint(b);
        for (size_t c = 0; c < s.polygons.size(); ++c) {
            const bool exact = crossesExactly(s.polygons[c], a, b);
            crossings += exact;
            tally(crossesFiltered(cx.filter(int(c)), ia, ib), exact, t);
        }
    }
    CHECK(t.wrong == 0);
    CHECK(crossings > 100);
    INFO("decided " << t.decided << ", unknown " << t.unknown);
    // Most pairs are decided on intervals; those left are mostly segments ending on the
    // polygon's plane (a vertex of it), which only exact arithmetic can tell from crossing.
    CHECK(t.decided > 3 * t.unknown);
}

TEST_CASE("box tree segment traversal visits every box the slab test accepts", "[mesher][events]") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-10, 10), w(0, 2);
    std::vector<Box3> boxes;
    for (int i = 0; i < 500; ++i) {
        Box3 b;
        const std::array<double, 3> lo{u(rng), u(rng), u(rng)};
        b.add(lo);
        b.add(std::array<double, 3>{lo[0] + w(rng), lo[1] + w(rng), lo[2] + w(rng)});
        boxes.push_back(b);
    }
    const BoxTree tree(boxes);
    long hits = 0, missed = 0, extra = 0;
    for (int i = 0; i < 200; ++i) {
        const std::array<double, 3> a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
        std::vector<int> seen;
        tree.anyOnSegment(a, b, 1e-9, [&](int id) {
            seen.push_back(id);
            return false;
        });
        std::sort(seen.begin(), seen.end());
        for (int id = 0; id < int(boxes.size()); ++id) {
            const bool want = BoxTree::segmentMeets(boxes[id], a, b, 1e-9);
            const bool got = std::binary_search(seen.begin(), seen.end(), id);
            hits += want;
            missed += want && !got;
            extra += got && !want;
        }
    }
    CHECK(missed == 0);
    CHECK(extra == 0);
    CHECK(hits > 200);
    // Stops at the first hit.
    int calls = 0;
    CHECK(
        tree.anyOnSegment({-10, -10, -10}, {10, 10, 10}, 1e-9, [&](int) { return ++calls == 2; }));
    CHECK(calls == 2);
}

TEST_CASE("the poll hook reaches inside the events and the clipping of one receiver",
          "[mesher][events]") {
    // A time limit throws from the poll: both stages of one receiver must stop, not finish.
    Diagnostics diag;
    const Scene scene = loadScene(scenePath("boxes-100"), diag);
    const ExactScene s = buildExactScene(scene, diag);
    const EventContext cx(s);
    int floor = -1;
    for (size_t p = 0; p < s.polygons.size() && floor < 0; ++p)
        if (!s.polygons[p].light && s.polygons[p].box.diagonal() > 0.5 * s.bounds.diagonal())
            floor = int(p);
    REQUIRE(floor >= 0);
    REQUIRE(s.lights.size() == 1);
    // Atomic: the clipping of one receiver runs its curves in parallel, so the hook is called
    // from several threads (as the command line's is, through a mutex).
    std::atomic<int> polls{0};
    const std::function<void()> stop = [&] {
        if (++polls >= 3) throw std::runtime_error("time limit");
    };
    EventCounters counters;
    EventOptions options;
    options.poll = &stop;
    CHECK_THROWS_AS(criticalCurves(cx, floor, s.lights[0], counters, options), std::runtime_error);
    // The events of one receiver run in parallel chunks too: each other thread stops at its
    // first poll after the third.
    CHECK(polls >= 3);
    CHECK(polls <= 2 + int(tbb::this_task_arena::max_concurrency()));
    // Without the hook the same receiver gives curves, whose clipping polls too.
    EventCounters c2;
    auto curves = criticalCurves(cx, floor, s.lights[0], c2);
    REQUIRE(curves.size() > 100);
    polls = 0;
    double removed = 0, total = 0;
    CHECK_THROWS_AS(clipHiddenCurves(cx, floor, curves, removed, total, &stop), std::runtime_error);
    CHECK(polls >= 3);
    CHECK(polls <= 2 + int(tbb::this_task_arena::max_concurrency()));
}

TEST_CASE("filtered crossings of non-convex polygons agree with the exact test",
          "[mesher][events]") {
    // The notched face of awkwardScene and a comb of five teeth at z = 5 (facing +z), crossed by
    // segments through random points of their planes and through points on their edges and at
    // their vertices (the cases only exact arithmetic decides).
    Scene scene = awkwardScene();
    {
        Face f;
        const std::vector<Vec3d> comb = {{0, 0, 5}, {10, 0, 5}, {10, 4, 5},  {9, 4, 5},  {9, 1, 5},
                                         {7, 1, 5}, {7, 4, 5},  {5, 4, 5},   {5, 1, 5},  {3, 1, 5},
                                         {3, 4, 5}, {1, 4, 5},  {1, 1, 5.0}, {0.5, 1, 5}};
        for (const auto& p : comb) {
            f.vertices.push_back(int(scene.positions.size()));
            scene.positions.push_back(p);
        }
        f.where = {"test.obj", int(scene.faces.size()) + 1};
        scene.faces.push_back(f);
    }
    Diagnostics diag;
    const ExactScene s = buildExactScene(scene, diag);
    REQUIRE(s.polygons.size() == 4);
    const EventContext cx(s);
    REQUIRE_FALSE(cx.filter(0).convex);
    REQUIRE_FALSE(cx.filter(3).convex);
    std::mt19937 rng(777);
    std::uniform_real_distribution<double> unit(0, 1);
    Tally t;
    long inside = 0, outside = 0, fanWrong = 0;
    for (int poly : {0, 3}) {
        const Polygon& P = s.polygons[size_t(poly)];
        const Vector3 n = P.plane.orthogonal_vector();
        const size_t nv = P.vertices.size();
        for (int i = 0; i < 3000; ++i) {
            // A point of the plane: random in the box, on an edge, or at a vertex.
            Point3 x;
            const size_t e = size_t(i) % nv;
            const Point3& v0 = s.points[P.vertices[e]];
            const Point3& v1 = s.points[P.vertices[(e + 1) % nv]];
            if (i % 5 == 0) {
                x = v0;
            } else if (i % 5 == 1) {
                x = v0 + FT(unit(rng)) * (v1 - v0);
            } else {
                // In the polygon's box grown by a quarter on each side.
                Vec3d lo = s.pointsD[size_t(P.vertices[0])], hi = lo;
                for (int v : P.vertices)
                    for (int k = 0; k < 3; ++k) {
                        lo[k] = std::min(lo[k], s.pointsD[size_t(v)][k]);
                        hi[k] = std::max(hi[k], s.pointsD[size_t(v)][k]);
                    }
                double c[3];
                for (int k = 0; k < 3; ++k)
                    c[k] = lo[k] + (1.5 * unit(rng) - 0.25) * (hi[k] - lo[k]);
                x = P.plane.projection(Point3(c[0], c[1], c[2]));
            }
            const Vector3 tilt(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
            const Point3 a = x + (n + tilt) * FT(0.7), b = x - (n + tilt) * FT(1.3);
            const bool exact = crossesExactly(P, a, b);
            (exact ? inside : outside)++;
            tally(crossesFiltered(cx.filter(poly), approxPoint(a), approxPoint(b)), exact, t);
            fanWrong += crossesPolygon(s, P, a, b) != exact;
        }
    }
    CHECK(t.wrong == 0);
    CHECK(fanWrong == 0);  // the exact test without the crossing point, where it decides
    CHECK(inside > 500);
    CHECK(outside > 500);
    INFO("decided " << t.decided << ", unknown " << t.unknown);
    // Only the segments through an edge or a vertex (two in five) may stay undecided.
    CHECK(t.decided >= 3 * 6000 / 5);
    CHECK(t.unknown > 0);
}

TEST_CASE("plane classes join exactly the polygons of one plane", "[mesher][events]") {
    // Four unit squares on the plane x + 2y + 3z = 6 (two facing each way, apart), one moved
    // off it by 1e-12, one parallel plane, and the table scene's own faces.
    Scene scene;
    scene.path = "test.obj";
    scene.materials.push_back(Material{"default"});
    auto onPlane = [](double u, double v, double off) {
        // x = 6 - 2y - 3z + off, with (y, z) = (u, v).
        return Vec3d{6 - 2 * u - 3 * v + off, u, v};
    };
    auto square = [&](double u0, double v0, double off, bool flip) {
        Face f;
        std::vector<Vec3d> pts{onPlane(u0, v0, off), onPlane(u0 + 1, v0, off),
                               onPlane(u0 + 1, v0 + 1, off), onPlane(u0, v0 + 1, off)};
        if (flip) std::reverse(pts.begin(), pts.end());
        for (const auto& p : pts) {
            f.vertices.push_back(int(scene.positions.size()));
            scene.positions.push_back(p);
        }
        f.where = {"test.obj", int(scene.faces.size()) + 1};
        scene.faces.push_back(f);
    };
    square(0, 0, 0, false);
    square(5, 0, 0, true);
    square(0, 7, 0, false);
    square(9, 9, 0, true);
    square(0, 20, 1e-12, false);
    square(30, 0, 1, false);
    Diagnostics diag;
    const ExactScene s = buildExactScene(scene, diag);
    REQUIRE(s.polygons.size() == 6);
    const EventContext cx(s);
    for (int p = 1; p < 4; ++p) CHECK(cx.planeClass(p) == cx.planeClass(0));
    CHECK(cx.planeClass(4) != cx.planeClass(0));
    CHECK(cx.planeClass(5) != cx.planeClass(0));
    CHECK(cx.planeClass(5) != cx.planeClass(4));
    // On a real scene: equal classes only for exactly coplanar polygons (every vertex of one on
    // the other's plane), and the table's coplanar faces found.
    const Scene table = loadScene(scenePath("table"), diag);
    const ExactScene t = buildExactScene(table, diag);
    const EventContext tx(t);
    long joined = 0, wrong = 0;
    for (size_t p = 0; p < t.polygons.size(); ++p)
        for (size_t q = p + 1; q < t.polygons.size(); ++q) {
            if (tx.planeClass(int(p)) != tx.planeClass(int(q))) continue;
            ++joined;
            for (int v : t.polygons[q].vertices)
                wrong += side(t.polygons[p], t.points[size_t(v)]) != 0;
        }
    CHECK(wrong == 0);
    CHECK(joined > 0);
}
