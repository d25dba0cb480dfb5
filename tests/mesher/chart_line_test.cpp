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

}  // namespace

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
