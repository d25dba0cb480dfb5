#include "event_context.h"

#include <CGAL/FPU.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/geometry.h"

namespace dmesh::exact {

bool EventContext::shadowedFromLight(int light, int b0, int b1) const {
    const TripleKey key{light, std::min(b0, b1), std::max(b0, b1), 0, 0};
    return memoized(shadowMemo_, key, [&] { return computeShadowed(light, key[1], key[2]); });
}

bool EventContext::computeShadowed(int light, int b0, int b1) const {
    const ExactScene& s = scene;
    const Polygon& lit = s.polygons[size_t(light)];
    const std::vector<int> to = b0 == b1 ? std::vector<int>{b0} : std::vector<int>{b0, b1};
    // A blocker contains the point where the segment from the light's centroid to the middle
    // of b crosses its plane: its box meets one of the boxes along that segment.
    std::array<double, 3> c{0, 0, 0}, m{0, 0, 0};
    for (int v : lit.vertices)
        for (int k = 0; k < 3; ++k) c[k] += s.pointsD[size_t(v)][k] / double(lit.vertices.size());
    for (int v : to)
        for (int k = 0; k < 3; ++k) m[k] += s.pointsD[size_t(v)][k] / double(to.size());
    constexpr int kPieces = 16;
    std::vector<int> tried;
    for (int piece = 0; piece < kPieces; ++piece) {
        Box3 box;
        for (int end = 0; end < 2; ++end) {
            const double u = double(piece + end) / kPieces;
            box.add(std::array<double, 3>{c[0] + u * (m[0] - c[0]), c[1] + u * (m[1] - c[1]),
                                          c[2] + u * (m[2] - c[2])});
        }
        for (int q : s.tree.query(box.padded())) {
            if (q == light || !filters_[size_t(q)].convex) continue;
            if (std::find(tried.begin(), tried.end(), q) != tried.end()) continue;
            tried.push_back(q);
            const Polygon& poly = s.polygons[size_t(q)];
            // The plane strictly between the light and b.
            const int sideLight = side(q, lit.vertices[0]);
            if (sideLight == 0) continue;
            bool separates = true;
            for (int v : lit.vertices) separates = separates && side(q, v) == sideLight;
            for (int v : to) separates = separates && side(q, v) == -sideLight;
            if (!separates) continue;
            // Every segment's line inside every side of the polygon.
            bool inside = true;
            int sign = 0;
            const size_t n = poly.vertices.size();
            for (int l : lit.vertices)
                for (int x : to)
                    for (size_t i = 0; i < n && inside; ++i) {
                        const int o =
                            orientation(l, x, poly.vertices[i], poly.vertices[(i + 1) % n]);
                        if (o == 0 || (sign != 0 && o != sign)) inside = false;
                        sign = o;
                    }
            if (inside) return true;
        }
    }
    return false;
}

IvPoint approxPoint(const Point3& p) {
    const auto& ap = CGAL::approx(p);
    return {ap.x(), ap.y(), ap.z()};
}

EventContext::EventContext(const ExactScene& s) : scene(s) {
    pts_.reserve(s.pointsD.size());
    for (const auto& p : s.pointsD) pts_.emplace_back(p[0], p[1], p[2]);
    filters_.resize(s.polygons.size());
    for (size_t pid = 0; pid < s.polygons.size(); ++pid) {
        const Polygon& poly = s.polygons[pid];
        PolygonFilter& f = filters_[pid];
        const auto& vs = poly.vertices;
        // Any three non-collinear vertices span the (exactly planar) polygon's plane; the sign
        // relates their orientation to the plane's.
        bool found = false;
        for (size_t i = 1; i + 1 < vs.size() && !found; ++i)
            for (size_t j = i + 1; j < vs.size() && !found; ++j)
                if (!CGAL::collinear(pts_[vs[0]], pts_[vs[i]], pts_[vs[j]])) {
                    f.tri = {vs[0], vs[i], vs[j]};
                    found = true;
                }
        {
            using R = long double;
            auto at = [&](int v) {
                const auto& p = s.pointsD[size_t(v)];
                return std::array<R, 3>{R(p[0]), R(p[1]), R(p[2])};
            };
            auto minus = [](const std::array<R, 3>& a, const std::array<R, 3>& b) {
                return std::array<R, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
            };
            auto dot = [](const std::array<R, 3>& a, const std::array<R, 3>& b) {
                return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            };
            const auto q0 = at(vs[0]);
            f.span = {vs[0], vs[0], vs[0]};
            R best = -1;
            for (int v : vs) {
                const auto d = minus(at(v), q0);
                if (dot(d, d) > best) best = dot(d, d), f.span[1] = v;
            }
            best = -1;
            const auto e = minus(at(f.span[1]), q0);
            for (int v : vs) {
                const auto d = minus(at(v), q0);
                const std::array<R, 3> c{e[1] * d[2] - e[2] * d[1], e[2] * d[0] - e[0] * d[2],
                                         e[0] * d[1] - e[1] * d[0]};
                if (dot(c, c) > best) best = dot(c, c), f.span[2] = v;
            }
        }
        const Point3 &p0 = s.points[f.tri[0]], &p1 = s.points[f.tri[1]], &p2 = s.points[f.tri[2]];
        f.triSign =
            int(CGAL::sign(CGAL::cross_product(p1 - p0, p2 - p0) * poly.plane.orthogonal_vector()));
        const auto& ap = CGAL::approx(poly.plane);
        f.a = ap.a();
        f.b = ap.b();
        f.c = ap.c();
        f.d = ap.d();
        f.dropAxis = poly.proj.dropAxis;
        for (const Point2& q : poly.outline)
            f.outline.push_back({CGAL::to_double(q.x()), CGAL::to_double(q.y())});
        f.lo0 = f.hi0 = f.outline[0][0];
        f.lo1 = f.hi1 = f.outline[0][1];
        for (const auto& q : f.outline) {
            f.lo0 = std::min(f.lo0, q[0]);
            f.hi0 = std::max(f.hi0, q[0]);
            f.lo1 = std::min(f.lo1, q[1]);
            f.hi1 = std::max(f.hi1, q[1]);
        }
        // The outline's coordinates are input doubles, so Epick decides the turns exactly.
        f.convex = true;
        const size_t n = f.outline.size();
        for (size_t i = 0; i < n && f.convex; ++i) {
            const auto& o0 = f.outline[(i + n - 1) % n];
            const auto& o1 = f.outline[i];
            const auto& o2 = f.outline[(i + 1) % n];
            f.convex = CGAL::orientation(CGAL::Epick::Point_2(o0[0], o0[1]),
                                         CGAL::Epick::Point_2(o1[0], o1[1]),
                                         CGAL::Epick::Point_2(o2[0], o2[1])) != CGAL::RIGHT_TURN;
        }
    }
    // Plane classes: polygons sorted by a rounding of their unit plane (the largest normal
    // component made positive), then, among equal roundings, each in the class of the first
    // polygon whose plane holds its three spanning vertices exactly.
    const double scale = std::max(s.bounds.diagonal(), 1e-300);
    std::vector<std::pair<std::array<double, 4>, int>> keyed;
    keyed.reserve(s.polygons.size());
    for (size_t pid = 0; pid < s.polygons.size(); ++pid) {
        const auto& t = filters_[pid].tri;
        const auto& p0 = s.pointsD[size_t(t[0])];
        const auto& p1 = s.pointsD[size_t(t[1])];
        const auto& p2 = s.pointsD[size_t(t[2])];
        Vec3d n = geo::cross(geo::sub(p1, p0), geo::sub(p2, p0));
        size_t big = 0;
        for (size_t k = 1; k < 3; ++k)
            if (std::abs(n[k]) > std::abs(n[big])) big = k;
        const double len = geo::norm(n);
        const double sgn = n[big] < 0 ? -1.0 : 1.0;
        for (double& c : n) c = len > 0 ? sgn * c / len : 0;
        const double d = -geo::dot(n, p0) / scale;
        auto round = [](double x) { return std::round(x * 1048576.0) + 0.0; };
        keyed.push_back({{round(n[0]), round(n[1]), round(n[2]), round(d)}, int(pid)});
    }
    std::sort(keyed.begin(), keyed.end());
    planeClass_.assign(s.polygons.size(), -1);
    for (size_t i = 0; i < keyed.size();) {
        size_t j = i;
        while (j < keyed.size() && keyed[j].first == keyed[i].first) ++j;
        std::vector<int> reps;  // the first polygon of each class of this run
        for (size_t k = i; k < j; ++k) {
            const int pid = keyed[k].second;
            const auto& t = filters_[size_t(pid)].tri;
            for (int r : reps)
                if (side(r, t[0]) == 0 && side(r, t[1]) == 0 && side(r, t[2]) == 0) {
                    planeClass_[size_t(pid)] = planeClass_[size_t(r)];
                    break;
                }
            if (planeClass_[size_t(pid)] < 0) {
                planeClass_[size_t(pid)] = pid;
                reps.push_back(pid);
            }
        }
        i = j;
    }
}

namespace {

/// Whether the chart point (u, v), known by intervals, is strictly inside the outline of `f`
/// (any simple outline, convex or not), by the parity of the outline's crossings with the ray
/// from the point towards +u. Decided only when every step is: no vertex at the ray's height
/// within the intervals, and the point certainly off every edge whose box it may meet (so it is
/// not on the boundary, where only the exact test can tell). Called under protected rounding.
Decided insideByCrossings(const PolygonFilter& f, const Iv& u, const Iv& v) {
    bool inside = false;
    const size_t n = f.outline.size();
    for (size_t i = 0; i < n; ++i) {
        const auto& p = f.outline[i];
        const auto& q = f.outline[(i + 1) % n];
        // Above the ray: certain either way, or unknown.
        auto above = [&](double y) { return v.sup() < y ? 1 : (v.inf() >= y ? 0 : -1); };
        const int pa = above(p[1]), qa = above(q[1]);
        if (pa < 0 || qa < 0) return Decided::Unknown;
        const bool nearEdge = !(u.sup() < std::min(p[0], q[0]) || u.inf() > std::max(p[0], q[0]) ||
                                v.sup() < std::min(p[1], q[1]) || v.inf() > std::max(p[1], q[1]));
        if (pa == qa && !nearEdge) continue;
        // The point's side of the edge's line (positive: left of p -> q).
        const Iv cr =
            (Iv(q[0]) - Iv(p[0])) * (v - Iv(p[1])) - (Iv(q[1]) - Iv(p[1])) * (u - Iv(p[0]));
        const bool pos = cr.inf() > 0, neg = cr.sup() < 0;
        if (!pos && !neg) return Decided::Unknown;  // maybe on the edge
        // The edge crosses the ray (to the right of the point) when it goes up with the point
        // on its left, or down with the point on its right.
        if (pa != qa && (qa ? pos : neg)) inside = !inside;
    }
    return inside ? Decided::Yes : Decided::No;
}

}  // namespace

Decided crossesFiltered(const PolygonFilter& f, const IvPoint& a, const IvPoint& b) {
    CGAL::Protect_FPU_rounding<true> guard;
    const Iv sa = f.a * a.x + f.b * a.y + f.c * a.z + f.d;
    const Iv sb = f.a * b.x + f.b * b.y + f.c * b.z + f.d;
    // +1, -1, 0 when certain, 2 when the interval straddles zero.
    auto sign = [](const Iv& v) {
        if (v.inf() > 0) return 1;
        if (v.sup() < 0) return -1;
        return v.inf() == 0 && v.sup() == 0 ? 0 : 2;
    };
    const int ga = sign(sa), gb = sign(sb);
    if (ga == 0 || gb == 0) return Decided::No;  // an end on the plane: no crossing
    if (ga == 2 || gb == 2) return Decided::Unknown;
    if (ga == gb) return Decided::No;
    const Iv t = sa / (sa - sb);
    const Iv x = a.x + t * (b.x - a.x), y = a.y + t * (b.y - a.y), z = a.z + t * (b.z - a.z);
    const Iv& u = f.dropAxis == 0 ? y : (f.dropAxis == 1 ? z : x);
    const Iv& v = f.dropAxis == 0 ? z : (f.dropAxis == 1 ? x : y);
    if (u.sup() < f.lo0 || u.inf() > f.hi0 || v.sup() < f.lo1 || v.inf() > f.hi1)
        return Decided::No;
    if (!f.convex) return insideByCrossings(f, u, v);
    // Convex and counter-clockwise: strictly inside iff strictly left of every edge.
    bool inside = true;
    const size_t n = f.outline.size();
    for (size_t i = 0; i < n; ++i) {
        const auto& p = f.outline[i];
        const auto& q = f.outline[(i + 1) % n];
        // Differences as intervals: a double subtraction would round.
        const Iv cr =
            (Iv(q[0]) - Iv(p[0])) * (v - Iv(p[1])) - (Iv(q[1]) - Iv(p[1])) * (u - Iv(p[0]));
        if (cr.sup() <= 0) return Decided::No;
        if (!(cr.inf() > 0)) inside = false;
    }
    return inside ? Decided::Yes : Decided::Unknown;
}

}  // namespace dmesh::exact
