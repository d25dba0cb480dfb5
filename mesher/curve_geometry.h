// Geometry shared by the curve computations (contacts, critical curves, visibility clipping):
// parameter ranges on lines, pieces of lines inside polygons, and the face-plane helpers. Exact.
// Internal to the mesher.
#pragma once

#include <CGAL/FPU.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <array>
#include <optional>
#include <utility>
#include <vector>

#include "critical_curves.h"

namespace dmesh::exact {

using Interval = std::pair<FT, FT>;

/// A parameter range on a line, possibly unbounded on either side.
struct Range {
    std::optional<FT> lo, hi;          // nullopt: unbounded
    int loSource = -1, hiSource = -1;  ///< the `source` of the require() that set lo, hi
    bool empty = false;

    /// Restricts to {u : f0 + u f1 >= 0}; `source` names the half-space (see loSource).
    void require(const FT& f0, const FT& f1, int source = -1) {
        if (empty) return;
        const CGAL::Sign s1 = CGAL::sign(f1);
        if (s1 == CGAL::ZERO) {
            if (CGAL::sign(f0) == CGAL::NEGATIVE) empty = true;
            return;
        }
        // A bound that certainly does not tighten the range (decided on the intervals of f0
        // and f1) is not constructed: most half-spaces of a wedge bound it on the same side.
        const std::optional<FT>& bound = s1 == CGAL::POSITIVE ? lo : hi;
        if (bound) {
            CGAL::Protect_FPU_rounding<true> guard;
            const CGAL::Interval_nt<false> ui = -f0.approx() / f1.approx();
            const CGAL::Interval_nt<false>& bi = bound->approx();
            if (s1 == CGAL::POSITIVE ? ui.sup() <= bi.inf() : bi.sup() <= ui.inf()) return;
        }
        const FT u = -f0 / f1;
        if (s1 == CGAL::POSITIVE) {
            if (!lo || *lo < u) {
                lo = u;
                loSource = source;
            }
        } else {
            if (!hi || u < *hi) {
                hi = u;
                hiSource = source;
            }
        }
        if (lo && hi && *hi < *lo) empty = true;
    }
};

inline std::vector<Interval> intersect(const std::vector<Interval>& a, const Range& r) {
    std::vector<Interval> out;
    if (r.empty) return out;
    for (const auto& [u0, u1] : a) {
        FT lo = (r.lo && u0 < *r.lo) ? *r.lo : u0;
        FT hi = (r.hi && *r.hi < u1) ? *r.hi : u1;
        if (lo < hi) out.emplace_back(lo, hi);
    }
    return out;
}

inline std::vector<Interval> intersect(const std::vector<Interval>& a,
                                       const std::vector<Interval>& b) {
    std::vector<Interval> out;
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        FT lo = CGAL::max(a[i].first, b[j].first);
        FT hi = CGAL::min(a[i].second, b[j].second);
        if (lo < hi) out.emplace_back(lo, hi);
        if (a[i].second < b[j].second)
            ++i;
        else
            ++j;
    }
    return out;
}

inline bool onBoundary(const std::vector<Point2>& outline, const Point2& p) {
    return CGAL::bounded_side_2(outline.begin(), outline.end(), p, MeshTraits()) ==
           CGAL::ON_BOUNDARY;
}

/// Where the ends of pieces of a line p3 + u d3 come from, so that each end is built as the
/// meeting of the line's chart line with the line that bounds it (a few exact steps from the
/// input) rather than as p + u d: `line`, the chart line of p3 + u d3; `range` and
/// `rangeLines`, the half-spaces' chart lines by Range source; `clip`, the parameters made by
/// clipLineToPolygon on the receiver's outline with their sources. An end found in none of them
/// (by identity of the parameter) is p + u d.
struct PieceEnds {
    std::optional<ChartLine> line;
    const Range* range = nullptr;
    const std::vector<ChartLine>* rangeLines = nullptr;
    const std::vector<std::pair<FT, int>>* clip = nullptr;
    /// By Range source: the point object of an end set by that source, when it is shared with
    /// other curves (see SharedEnds); else the end is built from `rangeLines`.
    const std::vector<std::optional<Point2>>* rangePoints = nullptr;
};

/// Adds the pieces [u0,u1] of the line p3 + u d3 as curves in the receiver's chart.
inline void emitPieces(const Polygon& rec, const Point3& p3, const Vector3& d3,
                       const std::vector<Interval>& pieces, EdgeType type,
                       const CurveGenerators& gen, std::vector<Curve>& out,
                       const PieceEnds& ends = {}) {
    const Point2 p = rec.proj.project(p3);
    const Vector2 d = rec.proj.project(d3);
    auto endPoint = [&](const FT& u) -> Point2 {
        auto rangeEnd = [&](int source) -> Point2 {
            const size_t k = size_t(source);
            if (ends.rangePoints && k < ends.rangePoints->size() && (*ends.rangePoints)[k])
                return *(*ends.rangePoints)[k];
            return meet(*ends.line, (*ends.rangeLines)[k]);
        };
        if (ends.line) {
            const Range* r = ends.range;
            if (r && r->lo && r->loSource >= 0 && u.identical(*r->lo)) return rangeEnd(r->loSource);
            if (r && r->hi && r->hiSource >= 0 && u.identical(*r->hi)) return rangeEnd(r->hiSource);
            if (ends.clip)
                for (const auto& [v, source] : *ends.clip) {
                    if (!u.identical(v)) continue;
                    const size_t n = rec.outline.size();
                    if (source < 0) return rec.outline[size_t(-source - 1)];
                    return meet(*ends.line, lineThrough(rec.outline[size_t(source)],
                                                        rec.outline[(size_t(source) + 1) % n]));
                }
        }
        return p + u * d;
    };
    for (const auto& [u0, u1] : pieces) {
        Curve c;
        c.type = type;
        c.gen = gen;
        c.points = {endPoint(u0), endPoint(u1)};
        c.line = ends.line;
        out.push_back(std::move(c));
    }
}

inline bool allOnPlane(const ExactScene& s, const Polygon& poly, const Plane3& pl) {
    for (int v : poly.vertices)
        if (!pl.has_on(s.points[v])) return false;
    return true;
}

inline bool anyStrictlyInFront(const ExactScene& s, const Polygon& poly, const Polygon& of) {
    for (int v : poly.vertices)
        if (side(of, s.points[v]) > 0) return true;
    return false;
}

inline bool hasVertex(const Polygon& poly, int v) {
    return std::find(poly.vertices.begin(), poly.vertices.end(), v) != poly.vertices.end();
}

/// The light's chords in the plane of face `f`: the pieces of the line plane(f) ∩ plane(light)
/// inside the light and in front of the receiver's plane (a receiver point sees nothing of the
/// light behind it). Empty unless the face's plane strictly separates two light vertices.
inline std::vector<std::pair<Point3, Point3>> facePlaneChords(const ExactScene& s,
                                                              const Polygon& rec,
                                                              const Polygon& lit,
                                                              const Polygon& f) {
    std::vector<std::pair<Point3, Point3>> chords;
    bool pos = false, neg = false;
    for (int v : lit.vertices) {
        const int sd = side(f, s.points[v]);
        pos |= sd > 0;
        neg |= sd < 0;
    }
    if (!pos || !neg) return chords;
    auto inter = CGAL::intersection(f.plane, lit.plane);
    const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
    if (!line) return chords;
    const Point3 lp = line->point(0);
    const Vector3 ld = line->to_vector();
    Range front;
    const Vector3 nr = rec.plane.orthogonal_vector();
    front.require((lp - rec.plane.point()) * nr, ld * nr);
    for (const auto& [u0, u1] : intersect(
             clipLineToPolygon(lit.outline, lit.proj.project(lp), lit.proj.project(ld)), front))
        chords.emplace_back(lp + u0 * ld, lp + u1 * ld);
    return chords;
}

/// Signed area test helper: twice the signed area of (a, b, x).
inline FT orient2(const Point2& a, const Point2& b, const Point2& x) {
    return (b.x() - a.x()) * (x.y() - a.y()) - (b.y() - a.y()) * (x.x() - a.x());
}

/// The triangle (x, l1, l2) in f's chart, counter-clockwise; nothing when it is flat.
inline std::optional<std::array<Point2, 3>> chartTriangle(const Polygon& f, const Point3& x,
                                                          const Point3& l1, const Point3& l2) {
    std::array<Point2, 3> tri{f.proj.project(x), f.proj.project(l1), f.proj.project(l2)};
    const CGAL::Sign o = CGAL::sign(orient2(tri[0], tri[1], tri[2]));
    if (o == CGAL::ZERO) return std::nullopt;
    if (o == CGAL::NEGATIVE) std::swap(tri[1], tri[2]);
    return tri;
}

/// The part of face `f` inside the triangle (x, l1, l2) of its plane, in f's chart: the face
/// clipped by the triangle's three half-planes (Sutherland-Hodgman: the clipper is convex, so
/// the result has the area of the overlap even for a non-convex face). Empty when the two do
/// not overlap with positive area, i.e. when no segment from x to the chord l1 l2 passes
/// through the inside of f. Exact.
inline std::vector<Point2> faceOverlap(const Polygon& f, const Point3& x, const Point3& l1,
                                       const Point3& l2) {
    const auto tri = chartTriangle(f, x, l1, l2);
    if (!tri) return {};
    std::vector<Point2> poly = f.outline;
    for (int i = 0; i < 3 && !poly.empty(); ++i) {
        const Point2& a = (*tri)[i];
        const Point2& b = (*tri)[(i + 1) % 3];
        std::vector<Point2> next;
        for (size_t j = 0; j < poly.size(); ++j) {
            const Point2& p = poly[j];
            const Point2& q = poly[(j + 1) % poly.size()];
            const FT op = orient2(a, b, p), oq = orient2(a, b, q);
            if (CGAL::sign(op) != CGAL::NEGATIVE) next.push_back(p);
            if (CGAL::sign(op) * CGAL::sign(oq) == CGAL::NEGATIVE)
                next.push_back(p + (op / (op - oq)) * (q - p));
        }
        poly = std::move(next);
    }
    if (poly.size() < 3 ||
        CGAL::sign(CGAL::polygon_area_2(poly.begin(), poly.end(), K())) == CGAL::ZERO)
        return {};
    return poly;
}

/// The parameter t of the point l1 + t (l2 - l1) of the chord's line that x sees through y
/// (all in one chart of the plane; y not on the parallel to the chord through x).
inline FT chordParameter(const Point2& x, const Point2& y, const Point2& l1, const Point2& l2) {
    const Vector2 a = y - x, d = l2 - l1;
    return -orient2(x, y, l1) / (a.x() * d.y() - a.y() * d.x());
}

/// The face-plane event at receiver point x (in plane(f)): a point of f through which x sees
/// one of the chords, when x is not on f itself. See faceOverlap.
inline std::optional<Point2> facePlanePoint(const Polygon& f, const Point3& x,
                                            const std::vector<std::pair<Point3, Point3>>& chords) {
    if (CGAL::bounded_side_2(f.outline.begin(), f.outline.end(), f.proj.project(x), MeshTraits()) !=
        CGAL::ON_UNBOUNDED_SIDE)
        return std::nullopt;
    for (const auto& [l1, l2] : chords) {
        const auto poly = faceOverlap(f, x, l1, l2);
        if (poly.empty()) continue;
        // The vertex average of the overlap (convex for a convex face) is inside it.
        FT sx = 0, sy = 0;
        for (const Point2& p : poly) {
            sx += p.x();
            sy += p.y();
        }
        return Point2(sx / int(poly.size()), sy / int(poly.size()));
    }
    return std::nullopt;
}

}  // namespace dmesh::exact
