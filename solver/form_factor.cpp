#include "solver/form_factor.h"
#include "core/geometry.h"

#include <algorithm>
#include <cmath>

namespace dmesh {

namespace {

using geo::cross;
using geo::dot;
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

}  // namespace dmesh
