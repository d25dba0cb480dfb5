// Chart lines and the integer-determinant orientation (mesher/kernel.h): the points built from
// line coefficients are the points the older constructions gave, exactly, and the orientation's
// exact fallback gives CGAL's signs.
#include <catch2/catch.hpp>

#include <array>
#include <vector>

#include "core/rng.h"
#include "mesher/kernel.h"

using namespace dmesh;
using namespace dmesh::exact;

namespace {

FT orient(const Point2& a, const Point2& b, const Point2& x) {
    return (b.x() - a.x()) * (x.y() - a.y()) - (b.y() - a.y()) * (x.x() - a.x());
}

// The rational constructions that the integer ones replace: lazy numbers all the way.
struct RationalLine {
    FT a, b, c;
};
RationalLine rationalThrough(const Point2& p, const Point2& q) {
    return {p.y() - q.y(), q.x() - p.x(), p.x() * q.y() - q.x() * p.y()};
}
RationalLine rationalPlaneLine(const PlaneProjection& proj, const std::array<FT, 4>& P) {
    const Plane3& R = proj.plane;
    const std::array<FT, 4> r{R.a(), R.b(), R.c(), R.d()};
    const int k = proj.dropAxis;
    const int iu = k == 0 ? 1 : k == 1 ? 2 : 0;
    const int iv = k == 0 ? 2 : k == 1 ? 0 : 1;
    return {r[k] * P[iu] - P[k] * r[iu], r[k] * P[iv] - P[k] * r[iv], r[k] * P[3] - P[k] * r[3]};
}
Point2 rationalMeet(const RationalLine& l, const RationalLine& m) {
    const FT den = l.a * m.b - m.a * l.b;
    return Point2((l.b * m.c - m.b * l.c) / den, (l.c * m.a - m.c * l.a) / den);
}
Point3 rationalLift(const PlaneProjection& proj, const Point2& q) {
    const FT A = proj.plane.a(), B = proj.plane.b(), C = proj.plane.c(), D = proj.plane.d();
    switch (proj.dropAxis) {
        case 0: {
            FT y = q.x(), z = q.y();
            return Point3(-(B * y + C * z + D) / A, y, z);
        }
        case 1: {
            FT z = q.x(), x = q.y();
            return Point3(x, -(A * x + C * z + D) / B, z);
        }
        default: {
            FT x = q.x(), y = q.y();
            return Point3(x, y, -(A * x + B * y + D) / C);
        }
    }
}

// Evaluated on lines of their own: an exact evaluation narrows the intervals of the numbers
// it evaluates, and the tests compare intervals as built.
bool parallel(const RationalLine& l, const RationalLine& m) {
    return CGAL::sign(l.a * m.b - m.a * l.b) == CGAL::ZERO;
}

using Iv = CGAL::Interval_nt<false>;

bool contains(const Iv& i, const FT::ET& v) {
    return (!std::isfinite(i.inf()) || FT::ET(i.inf()) <= v) &&
           (!std::isfinite(i.sup()) || v <= FT::ET(i.sup()));
}
bool same(const Iv& a, const Iv& b) { return a.inf() == b.inf() && a.sup() == b.sup(); }

// The new point and the old one: equal intervals before any exact evaluation, equal exact
// values, and the interval holds the exact value.
void checkSame(const Point2& got, const Point2& old) {
    const auto ga = got.approx(), oa = old.approx();
    CHECK(same(ga.x(), oa.x()));
    CHECK(same(ga.y(), oa.y()));
    REQUIRE(got == old);
    const auto& e = CGAL::exact(got);
    CHECK(e.x() == CGAL::exact(old).x());
    CHECK(e.y() == CGAL::exact(old).y());
    CHECK(contains(ga.x(), e.x()));
    CHECK(contains(ga.y(), e.y()));
}
void checkSame(const Point3& got, const Point3& old) {
    const auto ga = got.approx(), oa = old.approx();
    for (int i = 0; i < 3; ++i) CHECK(same(ga[i], oa[i]));
    REQUIRE(got == old);
    const auto& e = CGAL::exact(got);
    for (int i = 0; i < 3; ++i) {
        CHECK(e[i] == CGAL::exact(old)[i]);
        CHECK(contains(ga[i], e[i]));
    }
}

// The line's exact coefficients are a positive multiple of the rational ones, and its
// intervals are those of the rational ones as built (and hold them).
void checkLine(const ChartLine& l, const RationalLine& r) {
    const std::array<Iv, 3> iv = coefficientIntervals(l);
    CHECK(same(iv[0], r.a.approx()));
    CHECK(same(iv[1], r.b.approx()));
    CHECK(same(iv[2], r.c.approx()));
    const std::array<FT, 3> c = coefficients(l);
    const std::array<FT, 3> o{r.a, r.b, r.c};
    int nonzero = 0;
    for (int i = 0; i < 3; ++i) {
        CHECK(contains(iv[i], CGAL::exact(o[i])));
        if (CGAL::sign(o[i]) != CGAL::ZERO) nonzero = i;
    }
    const FT s = c[nonzero] / o[nonzero];
    CHECK(CGAL::sign(s) == CGAL::POSITIVE);
    for (int i = 0; i < 3; ++i) CHECK(c[i] == s * o[i]);
}

// A random chart point: doubles, or rationals with unrelated denominators (thirds, sevenths),
// or with a shared one.
Point2 randomPoint(SplitMix64& rng, int kind) {
    const double x = rng.uniform() * 4 - 2, y = rng.uniform() * 4 - 2;
    switch (kind % 3) {
        case 0:
            return Point2(x, y);
        case 1:
            return Point2(FT(x) / 3, FT(y) / 7);
        default:
            return Point2(FT(int(x * 64)) / 11, FT(int(y * 64)) / 11);
    }
}

}  // namespace

TEST_CASE("integer meet and lineThrough equal the rational constructions exactly") {
    SplitMix64 rng = SplitMix64::stream(34, 0);
    int meets = 0;
    for (int k = 0; k < 300; ++k) {
        Point2 s[4];
        for (int i = 0; i < 4; ++i) s[i] = randomPoint(rng, k + i);
        // Degenerate inputs: axis-parallel lines (a zero coefficient), a line through the
        // origin (c = 0), points that are built by meet() themselves.
        if (k % 5 == 1) s[1] = Point2(s[0].x(), s[1].y());
        if (k % 5 == 2) s[3] = Point2(s[3].x(), s[2].y());
        if (k % 5 == 3) s[0] = Point2(0, 0);
        if (k % 7 == 4)
            s[2] = meet(lineThrough(s[0], s[3]), lineThrough(s[1], randomPoint(rng, k)));
        if (s[0] == s[1] || s[2] == s[3]) continue;
        const ChartLine l = lineThrough(s[0], s[1]), m = lineThrough(s[2], s[3]);
        const RationalLine rl = rationalThrough(s[0], s[1]), rm = rationalThrough(s[2], s[3]);
        if (parallel(rationalThrough(s[0], s[1]), rationalThrough(s[2], s[3]))) continue;
        // (Points first: an exact evaluation narrows the intervals of the rational coefficients.)
        const Point2 got = meet(l, m), old = rationalMeet(rl, rm);
        checkLine(l, rl);
        checkLine(m, rm);
        checkSame(got, old);
        ++meets;
    }
    CHECK(meets > 250);
    // Lines through lattice points that meet at a lattice point, and at the origin.
    checkSame(
        meet(lineThrough(Point2(-1, 0), Point2(1, 0)), lineThrough(Point2(0, -3), Point2(0, 5))),
        Point2(0, 0));
    checkSame(
        meet(lineThrough(Point2(0, 0), Point2(2, 2)), lineThrough(Point2(4, 0), Point2(0, 4))),
        Point2(2, 2));
}

TEST_CASE("integer planeLine meet and lift equal the rational constructions exactly") {
    SplitMix64 rng = SplitMix64::stream(35, 0);
    // Receiver planes whose largest normal component is x, y and z, positive and negative, one
    // through the origin.
    const std::array<Vector3, 6> normals{Vector3(5, 1, -2),  Vector3(1, -4, 2),
                                         Vector3(-1, 2, 7),  Vector3(-5, 0, 0),
                                         Vector3(0.5, 3, 0), Vector3(0, 0, -0.25)};
    const std::array<Point3, 6> origins{Point3(0.25, -1, 3), Point3(1.0 / 3, 2, -0.5),
                                        Point3(0, 0, 0),     Point3(0.1, 0.2, 0.3),
                                        Point3(-2, 0.7, 1),  Point3(0, 0, 1.5)};
    for (size_t j = 0; j < normals.size(); ++j) {
        const Plane3 rec(origins[j], normals[j]);
        const PlaneProjection proj(rec);
        for (int k = 0; k < 25; ++k) {
            const Point3 a(rng.uniform(), rng.uniform(), rng.uniform());
            const Point3 b(rng.uniform(), rng.uniform() - 1, rng.uniform());
            Vector3 n(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
            if (k % 6 == 0) n = Vector3(0, 1, 0);  // an axis-aligned plane
            const Vector3 n2(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
            const std::array<FT, 4> P = planeCoefficients(n, a), Q = planeCoefficients(n2, b);
            const ChartLine l = planeLine(proj, P), m = planeLine(proj, Q);
            const RationalLine rl = rationalPlaneLine(proj, P), rm = rationalPlaneLine(proj, Q);
            const RationalLine fresh = rationalPlaneLine(proj, P);
            if (CGAL::sign(fresh.a) == CGAL::ZERO && CGAL::sign(fresh.b) == CGAL::ZERO) continue;
            // A plane line met with a line through two chart points, and with another plane.
            // (Points first: an exact evaluation narrows the intervals of rational numbers.)
            const Point2 p = randomPoint(rng, k), q = randomPoint(rng, k + 1);
            const RationalLine rt = rationalThrough(p, q);
            std::vector<std::pair<Point2, Point2>> meets;
            if (!parallel(rationalPlaneLine(proj, P), rationalThrough(p, q)))
                meets.emplace_back(meet(l, lineThrough(p, q)), rationalMeet(rl, rt));
            if (!parallel(rationalPlaneLine(proj, P), rationalPlaneLine(proj, Q)))
                meets.emplace_back(meet(l, m), rationalMeet(rl, rm));
            checkLine(l, rl);
            // The plane given by a normal and a point, and by another chart's plane.
            checkLine(planeLine(proj, n, a), rationalPlaneLine(proj, planeCoefficients(n, a)));
            // A normal made by cross(), whose integer coordinates the line takes unnormalised.
            const Vector3 u = a - b, w = b - Point3(0.5, FT(1) / 3, 2);
            const Vector3 nc = cross(u, w), oldN = CGAL::cross_product(u, w);
            for (int i = 0; i < 3; ++i) CHECK(same(nc.approx()[i], oldN.approx()[i]));
            checkLine(planeLine(proj, nc, a), rationalPlaneLine(proj, planeCoefficients(oldN, a)));
            CHECK(nc == oldN);
            for (int i = 0; i < 3; ++i) CHECK(CGAL::exact(nc)[i] == CGAL::exact(oldN)[i]);
            CHECK(cross(u, u) == CGAL::NULL_VECTOR);
            const PlaneProjection other(Plane3(b, n2));
            checkLine(planeLine(proj, other),
                      rationalPlaneLine(proj, planeCoefficients(other.plane)));
            for (const auto& [got, old] : meets) {
                const Point3 y = proj.lift(got), oldY = rationalLift(proj, old);
                checkSame(got, old);
                checkSame(y, oldY);
                CHECK(rec.has_on(y));
            }
            // Lifts of chart points of every kind, the origin among them.
            for (const Point2& c : {p, q, Point2(0, 0), Point2(FT(1) / 3, 0)}) {
                const Point3 y = proj.lift(c), old = rationalLift(proj, c);
                checkSame(y, old);
                CHECK(rec.has_on(y));
                CHECK(proj.project(y) == c);
            }
        }
    }
}

TEST_CASE("meet of two chart lines is the crossing p + t (q - p) of their segments") {
    SplitMix64 rng = SplitMix64::stream(31, 0);
    int crossings = 0;
    while (crossings < 200) {
        Point2 s[4];
        for (auto& p : s) p = Point2(rng.uniform() - 0.5, rng.uniform() * 3);
        const FT op = orient(s[2], s[3], s[0]), oq = orient(s[2], s[3], s[1]);
        if (CGAL::sign(op) * CGAL::sign(oq) >= 0) continue;
        const Point2 old = s[0] + (op / (op - oq)) * (s[1] - s[0]);
        const Point2 x = meet(lineThrough(s[0], s[1]), lineThrough(s[2], s[3]));
        REQUIRE(x == old);
        ++crossings;
    }
    CHECK(crossings == 200);
}

TEST_CASE("planeLine is the chart trace of a plane on the chart's plane for every dropped axis") {
    SplitMix64 rng = SplitMix64::stream(32, 0);
    // Receiver planes whose largest normal component is x, y and z in turn.
    const std::array<Vector3, 3> normals{Vector3(5, 1, -2), Vector3(1, -4, 2), Vector3(-1, 2, 7)};
    for (int axis = 0; axis < 3; ++axis) {
        const Plane3 rec(Point3(0.25, -1, 3), normals[size_t(axis)]);
        const PlaneProjection proj(rec);
        REQUIRE(proj.dropAxis == axis);
        for (int k = 0; k < 20; ++k) {
            const Point3 a(rng.uniform(), rng.uniform(), rng.uniform());
            const Vector3 n(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
            const ChartLine l = planeLine(proj, planeCoefficients(n, a));
            const std::array<FT, 3> c = coefficients(l);
            auto inter = CGAL::intersection(Plane3(a, n), rec);
            const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
            REQUIRE(line);
            for (int i : {0, 1, -3}) {
                const Point2 p = proj.project(line->point(i));
                CHECK(c[0] * p.x() + c[1] * p.y() + c[2] == 0);
            }
            // And a point of the receiver's plane across the line is off it.
            const Vector3 nr = rec.orthogonal_vector();
            const Vector3 across = CGAL::cross_product(nr, CGAL::cross_product(n, nr));
            const Point2 off = proj.project(line->point(0) + across);
            CHECK(c[0] * off.x() + c[1] * off.y() + c[2] != 0);
        }
    }
}

TEST_CASE("exactOrientation gives CGAL's orientation on collinear and nearly collinear points") {
    SplitMix64 rng = SplitMix64::stream(33, 0);
    int counts[3] = {0, 0, 0};
    for (int k = 0; k < 300; ++k) {
        const Point2 p(rng.uniform(), rng.uniform()), q(rng.uniform(), rng.uniform());
        // A point of pq's line with a rational parameter (collinear: the intervals cannot
        // decide), and the same point moved by a tiny rational step to one side or the other.
        const FT t = FT(int(rng.uniform() * 1000) - 300) / 7;
        const Point2 on = p + t * (q - p);
        const FT eps = FT(k % 3 - 1) / FT(1e15);
        const Point2 r(on.x() + eps, on.y() - eps / 3);
        const CGAL::Orientation expected = CGAL::orientation(p, q, r);
        CHECK(exactOrientation(p, q, r) == expected);
        CHECK(orientation(p, q, r) == expected);
        CHECK(exactOrientation(r, p, q) == expected);
        ++counts[int(expected) + 1];
    }
    CHECK(counts[0] > 50);
    CHECK(counts[1] > 50);
    CHECK(counts[2] > 50);
}

TEST_CASE("sameLine tells equal chart lines from different planes apart from nearly equal ones") {
    SplitMix64 rng = SplitMix64::stream(34, 0);
    const Plane3 rec(Point3(0.25, -1, 3), Vector3(-1, 2, 7));
    const PlaneProjection proj(rec);
    int same = 0, moved = 0;
    for (int k = 0; k < 100; ++k) {
        // Two planes through one line of the receiver's plane (a box's bottom edge seen from
        // two light vertices): the same chart line, with coefficients that differ.
        const Point3 a = rec.projection(Point3(rng.uniform(), rng.uniform(), rng.uniform()));
        const Point3 b = rec.projection(Point3(rng.uniform(), rng.uniform(), rng.uniform()));
        const Point3 l1(rng.uniform(), rng.uniform(), 5 + rng.uniform());
        const Point3 l2(rng.uniform(), rng.uniform(), 5 + rng.uniform());
        const ChartLine m1 = planeLine(proj, CGAL::cross_product(b - a, l1 - a), a);
        const ChartLine m2 = planeLine(proj, CGAL::cross_product(b - a, l2 - a), a);
        const ChartLine through = lineThrough(proj.project(a), proj.project(b));
        CHECK(sameLine(m1, m2));
        CHECK(sameLine(m2, through));
        CHECK(sameLine(m1, m1));
        same += 3;
        // The same with one end moved off the line by a rational step of 1e-15: different.
        const Point2 pb = proj.project(b);
        const Point2 off(pb.x() + FT(1) / FT(1e15), pb.y());
        CHECK_FALSE(sameLine(through, lineThrough(proj.project(a), off)));
        CHECK_FALSE(sameLine(m1, lineThrough(proj.project(a), off)));
        moved += 2;
        // sameChartPoint: the crossing of m1 with a third line, and the same point built
        // from m2, are equal; the moved end is not b.
        const ChartLine third = lineThrough(Point2(rng.uniform(), -3), Point2(rng.uniform(), 4));
        CHECK(sameChartPoint(meet(m1, third), meet(m2, third)));
        CHECK_FALSE(sameChartPoint(off, pb));
    }
    CHECK(same == 300);
    CHECK(moved == 200);
}

TEST_CASE("onLine and sameMeet equal exact tests on concurrent and nearly concurrent lines") {
    SplitMix64 rng = SplitMix64::stream(35, 0);
    int on = 0, off = 0, meets = 0, apart = 0;
    for (int k = 0; k < 200; ++k) {
        const Point2 p = randomPoint(rng, k), q = randomPoint(rng, k + 1);
        const Point2 r = randomPoint(rng, k + 2), s = randomPoint(rng, k);
        if (parallel(rationalThrough(p, q), rationalThrough(r, s))) continue;
        const ChartLine l = lineThrough(p, q);
        const ChartLine a = lineThrough(r, s);
        const Point2 x = meet(l, a);
        // x as a plain rational point, a line through it, and one through a point 1e-15 beside
        // it.
        const Point2 xe(FT(CGAL::exact(x).x()), FT(CGAL::exact(x).y()));
        const Point2 beside(xe.x() + FT(1) / FT(1e15), xe.y());
        const Point2 t = randomPoint(rng, k + 1);
        for (const Point2& end : {xe, beside}) {
            if (CGAL::exact(t) == CGAL::exact(end) ||
                parallel(rationalThrough(p, q), rationalThrough(t, end)))
                continue;
            const ChartLine b = lineThrough(t, end);
            const bool equal = CGAL::exact(x) == CGAL::exact(meet(l, b));
            CHECK(sameMeet(l, a, b) == equal);
            CHECK(sameMeet(l, b, a) == equal);
            (equal ? meets : apart) += 1;
        }
        // onLine of the meet point against lines through it or beside it, against CGAL's exact
        // orientation of the point and the line's two points.
        for (const Point2& u : {t, xe, Point2(xe.x(), xe.y() + FT(1) / FT(3e15))}) {
            const Point2 v = CGAL::exact(u) == CGAL::exact(xe) ? randomPoint(rng, k + 2) : xe;
            if (CGAL::exact(u) == CGAL::exact(v)) continue;
            const bool expected = CGAL::orientation(u, v, xe) == CGAL::COLLINEAR;
            CHECK(onLine(lineThrough(u, v), x) == (expected ? 0 : 1));
            (expected ? on : off) += 1;
            const Point2 w = randomPoint(rng, k);
            if (CGAL::exact(u) == CGAL::exact(w)) continue;
            const bool expectedW = CGAL::orientation(u, w, xe) == CGAL::COLLINEAR;
            CHECK(onLine(lineThrough(u, w), x) == (expectedW ? 0 : 1));
            (expectedW ? on : off) += 1;
        }
        // A point not made by meet(), and a line through two equal points: no answer.
        CHECK(onLine(l, p) == -1);
        CHECK(onLine(lineThrough(r, r), x) == -1);
        CHECK(isLine(l));
        CHECK_FALSE(isLine(lineThrough(r, r)));
    }
    CHECK(meets > 100);
    CHECK(apart > 100);
    CHECK(on > 100);
    CHECK(off > 200);
}

TEST_CASE("compareCoordinate equals CGAL's coordinate comparisons and the same object is equal") {
    SplitMix64 rng = SplitMix64::stream(36, 0);
    int equal = 0;
    for (int k = 0; k < 300; ++k) {
        const Point2 p = randomPoint(rng, k);
        // One coordinate equal to p's, as a number of its own.
        const Point2 q = k % 2 ? Point2(FT(CGAL::exact(p).x()), randomPoint(rng, k).y())
                               : Point2(randomPoint(rng, k + 1).x(), FT(CGAL::exact(p).y()));
        const Point2 r = randomPoint(rng, k + 2);
        for (const Point2* b : {&p, &q, &r}) {
            for (int axis = 0; axis < 2; ++axis) {
                const CGAL::Comparison_result expected =
                    axis == 0 ? CGAL::compare(CGAL::exact(p).x(), CGAL::exact(b->x()))
                              : CGAL::compare(CGAL::exact(p).y(), CGAL::exact(b->y()));
                CHECK(compareCoordinate(p, *b, axis) == expected);
                CHECK(compareCoordinate(*b, p, axis) == CGAL::opposite(expected));
                if (expected == CGAL::EQUAL) ++equal;
            }
        }
        CHECK(CompareCoordinate2<0>()(p, p) == CGAL::EQUAL);
        CHECK(CompareCoordinate2<1>()(q, r) == compareCoordinate(q, r, 1));
    }
    CHECK(equal >= 900);
}

TEST_CASE("exactOrientation3 gives CGAL's orientation on coplanar and nearly coplanar points") {
    SplitMix64 rng = SplitMix64::stream(37, 0);
    int counts[3] = {0, 0, 0};
    auto rnd = [&](int kind) {
        const double x = rng.uniform() * 4 - 2, y = rng.uniform() * 4 - 2, z = rng.uniform();
        return kind % 2 ? Point3(x, y, z) : Point3(FT(x) / 3, FT(y) / 7, FT(z) / 11);
    };
    for (int k = 0; k < 300; ++k) {
        const Point3 p = rnd(k), q = rnd(k + 1), r = rnd(k);
        // A point of pqr's plane with rational weights (coplanar: intervals cannot decide),
        // moved by a tiny rational step off it or not.
        const FT u = FT(int(rng.uniform() * 1000) - 300) / 7, v = FT(int(rng.uniform() * 90)) / 13;
        const Point3 on = p + u * (q - p) + v * (r - p);
        const FT eps = FT(k % 3 - 1) / FT(1e15);
        const Point3 t(on.x() + eps, on.y() - eps / 3, on.z() + eps / 5);
        const CGAL::Orientation expected = CGAL::orientation(p, q, r, t);
        CHECK(exactOrientation3(p, q, r, t) == expected);
        CHECK(orientation3(p, q, r, t) == expected);
        CHECK(exactOrientation3(q, p, r, t) == -expected);
        ++counts[int(expected) + 1];
    }
    CHECK(counts[0] > 50);
    CHECK(counts[1] > 50);
    CHECK(counts[2] > 50);
}
