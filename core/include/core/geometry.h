// Small double-precision vector and polygon helpers shared by the solver and the viewer.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/scene.h"

namespace dmesh::geo {

inline Vec3d add(const Vec3d& a, const Vec3d& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3d mul(const Vec3d& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline Vec3d madd(const Vec3d& a, const Vec3d& b, double s) {
    return {a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s};
}
inline double dot(const Vec3d& a, const Vec3d& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3d cross(const Vec3d& a, const Vec3d& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3d& a) { return std::sqrt(dot(a, a)); }
inline Vec3d normalize(const Vec3d& a) {
    const double l = norm(a);
    return l > 0 ? mul(a, 1 / l) : Vec3d{0, 0, 0};
}
inline double maxComponent(const Vec3d& a) { return std::max({a[0], a[1], a[2]}); }

/// Newell's normal of a polygon: its direction is the front normal (counter-clockwise winding),
/// its length twice the area. Exact for planar polygons up to rounding.
inline Vec3d newellNormal(const std::vector<Vec3d>& p) {
    Vec3d n{0, 0, 0};
    for (size_t i = 0, k = p.size(); i < k; ++i) {
        const Vec3d& a = p[i];
        const Vec3d& b = p[(i + 1) % k];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    return n;
}

/// Area of a planar polygon.
inline double polygonArea(const std::vector<Vec3d>& p) { return 0.5 * norm(newellNormal(p)); }

/// True when the planar polygon with front normal n is convex (collinear corners allowed).
inline bool isConvex(const std::vector<Vec3d>& p, const Vec3d& n) {
    const size_t k = p.size();
    if (k <= 3) return true;
    double scale = 0;
    for (size_t i = 0; i < k; ++i) scale = std::max(scale, norm(sub(p[(i + 1) % k], p[i])));
    const double tol = -1e-12 * scale * scale;
    for (size_t i = 0; i < k; ++i) {
        const Vec3d e0 = sub(p[(i + 1) % k], p[i]);
        const Vec3d e1 = sub(p[(i + 2) % k], p[(i + 1) % k]);
        if (dot(cross(e0, e1), n) < tol) return false;
    }
    return true;
}

/// Triangulates a simple planar polygon (front normal n) by ear clipping; returns corner index
/// triples, counter-clockwise from the front. Convex polygons get a fan, without the flat
/// triangles that corners on a straight side next to the first corner would give (a merged
/// polygon keeps such corners where another polygon meets it).
inline std::vector<std::array<int, 3>> triangulate(const std::vector<Vec3d>& p, const Vec3d& n) {
    std::vector<std::array<int, 3>> out;
    const int k = int(p.size());
    if (k < 3) return out;
    if (isConvex(p, n)) {
        double scale = 0;
        for (int i = 0; i < k; ++i) scale = std::max(scale, norm(sub(p[(i + 1) % k], p[i])));
        const double nn = norm(n);
        for (int i = 1; i + 1 < k; ++i)
            if (dot(cross(sub(p[i], p[0]), sub(p[i + 1], p[0])), n) > 1e-12 * scale * scale * nn ||
                k == 3)
                out.push_back({0, i, i + 1});
        return out;
    }
    std::vector<int> idx(k);
    for (int i = 0; i < k; ++i) idx[i] = i;
    auto area2 = [&](int a, int b, int c) {
        return dot(cross(sub(p[b], p[a]), sub(p[c], p[a])), n);
    };
    auto inside = [&](int q, int a, int b, int c) {
        return area2(a, b, q) >= 0 && area2(b, c, q) >= 0 && area2(c, a, q) >= 0;
    };
    int guard = 0;
    while (idx.size() > 3 && guard < 4 * k * k) {
        bool clipped = false;
        const int m = int(idx.size());
        for (int i = 0; i < m; ++i) {
            const int a = idx[(i + m - 1) % m], b = idx[i], c = idx[(i + 1) % m];
            if (area2(a, b, c) <= 0) continue;
            bool ear = true;
            for (int j = 0; j < m && ear; ++j) {
                const int q = idx[j];
                if (q == a || q == b || q == c) continue;
                if (inside(q, a, b, c)) ear = false;
            }
            if (!ear) continue;
            out.push_back({a, b, c});
            idx.erase(idx.begin() + i);
            clipped = true;
            break;
        }
        if (!clipped) {  // not simple or numerically degenerate: fall back to a fan
            for (int i = 1; i + 1 < int(idx.size()); ++i)
                out.push_back({idx[0], idx[i], idx[i + 1]});
            return out;
        }
        ++guard;
    }
    if (idx.size() == 3) out.push_back({idx[0], idx[1], idx[2]});
    return out;
}

}  // namespace dmesh::geo
