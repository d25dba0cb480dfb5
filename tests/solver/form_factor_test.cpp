// Form factors against closed-form values (Baum, Rushmeier & Winget 1989;
// Howell's catalogue of configuration factors).
#include <catch2/catch.hpp>

#include <cmath>

#include "core/geometry.h"
#include "solver/form_factor.h"

using namespace dmesh;

namespace {

/// A horizontal square [x0,x1] x [y0,y1] at height z, wound so that its normal points down
/// (its front faces a receiver below it).
std::vector<Vec3d> squareFacingDown(double x0, double x1, double y0, double y1, double z) {
    return {{x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}};
}

}  // namespace

TEST_CASE("point-to-polygon form factors equal the analytic values", "[solver]") {
    const Vec3d origin{0, 0, 0}, up{0, 0, 1};
    // Unit square at height 1, receiver under a corner: 0.1385316.
    const auto corner = squareFacingDown(0, 1, 0, 1, 1);
    CHECK(pointPolygonFormFactor(origin, up, corner) == Approx(0.1385316).margin(1e-6));
    // Unit square centred above the receiver: 0.2394565.
    const auto centre = squareFacingDown(-0.5, 0.5, -0.5, 0.5, 1);
    CHECK(pointPolygonFormFactor(origin, up, centre) == Approx(0.2394565).margin(1e-6));
    // The signed formula: positive when the polygon's front faces the point, negative reversed.
    CHECK(lambertFormFactor(origin, up, corner) == Approx(0.1385316).margin(1e-6));
    std::vector<Vec3d> reversed(corner.rbegin(), corner.rend());
    CHECK(lambertFormFactor(origin, up, reversed) == Approx(-0.1385316).margin(1e-6));
    // Four corner squares tile the centred one (scaled by 1/2 in x,y at the same height):
    // the four quarter-squares of side 1/2 sum to the centred value.
    double quarters = 0;
    for (double sx : {-0.5, 0.0})
        for (double sy : {-0.5, 0.0})
            quarters +=
                pointPolygonFormFactor(origin, up, squareFacingDown(sx, sx + 0.5, sy, sy + 0.5, 1));
    CHECK(quarters == Approx(0.2394565).margin(1e-6));
}

TEST_CASE("polygons are clipped to the front of the receiver point", "[solver]") {
    const Vec3d origin{0, 0, 0}, up{0, 0, 1};
    // A vertical unit square standing on the receiver plane beside the point, and the same
    // square extended below the plane: the part below adds nothing.
    const std::vector<Vec3d> wall{{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}};
    const std::vector<Vec3d> deeper{{1, 0, -1}, {1, 1, -1}, {1, 1, 1}, {1, 0, 1}};
    const double f = pointPolygonFormFactor(origin, up, wall);
    CHECK(f > 0);
    CHECK(pointPolygonFormFactor(origin, up, deeper) == Approx(f).margin(1e-12));
    // Entirely behind the receiver: zero.
    CHECK(pointPolygonFormFactor(origin, up, squareFacingDown(0, 1, 0, 1, -1)) == 0);
    // A polygon in the receiver's own plane: zero.
    CHECK(pointPolygonFormFactor(origin, up, squareFacingDown(1, 2, 0, 1, 0)) == 0);
}

namespace {

/// Area-to-area form factor F(1 -> 2) by the midpoint rule over an n x n grid of unit square 1
/// (in the plane z = 0, [0,1]^2, normal +z) of the point-to-polygon factor to polygon 2.
double squareToPolygon(const std::vector<Vec3d>& target, int n) {
    double sum = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec3d x{(i + 0.5) / n, (j + 0.5) / n, 0};
            sum += pointPolygonFormFactor(x, {0, 0, 1}, target);
        }
    return sum / (double(n) * n);
}

}  // namespace

TEST_CASE("integrated point factors reproduce Howell's area-to-area factors", "[solver]") {
    // C-11, X = Y = 1: parallel, directly opposed unit squares at distance 1.
    CHECK(squareToPolygon(squareFacingDown(0, 1, 0, 1, 1), 64) == Approx(0.199825).epsilon(0.005));
    // C-11, X = 1, Y = 2: opposed 1 x 2 rectangles at distance 1 (receiver 1 x 2 as well).
    {
        const auto target = squareFacingDown(0, 1, 0, 2, 1);
        double sum = 0;
        const int n = 48;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < 2 * n; ++j)
                sum += pointPolygonFormFactor({(i + 0.5) / n, (j + 0.5) / n, 0}, {0, 0, 1}, target);
        CHECK(sum / (2.0 * n * n) == Approx(0.285875).epsilon(0.005));
    }
    // C-14, W = H = 1: perpendicular unit squares sharing the edge x = 1... here y = 0.
    const std::vector<Vec3d> wall{{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};  // normal +y
    CHECK(squareToPolygon(wall, 64) == Approx(0.200044).epsilon(0.005));
}

TEST_CASE("the gather's fast form factor equals the general one to 2e-7", "[solver]") {
    const std::vector<Vec3d> quad{
        {-0.3, -0.2, 0.7}, {0.9, -0.4, 1.1}, {1.0, 0.8, 0.4}, {-0.2, 0.6, -0.3}};
    for (double tilt : {0.0, 0.4, 1.2, 2.0}) {
        const Vec3d n{std::sin(tilt), 0, std::cos(tilt)};
        for (double x0 : {-0.5, 0.0, 0.3}) {
            const Vec3d x{x0, 0.1, 0};
            CHECK(pointPolygonFormFactorSmall(x, n, quad.data(), 4) ==
                  Approx(pointPolygonFormFactor(x, n, quad)).epsilon(2e-7).margin(1e-12));
            CHECK(pointPolygonFormFactorSmall(x, n, quad.data(), 3) ==
                  Approx(pointPolygonFormFactor(x, n, {quad[0], quad[1], quad[2]}))
                      .epsilon(2e-7)
                      .margin(1e-12));
        }
    }
}

namespace {

/// The integral of g over the differential form factor from x to `patch` by the gather's far
/// field: k x k stratified points of the whole patch (a bilinear square here), the unoccluded
/// factor shared among them by cos cos / r^2.
template <class G>
double fixedSamples(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& patch, int k, G g) {
    const Vec3d u = geo::sub(patch[1], patch[0]), v = geo::sub(patch[3], patch[0]);
    const Vec3d pn = geo::normalize(geo::newellNormal(patch));
    double wSum = 0, wg = 0;
    for (int a = 0; a < k; ++a)
        for (int b = 0; b < k; ++b) {
            const Vec3d p = geo::madd(geo::madd(patch[0], u, (a + 0.5) / k), v, (b + 0.5) / k);
            const Vec3d d = geo::sub(p, x);
            const double r2 = geo::dot(d, d);
            const double w = geo::dot(n, d) * -geo::dot(pn, d) / (r2 * r2);
            if (!(w > 0)) continue;
            wSum += w;
            wg += w * g(p);
        }
    return pointPolygonFormFactor(x, n, patch) * wg / wSum;
}

template <class G>
double nearField(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& patch, G g,
                 double* weightSum = nullptr) {
    std::vector<WeightedPoint> pts;
    nearFieldQuadrature(x, n, patch.data(), int(patch.size()), NearFieldOptions{}, 1, 7, pts);
    double sum = 0, wSum = 0;
    for (const auto& p : pts) {
        sum += p.weight * g(p.pos);
        wSum += p.weight;
    }
    if (weightSum) *weightSum = wSum;
    return sum;
}

}  // namespace

TEST_CASE("the near-field quadrature integrates steps at a crease and under a point", "[solver]") {
    // Two perpendicular unit squares sharing an edge (Howell's configuration): the floor y = 0
    // (normal +y) and the wall z = 0 (normal +z). The value over the wall is 1 on the strip
    // next to the crease (y < 0.1, a shadow's or a lit band's step) and 0 above, so the exact
    // integral is Lambert's factor of the strip.
    const std::vector<Vec3d> wall = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const Vec3d up{0, 1, 0};
    auto strip = [](const Vec3d& p) { return p[1] < 0.1 ? 1.0 : 0.0; };
    for (double h : {0.003, 0.01, 0.03}) {
        const Vec3d x{0.5, 0, h};
        const double exact =
            pointPolygonFormFactor(x, up, {{0, 0, 0}, {1, 0, 0}, {1, 0.1, 0}, {0, 0.1, 0}});
        double wSum = 0;
        const double near = nearField(x, up, wall, strip, &wSum);
        const double far = fixedSamples(x, up, wall, 4, strip);
        INFO("h " << h << ": exact " << exact << ", near field " << near << ", 4 x 4 samples "
                  << far);
        // The weights add up to the whole square's factor (Lambert over a partition).
        CHECK(wSum == Approx(pointPolygonFormFactor(x, up, wall)).epsilon(1e-6));
        CHECK(std::abs(near - exact) < 0.03 * exact);
        // The fixed samples (the far field's quadrature) miss by far more.
        CHECK(std::abs(far - exact) > 0.15 * exact);
    }
    // A point 0.02 below the middle of a facing unit square, the value 1 on the 0.1 x 0.1
    // square over it (its edges cut the deepest pieces, 1/16 wide, in two: measured 3.6% low,
    // where the 4 x 4 fixed samples all miss it).
    const auto above = squareFacingDown(0, 1, 0, 1, 0.02);
    const Vec3d x{0.5, 0.5, 0}, n{0, 0, 1};
    auto spot = [](const Vec3d& p) {
        return std::abs(p[0] - 0.5) < 0.05 && std::abs(p[1] - 0.5) < 0.05 ? 1.0 : 0.0;
    };
    const double exact =
        pointPolygonFormFactor(x, n, squareFacingDown(0.45, 0.55, 0.45, 0.55, 0.02));
    const double near = nearField(x, n, above, spot);
    INFO("above: exact " << exact << ", near field " << near << ", 4 x 4 samples "
                         << fixedSamples(x, n, above, 4, spot));
    CHECK(std::abs(near - exact) < 0.05 * exact);
    CHECK(std::abs(fixedSamples(x, n, above, 4, spot) - exact) > 0.5 * exact);
}
