#include "form_factor.h"

#include <algorithm>
#include <cmath>

namespace dmesh {

namespace {

Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3d& a) { return std::sqrt(dot(a, a)); }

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
            out.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2])});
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

double pointPolygonFormFactor(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& polygon) {
    return std::abs(lambertFormFactor(x, n, clipToFront(polygon, x, n)));
}

}  // namespace dmesh
