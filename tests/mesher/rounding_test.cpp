// The mesher's doubles of exact values do not depend on what was evaluated exactly before:
// refinement measures and Steiner points made from constructed points are the same whether or
// not (and in whichever order) the exact values of those points were computed for predicates.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "core/rng.h"
#include "mesher/receiver_mesh.h"

using namespace dmesh;
using namespace dmesh::exact;

namespace {

/// Crossing points of random segments, built as the clipping builds them: p + t (q - p) with t a
/// ratio of two orientations (lazy numbers whose intervals are a few ulps wide). Each call builds
/// new lazy objects with the same exact values.
std::vector<Point2> crossings(int n) {
    SplitMix64 rng = SplitMix64::stream(12, 0);
    auto orient = [](const Point2& a, const Point2& b, const Point2& x) {
        return (b.x() - a.x()) * (x.y() - a.y()) - (b.y() - a.y()) * (x.x() - a.x());
    };
    std::vector<Point2> out;
    while (int(out.size()) < n) {
        Point2 s[4];
        for (auto& p : s) p = Point2(rng.uniform(), rng.uniform());
        const FT op = orient(s[2], s[3], s[0]), oq = orient(s[2], s[3], s[1]);
        if (CGAL::sign(op) * CGAL::sign(oq) >= 0) continue;  // no proper crossing: draw again
        out.push_back(s[0] + (op / (op - oq)) * (s[1] - s[0]));
    }
    return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The old rounding: the midpoint of the lazy number's current interval.
Point2 intervalCircumcentre(const Point2& pa, const Point2& pb, const Point2& pc) {
    const double ax = CGAL::to_double(pa.x()), ay = CGAL::to_double(pa.y());
    const double bx = CGAL::to_double(pb.x()) - ax, by = CGAL::to_double(pb.y()) - ay;
    const double cx = CGAL::to_double(pc.x()) - ax, cy = CGAL::to_double(pc.y()) - ay;
    const double d = 2 * (bx * cy - by * cx);
    const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
    return Point2(ax + (cy * b2 - by * c2) / d, ay + (bx * c2 - cx * b2) / d);
}

}  // namespace

TEST_CASE("rounded circumcentres do not depend on which exact values were computed before",
          "[mesher][exact][rounding]") {
    const int n = 300;  // 100 triangles
    // The old rounding of points, taken before and after computing their exact values: the
    // intervals narrow, so it changes for some triangles (the case this test is about).
    const std::vector<Point2> old = crossings(n);
    std::vector<Point2> oldBefore;
    for (int i = 0; i + 2 < n; i += 3)
        oldBefore.push_back(intervalCircumcentre(old[i], old[i + 1], old[i + 2]));
    for (const Point2& p : old) p.exact();
    int oldChanged = 0;
    for (int i = 0, k = 0; i + 2 < n; i += 3, ++k)
        oldChanged += !(intervalCircumcentre(old[i], old[i + 1], old[i + 2]) == oldBefore[k]);
    CHECK(oldChanged > 10);

    // The same exact points built three times: never evaluated, evaluated explicitly, and
    // evaluated by exact comparisons with another copy (as predicates do).
    const std::vector<Point2> fresh = crossings(n);
    const std::vector<Point2> evaluated = crossings(n);
    const std::vector<Point2> compared = crossings(n);
    for (const Point2& p : evaluated) p.exact();
    for (int i = 0; i < n; ++i) REQUIRE(compared[i] == old[i]);
    int triangles = 0;
    for (int i = 0; i + 2 < n; i += 3) {
        Point2 a, b, c;
        // `fresh` first: its points are evaluated only by the rounding itself.
        const bool ok = roundedCircumcentre(fresh[i], fresh[i + 1], fresh[i + 2], a);
        REQUIRE(ok == roundedCircumcentre(evaluated[i], evaluated[i + 1], evaluated[i + 2], b));
        REQUIRE(ok == roundedCircumcentre(compared[i], compared[i + 1], compared[i + 2], c));
        if (!ok) continue;
        ++triangles;
        const auto da = toDouble(a), db = toDouble(b), dc = toDouble(c);
        CHECK(sameBits(da[0], db[0]));
        CHECK(sameBits(da[1], db[1]));
        CHECK(sameBits(da[0], dc[0]));
        CHECK(sameBits(da[1], dc[1]));
    }
    CHECK(triangles == n / 3);
    // The vertices' own doubles, from points never evaluated before.
    const std::vector<Point2> last = crossings(n);
    for (int i = 0; i < n; ++i) {
        const auto a = toDouble(last[i]), b = toDouble(evaluated[i]);
        CHECK(sameBits(a[0], b[0]));
        CHECK(sameBits(a[1], b[1]));
    }
}
