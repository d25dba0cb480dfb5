// Exact direct light by backprojection: closed-form configurations, degenerate ones (occluder
// edges exactly over the point, projections exactly covering the light), and a brute-force
// integration with several overlapping occluders.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/geometry.h"
#include "solver/backprojection.h"
#include "solver/form_factor.h"

using namespace dmesh;
using namespace dmesh::geo;

namespace {

/// A scene of bare polygons (no triangles: backprojection needs outlines only). Polygon 0 is the
/// receiver (the plane z = 0, normal +z), polygon 1 the light [-1/2,1/2]^2 at z = 1 facing down.
struct Bare {
    DiscontinuityMesh mesh;
    Bare() {
        Material grey, light;
        light.kd = {0, 0, 0};
        light.ke = {1, 1, 1};
        mesh.materials = {grey, light};
        add({{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}}, false);
        add({{-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {0.5, 0.5, 1}, {0.5, -0.5, 1}}, true);
    }
    void add(std::vector<Vec3d> outline, bool isLight = false) {
        MeshPolygon p;
        p.outline = std::move(outline);
        p.light = isLight;
        p.material = isLight ? 1 : 0;
        p.normal = normalize(newellNormal(p.outline));
        p.area = polygonArea(p.outline);
        mesh.polygons.push_back(p);
    }
    /// A horizontal rectangle at height z (either winding: occluders block from both sides).
    void rect(double x0, double x1, double y0, double y1, double z) {
        add({{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
    }
    double ff(const Vec3d& x, const Vec3d& n = {0, 0, 1}) const {
        const OccluderSet occ(mesh);
        const auto lights = meshLights(mesh);
        return visibleFormFactor(x, n, 0, lights.at(0), occ);
    }
};

const double kCentre = 0.2394565;  // analytic: unit square centred at height 1

/// Brute force: the form factor of the light's visible part by a fine midpoint rule over the
/// light with exact ray-polygon tests.
double bruteForce(const DiscontinuityMesh& mesh, const Vec3d& x, const Vec3d& n, int cells) {
    const auto& L = mesh.polygons[1].outline;
    double sum = 0;
    const double h = 1.0 / cells;
    for (int i = 0; i < cells; ++i)
        for (int j = 0; j < cells; ++j) {
            const Vec3d q{-0.5 + (i + 0.5) * h, -0.5 + (j + 0.5) * h, L[0][2]};
            const Vec3d d = sub(q, x);
            const double r2 = dot(d, d);
            const double cx = dot(n, d) / std::sqrt(r2), cl = d[2] / std::sqrt(r2);
            if (cx <= 0) continue;
            bool blocked = false;
            for (size_t p = 2; p < mesh.polygons.size() && !blocked; ++p) {
                const auto& o = mesh.polygons[p].outline;
                const Vec3d on = newellNormal(o);
                const double den = dot(on, d);
                if (den == 0) continue;
                const double t = dot(on, sub(o[0], x)) / den;
                if (t <= 0 || t >= 1) continue;
                const Vec3d hit = madd(x, d, t);
                // Inside one of the triangles of the (possibly non-convex) polygon.
                for (const auto& tri : triangulate(o, on)) {
                    bool inside = true;
                    for (int k = 0; k < 3 && inside; ++k)
                        inside =
                            dot(cross(sub(o[tri[(k + 1) % 3]], o[tri[k]]), sub(hit, o[tri[k]])),
                                on) >= 0;
                    blocked |= inside;
                }
            }
            if (!blocked) sum += cx * cl / (M_PI * r2) * h * h;
        }
    return sum;
}

}  // namespace

TEST_CASE("backprojection without occluders is the unoccluded form factor", "[solver][exact]") {
    Bare b;
    CHECK(b.ff({0, 0, 0}) == Approx(kCentre).margin(1e-6));
    // A point level with or above the light, and a point whose front faces away, see nothing.
    CHECK(b.ff({0, 0, 1}) == 0.0);
    CHECK(b.ff({0, 0, 2}) == 0.0);
    CHECK(b.ff({0, 0, 0}, {0, 0, -1}) == 0.0);
}

TEST_CASE("an occluder edge exactly over the point hides exactly half the light",
          "[solver][exact]") {
    Bare b;
    const double full = b.ff({0, 0, 0});
    b.rect(0, 3, -3, 3, 0.5);  // its edge x = 0 passes over the point
    CHECK(std::abs(b.ff({0, 0, 0}) - full / 2) < 1e-12);
    // The same half with the occluder's winding reversed: occluders block from both sides.
    Bare c;
    c.add({{0, -3, 0.5}, {0, 3, 0.5}, {3, 3, 0.5}, {3, -3, 0.5}});
    CHECK(std::abs(c.ff({0, 0, 0}) - full / 2) < 1e-12);
}

TEST_CASE("projections with edges on the light's edges", "[solver][exact]") {
    Bare b;
    const double full = b.ff({0, 0, 0});
    SECTION("a square at half height projecting exactly onto the light hides all of it") {
        b.rect(-0.25, 0.25, -0.25, 0.25, 0.5);
        CHECK(std::abs(b.ff({0, 0, 0})) < 1e-12);
    }
    SECTION("a quarter square hides one symmetric quadrant") {
        b.rect(0, 0.25, 0, 0.25, 0.5);
        CHECK(std::abs(b.ff({0, 0, 0}) - 0.75 * full) < 1e-12);
    }
    SECTION("two quadrants from two occluders at different heights, overlapping in projection") {
        b.rect(0, 0.25, 0, 0.25, 0.5);    // projects to [0,1/2]^2
        b.rect(0, 0.125, 0, 0.25, 0.25);  // projects to [0,1/2] x [0,1]: clipped to the light
        b.rect(-0.1, 0, 0, 0.1, 0.2);     // projects to [-1/2,0] x [0,1/2]
        CHECK(std::abs(b.ff({0, 0, 0}) - 0.5 * full) < 1e-12);
    }
    SECTION("occluders beyond the light, below the point, or in the light's plane do nothing") {
        b.rect(-1, 1, -1, 1, 1.5);
        b.rect(-1, 1, -1, 1, -0.5);
        b.rect(-2, 2, -2, 2, 1.0);  // like a ceiling around a light set into it
        CHECK(b.ff({0, 0, 0}) == Approx(full).epsilon(1e-14));
    }
}

TEST_CASE("backprojection agrees with brute-force integration under overlapping occluders",
          "[solver]") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-0.6, 0.6), H(0.15, 0.85);
    for (int trial = 0; trial < 6; ++trial) {
        Bare b;
        for (int k = 0; k < 5; ++k) {
            const double z = H(rng);
            const double x0 = U(rng) * z, y0 = U(rng) * z;
            const double w = 0.1 + 0.3 * std::abs(U(rng)) * z, h = 0.1 + 0.3 * std::abs(U(rng)) * z;
            if (k % 2) {
                // a tilted triangle
                b.add({{x0, y0, z}, {x0 + w, y0, z + 0.1}, {x0, y0 + h, z - 0.05}});
            } else {
                b.rect(x0, x0 + w, y0, y0 + h, z);
            }
        }
        // An L-shaped (non-convex) occluder as one polygon.
        b.add({{-0.3, -0.3, 0.6},
               {0.0, -0.3, 0.6},
               {0.0, -0.15, 0.6},
               {-0.15, -0.15, 0.6},
               {-0.15, 0.0, 0.6},
               {-0.3, 0.0, 0.6}});
        const Vec3d x{0.05 * trial - 0.1, 0.03, 0};
        const Vec3d n = normalize(Vec3d{0.1 * (trial % 3), 0, 1});
        const double exact = b.ff(x, n);
        const double brute = bruteForce(b.mesh, x, n, 600);
        INFO("trial " << trial);
        // The midpoint rule's error on the shadow boundaries is about perimeter * cell / area.
        CHECK(exact == Approx(brute).margin(2e-3 * kCentre));
        CHECK(exact >= 0);
        CHECK(exact <= pointPolygonFormFactor(x, n, b.mesh.polygons[1].outline) + 1e-12);
    }
}
