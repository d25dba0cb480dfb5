#include "solver/form_factor.h"
#include "core/geometry.h"
#include "core/rng.h"

#include <algorithm>
#include <cmath>

namespace dmesh {

namespace {

using geo::add;
using geo::cross;
using geo::dot;
using geo::madd;
using geo::mul;
using geo::norm;
using geo::sub;

/// atan2(y, x) for y >= 0, to about 1e-7 relative (Cephes' atanf polynomial after reduction to
/// |t| <= tan(pi/8)); ~3x faster than the library's double atan2.
inline double fastAtan2(double y, double x) {
    const double ax = std::abs(x);
    const bool swap = y > ax;
    double t = swap ? ax / y : (ax > 0 ? y / ax : 0);  // in [0, 1]
    double base = 0;
    if (t > 0.41421356237309503) {
        t = (t - 1) / (t + 1);
        base = M_PI / 4;
    }
    const double z = t * t;
    double r = base + ((((8.05374449538e-2 * z - 1.38776856032e-1) * z + 1.99777106478e-1) * z -
                        3.33329491539e-1) *
                           z * t +
                       t);
    if (swap) r = M_PI / 2 - r;
    if (x < 0) r = M_PI - r;
    return r;
}

}  // namespace

std::vector<Vec3d> clipToFront(const std::vector<Vec3d>& polygon, const Vec3d& x, const Vec3d& n) {
    // Points closer to the plane than a tiny, scale-relative distance count as on it: the
    // formula's integrand vanishes there, and keeping them would divide by |R| ~ 0.
    double scale = 0;
    for (const auto& p : polygon) scale = std::max(scale, norm(sub(p, x)));
    const double eps = 1e-12 * scale;
    std::vector<Vec3d> out;
    const size_t k = polygon.size();
    for (size_t i = 0; i < k; ++i) {
        const Vec3d& p = polygon[i];
        const Vec3d& q = polygon[(i + 1) % k];
        const double dp = dot(sub(p, x), n) - eps, dq = dot(sub(q, x), n) - eps;
        if (dp > 0) out.push_back(p);
        if ((dp > 0) != (dq > 0)) {
            const double t = dp / (dp - dq);
            out.push_back(
                {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2])});
        }
    }
    return out.size() >= 3 ? out : std::vector<Vec3d>{};
}

double lambertFormFactor(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& polygon) {
    const size_t k = polygon.size();
    if (k < 3) return 0;
    double sum = 0;
    for (size_t i = 0; i < k; ++i) {
        const Vec3d r0 = sub(polygon[i], x);
        const Vec3d r1 = sub(polygon[(i + 1) % k], x);
        const Vec3d c = cross(r0, r1);
        const double cn = norm(c);
        if (cn == 0) continue;  // an edge pointing at x subtends no angle
        // The angle between R_i and R_{i+1}, accurate for small and large angles.
        const double gamma = std::atan2(cn, dot(r0, r1));
        sum += gamma * dot(n, c) / cn;
    }
    return -sum / (2 * M_PI);
}

double pointPolygonFormFactorSmall(const Vec3d& x, const Vec3d& n, const Vec3d* corners,
                                   int count) {
    if (count > 8)
        return pointPolygonFormFactor(x, n, std::vector<Vec3d>(corners, corners + count));
    // The same clipping as clipToFront, on the stack; R_i = P_i - x directly.
    double scale = 0;
    Vec3d r[8];
    double d[8];
    for (int i = 0; i < count; ++i) {
        r[i] = sub(corners[i], x);
        scale = std::max(scale, norm(r[i]));
    }
    const double eps = 1e-12 * scale;
    for (int i = 0; i < count; ++i) d[i] = dot(r[i], n) - eps;
    Vec3d c[16];
    int k = 0;
    for (int i = 0; i < count; ++i) {
        const int j = (i + 1) % count;
        if (d[i] > 0) c[k++] = r[i];
        if ((d[i] > 0) != (d[j] > 0)) {
            const double t = d[i] / (d[i] - d[j]);
            c[k++] = {r[i][0] + t * (r[j][0] - r[i][0]), r[i][1] + t * (r[j][1] - r[i][1]),
                      r[i][2] + t * (r[j][2] - r[i][2])};
        }
    }
    if (k < 3) return 0;
    double sum = 0;
    for (int i = 0; i < k; ++i) {
        const Vec3d& r0 = c[i];
        const Vec3d& r1 = c[(i + 1) % k];
        const Vec3d cr = cross(r0, r1);
        const double cn = norm(cr);
        if (cn == 0) continue;
        sum += fastAtan2(cn, dot(r0, r1)) * dot(n, cr) / cn;
    }
    return std::abs(sum / (2 * M_PI));
}

double pointPolygonFormFactor(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& polygon) {
    return std::abs(lambertFormFactor(x, n, clipToFront(polygon, x, n)));
}

namespace {

/// The point of a triangle (count 3: s the square root of the area fraction from corner 0, t
/// along the opposite edge) or a bilinear quad at (s, t), and the area per unit parameter area.
Vec3d patchPoint(const Vec3d* c, int count, const Vec3d& normal, double s, double t,
                 double& jacobian) {
    if (count == 3) {
        const double r = std::sqrt(s);
        const double a = 1 - r, b = r * (1 - t), g = r * t;
        jacobian = 0.5 * norm(cross(sub(c[1], c[0]), sub(c[2], c[0])));
        return add(add(mul(c[0], a), mul(c[1], b)), mul(c[2], g));
    }
    const Vec3d u = sub(c[1], c[0]), v = sub(c[3], c[0]), w = add(sub(c[0], c[1]), sub(c[2], c[3]));
    const Vec3d ds = madd(u, w, t), dt = madd(v, w, s);
    jacobian = std::abs(dot(normal, cross(ds, dt)));
    return madd(madd(madd(c[0], u, s), v, t), w, s * t);
}

double diameter(const Vec3d* c, int n) {
    double d = 0;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) d = std::max(d, norm(sub(c[i], c[j])));
    return d;
}

}  // namespace

void nearFieldQuadrature(const Vec3d& x, const Vec3d& n, const Vec3d* corners, int count,
                         const NearFieldOptions& options, uint64_t seed, uint64_t stream,
                         std::vector<WeightedPoint>& out) {
    if (count != 3 && count != 4) return;
    const Vec3d normal =
        geo::normalize(geo::newellNormal(std::vector<Vec3d>(corners, corners + count)));
    SplitMix64 rng = SplitMix64::stream(seed, stream, 0x6e656172ull);
    rng.next();
    const int m = std::clamp(options.rays, 1, 8);
    struct Piece {
        double s0, s1, t0, t1;
        int depth;
    };
    std::vector<Piece> stack{{0, 1, 0, 1, 0}};
    double wPoint[64];
    while (!stack.empty()) {
        const Piece q = stack.back();
        stack.pop_back();
        double jac;
        const Vec3d c4[4] = {patchPoint(corners, count, normal, q.s0, q.t0, jac),
                             patchPoint(corners, count, normal, q.s1, q.t0, jac),
                             patchPoint(corners, count, normal, q.s1, q.t1, jac),
                             patchPoint(corners, count, normal, q.s0, q.t1, jac)};
        // The piece's corners in the patch's winding, without the repeated corner 0 of a
        // triangle's pieces at s = 0.
        Vec3d pc[4];
        int nc = 0;
        for (int i = 0; i < 4; ++i)
            if (nc == 0 || c4[i] != pc[nc - 1]) pc[nc++] = c4[i];
        if (nc > 1 && pc[nc - 1] == pc[0]) --nc;
        if (nc < 3) continue;
        Vec3d centre{0, 0, 0};
        for (int i = 0; i < nc; ++i) centre = add(centre, pc[i]);
        centre = mul(centre, 1.0 / nc);
        if (q.depth < options.depth && norm(sub(centre, x)) < options.factor * diameter(pc, nc)) {
            const double sm = 0.5 * (q.s0 + q.s1), tm = 0.5 * (q.t0 + q.t1);
            stack.push_back({q.s0, sm, q.t0, tm, q.depth + 1});
            stack.push_back({sm, q.s1, q.t0, tm, q.depth + 1});
            stack.push_back({sm, q.s1, tm, q.t1, q.depth + 1});
            stack.push_back({q.s0, sm, tm, q.t1, q.depth + 1});
            continue;
        }
        const double fu = pointPolygonFormFactorSmall(x, n, pc, nc);
        if (!(fu > 0)) continue;
        const size_t first = out.size();
        double wSum = 0;
        for (int a = 0; a < m; ++a)
            for (int b = 0; b < m; ++b) {
                const double ss = q.s0 + (a + rng.uniform()) / m * (q.s1 - q.s0);
                const double tt = q.t0 + (b + rng.uniform()) / m * (q.t1 - q.t0);
                const Vec3d pos = patchPoint(corners, count, normal, ss, tt, jac);
                const Vec3d d = sub(pos, x);
                const double r2 = dot(d, d);
                const double cx = dot(n, d), cp = -dot(normal, d);
                if (cx <= 0 || cp <= 0 || r2 == 0) continue;
                wPoint[out.size() - first] = jac * cx * cp / (r2 * r2);
                wSum += wPoint[out.size() - first];
                out.push_back({pos, 0});
            }
        if (!(wSum > 0)) {
            out.resize(first);
            continue;
        }
        for (size_t k = first; k < out.size(); ++k) out[k].weight = fu * wPoint[k - first] / wSum;
    }
}

}  // namespace dmesh
