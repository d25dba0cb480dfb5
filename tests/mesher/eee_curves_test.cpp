// EEE conics and occluder-occluder EV curves against closed-form geometry.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "common/test_support.h"
#include "io/scene_obj.h"
#include "mesher/eee_curves.h"
#include "mesher/mesher_internal.h"

using namespace dmesh;
using namespace dmesh::exact;

namespace {

using dmesh::test::scenePath;

int polygonNamed(const ExactMeshing& m, const std::string& name) {
    for (size_t i = 0; i < m.scene.polygons.size(); ++i)
        if (m.scene.polygonName(int(i)) == name) return int(i);
    return -1;
}

/// The quadric of the lines meeting three lines, written independently of the mesher's
/// parametrisation: a point X lies on it iff the three planes through X and each line share a
/// line, i.e. their normals are linearly dependent: det[n0, n1, n2] = 0 with
/// n_i = (a_i - X) x (b_i - X). (A cubic in X: the quadric times a factor that vanishes at
/// infinity only.)
FT quadric(const std::array<Segment3, 3>& lines, const Point3& x) {
    std::array<Vector3, 3> n;
    for (int i = 0; i < 3; ++i)
        n[i] = CGAL::cross_product(lines[i].source() - x, lines[i].target() - x);
    return CGAL::determinant(n[0], n[1], n[2]);
}

/// The same in double, with its gradient (central differences), for a distance estimate.
double quadricDistance(const std::array<Segment3, 3>& lines, const std::array<double, 3>& p,
                       int dropAxis) {
    auto q = [&](const std::array<double, 3>& x) {
        return CGAL::to_double(quadric(lines, Point3(x[0], x[1], x[2])));
    };
    const double h = 1e-6;
    double g2 = 0;
    for (int k = 0; k < 3; ++k) {
        if (k == dropAxis) continue;  // the floor's normal: the distance within the floor
        auto a = p, b = p;
        a[k] -= h;
        b[k] += h;
        const double g = (q(b) - q(a)) / (2 * h);
        g2 += g * g;
    }
    return std::abs(q(p)) / std::sqrt(g2);
}

std::array<Segment3, 3> generators(const ExactScene& s, const CurveGenerators& g) {
    auto seg = [&](int eid) {
        return Segment3(s.points[s.edges[eid].a], s.points[s.edges[eid].b]);
    };
    return {seg(g.lightEdge), seg(g.occluderEdge), seg(g.occluderEdge2)};
}

}  // namespace

/// eee-bars with its light levelled (y = 4). The shipped light is tilted (y = 4 + x / 4);
/// levelled, the bars, the light and the floor are all horizontal: the quadric of three
/// horizontal lines is a hyperbolic paraboloid whose director plane is horizontal, so the floor
/// cuts it in a line (the degenerate case). Tilted, the light's x edges give real conics (its z
/// edges, parallel to bar_z, still give lines).
Scene levelledEeeBars(Diagnostics& diag) {
    Scene scene = loadScene(scenePath("eee-bars"), diag);
    for (const Face& f : scene.faces) {
        if (f.group != "light") continue;
        for (int v : f.vertices) scene.positions[v][1] = 4;
    }
    return scene;
}

TEST_CASE("eee-bars: EEE polyline vertices lie exactly on the quadric of their three edges",
          "[mesher][exact]") {
    Diagnostics diag;
    const bool turned = GENERATE(false, true);  // true: the shipped, tilted light
    INFO((turned ? "shipped scene (light tilted)" : "light levelled"));
    const Scene scene = turned ? loadScene(scenePath("eee-bars"), diag) : levelledEeeBars(diag);
    CHECK(diag.warnings.empty());  // the tilted light is planar
    MeshOptions opt;
    const auto m = exact::meshExact(scene, opt, diag);
    const ExactScene& s = m->scene;
    const int floor = polygonNamed(*m, "floor");
    const int light = polygonNamed(*m, "light");
    REQUIRE(floor >= 0);
    REQUIRE(light >= 0);
    REQUIRE(m->stats.curvesEEE > 0);
    CHECK(m->stats.eeeKept > 0);
    CHECK(m->stats.eeeConsidered >= m->stats.eeeKept);

    const Polygon& fp = s.polygons[floor];
    const double tol = opt.eeeTolerance * fp.box.diagonal();
    auto barOf = [&](int eid) {
        for (int p : s.edges[eid].polygons) return scene.faces[s.polygons[p].face].group;
        return std::string();
    };

    // The curves as computed, before visibility clipping: every vertex but a piece's two ends
    // (which may be cut by the floor's boundary) is R(t) for some t, exactly on the conic.
    auto raw = [&](double tolerance, size_t& vertices, int& curved) {
        EventCounters counters;
        EventOptions eo;
        eo.eeeTolerance = tolerance;
        int curves = 0;
        vertices = 0;
        curved = 0;
        for (const auto& c : criticalCurves(s, floor, light, counters, eo)) {
            if (c.type != EdgeType::EEE) continue;
            ++curves;
            vertices += c.points.size();
            const auto lines = generators(s, c.gen);
            for (size_t i = 1; i + 1 < c.points.size(); ++i) {
                const Point3 x = fp.proj.lift(c.points[i]);
                CHECK(x.y() == 0);
                CHECK(quadric(lines, x) == 0);
            }
            for (size_t i = 1; i + 1 < c.points.size(); ++i)
                if (!CGAL::collinear(c.points.front(), c.points[i], c.points.back())) {
                    ++curved;
                    break;
                }
            // A point off the conic is not on the quadric: the check can fail.
            const Point3 off = fp.proj.lift(c.points[0]) + Vector3(FT(1) / 1024, 0, FT(1) / 1024);
            CHECK(quadric(lines, off) != 0);
        }
        CHECK(counters.eeeKept > 0);
        CHECK(counters.eeeConsidered >= counters.eeeKept);
        return curves;
    };
    size_t coarseVertices = 0, fineVertices = 0;
    int coarseCurved = 0, fineCurved = 0;
    CHECK(raw(opt.eeeTolerance, coarseVertices, coarseCurved) > 0);
    CHECK(raw(1e-5, fineVertices, fineCurved) > 0);
    if (turned) {
        CHECK(fineVertices > coarseVertices);  // real conics: more chords
        CHECK(fineCurved > 0);
    } else {
        CHECK(fineVertices == coarseVertices);  // lines: one chord at any tolerance
        CHECK(fineCurved == 0);
    }

    // In the mesh (clipped, split where other curves cross): every vertex and chord midpoint is
    // within the tolerance of its conic (first-order distance in the floor's plane, in double).
    int curves = 0;
    double worst = 0;
    for (const auto& c : m->meshes[floor]->curves()) {
        if (c.type != EdgeType::EEE) continue;
        ++curves;
        REQUIRE(c.gen.light == light);
        REQUIRE(c.gen.lightEdge >= 0);
        REQUIRE(c.gen.occluderEdge >= 0);
        REQUIRE(c.gen.occluderEdge2 >= 0);
        // One edge of the light, one of each bar (a bar's own edges are never stabbed together).
        CHECK(s.edges[c.gen.lightEdge].polygons == std::vector<int>{light});
        CHECK(barOf(c.gen.occluderEdge) != barOf(c.gen.occluderEdge2));
        const auto& ps = s.edges[c.gen.occluderEdge].polygons;
        CHECK(std::find(ps.begin(), ps.end(), c.gen.occluder) != ps.end());
        const auto lines = generators(s, c.gen);
        REQUIRE(c.points.size() >= 2);
        for (size_t i = 0; i < c.points.size(); ++i) {
            worst = std::max(worst, quadricDistance(lines, toDouble(fp.proj.lift(c.points[i])),
                                                    fp.proj.dropAxis));
            if (i + 1 == c.points.size()) continue;
            const Point3 mid = fp.proj.lift(CGAL::midpoint(c.points[i], c.points[i + 1]));
            worst = std::max(worst, quadricDistance(lines, toDouble(mid), fp.proj.dropAxis));
        }
    }
    CHECK(curves == m->stats.curvesEEE);  // all on the floor
    CHECK(curves > 0);
    CHECK(worst < tol);
}

TEST_CASE("eeePoint is on the line through the light edge point and both occluder edges",
          "[mesher][exact]") {
    // Light edge along x at y = 4, two skew edges below; the floor y = 0.
    const Point3 q1(-1, 4, -1), q2(1, 4, -1);
    const Point3 a1(-1.5, 2, 0.25), b1(1.5, 2, 0.25);    // along x
    const Point3 a2(-0.25, 3, -1.5), b2(-0.25, 3, 1.5);  // along z
    const Plane3 floor(Point3(0, 0, 0), Vector3(0, 1, 0));
    const FT t = FT(3) / 8;
    const auto r = eeePoint(q1, q2, a1, b1, a2, b2, floor, t);
    REQUIRE(r.has_value());
    const Point3 L = q1 + t * (q2 - q1);
    CHECK(floor.has_on(*r));
    // The line L-r meets both lines: coplanar with each.
    CHECK(CGAL::coplanar(L, *r, a1, b1));
    CHECK(CGAL::coplanar(L, *r, a2, b2));
    CHECK(quadric({Segment3(q1, q2), Segment3(a1, b1), Segment3(a2, b2)}, *r) == 0);
}

TEST_CASE("eeeChartPoint is eeePoint in the chart: same exact value and intervals",
          "[mesher][exact]") {
    // Random triples over receivers of each chart axis, with t a double, a third, and 0 and 1;
    // the exact values are compared as rationals and the intervals bound for bound.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-2, 2);
    auto point = [&] { return Point3(u(rng), u(rng) + 3, u(rng)); };
    const std::array<Plane3, 3> planes{Plane3(1, 0.25, 0.125, 0.5), Plane3(0.3, 1, -0.2, 0.7),
                                       Plane3(0.1, -0.3, 1, 0.9)};
    int compared = 0;
    for (int k = 0; k < 60; ++k) {
        const Point3 q1 = point(), q2 = point(), a1 = point(), b1 = point(), a2 = point(),
                     b2 = point();
        const PlaneProjection proj(planes[size_t(k % 3)]);
        REQUIRE(proj.dropAxis == k % 3);
        for (const FT& t : {FT(0), FT(1), FT(1) / 3, FT(u(rng) / 4 + 0.5)}) {
            const auto r = eeePoint(q1, q2, a1, b1, a2, b2, proj.plane, t);
            const auto p = eeeChartPoint(q1, q2, a1, b1, a2, b2, proj, t);
            REQUIRE(r.has_value() == p.has_value());
            if (!r) continue;
            const Point2 want = proj.project(*r);
            const auto& wa = want.approx();
            const auto& pa = p->approx();
            CHECK(wa.x().inf() == pa.x().inf());
            CHECK(wa.x().sup() == pa.x().sup());
            CHECK(wa.y().inf() == pa.y().inf());
            CHECK(wa.y().sup() == pa.y().sup());
            CHECK(CGAL::exact(want) == CGAL::exact(*p));
            ++compared;
        }
    }
    CHECK(compared > 200);
    // The light edge and both edges in the plane y = 2: the planes through L and each edge are
    // that plane, so the line is not unique; no point either way.
    const Point3 q1(-1, 2, -1), q2(1, 2, -1), a1(-1, 2, 1), b1(1, 2, 2), a2(0, 2, 3), b2(2, 2, 0);
    const PlaneProjection floor(Plane3(Point3(0, 0, 0), Vector3(0, 1, 0)));
    CHECK_FALSE(eeePoint(q1, q2, a1, b1, a2, b2, floor.plane, FT(1) / 2).has_value());
    CHECK_FALSE(eeeChartPoint(q1, q2, a1, b1, a2, b2, floor, FT(1) / 2).has_value());
}

TEST_CASE("overlapping-shadows: occluder-occluder EV curves bound the overlap of the penumbrae",
          "[mesher][exact]") {
    Diagnostics diag;
    const Scene scene = loadScene(scenePath("overlapping-shadows"), diag);
    const auto m = exact::meshExact(scene, MeshOptions{}, diag);
    const ExactScene& s = m->scene;
    const int floor = polygonNamed(*m, "floor");
    const int light = polygonNamed(*m, "light");
    REQUIRE(floor >= 0);
    const Polygon& fp = s.polygons[floor];
    const Polygon& lp = s.polygons[light];
    int count = 0;
    for (const auto& c : m->meshes[floor]->curves()) {
        if (c.type != EdgeType::EV || c.gen.lightVertex >= 0 || c.gen.occluderVertex < 0) continue;
        ++count;
        CHECK(c.gen.light == light);
        CHECK(c.gen.lightEdge == -1);
        const Point3& w = s.points[c.gen.occluderVertex];
        const Edge& e = s.edges[c.gen.occluderEdge];
        const Point3& a = s.points[e.a];
        const Point3& b = s.points[e.b];
        // The vertex and the edge belong to different plates.
        const int faceW =
            s.polygons[s.edges[s.vertexEdges[c.gen.occluderVertex][0]].polygons[0]].face;
        CHECK(scene.faces[faceW].group != scene.faces[s.polygons[c.gen.occluder].face].group);
        REQUIRE(c.points.size() >= 2);
        // By hand, at the midpoint X of each piece: X is in the plane (w, a, b); the line X-w
        // meets the segment ab and the light polygon, with w between X and the light.
        for (size_t i = 0; i + 1 < c.points.size(); ++i) {
            const Point3 x = fp.proj.lift(CGAL::midpoint(c.points[i], c.points[i + 1]));
            CHECK(CGAL::coplanar(x, w, a, b));
            const auto hitLight = CGAL::intersection(Line3(x, w), lp.plane);
            REQUIRE(bool(hitLight));
            const Point3* q = boost::get<Point3>(&*hitLight);
            REQUIRE(q);
            CHECK(CGAL::bounded_side_2(lp.outline.begin(), lp.outline.end(), lp.proj.project(*q),
                                       K()) != CGAL::ON_UNBOUNDED_SIDE);
            const auto hitEdge = CGAL::intersection(Segment3(x, *q), Segment3(a, b));
            CHECK(bool(hitEdge));
            CHECK(Segment3(x, *q).has_on(w));
        }
    }
    CHECK(count == m->stats.curvesEVOccluder);
    CHECK(count == 8);
}

TEST_CASE("EEE pruning: no triple is computed without two occluders in one shadow", "[mesher]") {
    Diagnostics diag;
    const auto cube =
        exact::meshExact(loadScene(scenePath("cube-on-floor"), diag), MeshOptions{}, diag);
    CHECK(cube->stats.eeeConsidered == 0);  // one convex occluder: pruned before exact work
    CHECK(cube->stats.curvesEEE == 0);
    CHECK(cube->stats.curvesEVOccluder == 0);
}

namespace {

/// Three thin bars at three heights, mutually skew (two of them tilted, so that the floor cuts
/// the quadrics of their edges in real conics), under a large tilted light above a floor. y is
/// up; faces are counter-clockwise seen from their front.
Scene threeBars() {
    Scene scene;
    scene.path = "three-bars.obj";
    scene.materials.push_back(Material{"default"});
    Material light{"light"};
    light.kd = {0, 0, 0};
    light.ke = {1, 1, 1};
    scene.materials.push_back(light);
    auto vertex = [&](const Vec3d& p) {
        for (size_t i = 0; i < scene.positions.size(); ++i)
            if (scene.positions[i] == p) return int(i);
        scene.positions.push_back(p);
        return int(scene.positions.size() - 1);
    };
    auto face = [&](const std::vector<Vec3d>& ps, int material, const std::string& name) {
        Face f;
        for (const Vec3d& p : ps) f.vertices.push_back(vertex(p));
        f.material = material;
        f.group = name;
        f.where = {"three-bars.obj", int(scene.faces.size()) + 1};
        scene.faces.push_back(f);
    };
    auto add = [](const Vec3d& a, const Vec3d& b, double s) {
        return Vec3d{a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
    };
    // The parallelepiped c + [-1, 1] u + [-1, 1] v + [-1, 1] w, (u x v) . w > 0.
    auto bar = [&](const Vec3d& c, const Vec3d& u, Vec3d v, Vec3d w, const std::string& name) {
        const double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                           u[2] * (v[0] * w[1] - v[1] * w[0]);
        if (det < 0) std::swap(v, w);
        // The face of normal direction a, spanned by b, c' with (b x c') . a > 0.
        auto quad = [&](const Vec3d& a, double sa, const Vec3d& b, const Vec3d& cc) {
            const Vec3d m = add(c, a, sa);
            face({add(add(m, b, -1), cc, -1), add(add(m, b, 1), cc, -1), add(add(m, b, 1), cc, 1),
                  add(add(m, b, -1), cc, 1)},
                 0, name);
        };
        quad(u, 1, v, w);
        quad(u, -1, w, v);
        quad(v, 1, w, u);
        quad(v, -1, u, w);
        quad(w, 1, u, v);
        quad(w, -1, v, u);
    };
    const double h = 1.0 / 16;
    bar({0, 1, 0}, {2.5, 0, 0}, {0, h, 0}, {0, 0, h}, "bar_low");
    bar({0, 1.75, 0.125}, {0, 0.25, 2.5}, {h, 0, 0}, {0, h, 0}, "bar_mid");
    bar({0.25, 2.5, -0.25}, {2, 0.5, 2}, {0, h, 0}, {h, 0, -h}, "bar_high");
    face({{-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4}}, 0, "floor");
    // The light, y = 4 + x / 8, facing down.
    face({{3, 4.375, -3}, {3, 4.375, 3}, {-3, 3.625, 3}, {-3, 3.625, -3}}, 1, "light");
    return scene;
}

}  // namespace

TEST_CASE("three bars: EEE curves of three occluder edges lie exactly on their quadric",
          "[mesher][exact]") {
    Diagnostics diag;
    const Scene scene = threeBars();
    MeshOptions opt;
    const auto m = exact::meshExact(scene, opt, diag);
    const ExactScene& s = m->scene;
    const int floor = polygonNamed(*m, "floor");
    const int light = polygonNamed(*m, "light");
    REQUIRE(floor >= 0);
    REQUIRE(light >= 0);
    CHECK(m->stats.eeeOccluderKept > 0);
    CHECK(m->stats.eeeOccluderConsidered >= m->stats.eeeOccluderKept);
    const Polygon& fp = s.polygons[floor];
    auto barOf = [&](int eid) {
        for (int p : s.edges[eid].polygons) return scene.faces[s.polygons[p].face].group;
        return std::string();
    };
    auto seg = [&](int eid) {
        return Segment3(s.points[s.edges[eid].a], s.points[s.edges[eid].b]);
    };
    auto check = [&](const CurveGenerators& g) {
        REQUIRE(g.light == light);
        CHECK(g.lightEdge == -1);
        REQUIRE(g.occluderEdge >= 0);
        REQUIRE(g.occluderEdge2 >= 0);
        REQUIRE(g.occluderEdge3 >= 0);
        // One edge of each bar, in order from the light (the bars are stacked).
        CHECK(barOf(g.occluderEdge) == "bar_high");
        CHECK(barOf(g.occluderEdge2) == "bar_mid");
        CHECK(barOf(g.occluderEdge3) == "bar_low");
        const auto& ps = s.edges[g.occluderEdge].polygons;
        CHECK(std::find(ps.begin(), ps.end(), g.occluder) != ps.end());
    };

    // As computed (before clipping): every vertex but a piece's ends is R(t), exactly on the
    // quadric of the three occluder edges; some pieces are real conics.
    EventCounters counters;
    EventOptions fine;
    fine.eeeTolerance = 1e-5;  // short pieces: a fine tolerance puts vertices inside them
    int raw = 0, curved = 0;
    size_t vertices = 0;
    for (const auto& c : criticalCurves(s, floor, light, counters, fine)) {
        if (c.type != EdgeType::EEE || c.gen.occluderEdge3 < 0) continue;
        ++raw;
        check(c.gen);
        const std::array<Segment3, 3> lines{seg(c.gen.occluderEdge), seg(c.gen.occluderEdge2),
                                            seg(c.gen.occluderEdge3)};
        REQUIRE(c.points.size() >= 2);
        vertices += c.points.size();
        for (size_t i = 1; i + 1 < c.points.size(); ++i) {
            const Point3 x = fp.proj.lift(c.points[i]);
            CHECK(x.y() == 0);
            CHECK(quadric(lines, x) == 0);
        }
        for (size_t i = 1; i + 1 < c.points.size(); ++i)
            if (!CGAL::collinear(c.points.front(), c.points[i], c.points.back())) {
                ++curved;
                break;
            }
        const Point3 off = fp.proj.lift(c.points[0]) + Vector3(FT(1) / 1024, 0, FT(1) / 1024);
        CHECK(quadric(lines, off) != 0);
    }
    INFO("raw three-occluder EEE pieces " << raw << ", vertices " << vertices);
    CHECK(raw > 0);
    CHECK(vertices > 2 * size_t(raw));  // vertices inside the pieces, checked on the quadric
    CHECK(curved > 0);
    CHECK(counters.eeeOccluderKept > 0);

    // In the mesh: the same generators, every vertex within the tolerance of the quadric.
    const double tol = opt.eeeTolerance * fp.box.diagonal();
    int meshed = 0;
    double worst = 0;
    for (const auto& c : m->meshes[floor]->curves()) {
        if (c.type != EdgeType::EEE || c.gen.lightEdge >= 0) continue;
        ++meshed;
        check(c.gen);
        const std::array<Segment3, 3> lines{seg(c.gen.occluderEdge), seg(c.gen.occluderEdge2),
                                            seg(c.gen.occluderEdge3)};
        for (const auto& p : c.points)
            worst = std::max(worst,
                             quadricDistance(lines, toDouble(fp.proj.lift(p)), fp.proj.dropAxis));
    }
    CHECK(meshed > 0);
    CHECK(meshed == m->stats.curvesEEEOccluder);
    CHECK(worst < tol);
}

TEST_CASE("EEE cull: lines through two segments reach the light plane where expected", "[mesher]") {
    // Light plane z = 0; e1 at height 1 along x, e2 at height 2 along y. A line through
    // A = (x, 0, 1) and B = (0, y, 2) meets z = 0 at 2A - B = (2x, -y, 0): the rectangle
    // [-2, 2] x [-1, 1].
    const std::array<double, 4> light{0, 0, 1, 0};
    const std::array<double, 3> a1{-1, 0, 1}, b1{1, 0, 1}, a2{0, -1, 2}, b2{0, 1, 2};
    auto square = [](double x0, double y0, double x1, double y1) {
        return std::vector<std::array<double, 3>>{
            {x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
    };
    CHECK(eeePairMayReachLight(light, a1, b1, a2, b2, square(-0.5, -0.5, 0.5, 0.5)));
    CHECK(eeePairMayReachLight(light, a1, b1, a2, b2, square(1.9, 0.9, 3, 3)));
    CHECK_FALSE(eeePairMayReachLight(light, a1, b1, a2, b2, square(5, 5, 6, 6)));
    CHECK_FALSE(eeePairMayReachLight(light, a1, b1, a2, b2, square(2.1, -5, 3, 5)));
    // A light edge: the segment x = 1.9 is reached, x = 2.1 is not.
    CHECK(eeePairMayReachLight(light, a1, b1, a2, b2, {{1.9, -5, 0}, {1.9, 5, 0}}));
    CHECK_FALSE(eeePairMayReachLight(light, a1, b1, a2, b2, {{2.1, -5, 0}, {2.1, 5, 0}}));
    // The segments given in the other order, and the plane with the opposite orientation.
    CHECK_FALSE(eeePairMayReachLight({0, 0, -1, 0}, a2, b2, a1, b1, square(2.1, -5, 3, 5)));
    CHECK(eeePairMayReachLight({0, 0, -1, 0}, a2, b2, a1, b1, square(1.9, 0.9, 3, 3)));
    // A segment crossing the height of the other: some lines are parallel to the plane, no
    // bound is claimed.
    CHECK(eeePairMayReachLight(light, a1, b1, {0, -1, 0.5}, {0, 1, 1.5}, square(50, 50, 60, 60)));
}

TEST_CASE("EEE cull: never drops a pair with a line to a small target around its hit point",
          "[mesher]") {
    // Random tilted plane and segments in front of it; a line through random points of both
    // segments meets the plane at X: a tiny triangle around X must never be culled.
    uint64_t state = 12345;
    auto rnd = [&] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) / double(1ull << 53);
    };
    int tested = 0;
    for (int it = 0; it < 2000; ++it) {
        const std::array<double, 3> n{rnd() - 0.5, rnd() - 0.5, 1.0};
        const std::array<double, 4> pl{n[0], n[1], n[2], rnd() - 0.5};
        auto h = [&](const std::array<double, 3>& p) {
            return pl[0] * p[0] + pl[1] * p[1] + pl[2] * p[2] + pl[3];
        };
        auto point = [&] {
            return std::array<double, 3>{4 * rnd() - 2, 4 * rnd() - 2, 1 + 3 * rnd()};
        };
        const auto a = point(), b = point(), c = point(), d = point();
        const double la = rnd(), lc = rnd();
        std::array<double, 3> A, C, X;
        for (int k = 0; k < 3; ++k) {
            A[size_t(k)] = a[size_t(k)] + la * (b[size_t(k)] - a[size_t(k)]);
            C[size_t(k)] = c[size_t(k)] + lc * (d[size_t(k)] - c[size_t(k)]);
        }
        const double hA = h(A), hC = h(C);
        if (!(std::abs(hA - hC) > 1e-3)) continue;
        for (int k = 0; k < 3; ++k)
            X[size_t(k)] = (hA * C[size_t(k)] - hC * A[size_t(k)]) / (hA - hC);
        if (std::abs(X[0]) > 1e3 || std::abs(X[1]) > 1e3) continue;
        // A small triangle of the plane around X (z from the plane equation).
        std::vector<std::array<double, 3>> tri;
        for (const auto& [dx, dy] : {std::make_pair(1e-3, 0.0), std::make_pair(-1e-3, 1e-3),
                                     std::make_pair(-1e-3, -1e-3)}) {
            const double x = X[0] + dx, y = X[1] + dy;
            tri.push_back({x, y, -(pl[0] * x + pl[1] * y + pl[3]) / pl[2]});
        }
        ++tested;
        INFO("iteration " << it);
        REQUIRE(eeePairMayReachLight(pl, a, b, c, d, tri));
    }
    CHECK(tested > 1000);
}

TEST_CASE("cubicSignChanges finds the sign changes of a cubic in (0 1) and nothing else",
          "[mesher]") {
    // (t - a)(t - b)(t - c) expanded, times a scale.
    auto cubic = [](double a, double b, double c, double k) {
        return std::array<double, 4>{-k * a * b * c, k * (a * b + b * c + a * c), -k * (a + b + c),
                                     k};
    };
    SECTION("three simple roots") {
        const auto r = cubicSignChanges(cubic(0.2, 0.5, 0.9, 3.0));
        REQUIRE(r.size() == 3);
        CHECK(r[0] == Approx(0.2).margin(1e-13));
        CHECK(r[1] == Approx(0.5).margin(1e-13));
        CHECK(r[2] == Approx(0.9).margin(1e-13));
    }
    SECTION("a double root is no sign change") {
        // Dyadic roots: the coefficients are exact, so 0.5 is a true double root (and a
        // turning point, found exactly).
        const auto r = cubicSignChanges(cubic(0.5, 0.5, 0.125, -2.0));
        REQUIRE(r.size() == 1);
        CHECK(r[0] == Approx(0.125).margin(1e-13));
    }
    SECTION("roots outside (0, 1) are left out") {
        CHECK(cubicSignChanges(cubic(-1.0, 2.0, 3.0, 1.0)).empty());
        const auto r = cubicSignChanges(cubic(-0.5, 0.75, 1.5, 1e-6));
        REQUIRE(r.size() == 1);
        CHECK(r[0] == Approx(0.75).margin(1e-13));
    }
    SECTION("lower degrees, and a leading coefficient near zero") {
        const auto lin = cubicSignChanges({-0.3, 1.0, 0.0, 0.0});
        REQUIRE(lin.size() == 1);
        CHECK(lin[0] == Approx(0.3).margin(1e-14));
        const auto quad = cubicSignChanges({0.08, -0.6, 1.0, 1e-40});  // (t - 0.2)(t - 0.4)
        REQUIRE(quad.size() == 2);
        CHECK(quad[0] == Approx(0.2).margin(1e-13));
        CHECK(quad[1] == Approx(0.4).margin(1e-13));
        CHECK(cubicSignChanges({0.0, 0.0, 0.0, 0.0}).empty());
        CHECK(cubicSignChanges({1.0, 0.0, 0.0, 0.0}).empty());
    }
}
