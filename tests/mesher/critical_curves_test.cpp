// EV/VE critical curves and D0 contact curves against closed-form geometry, exactly.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "common/test_support.h"
#include "io/scene_obj.h"
#include "mesher/critical_curves.h"
#include "mesher/event_context.h"
#include "mesher/mesher_internal.h"

using namespace dmesh;
using namespace dmesh::exact;

namespace {

/// A scene built in code: y is up; each quad is given counter-clockwise from its front.
struct SceneBuilder {
    Scene scene;
    SceneBuilder() {
        scene.path = "test.obj";
        scene.materials.push_back(Material{"default"});
        Material light{"light"};
        light.kd = {0, 0, 0};
        light.ke = {1, 1, 1};
        scene.materials.push_back(light);
    }
    int vertex(const Vec3d& p) {
        for (size_t i = 0; i < scene.positions.size(); ++i)
            if (scene.positions[i] == p) return int(i);
        scene.positions.push_back(p);
        return int(scene.positions.size() - 1);
    }
    /// A horizontal square [x0,x1] x [z0,z1] at height y, facing up (+y) or down.
    void square(double x0, double x1, double z0, double z1, double y, bool up, bool light,
                const std::string& name) {
        std::vector<int> v{vertex({x0, y, z0}), vertex({x0, y, z1}), vertex({x1, y, z1}),
                           vertex({x1, y, z0})};
        if (!up) std::reverse(v.begin(), v.end());
        Face f;
        f.vertices = v;
        f.material = light ? 1 : 0;
        f.group = name;
        f.where = {"test.obj", int(scene.faces.size()) + 1};
        scene.faces.push_back(f);
    }
};

/// Appends a face of the given material and group with new vertices at `points`.
void addFace(Scene& scene, int material, const std::string& group,
             std::initializer_list<Vec3d> points) {
    Face f;
    for (const Vec3d& p : points) {
        scene.positions.push_back(p);
        f.vertices.push_back(int(scene.positions.size()) - 1);
    }
    f.material = material;
    f.group = group;
    f.where = {"test.obj", int(scene.faces.size()) + 1};
    scene.faces.push_back(f);
}

using Seg = std::pair<Point3, Point3>;

Seg normalized(Point3 a, Point3 b) {
    if (CGAL::compare_xyz(b, a) == CGAL::SMALLER) std::swap(a, b);
    return {a, b};
}

struct SegLess {
    bool operator()(const Seg& s, const Seg& t) const {
        auto c = CGAL::compare_xyz(s.first, t.first);
        if (c != CGAL::EQUAL) return c == CGAL::SMALLER;
        return CGAL::compare_xyz(s.second, t.second) == CGAL::SMALLER;
    }
};

using dmesh::test::scenePath;

int polygonNamed(const ExactScene& s, const std::string& name) {
    for (size_t i = 0; i < s.polygons.size(); ++i)
        if (s.polygonName(int(i)) == name) return int(i);
    return -1;
}

/// The polygon all of whose vertices have coordinate `axis` equal to `value`.
int polygonOnPlane(const ExactScene& s, int axis, double value) {
    for (size_t i = 0; i < s.polygons.size(); ++i) {
        bool all = true;
        for (int v : s.polygons[i].vertices) all &= s.pointsD[v][axis] == value;
        if (all) return int(i);
    }
    return -1;
}

std::vector<Curve> facePlaneCurves(const std::vector<Curve>& curves) {
    std::vector<Curve> out;
    for (const auto& c : curves)
        if (isFacePlane(c)) out.push_back(c);
    return out;
}

}  // namespace

TEST_CASE("EV and VE curves of a parallel occluder equal the similar-triangle points exactly",
          "[mesher][exact]") {
    // Light at y = 3, occluder at y = 1.25 (between), floor at y = 0. A ray from light point q
    // through occluder point p meets the floor at q + t (p - q) with t = 3 / (3 - 1.25) = 12/7:
    // not a binary fraction, so only exact arithmetic reproduces it.
    SceneBuilder b;
    b.square(-10, 10, -10, 10, 0, true, false, "floor");
    b.square(-1, 1, -1, 1, 3, false, true, "light");
    b.square(-0.5, 0.75, -0.25, 0.5, 1.25, true, false, "occluder");
    Diagnostics diag;
    ExactScene s = buildExactScene(b.scene, diag);
    REQUIRE(s.polygons.size() == 3);
    const int floor = 0, light = 1, occluder = 2;

    EventCounters counters;
    auto curves = criticalCurves(s, floor, light, counters);
    CHECK(counters.occluders == 1);

    const FT t = FT(3) / (FT(3) - FT(1.25));
    auto trace = [&](const Point3& q, const Point3& p) { return q + t * (p - q); };
    const Polygon& lp = s.polygons[light];
    const Polygon& op = s.polygons[occluder];
    const Polygon& fp = s.polygons[floor];

    std::set<Seg, SegLess> expectedEV, expectedVE, gotEV, gotVE;
    for (int v : lp.vertices)  // every occluder edge is free, hence a silhouette
        for (size_t i = 0; i < op.vertices.size(); ++i) {
            const Point3& a = s.points[op.vertices[i]];
            const Point3& c = s.points[op.vertices[(i + 1) % op.vertices.size()]];
            expectedEV.insert(normalized(trace(s.points[v], a), trace(s.points[v], c)));
        }
    for (size_t i = 0; i < lp.vertices.size(); ++i)
        for (int w : op.vertices) {
            const Point3& q1 = s.points[lp.vertices[i]];
            const Point3& q2 = s.points[lp.vertices[(i + 1) % lp.vertices.size()]];
            expectedVE.insert(normalized(trace(q1, s.points[w]), trace(q2, s.points[w])));
        }
    for (const auto& c : curves) {
        REQUIRE(c.points.size() == 2);
        Seg seg = normalized(fp.proj.lift(c.points[0]), fp.proj.lift(c.points[1]));
        CHECK(c.gen.light == light);
        CHECK(c.gen.occluder == occluder);
        (c.type == EdgeType::EV ? gotEV : gotVE).insert(seg);
    }
    CHECK(expectedEV.size() == 16);
    CHECK(expectedVE.size() == 16);
    CHECK(gotEV == expectedEV);  // exact rational equality of every end point
    CHECK(gotVE == expectedVE);

    // One concrete point, written out: light corner (1,3,1) through occluder corner
    // (0.75,1.25,0.5) lands at x = 1 + 12/7 (0.75 - 1) = 4/7, z = 1 + 12/7 (0.5 - 1) = 1/7.
    const Point3 corner(FT(4) / 7, 0, FT(1) / 7);
    bool found = false;
    for (const auto& sg : gotEV) found |= sg.first == corner || sg.second == corner;
    CHECK(found);
}

TEST_CASE("shaft culling drops only occluders no light-to-receiver segment meets",
          "[mesher][exact]") {
    // Floor y = 0 over [-10, 10]^2, light [-1, 1]^2 at y = 3. At y = 2.5 the hull of the two
    // spans x, z in [-2.5, 2.5]. Three squares lie in the box of light and floor and in front of
    // both: one inside the hull, one straddling its side (x from 2 to 4), and one wholly outside
    // it (x, z from 8 to 9). Only the last is culled, and the floor's curves are those of the
    // scene without it: 16 EV and 16 VE of the inside square, 6 and 6 of the straddling one.
    auto build = [](bool withOutside) {
        SceneBuilder b;
        b.square(-10, 10, -10, 10, 0, true, false, "floor");
        b.square(-1, 1, -1, 1, 3, false, true, "light");
        b.square(-0.5, 0.75, -0.25, 0.5, 1.25, true, false, "inside");
        b.square(2, 4, -0.5, 0.5, 2.5, true, false, "straddle");
        if (withOutside) b.square(8, 9, 8, 9, 2.5, true, false, "outside");
        return b.scene;
    };
    const Scene withScene = build(true), withoutScene = build(false);
    Diagnostics diag;
    const ExactScene with = buildExactScene(withScene, diag);
    const ExactScene without = buildExactScene(withoutScene, diag);
    REQUIRE(with.polygons.size() == 5);
    EventCounters cw, co;
    const auto curves = criticalCurves(with, 0, 1, cw);
    const auto reference = criticalCurves(without, 0, 1, co);
    CHECK(cw.occluders == 2);  // the box alone keeps 3
    CHECK(co.occluders == 2);
    int ev[2] = {0, 0}, ve[2] = {0, 0};
    for (const auto& c : curves) {
        REQUIRE((c.gen.occluder == 2 || c.gen.occluder == 3));
        const int k = c.gen.occluder - 2;
        if (c.type == EdgeType::EV) ++ev[k];
        if (c.type == EdgeType::VE) ++ve[k];
    }
    CHECK(ev[0] == 16);
    CHECK(ve[0] == 16);
    CHECK(ev[1] == 6);
    CHECK(ve[1] == 6);
    CHECK(curves.size() == 44);
    REQUIRE(curves.size() == reference.size());
    for (size_t i = 0; i < curves.size(); ++i) {
        CHECK(curves[i].type == reference[i].type);
        CHECK(curves[i].points == reference[i].points);  // exact, in the same order
    }
}

TEST_CASE("no events from occluders behind the light or below the receiver", "[mesher][exact]") {
    SceneBuilder b;
    b.square(-10, 10, -10, 10, 0, true, false, "floor");
    b.square(-1, 1, -1, 1, 3, false, true, "light");
    b.square(-0.5, 0.5, -0.5, 0.5, 4, true, false, "above-light");
    b.square(-0.5, 0.5, -0.5, 0.5, -1, true, false, "below-floor");
    Diagnostics diag;
    ExactScene s = buildExactScene(b.scene, diag);
    EventCounters counters;
    CHECK(criticalCurves(s, 0, 1, counters).empty());
    CHECK(counters.occluders == 0);
}

TEST_CASE("a square lying on the floor gives its outline as D0 curves and covers the floor",
          "[mesher][exact]") {
    SceneBuilder b;
    b.square(-10, 10, -10, 10, 0, true, false, "floor");
    b.square(-1, 1, -1, 1, 3, false, true, "light");
    b.square(-0.5, 0.5, -0.25, 0.25, 0, false, false, "mat");  // facing down, on the floor
    Diagnostics diag;
    ExactScene s = buildExactScene(b.scene, diag);
    Contacts c = contactCurves(s, 0);
    CHECK(c.curves.size() == 4);
    CHECK(c.coveredBy == std::vector<int>{2});
    FT length = 0;
    for (const auto& cv : c.curves) {
        CHECK(cv.type == EdgeType::D0);
        length += CGAL::squared_distance(cv.points[0], cv.points[1]);
    }
    CHECK(length == FT(1) + FT(1) + FT(0.25) + FT(0.25));  // squared side lengths
}

TEST_CASE("D0 pieces of touching mats on both chart axes are united once per part",
          "[mesher][exact]") {
    // Three mats facing down on the floor (no two share a vertex): A and B touch along the
    // line z = 0.25 (A's edge x in [-0.5, 0.5], B's x in [0, 1]), A and C along x = 0.5 (A's
    // z in [-0.25, 0.25], C's z in [-0.5, 0]). On each shared line the two overlapping pieces
    // become three parts; every other edge of the mats is one piece.
    SceneBuilder b;
    b.square(-10, 10, -10, 10, 0, true, false, "floor");
    b.square(-1, 1, -1, 1, 3, false, true, "light");
    b.square(-0.5, 0.5, -0.25, 0.25, 0, false, false, "A");
    b.square(0, 1, 0.25, 0.75, 0, false, false, "B");
    b.square(0.5, 0.75, -0.5, 0, 0, false, false, "C");
    Diagnostics diag;
    ExactScene s = buildExactScene(b.scene, diag);
    Contacts c = contactCurves(s, 0);
    CHECK(c.curves.size() == 14);
    FT length = 0;
    int onAB = 0, onAC = 0;
    for (const auto& cv : c.curves) {
        CHECK(cv.type == EdgeType::D0);
        REQUIRE(cv.points.size() == 2);
        length += CGAL::squared_distance(cv.points[0], cv.points[1]);
        const Point3 a = s.polygons[0].proj.lift(cv.points[0]);
        const Point3 e = s.polygons[0].proj.lift(cv.points[1]);
        onAB += a.z() == FT(0.25) && e.z() == FT(0.25);
        onAC += a.x() == FT(0.5) && e.x() == FT(0.5);
    }
    CHECK(onAB == 3);
    CHECK(onAC == 3);
    // Squared lengths: z = 0.25: 3 x 0.25; x = 0.5: 3 x 0.0625; A: 1 + 0.25; B: 1 + 2 x 0.25;
    // C: 2 x 0.0625 + 0.25.
    CHECK(length == FT(4.0625));
}

TEST_CASE("clipping a line to a non-convex polygon gives every inside interval",
          "[mesher][exact]") {
    // A U shape: the line y = 2 crosses both arms.
    std::vector<Point2> u{{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
    auto iv = clipLineToPolygon(u, Point2(-1, 2), Vector2(1, 0));
    REQUIRE(iv.size() == 2);
    CHECK(iv[0] == std::make_pair(FT(1), FT(2)));
    CHECK(iv[1] == std::make_pair(FT(3), FT(4)));
    // Along the bottom edge (on the boundary): the closed polygon contains it.
    auto edge = clipLineToPolygon(u, Point2(0, 0), Vector2(1, 0));
    REQUIRE(edge.size() == 1);
    CHECK(edge[0] == std::make_pair(FT(0), FT(3)));
}

TEST_CASE("cube on floor: the plane of the cube's +z face gives the face-plane curve exactly",
          "[mesher][exact]") {
    // The light is [1,2] x [0,1] at y = 3: of the cube's faces ([-0.5,0.5]^2 x [0,1]) only the
    // +z face's plane z = 0.5 cuts it, in the chord x in [1,2]. In that plane a floor point
    // (x, 0) with x < -0.5 sees the face between the horizontal and the face's corner
    // (-0.5, 1), i.e. the light's line y = 3 from x + 3 (-0.5 - x) = -1.5 - 2x on: it overlaps
    // the chord while -1.5 - 2x < 2, x > -1.75. Beyond the face (x > 0.5) the face hides only
    // x <= 1.5 - 2x < 1 of that line: nothing. Under the cube the point is on the face (D0).
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    ExactScene s = buildExactScene(scene, diag);
    const int floor = polygonNamed(s, "floor"), light = polygonNamed(s, "light");
    REQUIRE(floor >= 0);
    REQUIRE(light >= 0);
    const int face = polygonOnPlane(s, 2, 0.5);
    REQUIRE(face >= 0);

    EventCounters counters;
    auto curves = criticalCurves(s, floor, light, counters);
    auto fp = facePlaneCurves(curves);
    REQUIRE(fp.size() == 1);
    const Curve& c = fp[0];
    CHECK(c.type == EdgeType::EV);
    CHECK(c.gen.light == light);
    CHECK(c.gen.occluder == face);
    CHECK(c.gen.occluderEdge == s.polygons[face].edges[0]);
    CHECK(c.gen.lightVertex == -1);
    CHECK(c.gen.lightEdge == -1);
    CHECK(c.gen.occluderVertex == -1);
    REQUIRE(c.points.size() == 2);
    const Polygon& fl = s.polygons[floor];
    const Seg got = normalized(fl.proj.lift(c.points[0]), fl.proj.lift(c.points[1]));
    CHECK(got.first == Point3(FT(-1.75), 0, FT(0.5)));
    CHECK(got.second == Point3(FT(-0.5), 0, FT(0.5)));

    // Nothing hides it: visibility clipping keeps it whole.
    double removed = 0, total = 0;
    auto kept = facePlaneCurves(clipHiddenCurves(s, floor, curves, removed, total));
    REQUIRE(kept.size() == 1);
    CHECK(normalized(fl.proj.lift(kept[0].points.front()), fl.proj.lift(kept[0].points.back())) ==
          got);

    // The cube's own faces are on the face's plane only along their boundary: no curve there.
    for (size_t r = 0; r < s.polygons.size(); ++r) {
        if (int(r) == floor || int(r) == light) continue;
        EventCounters cr;
        CHECK(facePlaneCurves(criticalCurves(s, int(r), light, cr)).empty());
    }

    // The whole mesher counts it.
    auto m = meshExact(scene, MeshOptions{}, diag);
    CHECK(m->stats.curvesFacePlane == 1);
}

TEST_CASE("a face-plane curve behind a plate hiding the light is clipped", "[mesher][exact]") {
    // cube-on-floor with a plate at y = 2 over the whole light: the critical lines from the
    // floor through the +z face to the light cross it.
    Diagnostics diag;
    Scene scene = loadScene(scenePath("cube-on-floor"), diag);
    Face plate;
    for (const Vec3d& p : {Vec3d{-3, 2, -3}, Vec3d{-3, 2, 3}, Vec3d{3, 2, 3}, Vec3d{3, 2, -3}}) {
        scene.positions.push_back(p);
        plate.vertices.push_back(int(scene.positions.size()) - 1);
    }
    plate.group = "plate";
    plate.where = {"test.obj", 1};
    scene.faces.push_back(plate);
    ExactScene s = buildExactScene(scene, diag);
    const int floor = polygonNamed(s, "floor"), light = polygonNamed(s, "light");
    EventCounters counters;
    auto curves = criticalCurves(s, floor, light, counters);
    REQUIRE(facePlaneCurves(curves).size() == 1);
    double removed = 0, total = 0;
    CHECK(facePlaneCurves(clipHiddenCurves(s, floor, curves, removed, total)).empty());
    CHECK(removed > 0);
}

TEST_CASE("curves through one point cut each other there exactly once", "[mesher][exact]") {
    // Nothing between the floor and the light, so visibility clipping keeps every piece and
    // only cuts the curves where they meet. Every curve passes through x = (1/3, 1/7) (not a
    // double: the cut parameters are ratios whose intervals overlap, decided exactly): curve 0
    // and six others through it, two more ending there (x built another way). Curve 0 must be
    // cut at x once, each crossing curve once, and the curves that end there not at all.
    SceneBuilder b;
    b.square(-10, 10, -10, 10, 0, true, false, "floor");
    b.square(-1, 1, -1, 1, 3, false, true, "light");
    Diagnostics diag;
    ExactScene s = buildExactScene(b.scene, diag);
    REQUIRE(s.polygons.size() == 2);
    const int floor = 0, light = 1;
    CurveGenerators gen;
    gen.light = light;
    gen.lightVertex = s.polygons[light].vertices[0];
    gen.occluderEdge = s.polygons[floor].edges[0];
    const Point2 x(FT(1) / 3, FT(1) / 7);
    auto curve = [&](const Point2& a, const Point2& c) {
        Curve cv;
        cv.type = EdgeType::EV;
        cv.gen = gen;
        cv.points = {a, c};
        return cv;
    };
    std::vector<Curve> curves;
    curves.push_back(curve(x + Vector2(-2, -0.75), x + Vector2(3, 1.125)));
    const double dirs[6][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -2}, {-3, 1}, {0.25, 3}};
    for (const auto& d : dirs) {
        const Vector2 v(d[0], d[1]);
        curves.push_back(curve(x - FT(0.5) * v, x + FT(1.5) * v));
    }
    const Point2 x2(FT(2) / 6, FT(3) / 21);
    curves.push_back(curve(x2, x2 + Vector2(2, -5)));
    curves.push_back(
        curve(Point2(FT(1) / 3 - 4, FT(1) / 7 + 1) + Vector2(4, -1), x2 + Vector2(1, 7)));
    double removed = 0, total = 0;
    const auto out = clipHiddenCurves(s, floor, curves, removed, total);
    REQUIRE(out.size() == curves.size());
    CHECK(removed == 0);
    for (size_t k = 0; k < out.size(); ++k) {
        INFO("curve " << k);
        CHECK(out[k].points.front() == curves[k].points.front());
        CHECK(out[k].points.back() == curves[k].points.back());
        if (k <= 6) {
            REQUIRE(out[k].points.size() == 3);
            CHECK(out[k].points[1] == x);
        } else {
            CHECK(out[k].points.size() == 2);
        }
    }
}

TEST_CASE("a plate under the whole light hides the curves of eee-bars whole without cut points",
          "[mesher][exact]") {
    // eee-bars with a plate at y = 3, between the bars (y <= 2.65) and the tilted light
    // (y = 4 + x / 4 >= 3.75), wider than the light's view of the floor and below the light's
    // plane everywhere (x >= -3.5): every critical line from the floor to the light crosses it.
    // Each EV, VE and EEE curve is then found hidden whole by the plate (blocked at one point, and
    // no line of the curve passes over the plate's edges), and dropped without its cut points;
    // face-plane curves take their own test and are dropped too. Without the plate, the bars hide
    // parts of each other's curves.
    Diagnostics diag;
    Scene scene = loadScene(scenePath("eee-bars"), diag);
    const bool withPlate = GENERATE(false, true);
    INFO((withPlate ? "with the plate" : "without the plate"));
    if (withPlate) {
        Face plate;
        for (const Vec3d& p :
             {Vec3d{-3.5, 3, -3.5}, Vec3d{3.5, 3, -3.5}, Vec3d{3.5, 3, 3.5}, Vec3d{-3.5, 3, 3.5}}) {
            scene.positions.push_back(p);
            plate.vertices.push_back(int(scene.positions.size()) - 1);
        }
        plate.material = scene.faces[0].material;
        plate.group = "plate";
        plate.where = {"test.obj", 1};
        scene.faces.push_back(plate);
    }
    ExactScene s = buildExactScene(scene, diag);
    const int floor = polygonNamed(s, "floor"), light = polygonNamed(s, "light");
    REQUIRE(floor >= 0);
    REQUIRE(light >= 0);
    EventCounters counters;
    // With the plate, the bars' edges and vertices are hidden from the whole light by it: the
    // events leave them out at once, and only face-plane curves are made.
    if (withPlate) {
        const auto culled = criticalCurves(s, floor, light, counters);
        for (const auto& c : culled) CHECK(isFacePlane(c));
        CHECK(!culled.empty());
    }
    // Without that culling, the clipping is to drop them.
    EventOptions keepShadowed;
    keepShadowed.cullShadowed = false;
    const auto curves = criticalCurves(s, floor, light, counters, keepShadowed);
    int ev = 0, ve = 0, eee = 0, fp = 0;
    for (const auto& c : curves) {
        if (isFacePlane(c))
            ++fp;
        else if (c.type == EdgeType::EV)
            ++ev;
        else if (c.type == EdgeType::VE)
            ++ve;
        else if (c.type == EdgeType::EEE)
            ++eee;
    }
    INFO("curves: ev " << ev << ", ve " << ve << ", eee " << eee << ", face plane " << fp);
    REQUIRE(ev > 0);
    REQUIRE(ve > 0);
    REQUIRE(eee > 0);
    double removed = 0, total = 0;
    long whole = 0;
    const auto out = clipHiddenCurves(s, floor, curves, removed, total, &whole);
    if (withPlate) {
        CHECK(out.empty());
        CHECK(removed == Approx(total).epsilon(1e-12));
        // Some VE lines enter a bar's corner at their occluder vertex, which hides them first
        // (entersCorner): all others are hidden whole by the plate.
        CHECK(whole >= ev + eee);
        CHECK(whole <= ev + ve + eee);
        std::vector<Curve> evEee;
        for (const auto& c : curves)
            if (!isFacePlane(c) && (c.type == EdgeType::EV || c.type == EdgeType::EEE))
                evEee.push_back(c);
        long wholeEvEee = 0;
        double r2 = 0, t2 = 0;
        CHECK(clipHiddenCurves(s, floor, evEee, r2, t2, &wholeEvEee).empty());
        CHECK(wholeEvEee == ev + eee);
    } else {
        int kept = 0;
        for (const auto& c : out) kept += c.type != EdgeType::D0;
        CHECK(kept > 0);
        CHECK(whole < ev + ve + eee);
        CHECK(removed < total);
    }
}

TEST_CASE("eee curves of two coplanar occluder edges are clipped like the others",
          "[mesher][exact]") {
    // Two triangles with edges e1, e2 in the plane z = 0 (not parallel, one above the other)
    // under eee-bars' light, whose edges along z cross that plane: the critical lines of the
    // light edge with e1 and e2 lie in z = 0 and pass through the light edge's crossing point
    // (a fan, not a quadric). A plate just under the light blocks every one of them, so the
    // clipping must drop those curves too: the line through a receiver point and the two
    // edges' lines is not unique there, and the clipping takes it through the fan's apex.
    Diagnostics diag;
    Scene scene = loadScene(scenePath("eee-bars"), diag);
    std::vector<Face> kept;
    for (const Face& f : scene.faces)
        if (f.group == "floor" || f.group == "light") kept.push_back(f);
    const int material = kept[0].material;
    scene.faces = kept;
    auto add = [&](const std::string& group, std::initializer_list<Vec3d> points) {
        addFace(scene, material, group, points);
    };
    add("upper", {Vec3d{-0.5, 3.0, 0}, Vec3d{0.5, 3.1, 0}, Vec3d{0, 3.05, 0.5}});
    add("lower", {Vec3d{-1.0, 2.0, 0}, Vec3d{1.0, 1.9, 0}, Vec3d{0, 1.95, -0.5}});
    add("plate", {Vec3d{-3.5, 3.5, -3.5}, Vec3d{-3.5, 3.5, 3.5}, Vec3d{3.5, 3.5, 3.5},
                  Vec3d{3.5, 3.5, -3.5}});
    ExactScene s = buildExactScene(scene, diag);
    const int floor = polygonNamed(s, "floor"), light = polygonNamed(s, "light");
    REQUIRE(floor >= 0);
    REQUIRE(light >= 0);
    EventCounters counters;
    EventOptions keepShadowed;
    keepShadowed.cullShadowed = false;
    const auto curves = criticalCurves(s, floor, light, counters, keepShadowed);
    int coplanar = 0;
    for (const auto& c : curves) {
        if (c.type != EdgeType::EEE || c.gen.occluderEdge2 < 0) continue;
        const Edge& e1 = s.edges[size_t(c.gen.occluderEdge)];
        const Edge& e2 = s.edges[size_t(c.gen.occluderEdge2)];
        coplanar += CGAL::coplanar(s.points[e1.a], s.points[e1.b], s.points[e2.a], s.points[e2.b]);
    }
    INFO("curves " << curves.size() << ", eee of coplanar edges " << coplanar);
    REQUIRE(coplanar > 0);
    double removed = 0, total = 0;
    const auto out = clipHiddenCurves(s, floor, curves, removed, total);
    int eeeLeft = 0;
    for (const auto& c : out) eeeLeft += c.type == EdgeType::EEE;
    CHECK(eeeLeft == 0);
    // With the culling, the plate hides the triangles' edges from the whole light: no curve
    // of theirs is made at all.
    const auto culled = criticalCurves(s, floor, light, counters);
    for (const auto& c : culled) CHECK(c.gen.occluder == polygonNamed(s, "plate"));
}

TEST_CASE(
    "an edge is hidden from the whole light only by a polygon that covers the light's view "
    "of it strictly",
    "[mesher][exact]") {
    // A square light at y = 4 over [-1, 1]^2 facing down and a small triangle at the origin:
    // the segments from the light's corners to the vertex (0, 0, 0) cross y = 2 at
    // (+-0.5, 2, +-0.5). A plate at y = 2 over [-h, h]^2 hides that vertex from the whole light
    // when h > 0.5; at h = 0.5 those segments meet its corners, which is not its interior.
    const double h = GENERATE(0.4, 0.5, 0.6);
    INFO("plate half-width " << h);
    SceneBuilder b;
    Scene& scene = b.scene;
    addFace(scene, 1, "light",
            {Vec3d{-1, 4, -1}, Vec3d{1, 4, -1}, Vec3d{1, 4, 1}, Vec3d{-1, 4, 1}});
    addFace(scene, 0, "plate",
            {Vec3d{-h, 2, -h}, Vec3d{-h, 2, h}, Vec3d{h, 2, h}, Vec3d{h, 2, -h}});
    addFace(scene, 0, "tip", {Vec3d{0, 0, 0}, Vec3d{0.05, -0.5, 0}, Vec3d{0, -0.5, 0.05}});
    Diagnostics diag;
    ExactScene s = buildExactScene(scene, diag);
    const int light = polygonNamed(s, "light"), tip = polygonNamed(s, "tip");
    REQUIRE(light >= 0);
    REQUIRE(tip >= 0);
    int w = -1, u = -1;
    for (int v : s.polygons[size_t(tip)].vertices) {
        if (s.points[size_t(v)] == Point3(0, 0, 0)) w = v;
        if (s.points[size_t(v)] == Point3(0.05, -0.5, 0)) u = v;
    }
    REQUIRE(w >= 0);
    REQUIRE(u >= 0);
    const EventContext cx(s);
    CHECK(cx.shadowedFromLight(light, w, w) == (h > 0.5));
    // The edge to (0.05, -0.5, 0): the crossings from its far end reach |x| = 5.2 / 9 < 0.6.
    CHECK(cx.shadowedFromLight(light, w, u) == (h > 0.5));
    CHECK(cx.shadowedFromLight(light, u, w) == (h > 0.5));
}
