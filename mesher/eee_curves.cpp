#include "eee_curves.h"

#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <tuple>
#include <unordered_map>

namespace dmesh::exact {

namespace {

// Sampling runs in long double: it only decides where to put polyline vertices and where the
// valid intervals end between exact bounds; every vertex is then computed exactly.
using Real = long double;

struct V3 {
    Real x = 0, y = 0, z = 0;
};
V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(Real s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
Real dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Real norm(const V3& a) { return std::sqrt(dot(a, a)); }

V3 toV3(const std::array<double, 3>& p) { return {p[0], p[1], p[2]}; }

struct PlaneD {
    V3 n;
    Real d = 0;
    Real eval(const V3& p) const { return dot(n, p) + d; }
};
PlaneD toPlaneD(const Plane3& p) {
    const auto d = toDouble(p);
    return {{d[0], d[1], d[2]}, d[3]};
}

FT evalPlane(const Plane3& p, const Point3& q) {
    return p.a() * q.x() + p.b() * q.y() + p.c() * q.z() + p.d();
}

/// One (light edge, edge, edge) triple in long double.
struct Triple {
    V3 q1, q2, a1, b1, a2, b2;
    PlaneD rec, light;
    Real lightNorm = 0;                  ///< norm(light.n)
    std::vector<PlaneD> faces1, faces2;  ///< face planes of e1, e2 (not two: always silhouette)
    V3 lo, hi;                           ///< the receiver's box, padded
    /// Three occluder edges: q1q2 is the occluder edge e0 (not on the light), the line through
    /// L(t) must also cross e0 and reach the light polygon's interior (outline `light2` in the
    /// chart dropping axis `drop`), and e0 must be a silhouette along it (faces0).
    bool viaOccluder = false;
    std::vector<PlaneD> faces0;
    std::vector<std::array<Real, 2>> light2;
    int drop = 0;
    /// The receiver's outline in the chart dropping axis `recDrop`, when it has few vertices
    /// (else empty): the cheap rejection then asks for R(t) inside it (see outlineCrossings).
    std::vector<std::array<Real, 2>> rec2;
    int recDrop = 0;
    /// Validity for any receiver (see tripleLives): the conditions on the receiver are left out.
    bool anyReceiver = false;
};

/// The outline of polygon p (input doubles) in the chart dropping axis `drop`.
std::vector<std::array<Real, 2>> outline2(const ExactScene& s, const Polygon& p, int drop) {
    const int u = drop == 0 ? 1 : 0, v = drop == 2 ? 1 : 2;
    std::vector<std::array<Real, 2>> out;
    for (int vid : p.vertices) out.push_back({s.pointsD[vid][u], s.pointsD[vid][v]});
    return out;
}

/// The receiver's outline for the cheap rejection (Triple::rec2): up to this many vertices.
constexpr size_t kOutlineRejection = 12;

/// The axis a chart of a plane with normal n drops (its largest component).
int dropOf(const V3& n) {
    const Real ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
    return ax >= ay && ax >= az ? 0 : ay >= az ? 1 : 2;
}

/// Whether p is inside the outline (in the chart dropping axis `drop`), by crossing parity.
bool insideOutline(const std::vector<std::array<Real, 2>>& outline, int drop, const V3& p) {
    const int u = drop == 0 ? 1 : 0, v = drop == 2 ? 1 : 2;
    const Real c[3] = {p.x, p.y, p.z};
    const Real x = c[u], y = c[v];
    bool in = false;
    for (size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
        const auto& a = outline[i];
        const auto& b = outline[j];
        if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0])
            in = !in;
    }
    return in;
}

bool insideLight(const Triple& g, const V3& p) { return insideOutline(g.light2, g.drop, p); }

struct Sample {
    bool valid = false;
    V3 r;                 ///< R(t), on the receiver plane
    Real s1 = 0, s2 = 0;  ///< line parameters of the crossings with e1, e2 (0 at the light)
    Real s0 = 0;          ///< ... with e0 (three occluder edges; 0 on a light edge)
    /// Invalid by a condition that keeps its value between two consecutive bounds of t (see
    /// traceTriple): L(t) on the wrong side of the receiver's or a face's plane, or the line
    /// missing an edge between its ends. Then every t between those bounds is invalid.
    bool steady = false;
};

bool silhouetteFrom(const std::vector<PlaneD>& faces, const V3& p) {
    if (faces.size() != 2) return true;
    const Real f0 = faces[0].eval(p), f1 = faces[1].eval(p);
    return f0 == 0 || f1 == 0 || (f0 > 0) != (f1 > 0);
}

/// The critical line through L(t) and its validity (see eeeCurves), in long double. With
/// `lightSteady`, a line missing the light counts as steady (see outlineCrossings: the caller's
/// bounds include those where the line crosses the light's outline).
Sample evaluate(const Triple& g, Real t, bool lightSteady = false) {
    Sample out;
    if (!(t >= 0 && t <= 1)) return out;
    const V3 P = g.q1 + t * (g.q2 - g.q1);
    // On a light edge the line starts at P: its conditions on P alone first (they are cheap).
    if (!g.viaOccluder && ((!g.anyReceiver && !(g.rec.eval(P) > 0)) ||
                           !silhouetteFrom(g.faces1, P) || !silhouetteFrom(g.faces2, P))) {
        out.steady = true;
        return out;
    }
    const V3 n1 = cross(g.a1 - P, g.b1 - P), n2 = cross(g.a2 - P, g.b2 - P);
    V3 d = cross(n1, n2);
    const Real dn = norm(d);
    if (!(dn > 1e-14L * norm(n1) * norm(n2))) return out;
    // The line's origin on the light: L(t) itself on a light edge, else where the line through
    // P = L(t) on e0 meets the light's plane, inside the light.
    V3 L = P;
    if (g.viaOccluder) {
        const Real hd = dot(g.light.n, d);
        if (!(std::abs(hd) > 1e-12L * dn * g.lightNorm)) return out;
        L = P + (-g.light.eval(P) / hd) * d;
        if (!insideLight(g, L)) {
            out.steady = lightSteady;
            return out;
        }
    }
    Real dl = dot(d, g.light.n);
    if (dl < 0) {
        d = Real(-1) * d;
        dl = -dl;
    }
    if (!(dl > 1e-12L * dn * g.lightNorm)) return out;  // must go to the light's front
    // The line's parameter at the receiver's plane (no bound for any receiver).
    Real sR = HUGE_VALL;
    if (!g.anyReceiver) {
        const Real hL = g.rec.eval(L), hd = dot(g.rec.n, d);
        if (!(hL > 0) || !(hd < 0)) return out;
        sR = -hL / hd;
    }
    auto crosses = [&](const V3& a, const V3& b, Real& s) {
        const V3 e = b - a, w = a - L, dxe = cross(d, e);
        const Real den = dot(dxe, dxe);
        if (!(den > 0)) return false;
        s = dot(cross(w, e), dxe) / den;
        const Real u = dot(cross(w, d), dxe) / den;
        if (!(u >= 0 && u <= 1)) {
            out.steady = true;
            return false;
        }
        return s > 0 && s < sR;
    };
    if (!crosses(g.a1, g.b1, out.s1) || !crosses(g.a2, g.b2, out.s2)) return out;
    if (!silhouetteFrom(g.faces1, L) || !silhouetteFrom(g.faces2, L)) return out;
    if (g.viaOccluder) {
        out.s0 = dot(P - L, d) / dot(d, d);
        if (!(out.s0 > 0 && out.s0 < sR) || !silhouetteFrom(g.faces0, L)) return out;
    }
    if (g.anyReceiver) {
        out.valid = true;
        return out;
    }
    out.r = L + sR * d;
    if (out.r.x < g.lo.x || out.r.y < g.lo.y || out.r.z < g.lo.z || out.r.x > g.hi.x ||
        out.r.y > g.hi.y || out.r.z > g.hi.z)
        return out;
    out.valid = true;
    return out;
}

Real distanceToSegment(const V3& p, const V3& a, const V3& b) {
    const V3 ab = b - a;
    const Real len2 = dot(ab, ab);
    Real u = len2 > 0 ? dot(p - a, ab) / len2 : 0;
    u = std::clamp(u, Real(0), Real(1));
    return norm(p - (a + u * ab));
}

/// Parameter of the polyline: the t used for sampling, and the exact t of the vertex.
struct Knot {
    double t;  ///< where to evaluate in long double
    FT exact;  ///< the vertex is R(exact)
};

/// Appends to `knots` the interior knots of [a, b] (a, b valid) that keep the chordal deviation
/// of R below `tol`.
/// The dyadic rational with the fewest bits in the middle half of (ta, tb): the bit size of
/// R(t) grows with that of t, and exact predicates on the receiver's points with it.
double shortDyadic(double ta, double tb) {
    const double mid = 0.5 * (ta + tb);
    for (int k = 1; k < 60; ++k) {
        const double step = std::ldexp(1.0, -k);
        const double t = std::round(mid / step) * step;
        if (t > ta + 0.25 * (tb - ta) && t < tb - 0.25 * (tb - ta)) return t;
    }
    return mid;
}

void subdivide(const Triple& g, double ta, const V3& ra, double tb, const V3& rb, Real tol,
               int depth, std::vector<Knot>& knots) {
    const double tm = shortDyadic(ta, tb);
    if (!(tm > ta && tm < tb) || depth > 40) return;
    const Sample sm = evaluate(g, tm);
    if (!sm.valid) return;  // an invalid island the sampling missed: keep the chord
    Real dev = distanceToSegment(sm.r, ra, rb);
    if (depth < 3)  // the first levels also look at the quarter points
        for (double f : {0.25, 0.75}) {
            const Sample sq = evaluate(g, ta + f * (tb - ta));
            if (sq.valid) dev = std::max(dev, distanceToSegment(sq.r, ra, rb));
        }
    if (!(dev > tol)) return;
    subdivide(g, ta, ra, tm, sm.r, tol, depth + 1, knots);
    knots.push_back({tm, FT(tm)});
    subdivide(g, tm, sm.r, tb, rb, tol, depth + 1, knots);
}

/// Bisection in double between a valid and an invalid t: the valid side of the boundary.
double boundary(const Triple& g, double valid, double invalid) {
    for (int i = 0; i < 80; ++i) {
        const double m = 0.5 * (valid + invalid);
        if (m == valid || m == invalid) break;
        (evaluate(g, m).valid ? valid : invalid) = m;
    }
    // A nearby valid t with fewer bits (see shortDyadic): the bound is approximate anyway.
    for (int k = 8; k < 53; ++k) {
        const double step = std::ldexp(1.0, -k);
        const double t = std::round(valid / step) * step;
        if (std::abs(t - valid) < 1e-9 && evaluate(g, t).valid) return t;
    }
    return valid;
}

void addRootD(Real f0, Real f1, std::vector<Real>& ts) {
    if (f1 == 0) return;
    const Real t = -f0 / f1;
    if (t > 0 && t < 1) ts.push_back(t);
}

/// A chart point in double from its current interval: the centre and a radius that covers the
/// interval (conservative whatever the interval is).
struct DiscD {
    double x = 0, y = 0, r = 0;
};
DiscD discOf(const Point2& p) {
    const auto& a = p.approx();
    const double x = 0.5 * (a.x().inf() + a.x().sup()), y = 0.5 * (a.y().inf() + a.y().sup());
    const double hx = std::max(a.x().sup() - x, x - a.x().inf());
    const double hy = std::max(a.y().sup() - y, y - a.y().inf());
    return {x, y, std::sqrt(hx * hx + hy * hy) * (1 + 1e-15)};
}

/// The receiver's outline in double, to show cheaply that a chord lies inside it.
struct OutlineD {
    std::vector<DiscD> v;
    double margin = 0;  ///< covers the rounding of the tests and the outline's intervals

    explicit OutlineD(const Polygon& rec) {
        double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL}, r = 0;
        for (const Point2& p : rec.outline) {
            v.push_back(discOf(p));
            lo[0] = std::min(lo[0], v.back().x);
            lo[1] = std::min(lo[1], v.back().y);
            hi[0] = std::max(hi[0], v.back().x);
            hi[1] = std::max(hi[1], v.back().y);
            r = std::max(r, v.back().r);
        }
        margin = 1e-9 * std::hypot(hi[0] - lo[0], hi[1] - lo[1]) + r;
    }

    static double segmentDistance(double px, double py, double ax, double ay, double bx,
                                  double by) {
        const double ex = bx - ax, ey = by - ay, len2 = ex * ex + ey * ey;
        double u = len2 > 0 ? ((px - ax) * ex + (py - ay) * ey) / len2 : 0;
        u = std::clamp(u, 0.0, 1.0);
        return std::hypot(px - (ax + u * ex), py - (ay + u * ey));
    }

    /// True only when every point of every segment between the discs of p and q is strictly
    /// inside the outline: then the exact clip of chord pq is pq itself.
    bool holds(const DiscD& p, const DiscD& q) const {
        const double m = margin + std::max(p.r, q.r);
        if (!std::isfinite(m) || !std::isfinite(p.x + p.y + q.x + q.y)) return false;
        bool in = false;
        for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
            const DiscD &a = v[i], &b = v[j];
            // Crossing the chord (double orientations), or nearer to it than the margin.
            const double oa = (q.x - p.x) * (a.y - p.y) - (q.y - p.y) * (a.x - p.x);
            const double ob = (q.x - p.x) * (b.y - p.y) - (q.y - p.y) * (b.x - p.x);
            const double op = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
            const double oq = (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x);
            if ((oa > 0) != (ob > 0) && (op > 0) != (oq > 0)) return false;
            if (!(segmentDistance(p.x, p.y, a.x, a.y, b.x, b.y) > m) ||
                !(segmentDistance(q.x, q.y, a.x, a.y, b.x, b.y) > m) ||
                !(segmentDistance(a.x, a.y, p.x, p.y, q.x, q.y) > m) ||
                !(segmentDistance(b.x, b.y, p.x, p.y, q.x, q.y) > m))
                return false;
            // Crossing parity of p's horizontal ray (p is far from every edge).
            if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
                in = !in;
        }
        return in;
    }
};

/// Splits the 2D polyline into its parts inside the receiver (chords clipped exactly) and
/// appends them as curves.
void emitClipped(const Polygon& rec, const std::vector<Point2>& pts, const CurveGenerators& gen,
                 std::vector<Curve>& out) {
    const OutlineD outlineD(rec);
    Curve cur;
    cur.type = EdgeType::EEE;
    cur.gen = gen;
    auto flush = [&] {
        if (cur.points.size() >= 2) out.push_back(cur);
        cur.points.clear();
    };
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
        const Point2& p = pts[i];
        const Point2& q = pts[i + 1];
        if (p == q) continue;
        if (outlineD.holds(discOf(p), discOf(q))) {
            // The chord is inside: its clip is itself (the same points as the exact clip's).
            if (cur.points.empty() ||
                (!CGAL::identical(cur.points.back(), p) && cur.points.back() != p)) {
                flush();
                cur.points.push_back(p);
            }
            cur.points.push_back(q);
            continue;
        }
        for (const auto& [u0, u1] : clipLineToPolygon(rec.outline, p, q - p)) {
            const FT lo = CGAL::max(u0, FT(0)), hi = CGAL::min(u1, FT(1));
            if (!(lo < hi)) continue;
            const Point2 a = lo == 0 ? p : p + lo * (q - p);
            const Point2 b = hi == 1 ? q : p + hi * (q - p);
            // The previous chord's end is often the same point object as this one's start:
            // identity first (an exact comparison of a point with itself costs its exact value).
            if (cur.points.empty() ||
                (!CGAL::identical(cur.points.back(), a) && cur.points.back() != a)) {
                flush();
                cur.points.push_back(a);
            }
            cur.points.push_back(b);
        }
    }
    flush();
}

/// The lines from a light edge q1q2 through an edge ab, beyond ab, lie in four half-spaces: on
/// b's side of plane(q1, q2, a), on a's side of plane(q1, q2, b), and away from q2 (q1) across
/// plane(q1, a, b) (plane(q2, a, b)); and in front of the receiver. In double, with a margin.
struct ShadowWedge {
    std::vector<PlaneD> planes;  ///< X is inside when every eval(X) >= -margin
    Real margin = 0;

    ShadowWedge(const V3& q1, const V3& q2, const V3& a, const V3& b, const PlaneD& rec,
                Real scale) {
        margin = 1e-9L * scale;
        auto add = [&](const V3& p0, const V3& p1, const V3& p2, const V3& inside, bool flip) {
            V3 n = cross(p1 - p0, p2 - p0);
            const Real len = norm(n);
            if (!(len > 0)) return;  // degenerate: no constraint (conservative)
            n = (1 / len) * n;
            PlaneD pl{n, -dot(n, p0)};
            const Real side = pl.eval(inside);
            if (std::abs(side) <= margin) return;
            if ((side < 0) != flip) pl = {Real(-1) * pl.n, -pl.d};
            planes.push_back(pl);
        };
        add(q1, q2, a, b, false);
        add(q1, q2, b, a, false);
        add(q1, a, b, q2, true);
        add(q2, a, b, q1, true);
        const Real len = norm(rec.n);
        if (len > 0) planes.push_back({(1 / len) * rec.n, rec.d / len});
    }

    /// False only when no point of segment cd is inside.
    bool meets(const V3& c, const V3& d) const {
        Real lo = 0, hi = 1;
        for (const PlaneD& pl : planes) {
            const Real f0 = pl.eval(c) + margin, f1 = pl.eval(d) + margin;
            if (f0 < 0 && f1 < 0) return false;
            if (f0 < 0)
                lo = std::max(lo, f0 / (f0 - f1));
            else if (f1 < 0)
                hi = std::min(hi, f0 / (f0 - f1));
            if (hi < lo) return false;
        }
        return true;
    }
};

/// Exact data of one triple: the parametrised edge q1q2 (L(t) = q1 + t (q2 - q1)), the two
/// edges a1b1, a2b2 the lines meet, and the planes on which L(t) ends a valid range.
struct TripleExact {
    const Point3 *q1, *q2, *a1, *b1, *a2, *b2;
    std::vector<const Plane3*> planes;
    /// Per plane, three input vertices of its polygon that span it (in double, exact values):
    /// where L(t) crosses it is then found in long double from exact data.
    std::vector<std::array<V3, 3>> planeVertices;

    void addPlane(const EventContext& cx, int pid) {
        const ExactScene& s = cx.scene;
        planes.push_back(&s.polygons[size_t(pid)].plane);
        const auto& v = cx.filter(pid).span;
        planeVertices.push_back({toV3(s.pointsD[size_t(v[0])]), toV3(s.pointsD[size_t(v[1])]),
                                 toV3(s.pointsD[size_t(v[2])])});
    }
};

/// Polynomials in t of degree at most 3 (c[0] + c[1] t + ...): the products below never
/// exceed it.
using Poly = std::array<Real, 4>;
Poly operator+(const Poly& a, const Poly& b) {
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]};
}
Poly operator-(const Poly& a, const Poly& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]};
}
Poly operator*(const Poly& a, const Poly& b) {
    Poly r{};
    for (size_t i = 0; i < 4; ++i)
        for (size_t j = 0; i + j < 4; ++j) r[i + j] += a[i] * b[j];
    return r;
}
Poly constant(Real c) { return {c, 0, 0, 0}; }
Real at(const Poly& p, Real t) { return ((p[3] * t + p[2]) * t + p[1]) * t + p[0]; }
struct VP {
    Poly x, y, z;
};
VP operator-(const VP& a, const VP& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
VP operator*(const Poly& s, const VP& a) { return {s * a.x, s * a.y, s * a.z}; }
VP cross(const VP& a, const VP& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Poly dot(const V3& n, const VP& a) {
    return constant(n.x) * a.x + constant(n.y) * a.y + constant(n.z) * a.z;
}
VP constantV(const V3& v) { return {constant(v.x), constant(v.y), constant(v.z)}; }

/// Appends the roots of p in (0, 1) where it changes sign: between the roots of its
/// derivative, by regula falsi.
void signChanges(const Poly& p, std::vector<Real>& out) {
    const Real scale = std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2]), std::abs(p[3])});
    if (!(scale > 0) || !std::isfinite(scale)) return;
    std::vector<Real> cuts{0};
    // p' = 3 c3 t^2 + 2 c2 t + c1.
    const Real a = 3 * p[3], b = 2 * p[2], c = p[1];
    if (std::abs(a) > 1e-30L * scale) {
        const Real disc = b * b - 4 * a * c;
        if (disc >= 0) {
            const Real q = -0.5L * (b + std::copysign(std::sqrt(disc), b));
            for (Real r : {q / a, q != 0 ? c / q : Real(-1)})
                if (r > 0 && r < 1) cuts.push_back(r);
        }
    } else if (b != 0) {
        const Real r = -c / b;
        if (r > 0 && r < 1) cuts.push_back(r);
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.push_back(1);
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
        Real lo = cuts[i], hi = cuts[i + 1];
        Real flo = at(p, lo), fhi = at(p, hi);
        if (!((flo < 0 && fhi > 0) || (flo > 0 && fhi < 0))) continue;
        // Regula falsi, Illinois variant: superlinear, and the root stays bracketed.
        Real m = lo;
        int kept = 0;  // which end stayed last time: -1 lo, 1 hi
        for (int k = 0; k < 100; ++k) {
            Real next = (lo * fhi - hi * flo) / (fhi - flo);
            if (!(next > lo && next < hi)) next = 0.5L * (lo + hi);
            if (!(next > lo && next < hi)) break;
            const bool done = std::abs(next - m) <= 1e-15L;
            m = next;
            const Real fm = at(p, m);
            if (fm == 0 || done) break;
            if ((fm < 0) == (flo < 0)) {
                lo = m;
                flo = fm;
                if (kept == 1) fhi *= 0.5L;
                kept = 1;
            } else {
                hi = m;
                fhi = fm;
                if (kept == -1) flo *= 0.5L;
                kept = -1;
            }
        }
        out.push_back(m);
    }
}

/// Where the line through P(t) with direction d(t) meets a plane: N(t) / W(t), N a cubic and W
/// a quadratic in t for P linear and d quadratic.
struct PlaneTrace {
    VP N;
    Poly W;

    PlaneTrace(const VP& P, const VP& d, const PlaneD& pl) {
        W = dot(pl.n, d);
        N = W * P - (dot(pl.n, P) + constant(pl.d)) * d;
    }
    V3 at(Real t) const {
        const Real w = dmesh::exact::at(W, t);
        return {dmesh::exact::at(N.x, t) / w, dmesh::exact::at(N.y, t) / w,
                dmesh::exact::at(N.z, t) / w};
    }
};

/// The t in (0, 1) where the trace crosses a side of `outline` (in the chart dropping axis
/// `drop`) or runs off to infinity, sorted, in `ts`; false when the trace is outside the
/// outline between every two of them (tested at the middles).
bool outlineCrossings(const PlaneTrace& tr, int drop,
                      const std::vector<std::array<Real, 2>>& outline, std::vector<Real>& ts) {
    const int u = drop == 0 ? 1 : 0, v = drop == 2 ? 1 : 2;
    const Poly* Nc[3] = {&tr.N.x, &tr.N.y, &tr.N.z};
    const Poly &Nu = *Nc[u], &Nv = *Nc[v];
    ts.clear();
    signChanges(tr.W, ts);
    for (size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
        const auto& a = outline[j];
        const auto& b = outline[i];
        signChanges(constant(b[0] - a[0]) * (Nv - constant(a[1]) * tr.W) -
                        constant(b[1] - a[1]) * (Nu - constant(a[0]) * tr.W),
                    ts);
    }
    std::sort(ts.begin(), ts.end());
    bool any = false;
    Real prev = 0;
    for (size_t k = 0; k <= ts.size() && !any; ++k) {
        const Real t = k < ts.size() ? ts[k] : Real(1);
        if (t > prev && at(tr.W, 0.5L * (prev + t)) != 0)
            any = insideOutline(outline, drop, tr.at(0.5L * (prev + t)));
        prev = t;
    }
    return any;
}

/// False only when no line through a point of segment ab and a point of segment cd meets the
/// light's plane within the convex outline `target` (in the chart of the light's plane that
/// drops axis `drop`; two points: a segment), with a wide margin: every critical line of a
/// triple passes through each of its three edges and meets the light's plane on the light edge
/// or in the light. For A on ab and B on cd (where the light's plane function h differs) that
/// point is X = (h(A) B - h(B) A) / (h(A) - h(B)): with the sign of h(A) - h(B) the same at the
/// four corners, X runs over a region inside the convex hull of the images of the corners, which
/// is tested for a separating line with the target.
bool pairMayReach(const PlaneD& light, int drop, const V3& a, const V3& b, const V3& c, const V3& d,
                  const std::vector<std::array<Real, 2>>& target) {
    const Real h[4] = {light.eval(a), light.eval(b), light.eval(c), light.eval(d)};
    const V3* pts[4] = {&a, &b, &c, &d};
    const Real hMax = std::max({std::abs(h[0]), std::abs(h[1]), std::abs(h[2]), std::abs(h[3])});
    std::array<std::array<Real, 2>, 4> x;
    int sign = 0, n = 0;
    const int u = drop == 0 ? 1 : 0, v = drop == 2 ? 1 : 2;
    Real extent = 0;
    for (int i = 0; i < 2; ++i)
        for (int j = 2; j < 4; ++j) {
            const Real dh = h[i] - h[j];
            if (!(std::abs(dh) > 1e-2L * hMax)) return true;  // near parallel: no bound
            const int sg = dh > 0 ? 1 : -1;
            if (sign != 0 && sg != sign) return true;  // through infinity
            sign = sg;
            const V3 X = (1 / dh) * (h[i] * *pts[j] - h[j] * *pts[i]);
            const Real c3[3] = {X.x, X.y, X.z};
            x[size_t(n++)] = {c3[u], c3[v]};
            extent = std::max({extent, std::abs(c3[u]), std::abs(c3[v])});
        }
    for (const auto& t : target) extent = std::max({extent, std::abs(t[0]), std::abs(t[1])});
    if (!std::isfinite(extent)) return true;
    const Real margin = 1e-6L * extent;
    // A line through p and q with every point of `in` on its left (or on it) and every point of
    // `out` to its right by more than the margin separates them.
    auto separates = [&](const std::array<Real, 2>& p, const std::array<Real, 2>& q, const auto& in,
                         const auto& outside) {
        const Real ex = q[0] - p[0], ey = q[1] - p[1], len = std::sqrt(ex * ex + ey * ey);
        if (!(len > margin)) return false;
        auto side = [&](const std::array<Real, 2>& r) {
            return (ex * (r[1] - p[1]) - ey * (r[0] - p[0])) / len;
        };
        Real inMin = HUGE_VALL, outMax = -HUGE_VALL;
        for (const auto& r : in) inMin = std::min(inMin, side(r));
        for (const auto& r : outside) outMax = std::max(outMax, side(r));
        if (inMin >= -margin && outMax < -2 * margin) return true;
        Real inMax = -HUGE_VALL, outMin = HUGE_VALL;
        for (const auto& r : in) inMax = std::max(inMax, side(r));
        for (const auto& r : outside) outMin = std::min(outMin, side(r));
        return inMax <= margin && outMin > 2 * margin;
    };
    for (size_t i = 0; i < target.size(); ++i)
        if (separates(target[i], target[(i + 1) % target.size()], target, x)) return false;
    for (size_t i = 0; i < x.size(); ++i)
        for (size_t j = i + 1; j < x.size(); ++j)
            if (separates(x[i], x[j], x, target)) return false;
    return true;
}

/// False only when the triple has no critical line (pairMayReach on its pairs of edges).
bool tripleMayReach(const Triple& g) {
    const int drop = dropOf(g.light.n);
    if (!g.viaOccluder) {
        const int u = drop == 0 ? 1 : 0, v = drop == 2 ? 1 : 2;
        const Real c1[3] = {g.q1.x, g.q1.y, g.q1.z}, c2[3] = {g.q2.x, g.q2.y, g.q2.z};
        const std::vector<std::array<Real, 2>> edge{{c1[u], c1[v]}, {c2[u], c2[v]}};
        return pairMayReach(g.light, drop, g.a1, g.b1, g.a2, g.b2, edge);
    }
    return pairMayReach(g.light, drop, g.a1, g.b1, g.a2, g.b2, g.light2) &&
           pairMayReach(g.light, drop, g.q1, g.q2, g.a1, g.b1, g.light2) &&
           pairMayReach(g.light, drop, g.q1, g.q2, g.a2, g.b2, g.light2);
}

/// Bounds of the t-intervals where the line through L(t) and an end point of one edge meets
/// the other's line (appended to `ts`).
void endpointBoundsD(const Triple& g, std::vector<Real>& ts) {
    auto detD = [](const V3& p, const V3& q, const V3& r) { return dot(p, cross(q, r)); };
    for (const auto& [v, a, b] :
         {std::make_tuple(g.a1, g.a2, g.b2), std::make_tuple(g.b1, g.a2, g.b2),
          std::make_tuple(g.a2, g.a1, g.b1), std::make_tuple(g.b2, g.a1, g.b1)})
        addRootD(detD(g.q1 - v, a - v, b - v), detD(g.q2 - g.q1, a - v, b - v), ts);
}

/// L(t) and the critical line's direction d(t) = n1 x n2 as polynomials in t.
VP pointPoly(const Triple& g) {
    return {{g.q1.x, g.q2.x - g.q1.x, 0, 0},
            {g.q1.y, g.q2.y - g.q1.y, 0, 0},
            {g.q1.z, g.q2.z - g.q1.z, 0, 0}};
}
VP directionPoly(const Triple& g, const VP& P) {
    return cross(cross(constantV(g.a1) - P, constantV(g.b1) - P),
                 cross(constantV(g.a2) - P, constantV(g.b2) - P));
}

/// Samples per interval of the cheap rejection.
constexpr int kSamples = 24;

/// The cheap rejection in long double before any exact work: whether some sample of the
/// intervals between consecutive `bounds` is valid, and with `recTrace`, has R(t) in the
/// receiver's outline (outside it is then steady too: the bounds include where R(t) crosses
/// it). `samples` + 1 samples per interval.
bool anyValidSample(const Triple& g, const std::vector<Real>& bounds, const PlaneTrace* recTrace,
                    int samples) {
    // The middle sample first: invalid by a steady condition, it rules out its interval
    // (unless the interval is too short for its samples to tell its inside from its bounds).
    const int middle = samples / 2;
    for (size_t k = 0; k + 1 < bounds.size(); ++k) {
        auto tAt = [&](int m) {
            return bounds[k] + (m + Real(0.5)) / (samples + 1) * (bounds[k + 1] - bounds[k]);
        };
        auto useful = [&](int m) {
            const Sample sm = evaluate(g, tAt(m), true);
            const bool in =
                sm.valid && (!recTrace || insideOutline(g.rec2, g.recDrop, recTrace->at(tAt(m))));
            return std::make_pair(in, sm.steady || sm.valid);
        };
        const auto [in, steady] = useful(middle);
        if (in) return true;
        if (steady && bounds[k + 1] - bounds[k] > 1e-12L) continue;
        for (int m = 0; m <= samples; ++m)
            if (m != middle && useful(m).first) return true;
    }
    return false;
}

/// Whether some line of the triple may be valid for some receiver: the cheap rejection of
/// traceTriple without the conditions on the receiver (its plane, box and outline) and their
/// bounds, so that a triple it rejects has no valid sample for any receiver. It is the same
/// for every receiver, so it is asked once per light (EventContext::tripleMemo): a triple of
/// one light is met again on most receivers behind it.
bool tripleLives(Triple g) {
    g.anyReceiver = true;
    if (!tripleMayReach(g)) return false;
    std::vector<Real> rootsD{0, 1};
    endpointBoundsD(g, rootsD);
    for (const std::vector<PlaneD>* faces : {&g.faces1, &g.faces2})
        for (const PlaneD& pl : *faces)
            addRootD(pl.eval(g.q1), pl.eval(g.q2) - pl.eval(g.q1), rootsD);
    if (g.viaOccluder) {
        addRootD(g.light.eval(g.q1), g.light.eval(g.q2) - g.light.eval(g.q1), rootsD);
        const VP P = pointPoly(g);
        std::vector<Real> ts;
        if (!outlineCrossings(PlaneTrace(P, directionPoly(g, P), g.light), g.drop, g.light2, ts))
            return false;
        rootsD.insert(rootsD.end(), ts.begin(), ts.end());
    }
    std::sort(rootsD.begin(), rootsD.end());
    return anyValidSample(g, rootsD, nullptr, kSamples);
}

/// One triple (see eeeCurves): the valid t-ranges (exact bounds where a condition is linear in
/// t: `x.planes` in exact arithmetic and `planesD` in long double, the lines through an end point
/// of one edge, the crossings of the edges with the receiver plane; bisection elsewhere), sampled
/// until the chordal deviation is below `tol`, every vertex R(t) exact; chords clipped to the
/// receiver. `genOf` names the generators from the last valid sample (their order along the
/// line). True when some curve piece was appended.
bool traceTriple(const Polygon& rec, const Triple& g, const TripleExact& x,
                 const std::vector<PlaneD>& planesD, Real tol,
                 const std::function<CurveGenerators(const Sample&)>& genOf,
                 std::vector<Curve>& out) {
    const Point3 &q1 = *x.q1, &q2 = *x.q2, &a1 = *x.a1, &b1 = *x.b1, &a2 = *x.a2, &b2 = *x.b2;
    const size_t before = out.size();
    if (!tripleMayReach(g)) return false;
    // Bounds of the t-intervals where the linear conditions keep one value: the line through
    // L(t) and an end point of one edge meets the other's line; L(t) on one of the planes.
    auto detD = [](const V3& p, const V3& q, const V3& r) { return dot(p, cross(q, r)); };
    std::vector<Real> rootsD{0, 1};
    endpointBoundsD(g, rootsD);
    for (const auto& [a, b, c, d] :
         {std::make_tuple(g.a1, g.b1, g.a2, g.b2), std::make_tuple(g.a2, g.b2, g.a1, g.b1)}) {
        const Real ha = g.rec.eval(a), hb = g.rec.eval(b);
        if (!((ha < 0 && hb > 0) || (ha > 0 && hb < 0))) continue;
        const V3 xp = a + (ha / (ha - hb)) * (b - a);
        addRootD(detD(g.q1 - xp, c - xp, d - xp), detD(g.q2 - g.q1, c - xp, d - xp), rootsD);
    }
    for (const auto& pl : planesD) addRootD(pl.eval(g.q1), pl.eval(g.q2) - pl.eval(g.q1), rootsD);
    // L(t) and the line's direction d(t) = n1 x n2 as polynomials in t, made when a trace on
    // the light's or the receiver's plane is asked for.
    const VP P = pointPoly(g);
    std::optional<VP> dir;
    auto traceOn = [&](const PlaneD& pl) {
        if (!dir) dir = directionPoly(g, P);
        return PlaneTrace(P, *dir, pl);
    };
    std::vector<Real> ts;
    // Three occluder edges: where the line crosses the light's outline, so that a line missing
    // the light rules out its interval as a steady condition does; no curve when it misses the
    // light at every t.
    if (g.viaOccluder) {
        if (!outlineCrossings(traceOn(g.light), g.drop, g.light2, ts)) return false;
        rootsD.insert(rootsD.end(), ts.begin(), ts.end());
    }
    std::sort(rootsD.begin(), rootsD.end());
    // Cheap rejection in long double before any exact work.
    std::optional<PlaneTrace> recTrace;
    auto anyUseful = [&] {
        return anyValidSample(g, rootsD, recTrace ? &*recTrace : nullptr, kSamples);
    };
    if (!anyUseful()) return false;
    // A valid line: then whether its R(t) reaches the receiver's outline (few vertices), which
    // many triples of a small receiver (its box is all the samples look at) never do.
    if (!g.rec2.empty()) {
        recTrace = traceOn(g.rec);
        if (!outlineCrossings(*recTrace, g.recDrop, g.rec2, ts)) return false;
        rootsD.insert(rootsD.end(), ts.begin(), ts.end());
        std::sort(rootsD.begin(), rootsD.end());
        if (!anyUseful()) return false;
    }

    // The same bounds exactly, each with its value in long double from the double data (what
    // the samples start from: no exact value is made for a bound that no curve ends at).
    struct Root {
        FT t;
        double approx;
        bool stable = false;  ///< approx is the exact value's double
        double err = 0;       ///< approx is within err of t
    };
    std::vector<Root> roots{{FT(0), 0.0, true, 0.0}, {FT(1), 1.0, true, 0.0}};
    // A bound t = -f0 / f1 in (0, 1), with f0d and f1d: f0 and f1 in long double, both within
    // err of them. A bound whose long double value may be off by more than 1e-12 takes its
    // exact value's double at once.
    auto pushRoot = [&](const FT& t, Real f0d, Real f1d, Real err) {
        const Real td = std::clamp(-f0d / f1d, Real(0), Real(1));
        const Real errT = err * 2 / std::abs(f1d);
        if (std::abs(f1d) > 2 * err && std::isfinite(td) && errT < 1e-9L)
            roots.push_back({t, double(td), false, double(errT)});
        else
            roots.push_back({t, toDoubleStable(t), true, 0.0});
    };
    // The root t = -f0 / f1 of f0 + t f1, when it lies in (0, 1).
    auto addRootX = [&](const FT& f0, const FT& f1, Real f0d, Real f1d, Real err) {
        if (CGAL::sign(f1) == CGAL::ZERO) return;
        const FT t = -f0 / f1;
        if (CGAL::sign(t) != CGAL::POSITIVE || !(t < 1)) return;
        pushRoot(t, f0d, f1d, err);
    };
    // The bounds from planes through input points are kept when the plane strictly separates
    // q1 and q2, told by orientations of input points (filtered predicates): f1 is often exactly
    // zero (a light edge parallel to a plane), which the lazy f1 finds only by evaluating itself
    // exactly.
    {
        const std::array<std::tuple<const Point3*, const Point3*, const Point3*>, 4> vx{
            std::make_tuple(&a1, &a2, &b2), std::make_tuple(&b1, &a2, &b2),
            std::make_tuple(&a2, &a1, &b1), std::make_tuple(&b2, &a1, &b1)};
        const std::array<std::tuple<V3, V3, V3>, 4> vd{
            std::make_tuple(g.a1, g.a2, g.b2), std::make_tuple(g.b1, g.a2, g.b2),
            std::make_tuple(g.a2, g.a1, g.b1), std::make_tuple(g.b2, g.a1, g.b1)};
        for (size_t i = 0; i < vx.size(); ++i) {
            const auto& [v, a, b] = vx[i];
            const auto& [vD, aD, bD] = vd[i];
            // f(x) = (x - v) . ((a - v) x (b - v)) has the sign of orientation(v, a, b, x).
            const int s1 = int(CGAL::orientation(*v, *a, *b, q1));
            const int s2 = int(CGAL::orientation(*v, *a, *b, q2));
            if (s1 * s2 >= 0) continue;  // no root strictly inside (0, 1)
            const Vector3 c = CGAL::cross_product(*a - *v, *b - *v);
            const Real err =
                1e-17L * (norm(g.q1 - vD) + norm(g.q2 - g.q1)) * norm(aD - vD) * norm(bD - vD);
            pushRoot(-((q1 - *v) * c) / ((q2 - q1) * c), detD(g.q1 - vD, aD - vD, bD - vD),
                     detD(g.q2 - g.q1, aD - vD, bD - vD), err);
        }
    }
    // Where an edge crosses the receiver's plane, the line through the crossing point ends the
    // valid part exactly there (on the D0 curve of that contact).
    {
        const std::array<std::tuple<const Point3*, const Point3*, const Point3*, const Point3*>, 2>
            ex{std::make_tuple(&a1, &b1, &a2, &b2), std::make_tuple(&a2, &b2, &a1, &b1)};
        const std::array<std::tuple<V3, V3, V3, V3>, 2> ed{std::make_tuple(g.a1, g.b1, g.a2, g.b2),
                                                           std::make_tuple(g.a2, g.b2, g.a1, g.b1)};
        for (size_t i = 0; i < ex.size(); ++i) {
            const auto& [a, b, c, d] = ex[i];
            const FT ha = evalPlane(rec.plane, *a), hb = evalPlane(rec.plane, *b);
            if (CGAL::sign(ha) * CGAL::sign(hb) >= 0) continue;
            const Point3 xp = *a + (ha / (ha - hb)) * (*b - *a);
            const Vector3 cr = CGAL::cross_product(*c - xp, *d - xp);
            const auto& [aD, bD, cD, dD] = ed[i];
            const Real haD = g.rec.eval(aD), hbD = g.rec.eval(bD);
            const Real w = haD != hbD ? haD / (haD - hbD) : Real(0.5);
            const V3 xpD = aD + w * (bD - aD);
            // (rare: the exact value's double at once)
            addRootX((q1 - xp) * cr, (q2 - q1) * cr, detD(g.q1 - xpD, cD - xpD, dD - xpD),
                     detD(g.q2 - g.q1, cD - xpD, dD - xpD), HUGE_VALL);
        }
    }
    for (size_t i = 0; i < x.planes.size(); ++i) {
        const Plane3* pl = x.planes[i];
        const int s1 = int(pl->oriented_side(q1)), s2 = int(pl->oriented_side(q2));
        if (s1 * s2 >= 0) continue;  // no root strictly inside (0, 1)
        const FT f0 = evalPlane(*pl, q1);
        const auto& [p0, p1, p2] = x.planeVertices[i];
        const Real err =
            1e-17L * (norm(g.q1 - p0) + norm(g.q2 - g.q1)) * norm(p1 - p0) * norm(p2 - p0);
        pushRoot(-f0 / (evalPlane(*pl, q2) - f0), detD(g.q1 - p0, p1 - p0, p2 - p0),
                 detD(g.q2 - g.q1, p1 - p0, p2 - p0), err);
    }
    std::sort(roots.begin(), roots.end(), [](const Root& u, const Root& v) { return u.t < v.t; });
    {
        // Equal bounds are one, with the best of their values.
        size_t n = 0;
        for (size_t k = 0; k < roots.size(); ++k) {
            if (n > 0 && roots[n - 1].t == roots[k].t) {
                Root& r = roots[n - 1];
                if (roots[k].stable || (!r.stable && roots[k].err < r.err)) r = roots[k];
                continue;
            }
            roots[n++] = roots[k];
        }
        roots.resize(n);
    }
    // The first and last samples of an interval are 1e-9 of its width inside its bounds: a bound
    // whose long double value may be off by a sizeable part of that takes its exact double.
    for (size_t k = 0; k < roots.size(); ++k) {
        Root& r = roots[k];
        if (r.stable) continue;
        double width = HUGE_VAL;
        if (k > 0) width = std::min(width, r.approx - roots[k - 1].approx);
        if (k + 1 < roots.size()) width = std::min(width, roots[k + 1].approx - r.approx);
        if (!(r.err < 1e-13 * width)) {
            r.approx = toDoubleStable(r.t);
            r.stable = true;
        }
    }

    // Valid runs of t, each a list of knots.
    std::vector<std::vector<Knot>> runs;
    Sample lastValid;
    // A bound's double from its exact value, made only for the bounds of intervals that look
    // too short to tell from their long double values.
    auto stable = [&](Root& r) {
        if (!r.stable) {
            r.approx = toDoubleStable(r.t);
            r.stable = true;
        }
    };
    std::vector<Knot> samples;
    std::vector<Sample> ev;
    // Samples of [t0, t1]; the end points stand for the exact bounds, evaluated just inside.
    auto sampleInterval = [&](double t0, double t1, size_t k) {
        samples.clear();
        ev.clear();
        samples.push_back({t0 + 1e-9 * (t1 - t0), roots[k].t});
        for (int m = 1; m < kSamples; ++m) {
            const double t = t0 + (t1 - t0) * m / kSamples;
            samples.push_back({t, FT(t)});
        }
        samples.push_back({t1 - 1e-9 * (t1 - t0), roots[k + 1].t});
        // The middle sample first: invalid by a steady condition, so are all.
        const size_t middle = samples.size() / 2;
        const Sample sm = evaluate(g, samples[middle].t);
        if (!sm.valid && sm.steady) {
            ev.assign(samples.size(), sm);
            return false;
        }
        bool anyValid = false;
        for (size_t m = 0; m < samples.size(); ++m) {
            ev.push_back(m == middle ? sm : evaluate(g, samples[m].t));
            anyValid |= ev.back().valid;
        }
        return anyValid;
    };
    for (size_t k = 0; k + 1 < roots.size(); ++k) {
        // With the bounds' long double values (within 1e-13 of the interval's width of the exact
        // ones, see above), or their exact values' doubles where the interval looks too short.
        double t0 = roots[k].approx, t1 = roots[k + 1].approx;
        if (!(t1 - t0 > 1e-12)) {
            stable(roots[k]);
            stable(roots[k + 1]);
            t0 = roots[k].approx;
            t1 = roots[k + 1].approx;
            if (!(t1 - t0 > 1e-12)) continue;  // too short to carry a curve
        }
        if (!sampleInterval(t0, t1, k)) continue;
        std::vector<Knot> run;
        for (size_t m = 0; m < samples.size(); ++m) {
            if (ev[m].valid) {
                lastValid = ev[m];
                if (run.empty() && m > 0) {
                    const double tb = boundary(g, samples[m].t, samples[m - 1].t);
                    run.push_back({tb, FT(tb)});
                }
                if (run.empty() || run.back().t != samples[m].t) run.push_back(samples[m]);
                continue;
            }
            if (!run.empty()) {
                const double tb = boundary(g, samples[m - 1].t, samples[m].t);
                if (tb != run.back().t) run.push_back({tb, FT(tb)});
                runs.push_back(std::move(run));
                run.clear();
            }
        }
        if (!run.empty()) runs.push_back(std::move(run));
    }
    if (!lastValid.valid) return false;
    const CurveGenerators gen = genOf(lastValid);

    for (const auto& run : runs) {
        if (run.size() < 2) continue;
        // Polyline knots: the run's ends, refined until the chords follow the conic.
        std::vector<Knot> knots{run.front()};
        const Knot& last = run.back();
        subdivide(g, run.front().t, evaluate(g, run.front().t).r, last.t, evaluate(g, last.t).r,
                  tol, 0, knots);
        knots.push_back(last);
        std::vector<Point2> pts;
        for (const Knot& kn : knots)
            if (auto r = eeeChartPoint(q1, q2, a1, b1, a2, b2, rec.proj, kn.exact)) {
                const Point2& p = *r;
                if (pts.empty() || pts.back() != p) pts.push_back(p);
            }
        emitClipped(rec, pts, gen, out);
    }
    return out.size() > before;
}

bool shareVertex(const Edge& e, const Edge& f) {
    return e.a == f.a || e.a == f.b || e.b == f.a || e.b == f.b;
}

bool shareFace(const Edge& e, const Edge& f) {
    for (int p : e.polygons)
        if (std::find(f.polygons.begin(), f.polygons.end(), p) != f.polygons.end()) return true;
    return false;
}

}  // namespace

std::vector<double> cubicSignChanges(const std::array<double, 4>& c) {
    std::vector<Real> ts;
    signChanges({c[0], c[1], c[2], c[3]}, ts);
    std::sort(ts.begin(), ts.end());
    return std::vector<double>(ts.begin(), ts.end());
}

bool eeePairMayReachLight(const std::array<double, 4>& light, const std::array<double, 3>& a,
                          const std::array<double, 3>& b, const std::array<double, 3>& c,
                          const std::array<double, 3>& d,
                          const std::vector<std::array<double, 3>>& target) {
    const PlaneD pl{{light[0], light[1], light[2]}, light[3]};
    const int drop = dropOf(pl.n);
    const int u = drop == 0 ? 1 : 0, v = drop == 2 ? 1 : 2;
    std::vector<std::array<Real, 2>> t2;
    for (const auto& p : target) t2.push_back({p[size_t(u)], p[size_t(v)]});
    return pairMayReach(pl, drop, toV3(a), toV3(b), toV3(c), toV3(d), t2);
}

std::optional<Point3> eeePoint(const Point3& q1, const Point3& q2, const Point3& a1,
                               const Point3& b1, const Point3& a2, const Point3& b2,
                               const Plane3& plane, const FT& t) {
    const Point3 L = q1 + t * (q2 - q1);
    const Vector3 n1 = CGAL::cross_product(a1 - L, b1 - L);
    const Vector3 n2 = CGAL::cross_product(a2 - L, b2 - L);
    const Vector3 d = CGAL::cross_product(n1, n2);
    const FT hd = plane.orthogonal_vector() * d;
    if (CGAL::sign(hd) == CGAL::ZERO) return std::nullopt;
    return L + (-evalPlane(plane, L) / hd) * d;
}

void eeeCurves(const EventContext& cx, int receiver, int light,
               const std::vector<std::pair<int, int>>& edges, const EventOptions& options,
               EventCounters& counters, std::vector<Curve>& out) {
    const ExactScene& s = cx.scene;
    Poller poller(options.poll);
    const Polygon& rec = s.polygons[receiver];
    const Polygon& lit = s.polygons[light];
    const Real tol = Real(options.eeeTolerance) * Real(rec.box.diagonal());
    const Real scale = Real(s.bounds.diagonal());
    Triple g;
    g.rec = toPlaneD(rec.plane);
    g.light = toPlaneD(lit.plane);
    g.lightNorm = norm(g.light.n);
    if (rec.vertices.size() <= kOutlineRejection) {
        g.recDrop = dropOf(g.rec.n);
        g.rec2 = outline2(s, rec, g.recDrop);
    }
    {
        const double pad = 0.02 * rec.box.diagonal();
        g.lo = {rec.box.lo[0] - pad, rec.box.lo[1] - pad, rec.box.lo[2] - pad};
        g.hi = {rec.box.hi[0] + pad, rec.box.hi[1] + pad, rec.box.hi[2] + pad};
    }
    auto facePlanes = [&](const Edge& e) {
        std::vector<PlaneD> f;
        for (int p : e.polygons) f.push_back(toPlaneD(s.polygons[p].plane));
        return f;
    };

    for (int leid : lit.edges) {
        const Edge& le = s.edges[leid];
        const Point3& q1 = s.points[le.a];
        const Point3& q2 = s.points[le.b];
        if (cx.side(receiver, le.a) <= 0 && cx.side(receiver, le.b) <= 0) continue;
        const std::vector<std::array<double, 3>> from{s.pointsD[le.a], s.pointsD[le.b]};
        // Every critical line runs from the light edge to the receiver: in the hull of both.
        std::vector<std::array<double, 3>> shaftPoints = hullPoints(s, rec);
        shaftPoints.insert(shaftPoints.end(), from.begin(), from.end());
        const HullD shaft = HullD::of(shaftPoints, s.bounds.diagonal());
        // Edges that can be tangent to a line through the light edge, with their shadow boxes.
        struct Cand {
            int eid, oid;
            Box3 box, shadow;
        };
        std::vector<Cand> cands;
        for (const auto& [eid, oid] : edges) {
            const Edge& e = s.edges[eid];
            if (!shaft.meets(s.pointsD[e.a], s.pointsD[e.b])) continue;
            if (!cx.silhouette(e, {le.a, le.b})) continue;
            Cand c{eid, oid, {}, {}};
            c.box.add(s.pointsD[e.a]);
            c.box.add(s.pointsD[e.b]);
            c.box = c.box.padded();
            c.shadow = shadowBox(s, rec, from, {s.pointsD[e.a], s.pointsD[e.b]});
            cands.push_back(c);
        }
        g.q1 = toV3(s.pointsD[le.a]);
        g.q2 = toV3(s.pointsD[le.b]);
        // Per candidate, shared by its pairs: its shadow wedge from the light edge and its face
        // planes in double.
        std::vector<ShadowWedge> wedges;
        std::vector<std::vector<PlaneD>> facesOf;
        wedges.reserve(cands.size());
        facesOf.reserve(cands.size());
        for (const Cand& c : cands) {
            const Edge& e = s.edges[c.eid];
            wedges.emplace_back(g.q1, g.q2, toV3(s.pointsD[e.a]), toV3(s.pointsD[e.b]), g.rec,
                                scale);
            facesOf.push_back(facePlanes(e));
        }
        // The pairs with one edge in the other's shadow box, from a box tree of the candidates
        // (not a scan of all pairs), visited in increasing (i, j) as a scan would.
        std::vector<std::pair<int, int>> pairs;
        {
            std::vector<Box3> boxes;
            for (const Cand& c : cands) boxes.push_back(c.box);
            const BoxTree candTree(std::move(boxes));
            for (int i = 0; i < int(cands.size()); ++i)
                for (int j : candTree.query(cands[i].shadow))
                    if (j != i) pairs.emplace_back(std::min(i, j), std::max(i, j));
            std::sort(pairs.begin(), pairs.end());
            pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
        }
        forEachInOrder(
            pairs.size(), 8, out, counters, poller,
            [&](size_t item, std::vector<Curve>& into, EventCounters& tally, Poller& ticker) {
                const auto& [pi, pj] = pairs[item];
                Triple gc = g;
                const size_t i = size_t(pi), j = size_t(pj);
                ticker.tick();
                const Edge& e1 = s.edges[cands[i].eid];
                const Edge& e2 = s.edges[cands[j].eid];
                if (shareVertex(e1, e2) || shareFace(e1, e2)) return;
                // A common line through the light edge, e1 and e2 puts one edge in the other's
                // shadow (between it and the receiver).
                if (!cands[i].shadow.overlaps(cands[j].box) &&
                    !cands[j].shadow.overlaps(cands[i].box))
                    return;
                gc.a1 = toV3(s.pointsD[e1.a]);
                gc.b1 = toV3(s.pointsD[e1.b]);
                gc.a2 = toV3(s.pointsD[e2.a]);
                gc.b2 = toV3(s.pointsD[e2.b]);
                if (!wedges[i].meets(gc.a2, gc.b2) && !wedges[j].meets(gc.a1, gc.b1)) return;
                ++tally.eeeConsidered;
                const Point3 &a1 = s.points[e1.a], &b1 = s.points[e1.b];
                const Point3 &a2 = s.points[e2.a], &b2 = s.points[e2.b];
                const size_t before = into.size();
                CurveGenerators gen;
                gen.light = light;
                gen.lightEdge = leid;

                if (CGAL::coplanar(a1, b1, a2, b2)) {
                    // Lines meeting both lie in their plane (or pass through their common point,
                    // which is on neither segment here): the fan from where e0 crosses the plane.
                    Vector3 n = CGAL::cross_product(b1 - a1, a2 - a1);
                    if (n == CGAL::NULL_VECTOR) n = CGAL::cross_product(b1 - a1, b2 - a1);
                    if (n == CGAL::NULL_VECTOR) return;  // collinear edges
                    const Plane3 pl(a1, n);
                    const FT f1 = evalPlane(pl, q1), f2 = evalPlane(pl, q2);
                    if (CGAL::sign(f1) == CGAL::ZERO || CGAL::sign(f2) == CGAL::ZERO ||
                        CGAL::sign(f1) == CGAL::sign(f2))
                        return;
                    const Point3 p = q1 + (f1 / (f1 - f2)) * (q2 - q1);
                    if (CGAL::collinear(p, a1, b1) || CGAL::collinear(p, a2, b2)) return;
                    if (!isSilhouette(s, e1, {&p}) || !isSilhouette(s, e2, {&p})) return;
                    const bool firstNearer =
                        CGAL::compare_distance_to_point(p, CGAL::midpoint(a1, b1),
                                                        CGAL::midpoint(a2, b2)) != CGAL::LARGER;
                    gen.occluder = firstNearer ? cands[i].oid : cands[j].oid;
                    gen.occluderEdge = firstNearer ? cands[i].eid : cands[j].eid;
                    gen.occluderEdge2 = firstNearer ? cands[j].eid : cands[i].eid;
                    std::vector<HalfSpace> hs;
                    addCone(hs, p, n, a1 - p, b1 - p);
                    addCone(hs, p, n, a2 - p, b2 - p);
                    // Beyond both edges, seen from p.
                    for (const auto& [a, b] : {std::make_pair(a1, b1), std::make_pair(a2, b2)}) {
                        Vector3 c = CGAL::cross_product(b - a, n);
                        if (CGAL::sign((p - a) * c) == CGAL::POSITIVE) c = -c;
                        hs.emplace_back(c, a);
                    }
                    traceWedge(rec, lit, p, n, hs, EdgeType::EEE, gen, tally, into);
                    if (into.size() > before) ++tally.eeeKept;
                    return;
                }

                if (!tripleMayReach(gc)) return;  // (traceTriple's first test, before the set-up)
                gc.faces1 = facesOf[i];
                gc.faces2 = facesOf[j];
                {
                    // Asked with the edges in increasing id, the same on every receiver.
                    const bool ordered = cands[i].eid < cands[j].eid;
                    const EventContext::TripleKey key{light, leid,
                                                      ordered ? cands[i].eid : cands[j].eid,
                                                      ordered ? cands[j].eid : cands[i].eid, -1};
                    if (!cx.tripleMemo(key, [&] {
                            Triple o = gc;
                            if (!ordered) {
                                std::swap(o.a1, o.a2);
                                std::swap(o.b1, o.b2);
                                std::swap(o.faces1, o.faces2);
                            }
                            return tripleLives(std::move(o));
                        }))
                        return;
                }
                TripleExact x{&q1, &q2, &a1, &b1, &a2, &b2, {}, {}};
                for (const Edge* e : {&e1, &e2})
                    for (int p : e->polygons) x.addPlane(cx, p);
                x.addPlane(cx, receiver);
                std::vector<PlaneD> planesD = gc.faces1;
                planesD.insert(planesD.end(), gc.faces2.begin(), gc.faces2.end());
                planesD.push_back(gc.rec);
                const int ci = int(i), cj = int(j);
                traceTriple(
                    rec, gc, x, planesD, tol,
                    [&](const Sample& sm) {
                        const bool firstNearer = sm.s1 <= sm.s2;
                        CurveGenerators gn = gen;
                        gn.occluder = firstNearer ? cands[ci].oid : cands[cj].oid;
                        gn.occluderEdge = firstNearer ? cands[ci].eid : cands[cj].eid;
                        gn.occluderEdge2 = firstNearer ? cands[cj].eid : cands[ci].eid;
                        return gn;
                    },
                    into);
                if (into.size() > before) ++tally.eeeKept;
            });
    }
}

namespace {

/// The planes of the polygons on either side of `e`, in double.
std::vector<PlaneD> facePlanesD(const ExactScene& s, const Edge& e) {
    std::vector<PlaneD> f;
    for (int p : e.polygons) f.push_back(toPlaneD(s.polygons[p].plane));
    return f;
}

/// What every occluder triple of one receiver and light shares: their planes, the receiver's
/// padded box, and the light's outline in the plane of its dominant axis.
Triple occluderTripleFrame(const ExactScene& s, const Polygon& rec, const Polygon& lit) {
    Triple g;
    g.viaOccluder = true;
    g.rec = toPlaneD(rec.plane);
    g.light = toPlaneD(lit.plane);
    g.lightNorm = norm(g.light.n);
    if (rec.vertices.size() <= kOutlineRejection) {
        g.recDrop = dropOf(g.rec.n);
        g.rec2 = outline2(s, rec, g.recDrop);
    }
    const double pad = 0.02 * rec.box.diagonal();
    g.lo = {rec.box.lo[0] - pad, rec.box.lo[1] - pad, rec.box.lo[2] - pad};
    g.hi = {rec.box.hi[0] + pad, rec.box.hi[1] + pad, rec.box.hi[2] + pad};
    g.drop = dropOf(g.light.n);
    g.light2 = outline2(s, lit, g.drop);
    return g;
}

/// Traces the EEE curve of three occluder edges `eids` (of occluders `oids`, in any order from
/// the light) on `receiver`; `g` is the frame of occluderTripleFrame, its edges set here. Returns
/// whether a curve was kept.
bool traceOccluderTriple(const EventContext& cx, int receiver, int light, const Real& tol,
                         const std::array<int, 3>& eids, const std::array<int, 3>& oids, Triple& g,
                         std::vector<Curve>& out) {
    const ExactScene& s = cx.scene;
    const Polygon& rec = s.polygons[size_t(receiver)];
    const Edge &ea = s.edges[eids[0]], &eb = s.edges[eids[1]], &ec = s.edges[eids[2]];
    const Point3 &q1 = s.points[ea.a], &q2 = s.points[ea.b];
    const Point3 &a1 = s.points[eb.a], &b1 = s.points[eb.b];
    const Point3 &a2 = s.points[ec.a], &b2 = s.points[ec.b];
    g.q1 = toV3(s.pointsD[ea.a]);
    g.q2 = toV3(s.pointsD[ea.b]);
    g.a1 = toV3(s.pointsD[eb.a]);
    g.b1 = toV3(s.pointsD[eb.b]);
    g.a2 = toV3(s.pointsD[ec.a]);
    g.b2 = toV3(s.pointsD[ec.b]);
    if (!tripleMayReach(g)) return false;  // (traceTriple's first test, before the set-up)
    g.faces0 = facePlanesD(s, ea);
    g.faces1 = facePlanesD(s, eb);
    g.faces2 = facePlanesD(s, ec);
    // Asked with the edge that carries t first (the lines through nearly coplanar edges are
    // told apart differently from each of them: see the degenerate quadric below), the same
    // on every receiver that meets the triple in that order.
    if (!cx.tripleMemo({light, -1, eids[0], std::min(eids[1], eids[2]), std::max(eids[1], eids[2])},
                       [&] { return tripleLives(g); }))
        return false;
    TripleExact x{&q1, &q2, &a1, &b1, &a2, &b2, {}, {}};
    for (const Edge* e : {&eb, &ec})
        for (int p : e->polygons) x.addPlane(cx, p);
    x.addPlane(cx, receiver);
    x.addPlane(cx, light);
    std::vector<PlaneD> planesD = g.faces1;
    planesD.insert(planesD.end(), g.faces2.begin(), g.faces2.end());
    planesD.push_back(g.rec);
    planesD.push_back(g.light);
    return traceTriple(
        rec, g, x, planesD, tol,
        [&](const Sample& sm) {
            // Order the edges by their crossing with the line, from the light.
            std::array<std::pair<Real, int>, 3> o{
                std::make_pair(sm.s0, 0), std::make_pair(sm.s1, 1), std::make_pair(sm.s2, 2)};
            std::sort(o.begin(), o.end(),
                      [](const auto& u, const auto& v) { return u.first < v.first; });
            CurveGenerators gn;
            gn.light = light;
            gn.occluder = oids[o[0].second];
            gn.occluderEdge = eids[o[0].second];
            gn.occluderEdge2 = eids[o[1].second];
            gn.occluderEdge3 = eids[o[2].second];
            return gn;
        },
        out);
}

}  // namespace

void eeeOccluderCurves(const EventContext& cx, int receiver, int light,
                       const std::vector<std::pair<int, int>>& edges, const EventOptions& options,
                       EventCounters& counters, std::vector<Curve>& out) {
    const ExactScene& s = cx.scene;
    Poller poller(options.poll);
    const Polygon& rec = s.polygons[receiver];
    const Polygon& lit = s.polygons[light];
    const Real tol = Real(options.eeeTolerance) * Real(rec.box.diagonal());
    Triple g = occluderTripleFrame(s, rec, lit);

    // Every critical line runs from the light to the receiver, through the three edges in some
    // order ea, eb, ec from the light: each edge lies in the shaft of light and receiver, eb and
    // ec in ea's shadow box from the light and in the hull of ea and the receiver, ec in eb's.
    const std::vector<std::array<double, 3>> lightD = hullPoints(s, lit);
    const std::vector<std::array<double, 3>> recD = hullPoints(s, rec);
    std::vector<std::array<double, 3>> shaftPoints = recD;
    shaftPoints.insert(shaftPoints.end(), lightD.begin(), lightD.end());
    const HullD shaft = HullD::of(shaftPoints, s.bounds.diagonal());
    struct Cand {
        int eid, oid;
        Box3 box, shadow;
        std::optional<HullD> toReceiver;  ///< built on first use: most candidates never need it
    };
    std::vector<Cand> cands;
    std::unordered_map<int, int> candOf;  // edge id -> index in cands
    for (const auto& [eid, oid] : edges) {
        const Edge& e = s.edges[eid];
        if (!shaft.meets(s.pointsD[e.a], s.pointsD[e.b])) continue;
        Cand c{eid, oid, {}, {}, {}};
        c.box.add(s.pointsD[e.a]);
        c.box.add(s.pointsD[e.b]);
        c.box = c.box.padded();
        c.shadow = shadowBox(s, rec, lightD, {s.pointsD[e.a], s.pointsD[e.b]});
        candOf.emplace(eid, int(cands.size()));
        cands.push_back(std::move(c));
    }
    if (cands.size() < 3) return;
    // The hull of a candidate edge and the receiver.
    auto toReceiver = [&](Cand& c) -> const HullD& {
        if (!c.toReceiver) {
            std::vector<std::array<double, 3>> pts = recD;
            pts.push_back(s.pointsD[s.edges[c.eid].a]);
            pts.push_back(s.pointsD[s.edges[c.eid].b]);
            c.toReceiver = HullD::of(pts, s.bounds.diagonal());
        }
        return *c.toReceiver;
    };
    auto mutuallySilhouette = [&](const Edge& e, const Edge& f) {
        return cx.silhouette(e, {f.a, f.b}) && cx.silhouette(f, {e.a, e.b});
    };
    // Edges that can follow cands[i] on a line from the light (lazily, through the scene's tree).
    std::vector<std::optional<std::vector<int>>> nextOf(cands.size());
    std::vector<int> stamp(cands.size(), -1);
    auto next = [&](int i) -> const std::vector<int>& {
        if (nextOf[i]) return *nextOf[i];
        std::vector<int> list;
        Cand& a = cands[i];
        const Edge& ea = s.edges[a.eid];
        for (int pid : s.tree.query(a.shadow))
            for (int eid : s.polygons[pid].edges) {
                const auto it = candOf.find(eid);
                if (it == candOf.end() || it->second == i || stamp[it->second] == i) continue;
                stamp[it->second] = i;
                const Cand& b = cands[it->second];
                const Edge& eb = s.edges[b.eid];
                if (!a.shadow.overlaps(b.box)) continue;
                if (!toReceiver(a).meets(s.pointsD[eb.a], s.pointsD[eb.b])) continue;
                if (shareVertex(ea, eb) || shareFace(ea, eb)) continue;
                if (!mutuallySilhouette(ea, eb)) continue;
                list.push_back(it->second);
            }
        std::sort(list.begin(), list.end());
        nextOf[i] = std::move(list);
        return *nextOf[i];
    };
    std::set<std::array<int, 3>> done;  // a triple met in two orders is traced once
    for (int i = 0; i < int(cands.size()); ++i) {
        const std::vector<int> bs = next(i);
        for (int j : bs) {
            const std::vector<int>& cs = next(j);
            for (int k : cs) {
                if (k == i) continue;
                poller.tick();
                const Cand &ca = cands[i], &cb = cands[j], &cc = cands[k];
                const Edge &ea = s.edges[ca.eid], &eb = s.edges[cb.eid], &ec = s.edges[cc.eid];
                if (!ca.shadow.overlaps(cc.box)) continue;
                if (!toReceiver(cands[i]).meets(s.pointsD[ec.a], s.pointsD[ec.b])) continue;
                if (shareVertex(ea, ec) || shareFace(ea, ec)) continue;
                std::array<int, 3> key{i, j, k};
                std::sort(key.begin(), key.end());
                if (!done.insert(key).second) continue;
                if (!mutuallySilhouette(ea, ec)) continue;
                const Point3 &q1 = s.points[ea.a], &q2 = s.points[ea.b];
                const Point3 &a1 = s.points[eb.a], &b1 = s.points[eb.b];
                const Point3 &a2 = s.points[ec.a], &b2 = s.points[ec.b];
                // Two coplanar edges degenerate the quadric (into their plane and a pencil):
                // those events coincide with edge-vertex ones and are left out.
                if (CGAL::coplanar(q1, q2, a1, b1) || CGAL::coplanar(q1, q2, a2, b2) ||
                    CGAL::coplanar(a1, b1, a2, b2))
                    continue;
                ++counters.eeeOccluderConsidered;
                const bool kept =
                    traceOccluderTriple(cx, receiver, light, tol, {ca.eid, cb.eid, cc.eid},
                                        {ca.oid, cb.oid, cc.oid}, g, out);
                if (kept) ++counters.eeeOccluderKept;
            }
        }
    }
}

}  // namespace dmesh::exact
