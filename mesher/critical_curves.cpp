#include "critical_curves.h"

#include <CGAL/FPU.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "eee_curves.h"
#include "event_context.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <set>

namespace dmesh::exact {

namespace {

using Interval = std::pair<FT, FT>;

/// A parameter range on a line, possibly unbounded on either side.
struct Range {
    std::optional<FT> lo, hi;  // nullopt: unbounded
    bool empty = false;

    /// Restricts to {u : f0 + u f1 >= 0}.
    void require(const FT& f0, const FT& f1) {
        if (empty) return;
        const CGAL::Sign s1 = CGAL::sign(f1);
        if (s1 == CGAL::ZERO) {
            if (CGAL::sign(f0) == CGAL::NEGATIVE) empty = true;
            return;
        }
        const FT u = -f0 / f1;
        if (s1 == CGAL::POSITIVE) {
            if (!lo || *lo < u) lo = u;
        } else {
            if (!hi || u < *hi) hi = u;
        }
        if (lo && hi && *hi < *lo) empty = true;
    }
};

std::vector<Interval> intersect(const std::vector<Interval>& a, const Range& r) {
    std::vector<Interval> out;
    if (r.empty) return out;
    for (const auto& [u0, u1] : a) {
        FT lo = (r.lo && u0 < *r.lo) ? *r.lo : u0;
        FT hi = (r.hi && *r.hi < u1) ? *r.hi : u1;
        if (lo < hi) out.emplace_back(lo, hi);
    }
    return out;
}

std::vector<Interval> intersect(const std::vector<Interval>& a, const std::vector<Interval>& b) {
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

bool onBoundary(const std::vector<Point2>& outline, const Point2& p) {
    return CGAL::bounded_side_2(outline.begin(), outline.end(), p, K()) == CGAL::ON_BOUNDARY;
}

/// Adds the pieces [u0,u1] of the line p3 + u d3 as curves in the receiver's chart.
void emitPieces(const Polygon& rec, const Point3& p3, const Vector3& d3,
                const std::vector<Interval>& pieces, EdgeType type, const CurveGenerators& gen,
                std::vector<Curve>& out) {
    const Point2 p = rec.proj.project(p3);
    const Vector2 d = rec.proj.project(d3);
    for (const auto& [u0, u1] : pieces) {
        Curve c;
        c.type = type;
        c.gen = gen;
        c.points = {p + u0 * d, p + u1 * d};
        out.push_back(std::move(c));
    }
}

bool allOnPlane(const ExactScene& s, const Polygon& poly, const Plane3& pl) {
    for (int v : poly.vertices)
        if (!pl.has_on(s.points[v])) return false;
    return true;
}

bool anyStrictlyInFront(const ExactScene& s, const Polygon& poly, const Polygon& of) {
    for (int v : poly.vertices)
        if (side(of, s.points[v]) > 0) return true;
    return false;
}

bool hasVertex(const Polygon& poly, int v) {
    return std::find(poly.vertices.begin(), poly.vertices.end(), v) != poly.vertices.end();
}

/// The light's chords in the plane of face `f`: the pieces of the line plane(f) ∩ plane(light)
/// inside the light and in front of the receiver's plane (a receiver point sees nothing of the
/// light behind it). Empty unless the face's plane strictly separates two light vertices.
std::vector<std::pair<Point3, Point3>> facePlaneChords(const ExactScene& s, const Polygon& rec,
                                                       const Polygon& lit, const Polygon& f) {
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
FT orient2(const Point2& a, const Point2& b, const Point2& x) {
    return (b.x() - a.x()) * (x.y() - a.y()) - (b.y() - a.y()) * (x.x() - a.x());
}

/// The triangle (x, l1, l2) in f's chart, counter-clockwise; nothing when it is flat.
std::optional<std::array<Point2, 3>> chartTriangle(const Polygon& f, const Point3& x,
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
std::vector<Point2> faceOverlap(const Polygon& f, const Point3& x, const Point3& l1,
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
FT chordParameter(const Point2& x, const Point2& y, const Point2& l1, const Point2& l2) {
    const Vector2 a = y - x, d = l2 - l1;
    return -orient2(x, y, l1) / (a.x() * d.y() - a.y() * d.x());
}

/// The face-plane event at receiver point x (in plane(f)): a point of f through which x sees
/// one of the chords, when x is not on f itself. See faceOverlap.
std::optional<Point2> facePlanePoint(const Polygon& f, const Point3& x,
                                     const std::vector<std::pair<Point3, Point3>>& chords) {
    if (CGAL::bounded_side_2(f.outline.begin(), f.outline.end(), f.proj.project(x), K()) !=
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

/// A section of a polygon with a face's plane, in the face's chart, with its interval bounds.
struct FaceSection {
    Point2 s0, s1;
    CGAL::Simple_cartesian<Iv>::Point_2 a0, a1;       ///< approximations of s0, s1 (enclosing them)
    bool onChordLine0 = false, onChordLine1 = false;  ///< s0, s1 in the light's plane
    int id0 = -1, id1 = -1;  ///< keys of s0, s1: equal keys are equal points (sections that meet)
};

/// The sections with f's plane of the polygons that may hide face-plane events of f: the pieces
/// of plane(q) ∩ plane(f) inside q, for the polygons q whose boxes meet `box` other than `skip`,
/// in increasing polygon id. They do not depend on the receiver point, so one list serves every
/// piece of a curve (each piece's triangle to the light lies in `box`). Exact.
std::vector<FaceSection> faceSections(const EventContext& cx, int fid, const Box3& box,
                                      const std::vector<int>& skip, const Plane3& lightPlane,
                                      Poller& poller) {
    const ExactScene& s = cx.scene;
    const Polygon& f = s.polygons[fid];
    const Vector3 nf = f.plane.orthogonal_vector();
    const FT fa = f.plane.a(), fb = f.plane.b(), fc = f.plane.c(), fd = f.plane.d();
    std::vector<FaceSection> out;
    // Section ends are made from the polygon's own vertices (a vertex in f's plane, or the
    // point of an edge crossing it), so that they are short constructions and the same point
    // gets the same key on every polygon that shares the vertex or edge.
    std::map<std::pair<int, int>, int> ids;
    auto idOf = [&](const std::pair<int, int>& key) {
        return ids.emplace(key, int(ids.size())).first->second;
    };
    struct Crossing {
        Point3 x;
        FT u;                     ///< position along the line
        std::pair<int, int> key;  ///< (vertex, -1) or (edge's lower vertex, upper vertex)
    };
    for (int c : s.tree.query(box)) {
        if (std::find(skip.begin(), skip.end(), c) != skip.end()) continue;
        poller.tick();
        // A polygon strictly on one side of f's plane has no section with it (exact, on the
        // input points, before any construction).
        if (cx.planeMisses(fid, s.polygons[c])) continue;
        const Polygon& q = s.polygons[c];
        const Vector3 d3 = CGAL::cross_product(q.plane.orthogonal_vector(), nf);
        if (d3 == CGAL::NULL_VECTOR) continue;
        const size_t n = q.vertices.size();
        std::vector<CGAL::Oriented_side> sd(n);
        for (size_t i = 0; i < n; ++i) sd[i] = f.plane.oriented_side(s.points[q.vertices[i]]);
        std::vector<Crossing> xs;
        for (size_t i = 0; i < n; ++i) {
            const int va = q.vertices[i], vb = q.vertices[(i + 1) % n];
            const Point3& pa = s.points[va];
            if (sd[i] == CGAL::ON_ORIENTED_BOUNDARY) xs.push_back({pa, FT(0), {va, -1}});
            const CGAL::Oriented_side sb = sd[(i + 1) % n];
            if (sd[i] != CGAL::ON_ORIENTED_BOUNDARY && sb != CGAL::ON_ORIENTED_BOUNDARY &&
                sd[i] != sb) {
                const Point3& pb = s.points[vb];
                const FT ha = fa * pa.x() + fb * pa.y() + fc * pa.z() + fd;
                const FT hb = fa * pb.x() + fb * pb.y() + fc * pb.z() + fd;
                xs.push_back({pa + (ha / (ha - hb)) * (pb - pa),
                              FT(0),
                              {std::min(va, vb), std::max(va, vb)}});
            }
        }
        if (xs.size() < 2) continue;
        for (Crossing& x : xs) x.u = (x.x - xs[0].x) * d3;
        std::sort(xs.begin(), xs.end(),
                  [](const Crossing& a, const Crossing& b) { return a.u < b.u; });
        xs.erase(std::unique(xs.begin(), xs.end(),
                             [](const Crossing& a, const Crossing& b) {
                                 return a.key == b.key || a.u == b.u;
                             }),
                 xs.end());
        // The pieces between consecutive crossings that lie in q, joined where they meet.
        std::vector<std::pair<size_t, size_t>> pieces;
        for (size_t i = 0; i + 1 < xs.size(); ++i) {
            const Point2 mid = q.proj.project(CGAL::midpoint(xs[i].x, xs[i + 1].x));
            if (CGAL::bounded_side_2(q.outline.begin(), q.outline.end(), mid, K()) ==
                CGAL::ON_UNBOUNDED_SIDE)
                continue;
            if (!pieces.empty() && pieces.back().second == i)
                pieces.back().second = i + 1;
            else
                pieces.emplace_back(i, i + 1);
        }
        for (const auto& [i0, i1] : pieces) {
            const Point3& e0 = xs[i0].x;
            const Point3& e1 = xs[i1].x;
            FaceSection sec{f.proj.project(e0), f.proj.project(e1), {}, {}};
            sec.a0 = CGAL::approx(sec.s0);
            sec.a1 = CGAL::approx(sec.s1);
            sec.onChordLine0 = lightPlane.oriented_side(e0) == CGAL::ON_ORIENTED_BOUNDARY;
            sec.onChordLine1 = lightPlane.oriented_side(e1) == CGAL::ON_ORIENTED_BOUNDARY;
            sec.id0 = idOf(xs[i0].key);
            sec.id1 = idOf(xs[i1].key);
            out.push_back(std::move(sec));
        }
    }
    return out;
}

/// The chords of a face-plane curve with their ends in f's chart, and the sections that may
/// hide it, set up once per curve so that the exact values computed for one receiver point are
/// kept for the next.
struct FacePlaneView {
    struct Chord {
        Point2 a, b;  ///< the chord's ends l1, l2 in f's chart
    };
    std::vector<Chord> chords;
    std::vector<FaceSection> sections;
};

/// A vertex of the overlap of f with the triangle (m, l1, l2), with the side of the triangle
/// through m that made it (0: the side from m to tri[1], 2: the side from tri[2] to m, -1: a
/// vertex of f or a point of the chord). Its direction from m is then exactly that of the
/// side's chord end, which the sweep uses instead of a construction.
struct OverlapVertex {
    Point2 p;
    int side = -1;
};

/// faceOverlap on a triangle given in f's chart, counter-clockwise, with each vertex's side.
/// Signs come from filtered predicates, intersection points are built only at crossings.
std::vector<OverlapVertex> overlapWithSides(const Polygon& f, const std::array<Point2, 3>& tri) {
    std::vector<OverlapVertex> poly;
    poly.reserve(f.outline.size() + 3);
    for (const Point2& p : f.outline) poly.push_back({p, -1});
    std::vector<OverlapVertex> next;
    for (int i = 0; i < 3 && !poly.empty(); ++i) {
        const Point2& a = tri[i];
        const Point2& b = tri[(i + 1) % 3];
        next.clear();
        std::vector<CGAL::Orientation> o(poly.size());
        for (size_t j = 0; j < poly.size(); ++j) o[j] = CGAL::orientation(a, b, poly[j].p);
        for (size_t j = 0; j < poly.size(); ++j) {
            const size_t k = (j + 1) % poly.size();
            if (o[j] != CGAL::RIGHT_TURN) next.push_back(poly[j]);
            if (o[j] * o[k] == CGAL::NEGATIVE) {
                const FT op = orient2(a, b, poly[j].p), oq = orient2(a, b, poly[k].p);
                next.push_back(
                    {poly[j].p + (op / (op - oq)) * (poly[k].p - poly[j].p), i == 1 ? -1 : i});
            }
        }
        std::swap(poly, next);
    }
    if (poly.size() < 3) return {};
    FT area = 0;
    for (size_t j = 0; j < poly.size(); ++j)
        area += orient2(poly[0].p, poly[j].p, poly[(j + 1) % poly.size()].p);
    if (CGAL::sign(area) == CGAL::ZERO) return {};
    return poly;
}

/// Visibility of a face-plane event at receiver point m (in plane(f)): whether m is strictly
/// outside f and, through f, sees a chord (the event exists: see facePlanePoint), and the
/// sections of the other polygons with f's plane hide every chord point that m sees through f.
/// The chord points m sees through f form an interval of the chord parameter (the projection
/// of f's overlap with the triangle from m); it is hidden when the sections, clipped to the
/// triangle and projected from m the same way, cover it. Exact. Parameters of points on the two
/// sides through m are the chord ends' (0 or 1) without construction, sections on the chord's
/// line are known from their set-up, and signs come from filtered predicates, so the exact
/// fallback runs only at true coincidences.
bool facePlaneEventHidden(const Polygon& f, const Point3& m, const FacePlaneView& view,
                          Poller& poller) {
    const Point2 m2 = f.proj.project(m);
    if (CGAL::bounded_side_2(f.outline.begin(), f.outline.end(), m2, K()) !=
        CGAL::ON_UNBOUNDED_SIDE)
        return false;  // m on f: no event here
    bool event = false;
    for (const auto& chord : view.chords) {
        const Point2& a2 = chord.a;
        const Point2& b2 = chord.b;
        const CGAL::Orientation turn = CGAL::orientation(m2, a2, b2);
        if (turn == CGAL::COLLINEAR) continue;
        const bool swapped = turn == CGAL::RIGHT_TURN;
        const std::array<Point2, 3> tri{m2, swapped ? b2 : a2, swapped ? a2 : b2};
        // The chord parameter of a point made on side 0 (m to tri[1]) or side 2 (tri[2] to m).
        const FT tEnd1(swapped ? 1 : 0), tEnd2(swapped ? 0 : 1);
        auto paramOf = [&](const Point2& p, int side) -> FT {
            if (side == 0) return tEnd1;
            if (side == 2) return tEnd2;
            return chordParameter(m2, p, a2, b2);
        };
        const auto poly = overlapWithSides(f, tri);
        if (poly.empty()) continue;
        event = true;
        FT tlo = paramOf(poly[0].p, poly[0].side), thi = tlo;
        for (size_t j = 1; j < poly.size(); ++j) {
            const FT t = paramOf(poly[j].p, poly[j].side);
            if (t < tlo) tlo = t;
            if (thi < t) thi = t;
        }
        const std::array<CGAL::Simple_cartesian<Iv>::Point_2, 3> triA{
            CGAL::approx(tri[0]), CGAL::approx(tri[1]), CGAL::approx(tri[2])};
        // A cover of the chord parameter, with the class of the section end that bounds it on
        // each side (-1: a point made by clipping).
        struct Cover {
            FT lo, hi;
            int loId, hiId;
        };
        std::vector<Cover> covers;
        for (const FaceSection& sec : view.sections) {
            poller.tick();
            // Along the chord's line: in the light's plane (a ceiling around the light), not
            // between m and the light.
            if (sec.onChordLine0 && sec.onChordLine1) continue;
            // Both ends certainly strictly outside one edge of the triangle: the clip below
            // would be empty.
            bool outside = false;
            {
                CGAL::Protect_FPU_rounding<true> guard;
                auto orient = [](const auto& a, const auto& b, const auto& x) {
                    return (b.x() - a.x()) * (x.y() - a.y()) - (b.y() - a.y()) * (x.x() - a.x());
                };
                for (int i = 0; i < 3 && !outside; ++i)
                    outside = orient(triA[i], triA[(i + 1) % 3], sec.a0).sup() < 0 &&
                              orient(triA[i], triA[(i + 1) % 3], sec.a1).sup() < 0;
            }
            if (outside) continue;
            // The section s0 + u (s1 - s0), u in [lo, hi], clipped to the triangle; loSide and
            // hiSide: the side that set each bound (-1: the section's own end).
            const Point2& s0 = sec.s0;
            const Point2& s1 = sec.s1;
            FT lo = 0, hi = 1;
            int loSide = -1, hiSide = -1;
            bool empty = false;
            for (int i = 0; i < 3 && !empty; ++i) {
                const Point2& ta = tri[i];
                const Point2& tb = tri[(i + 1) % 3];
                // The chord's side: the section's ends on the chord's line are known.
                const CGAL::Orientation o0 =
                    i == 1 && sec.onChordLine0 ? CGAL::COLLINEAR : CGAL::orientation(ta, tb, s0);
                const CGAL::Orientation o1 =
                    i == 1 && sec.onChordLine1 ? CGAL::COLLINEAR : CGAL::orientation(ta, tb, s1);
                if (o0 != CGAL::RIGHT_TURN && o1 != CGAL::RIGHT_TURN) continue;  // inside
                if (o0 != CGAL::LEFT_TURN && o1 != CGAL::LEFT_TURN) {
                    empty = true;  // outside, or touching at one end only
                    break;
                }
                // A strict crossing at u = f0 / (f0 - f1).
                const FT f0 = i == 1 && sec.onChordLine0 ? FT(0) : orient2(ta, tb, s0);
                const FT f1 = i == 1 && sec.onChordLine1 ? FT(0) : orient2(ta, tb, s1);
                const FT u = f0 / (f0 - f1);
                if (o0 == CGAL::RIGHT_TURN) {  // entering
                    if (loSide == -1 || lo < u) {
                        lo = u;
                        loSide = i;
                    }
                } else if (hiSide == -1 || u < hi) {
                    hi = u;
                    hiSide = i;
                }
            }
            if (empty || !(lo < hi)) continue;
            // Seen edge-on from m: a cover of zero width, which cannot change the outcome.
            if (CGAL::orientation(s0, s1, m2) == CGAL::COLLINEAR) continue;
            const FT t0 = loSide == -1  ? chordParameter(m2, s0, a2, b2)
                          : loSide == 1 ? chordParameter(m2, s0 + lo * (s1 - s0), a2, b2)
                                        : paramOf(s0, loSide);
            const FT t1 = hiSide == -1  ? chordParameter(m2, s1, a2, b2)
                          : hiSide == 1 ? chordParameter(m2, s0 + hi * (s1 - s0), a2, b2)
                                        : paramOf(s1, hiSide);
            const int id0 = loSide == -1 ? sec.id0 : -1, id1 = hiSide == -1 ? sec.id1 : -1;
            if (t1 < t0)
                covers.push_back({t1, t0, id1, id0});
            else
                covers.push_back({t0, t1, id0, id1});
        }
        // Equal ids: the same point, so the same parameter.
        auto same = [](int a, int b) { return a >= 0 && a == b; };
        std::sort(covers.begin(), covers.end(), [&](const Cover& x, const Cover& y) {
            return !same(x.loId, y.loId) && x.lo < y.lo;
        });
        FT reach = tlo;
        int reachId = -1;
        for (const Cover& cv : covers) {
            if (!same(reachId, cv.loId) && reach < cv.lo) break;
            if (!same(reachId, cv.hiId) && reach < cv.hi) {
                reach = cv.hi;
                reachId = cv.hiId;
            }
        }
        if (reach < thi) return false;  // part of the chord is seen through f
    }
    return event;
}

}  // namespace

void addCone(std::vector<HalfSpace>& hs, const Point3& apex, const Vector3& n, Vector3 u1,
             Vector3 u2) {
    if (CGAL::sign(CGAL::cross_product(u1, u2) * n) == CGAL::NEGATIVE) std::swap(u1, u2);
    hs.emplace_back(CGAL::cross_product(n, u1), apex);
    hs.emplace_back(CGAL::cross_product(u2, n), apex);
}

void traceWedge(const Polygon& rec, const Polygon& lit, const Point3& apex, const Vector3& n,
                const std::vector<HalfSpace>& halfspaces, EdgeType type, const CurveGenerators& gen,
                EventCounters& counters, std::vector<Curve>& out) {
    // The wedge lies in plane(apex, n); its trace on the receiver plane is a line.
    if (CGAL::cross_product(n, rec.plane.orthogonal_vector()) == CGAL::NULL_VECTOR) return;
    auto inter = CGAL::intersection(Plane3(apex, n), rec.plane);
    if (!inter) return;
    const Line3* line = boost::get<Line3>(&*inter);
    if (!line) return;
    ++counters.wedges;
    // Through the apex when the apex lies on the receiver (an occluder standing on it): the
    // cone's planes then bound the line exactly at parameter 0, with no exact comparison.
    const Point3 p3 =
        rec.plane.oriented_side(apex) == CGAL::ON_ORIENTED_BOUNDARY ? apex : line->point(0);
    const Vector3 d3 = line->to_vector();
    Range r;
    for (const auto& [c, o] : halfspaces) r.require((p3 - o) * c, d3 * c);
    const Vector3 nl = lit.plane.orthogonal_vector();
    r.require((p3 - lit.plane.point()) * nl, d3 * nl);  // in front of the light
    if (r.empty) return;
    auto pieces =
        intersect(clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3)), r);
    emitPieces(rec, p3, d3, pieces, type, gen, out);
}

HullD HullD::of(const std::vector<std::array<double, 3>>& pts, double scale) {
    HullD h;
    const size_t n = pts.size();
    auto sub = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
        return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    };
    h.margin = 1e-9 * scale;
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j)
            for (size_t k = j + 1; k < n; ++k) {
                const auto u = sub(pts[j], pts[i]), v = sub(pts[k], pts[i]);
                std::array<double, 3> nv{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                                         u[0] * v[1] - u[1] * v[0]};
                const double len = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
                if (!(len > 1e-12 * scale * scale)) continue;
                for (double& c : nv) c /= len;
                const double d = -(nv[0] * pts[i][0] + nv[1] * pts[i][1] + nv[2] * pts[i][2]);
                bool below = true, above = true;
                for (const auto& p : pts) {
                    const double f = nv[0] * p[0] + nv[1] * p[1] + nv[2] * p[2] + d;
                    below &= f <= h.margin;
                    above &= f >= -h.margin;
                }
                if (below) h.planes.push_back({nv[0], nv[1], nv[2], d});
                if (above && !below) h.planes.push_back({-nv[0], -nv[1], -nv[2], -d});
            }
    return h;
}

bool HullD::meets(const std::array<double, 3>& a, const std::array<double, 3>& b) const {
    double lo = 0, hi = 1;
    for (const auto& pl : planes) {
        const double fa = pl[0] * a[0] + pl[1] * a[1] + pl[2] * a[2] + pl[3] - 2 * margin;
        const double fb = pl[0] * b[0] + pl[1] * b[1] + pl[2] * b[2] + pl[3] - 2 * margin;
        if (fa > 0 && fb > 0) return false;
        if (fa > 0)
            lo = std::max(lo, fa / (fa - fb));
        else if (fb > 0)
            hi = std::min(hi, fa / (fa - fb));
        if (hi < lo) return false;
    }
    return true;
}

std::vector<std::array<double, 3>> hullPoints(const ExactScene& s, const Polygon& poly) {
    std::vector<std::array<double, 3>> pts;
    if (poly.vertices.size() <= 12) {
        for (int v : poly.vertices) pts.push_back(s.pointsD[v]);
        return pts;
    }
    for (int c = 0; c < 8; ++c)
        pts.push_back({(c & 1 ? poly.box.hi : poly.box.lo)[0],
                       (c & 2 ? poly.box.hi : poly.box.lo)[1],
                       (c & 4 ? poly.box.hi : poly.box.lo)[2]});
    return pts;
}

bool isSilhouette(const ExactScene& s, const Edge& e, const std::vector<const Point3*>& from) {
    if (e.flat) return false;  // between two pieces of one plane: no fold, even seen edge-on
    if (e.polygons.size() != 2) return true;  // free edge, or non-manifold: conservative
    int common = 0;
    for (int pid : e.polygons)
        for (const Point3* p : from) {
            const int sd = side(s.polygons[pid], *p);
            if (sd == 0) return true;
            if (common == 0) common = sd;
            if (sd != common) return true;
        }
    return false;
}

Box3 shadowBox(const ExactScene& s, const Polygon& rec,
               const std::vector<std::array<double, 3>>& from,
               const std::vector<std::array<double, 3>>& through) {
    // The receiver plane in double; a relative margin covers its rounding.
    const Vector3 nv = rec.plane.orthogonal_vector();
    const double n[3] = {CGAL::to_double(nv.x()), CGAL::to_double(nv.y()), CGAL::to_double(nv.z())};
    const double d = CGAL::to_double(rec.plane.d());
    auto dist = [&](const std::array<double, 3>& p) {
        return n[0] * p[0] + n[1] * p[1] + n[2] * p[2] + d;
    };
    Box3 hull = rec.box;
    for (const auto& p : through) hull.add(p);
    Box3 box;
    for (const auto& p : through) box.add(p);
    for (const auto& q : from) {
        const double dq = dist(q);
        for (const auto& p : through) {
            const double dp = dist(p);
            // The ray from q through p reaches the plane beyond p only if it goes down to it
            // (with a margin for rounding); otherwise the volume is unbounded that way.
            if (!(dq - dp > 1e-9 * (std::abs(dq) + std::abs(dp)) && dp > -1e-9 * std::abs(dq)))
                return hull.padded();
            const double u = dq / (dq - dp);
            std::array<double, 3> x;
            for (int k = 0; k < 3; ++k) x[k] = q[k] + u * (p[k] - q[k]);
            box.add(x);
        }
    }
    // Grow by a relative margin: the traces are rounded.
    const double m = 1e-9 * std::max(1.0, box.diagonal());
    for (int k = 0; k < 3; ++k) {
        box.lo[k] = std::max(box.lo[k] - m, hull.lo[k]);
        box.hi[k] = std::min(box.hi[k] + m, hull.hi[k]);
    }
    return box.padded();
}

std::vector<Interval> clipLineToPolygon(const std::vector<Point2>& outline, const Point2& p,
                                        const Vector2& d) {
    std::vector<FT> us;
    const size_t n = outline.size();
    const Point2 q = p + d;
    const FT dd = d * d;
    for (size_t i = 0; i < n; ++i) {
        const Point2& a = outline[i];
        const Point2& b = outline[(i + 1) % n];
        const CGAL::Orientation oa = CGAL::orientation(p, q, a);
        const CGAL::Orientation ob = CGAL::orientation(p, q, b);
        if (oa == CGAL::COLLINEAR) us.push_back(((a - p) * d) / dd);
        if (oa != CGAL::COLLINEAR && ob != CGAL::COLLINEAR && oa != ob) {
            // Proper crossing: solve p + u d = a + t (b - a) for u.
            const Vector2 e = b - a;
            const Vector2 ap = a - p;
            const FT den = d.x() * e.y() - d.y() * e.x();
            us.push_back((ap.x() * e.y() - ap.y() * e.x()) / den);
        }
    }
    std::sort(us.begin(), us.end());
    us.erase(std::unique(us.begin(), us.end()), us.end());
    std::vector<Interval> out;
    for (size_t i = 0; i + 1 < us.size(); ++i) {
        const Point2 mid = p + ((us[i] + us[i + 1]) / 2) * d;
        if (CGAL::bounded_side_2(outline.begin(), outline.end(), mid, K()) ==
            CGAL::ON_UNBOUNDED_SIDE)
            continue;
        if (!out.empty() && out.back().second == us[i])
            out.back().second = us[i + 1];
        else
            out.emplace_back(us[i], us[i + 1]);
    }
    return out;
}

namespace {

/// D0 pieces on one line that overlap without being equal (the edge of a merged face against
/// the same edge split where a third polygon meets it) are cut at each other's end points and
/// every part is kept once, with the generators and direction of the first piece covering it:
/// the union of the pieces, as the unmerged faces gave it. Pieces that overlap no other stay
/// as they are, where they are.
std::vector<Curve> uniteCollinear(std::vector<Curve> pieces) {
    std::vector<std::vector<Curve>> slots(pieces.size());  // what replaces each piece
    std::vector<char> done(pieces.size(), 0);
    for (size_t i = 0; i < pieces.size(); ++i) {
        if (done[i]) continue;
        const Point2 p = pieces[i].points.front(), q = pieces[i].points.back();
        const Vector2 d = q - p;
        auto at = [&](const Point2& x) { return (x - p) * d; };  // increasing along the line
        std::vector<size_t> line;
        std::vector<std::pair<FT, FT>> spans;
        for (size_t j = i; j < pieces.size(); ++j)
            if (!done[j] && CGAL::collinear(p, q, pieces[j].points.front()) &&
                CGAL::collinear(p, q, pieces[j].points.back())) {
                line.push_back(j);
                done[j] = 1;
                const FT a = at(pieces[j].points.front()), b = at(pieces[j].points.back());
                spans.emplace_back(CGAL::min(a, b), CGAL::max(a, b));
            }
        std::sort(spans.begin(), spans.end());
        bool overlap = false;
        for (size_t k = 1; k < spans.size() && !overlap; ++k)
            overlap = spans[k].first < spans[k - 1].second;
        if (!overlap) {
            for (size_t j : line) slots[j].push_back(std::move(pieces[j]));
            continue;
        }
        std::vector<std::pair<FT, Point2>> ends;
        for (size_t j : line)
            for (const Point2* x : {&pieces[j].points.front(), &pieces[j].points.back()})
                ends.emplace_back(at(*x), *x);
        std::sort(ends.begin(), ends.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        ends.erase(std::unique(ends.begin(), ends.end(),
                               [](const auto& a, const auto& b) { return a.first == b.first; }),
                   ends.end());
        for (size_t k = 0; k + 1 < ends.size(); ++k) {
            const FT mid = (ends[k].first + ends[k + 1].first) / 2;
            for (size_t j : line) {
                const FT a = at(pieces[j].points.front()), b = at(pieces[j].points.back());
                if (mid < CGAL::min(a, b) || CGAL::max(a, b) < mid) continue;
                Curve c;
                c.type = pieces[j].type;
                c.gen = pieces[j].gen;
                c.points = {ends[k].second, ends[k + 1].second};
                if (b < a) std::swap(c.points[0], c.points[1]);
                slots[i].push_back(std::move(c));
                break;
            }
        }
    }
    std::vector<Curve> out;
    for (auto& slot : slots)
        for (auto& c : slot) out.push_back(std::move(c));
    return out;
}

}  // namespace

Contacts contactCurves(const ExactScene& s, int receiver) {
    const Polygon& rec = s.polygons[receiver];
    Contacts result;
    std::vector<Curve> raw;
    for (int oid : s.tree.query(rec.box.padded())) {
        if (oid == receiver) continue;
        const Polygon& occ = s.polygons[oid];
        CurveGenerators gen;
        gen.occluder = oid;
        if (allOnPlane(s, occ, rec.plane)) {
            // Coplanar overlap: the other polygon's edges, clipped to the receiver, bound it.
            const bool opposite =
                CGAL::sign(rec.plane.orthogonal_vector() * occ.plane.orthogonal_vector()) < 0;
            const bool onTop =
                opposite || (occ.light && !rec.light) || (occ.light == rec.light && oid < receiver);
            if (onTop) result.coveredBy.push_back(oid);
            for (size_t i = 0; i < occ.vertices.size(); ++i) {
                const Point3& a = s.points[occ.vertices[i]];
                const Point3& b = s.points[occ.vertices[(i + 1) % occ.vertices.size()]];
                const Point2 a2 = rec.proj.project(a);
                const Vector2 d2 = rec.proj.project(b - a);
                auto pieces = intersect(clipLineToPolygon(rec.outline, a2, d2),
                                        std::vector<Interval>{{FT(0), FT(1)}});
                emitPieces(rec, a, b - a, pieces, EdgeType::D0, gen, raw);
            }
            continue;
        }
        if (!anyStrictlyInFront(s, occ, rec)) continue;
        auto inter = CGAL::intersection(rec.plane, occ.plane);
        if (!inter) continue;
        const Line3* line = boost::get<Line3>(&*inter);
        if (!line) continue;
        const Point3 p3 = line->point(0);
        const Vector3 d3 = line->to_vector();
        auto inRec = clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3));
        if (inRec.empty()) continue;
        auto inOcc = clipLineToPolygon(occ.outline, occ.proj.project(p3), occ.proj.project(d3));
        emitPieces(rec, p3, d3, intersect(inRec, inOcc), EdgeType::D0, gen, raw);
    }
    // Drop pieces along the receiver's boundary, and exact duplicates (a cube's bottom face and
    // its side faces give the same footprint segments).
    std::set<std::pair<Point2, Point2>> seen;
    for (auto& c : raw) {
        const Point2 mid = CGAL::midpoint(c.points.front(), c.points.back());
        if (onBoundary(rec.outline, mid)) continue;
        auto key = std::minmax(c.points.front(), c.points.back());
        if (!seen.insert({key.first, key.second}).second) continue;
        result.curves.push_back(std::move(c));
    }
    result.curves = uniteCollinear(std::move(result.curves));
    return result;
}

std::vector<Curve> criticalCurves(const ExactScene& s, int receiver, int light,
                                  EventCounters& counters, const EventOptions& options) {
    const EventContext cx(s);
    return criticalCurves(cx, receiver, light, counters, options);
}

std::vector<Curve> criticalCurves(const EventContext& cx, int receiver, int light,
                                  EventCounters& counters, const EventOptions& options) {
    const ExactScene& s = cx.scene;
    Poller poller(options.poll);
    std::vector<Curve> out;
    const Polygon& rec = s.polygons[receiver];
    const Polygon& lit = s.polygons[light];
    // The receiver must see some of the light's front.
    // Sides of input vertices come from filtered orientation predicates on the input doubles
    // (cx.side): exact, and far cheaper than Epeck's plane tests.
    const bool lightInFront = cx.anyStrictlyInFront(lit, receiver);
    const bool recInFront = cx.anyStrictlyInFront(rec, light);
    if (!lightInFront || !recInFront) return out;

    // Where the light's own plane cuts the receiver, the light turns its back on the receiver's
    // points beyond: the cosine at the light falls to zero there with a jump in the derivative
    // of the irradiance (D1), with or without occluders. Typed EV, with no vertex or occluder.
    {
        bool behind = false, front = false;
        for (int v : rec.vertices) {
            const int sd = cx.side(light, v);
            behind |= sd < 0;
            front |= sd > 0;
        }
        if (behind && front) {
            auto inter = CGAL::intersection(lit.plane, rec.plane);
            const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
            if (line) {
                const Point3 p3 = line->point(0);
                const Vector3 d3 = line->to_vector();
                const Range unbounded;
                auto pieces = intersect(
                    clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3)),
                    unbounded);
                CurveGenerators gen;
                gen.light = light;
                emitPieces(rec, p3, d3, pieces, EdgeType::EV, gen, out);
            }
        }
    }

    // Shaft culling: occluders must meet the box of light and receiver and lie partly strictly
    // in front of both planes (every blocking point is between a receiver point and the light).
    Box3 shaft = rec.box;
    shaft.add(lit.box);
    std::vector<int> occluders;
    for (int oid : s.tree.query(shaft.padded())) {
        if (oid == receiver || oid == light) continue;
        const Polygon& occ = s.polygons[oid];
        if (!cx.anyStrictlyInFront(occ, receiver) || !cx.anyStrictlyInFront(occ, light)) continue;
        occluders.push_back(oid);
    }
    counters.occluders += long(occluders.size());
    if (occluders.empty()) return out;

    // Candidate occluder edges and vertices (welded ids, each once), with one owning polygon.
    std::vector<std::pair<int, int>> edges, vertices;  // (id, polygon)
    {
        std::set<int> seenE, seenV;
        for (int oid : occluders)
            for (size_t i = 0; i < s.polygons[oid].edges.size(); ++i) {
                const int eid = s.polygons[oid].edges[i];
                const Edge& e = s.edges[eid];
                // Edges in the receiver plane are contacts (D0); edges that are not strictly in
                // front of both the light and the receiver somewhere cannot block.
                const int ra = cx.side(receiver, e.a), rb = cx.side(receiver, e.b);
                const int la = cx.side(light, e.a), lb = cx.side(light, e.b);
                if (ra == 0 && rb == 0) continue;
                if (la <= 0 && lb <= 0) continue;
                if (ra <= 0 && rb <= 0) continue;
                if (seenE.insert(eid).second) edges.emplace_back(eid, oid);
                if (s.corner[e.a] && la > 0 && ra > 0 && seenV.insert(e.a).second)
                    vertices.emplace_back(e.a, oid);
                if (s.corner[e.b] && lb > 0 && rb > 0 && seenV.insert(e.b).second)
                    vertices.emplace_back(e.b, oid);
            }
    }

    auto addWedge = [&](const Point3& apex, const Vector3& n,
                        const std::vector<HalfSpace>& halfspaces, EdgeType type,
                        const CurveGenerators& gen) {
        traceWedge(rec, lit, apex, n, halfspaces, type, gen, counters, out);
    };

    // EV: light vertex v, occluder edge ab. Wedge {v + t (p - v) : p in ab, t >= 1}.
    for (size_t i = 0; i < lit.vertices.size(); ++i) {
        const int vid = lit.vertices[i];
        const Point3& v = s.points[vid];
        if (cx.side(receiver, vid) <= 0 || !ringCorner(s, lit, i)) continue;  // no corner: no event
        for (const auto& [eid, oid] : edges) {
            const Edge& e = s.edges[eid];
            poller.tick();
            if (!cx.silhouette(e, {vid})) continue;
            // The wedge lies in plane(v, a, b): nothing when the receiver is strictly on one
            // side of it (decided exactly on the input points, before any construction).
            if (cx.planeMisses(vid, e.a, e.b, rec)) continue;
            const Point3& a = s.points[e.a];
            const Point3& b = s.points[e.b];
            const Vector3 n = CGAL::cross_product(a - v, b - v);
            if (n == CGAL::NULL_VECTOR) continue;
            CurveGenerators gen;
            gen.light = light;
            gen.lightVertex = vid;
            gen.occluder = oid;
            gen.occluderEdge = eid;
            addWedge(v, n,
                     {{CGAL::cross_product(n, a - v), v},
                      {CGAL::cross_product(b - v, n), v},
                      {CGAL::cross_product(b - a, n), a}},
                     EdgeType::EV, gen);
        }
    }
    // VE: light edge q1q2, occluder vertex w. Wedge w + cone(w - q1, w - q2).
    for (size_t i = 0; i < lit.edges.size(); ++i) {
        const int leid = lit.edges[i];
        const Edge& le = s.edges[leid];
        const Point3& q1 = s.points[le.a];
        const Point3& q2 = s.points[le.b];
        if (cx.side(receiver, le.a) <= 0 && cx.side(receiver, le.b) <= 0) continue;
        for (const auto& [w_id, oid] : vertices) {
            poller.tick();
            // The wedge lies in plane(q1, q2, w).
            if (cx.planeMisses(le.a, le.b, w_id, rec)) continue;
            bool generates = false;
            for (int eid : s.vertexEdges[w_id])
                if (cx.silhouette(s.edges[eid], {le.a, le.b})) {
                    generates = true;
                    break;
                }
            if (!generates) continue;
            const Point3& w = s.points[w_id];
            const Vector3 d1 = w - q1, d2 = w - q2;
            const Vector3 n = CGAL::cross_product(d1, d2);
            if (n == CGAL::NULL_VECTOR) continue;
            CurveGenerators gen;
            gen.light = light;
            gen.lightEdge = leid;
            gen.occluder = oid;
            gen.occluderVertex = w_id;
            addWedge(w, n, {{CGAL::cross_product(d2, n), w}, {CGAL::cross_product(n, d1), w}},
                     EdgeType::VE, gen);
        }
    }

    // Generators of occluder-occluder events: edges and vertices that are silhouettes from some
    // point of the light (its vertices span it, and sides are linear, so the test is exact).
    std::vector<std::array<double, 3>> lightD;
    for (int v : lit.vertices) lightD.push_back(s.pointsD[v]);
    std::vector<std::pair<int, int>> silEdges;
    for (const auto& [eid, oid] : edges)
        if (cx.silhouette(s.edges[eid], lit.vertices)) silEdges.emplace_back(eid, oid);
    std::vector<int> silVertices;
    for (const auto& [wid, oid] : vertices)
        for (int eid : s.vertexEdges[wid])
            if (cx.silhouette(s.edges[eid], lit.vertices)) {
                silVertices.push_back(wid);
                break;
            }

    // Occluder-occluder EV: occluder vertex w and edge ab of another occluder. The critical
    // lines pass through w and ab and meet the light in the segment [l1, l2] where the plane
    // (w, a, b) cuts it. Either ab is nearer the light (the lines from the light through ab
    // graze w: the trace is the cone at w opposite to ab's part in front of the light), or w is
    // (the lines from the light through w graze ab: the trace lies beyond ab, in the cone at w
    // spanned by ab). Pruned in double first: w must lie in ab's shadow box, or ab meet w's.
    {
        // Both generators lie on a line from the light to the receiver: in the hull of both.
        std::vector<std::array<double, 3>> shaftPoints = hullPoints(s, rec);
        shaftPoints.insert(shaftPoints.end(), lightD.begin(), lightD.end());
        const HullD hull = HullD::of(shaftPoints, s.bounds.diagonal());
        std::vector<int> inShaft;
        for (int wid : silVertices)
            if (hull.meets(s.pointsD[wid], s.pointsD[wid])) inShaft.push_back(wid);
        silVertices = std::move(inShaft);
        std::vector<Box3> vertexShadow, vertexPoint;
        for (int wid : silVertices) {
            vertexShadow.push_back(shadowBox(s, rec, lightD, {s.pointsD[wid]}));
            Box3 p;
            p.add(s.pointsD[wid]);
            vertexPoint.push_back(p);
        }
        // The vertices near each edge come from two box trees rather than a scan of all of
        // them; merged in increasing index, they are visited in the order of the scan.
        const BoxTree pointTree(std::move(vertexPoint)), shadowTree(vertexShadow);
        std::vector<int> near;
        for (const auto& [eid, oid] : silEdges) {
            const Edge& e = s.edges[eid];
            if (!hull.meets(s.pointsD[e.a], s.pointsD[e.b])) continue;
            const Point3& a = s.points[e.a];
            const Point3& b = s.points[e.b];
            const Box3 edgeShadow = shadowBox(s, rec, lightD, {s.pointsD[e.a], s.pointsD[e.b]});
            Box3 edgeBox;
            edgeBox.add(s.pointsD[e.a]);
            edgeBox.add(s.pointsD[e.b]);
            {
                const std::vector<int> byEdge = pointTree.query(edgeShadow);
                const std::vector<int> byVertex = shadowTree.query(edgeBox.padded());
                near.clear();
                std::set_union(byEdge.begin(), byEdge.end(), byVertex.begin(), byVertex.end(),
                               std::back_inserter(near));
            }
            for (const int k : near) {
                const int wid = silVertices[k];
                if (wid == e.a || wid == e.b) continue;
                poller.tick();
                // Another occluder: w on a face of ab would make the plane that face's own.
                bool sameFace = false;
                for (int pid : e.polygons) sameFace |= hasVertex(s.polygons[pid], wid);
                if (sameFace) continue;
                // The curve lies in plane(w, a, b): nothing when the receiver misses it.
                if (cx.planeMisses(wid, e.a, e.b, rec)) continue;
                const Point3& w = s.points[wid];
                if (!cx.silhouette(e, {wid})) continue;
                bool vertexSil = false;
                for (int we : s.vertexEdges[wid])
                    if (cx.silhouette(s.edges[we], {e.a, e.b})) {
                        vertexSil = true;
                        break;
                    }
                if (!vertexSil) continue;
                ++counters.occluderPairs;
                const Vector3 n = CGAL::cross_product(a - w, b - w);
                if (n == CGAL::NULL_VECTOR) continue;
                int above = 0, below = 0;
                for (int q : lit.vertices) {
                    // sign((q - w) . ((a - w) x (b - w))), on the input points
                    const int sg = cx.orientation(wid, e.a, e.b, q);
                    above += sg > 0;
                    below += sg < 0;
                }
                if (above == int(lit.vertices.size()) || below == int(lit.vertices.size()))
                    continue;
                auto inter = CGAL::intersection(Plane3(w, n), lit.plane);
                const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
                if (!line) continue;
                const Point3 lp = line->point(0);
                const Vector3 ld = line->to_vector();
                CurveGenerators gen;
                gen.light = light;
                gen.occluder = oid;
                gen.occluderVertex = wid;
                gen.occluderEdge = eid;
                for (const auto& [u0, u1] :
                     clipLineToPolygon(lit.outline, lit.proj.project(lp), lit.proj.project(ld))) {
                    const Point3 l1 = lp + u0 * ld, l2 = lp + u1 * ld;
                    // ab nearer the light: its part strictly in front of the light's plane.
                    const FT da = lit.plane.a() * a.x() + lit.plane.b() * a.y() +
                                  lit.plane.c() * a.z() + lit.plane.d();
                    const FT db = lit.plane.a() * b.x() + lit.plane.b() * b.y() +
                                  lit.plane.c() * b.z() + lit.plane.d();
                    if (CGAL::sign(da) > 0 || CGAL::sign(db) > 0) {
                        const Point3 cut = a + (da / (da - db)) * (b - a);
                        const Point3 a1 = CGAL::sign(da) > 0 ? a : cut;
                        const Point3 b1 = CGAL::sign(db) > 0 ? b : cut;
                        if (a1 != b1) {
                            std::vector<HalfSpace> hs;
                            addCone(hs, w, n, w - a1, w - b1);
                            addCone(hs, w, n, w - l1, w - l2);
                            addWedge(w, n, hs, EdgeType::EV, gen);
                        }
                    }
                    // w nearer the light: beyond ab.
                    std::vector<HalfSpace> hs;
                    addCone(hs, w, n, a - w, b - w);
                    addCone(hs, w, n, w - l1, w - l2);
                    hs.emplace_back(CGAL::cross_product(b - a, n), a);
                    addWedge(w, n, hs, EdgeType::EV, gen);
                }
            }
        }
    }

    // Face plane: where the receiver crosses the plane P of an occluder face f that cuts the
    // light, f is seen edge-on and the occluder's silhouette swaps f's near and far edges; the
    // solid angle f hides grows with |distance to P|, so the irradiance has a kink (D1). In P
    // this is 2D visibility: x on the line P ∩ plane(receiver) is on the event where some
    // segment from x to the light's chord P ∩ light passes through f. That changes only where x
    // crosses the line through a vertex of f and a chord end, or enters f (a contact, D0): test
    // the midpoint of each piece between those parameters. Typed EV; see CurveGenerators.
    for (int fid : occluders) {
        const Polygon& f = s.polygons[fid];
        // The curve lies in f's plane: nothing when the receiver is strictly on one side.
        if (cx.planeMisses(fid, rec)) continue;
        if (CGAL::cross_product(f.plane.orthogonal_vector(), rec.plane.orthogonal_vector()) ==
            CGAL::NULL_VECTOR)
            continue;
        // Cheap before exact: some light vertex strictly on each side of P, and the face's
        // shadow volume reaching the receiver (the event's points are on lines from the light
        // through f, beyond it).
        bool pos = false, neg = false;
        for (int v : lit.vertices) {
            const int sd = cx.side(fid, v);
            pos |= sd > 0;
            neg |= sd < 0;
        }
        if (!pos || !neg) continue;
        if (!shadowBox(s, rec, lightD, hullPoints(s, f)).overlaps(rec.box.padded())) continue;
        const auto chords = facePlaneChords(s, rec, lit, f);
        if (chords.empty()) continue;
        auto inter = CGAL::intersection(f.plane, rec.plane);
        const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
        if (!line) continue;
        const Point3 p3 = line->point(0);
        const Vector3 d3 = line->to_vector();
        Range r;
        const Vector3 nl = lit.plane.orthogonal_vector();
        r.require((p3 - lit.plane.point()) * nl, d3 * nl);  // in front of the light
        const auto allowed = intersect(
            clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3)), r);
        if (allowed.empty()) continue;
        ++counters.facePlanes;
        std::vector<FT> us;
        for (const auto& [u0, u1] : allowed) {
            us.push_back(u0);
            us.push_back(u1);
        }
        for (const auto& [u0, u1] :
             clipLineToPolygon(f.outline, f.proj.project(p3), f.proj.project(d3))) {
            us.push_back(u0);
            us.push_back(u1);
        }
        // x = p3 + u d3 on the line through vertex w and chord end l: (w - l) x (x - l) . nf = 0.
        const Vector3 nf = f.plane.orthogonal_vector();
        for (const auto& chord : chords)
            for (const Point3* l : {&chord.first, &chord.second})
                for (int wid : f.vertices) {
                    const Vector3 wl = s.points[wid] - *l;
                    const FT b = CGAL::cross_product(wl, d3) * nf;
                    if (CGAL::sign(b) == CGAL::ZERO) continue;
                    us.push_back(-(CGAL::cross_product(wl, p3 - *l) * nf) / b);
                }
        std::sort(us.begin(), us.end());
        us.erase(std::unique(us.begin(), us.end()), us.end());
        std::vector<Interval> pieces;
        for (size_t i = 0; i + 1 < us.size(); ++i) {
            const FT mid = (us[i] + us[i + 1]) / 2;
            bool in = false;
            for (const auto& [u0, u1] : allowed) in |= u0 <= mid && mid <= u1;
            if (!in || !facePlanePoint(f, p3 + mid * d3, chords)) continue;
            if (!pieces.empty() && pieces.back().second == us[i])
                pieces.back().second = us[i + 1];
            else
                pieces.emplace_back(us[i], us[i + 1]);
        }
        CurveGenerators gen;
        gen.light = light;
        gen.occluder = fid;
        gen.occluderEdge = f.edges[0];
        emitPieces(rec, p3, d3, pieces, EdgeType::EV, gen, out);
    }

    eeeCurves(cx, receiver, light, silEdges, options, counters, out);
    eeeOccluderCurves(cx, receiver, light, silEdges, options, counters, out);
    return out;
}

namespace {

/// True when the open segment (a, b) passes through the interior of polygon `poly`.
bool crossesPolygon(const Polygon& poly, const Point3& a, const Point3& b) {
    const CGAL::Oriented_side sa = poly.plane.oriented_side(a), sb = poly.plane.oriented_side(b);
    if (sa == CGAL::ON_ORIENTED_BOUNDARY || sb == CGAL::ON_ORIENTED_BOUNDARY || sa == sb)
        return false;
    auto inter = CGAL::intersection(poly.plane, Segment3(a, b));
    if (!inter) return false;
    const Point3* p = boost::get<Point3>(&*inter);
    if (!p) return false;
    return CGAL::bounded_side_2(poly.outline.begin(), poly.outline.end(), poly.proj.project(*p),
                                K()) == CGAL::ON_BOUNDED_SIDE;
}

/// Whether the segment ab crosses a polygon other than the receiver, the light and the
/// generators. Candidates come from the box tree along the segment (not its box); each is
/// decided from interval bounds where they suffice, exactly otherwise.
bool blocked(const EventContext& cx, const Point3& a, const Point3& b, int receiver, int light,
             const std::vector<int>& generators, Poller& poller) {
    const ExactScene& s = cx.scene;
    const IvPoint ia = approxPoint(a), ib = approxPoint(b);
    std::array<double, 3> da, db;
    double pad = 1e-9 * s.bounds.diagonal();
    int k = 0;
    for (const auto& [pa, pb] :
         {std::make_pair(ia.x, ib.x), std::make_pair(ia.y, ib.y), std::make_pair(ia.z, ib.z)}) {
        da[k] = 0.5 * (pa.inf() + pa.sup());
        db[k] = 0.5 * (pb.inf() + pb.sup());
        pad = std::max({pad, pa.sup() - pa.inf(), pb.sup() - pb.inf()});
        ++k;
    }
    if (!std::isfinite(pad)) pad = 1e300;  // unbounded intervals: every box is a candidate
    return s.tree.anyOnSegment(da, db, pad, [&](int c) {
        if (c == receiver || c == light) return false;
        if (std::find(generators.begin(), generators.end(), c) != generators.end()) return false;
        poller.tick();
        switch (crossesFiltered(cx.filter(c), ia, ib)) {
            case Decided::No:
                return false;
            case Decided::Yes:
                return true;
            default:
                return crossesPolygon(s.polygons[c], a, b);
        }
    });
}

/// Whether the critical line from receiver point m through occluder vertex w to light point q
/// passes through the occluder's inside at w: m, or q, strictly behind every face at w. Then w
/// is not a silhouette point of that line (it is seen from inside the solid, e.g. from under a
/// box through its top corner), and the generator faces, which `blocked` ignores, hide it.
/// Needs two faces or more at w (a single polygon has no inside).
bool entersCorner(const ExactScene& s, int w, const Point3& m, const Point3& q, int receiver,
                  int light) {
    std::vector<int> faces;
    for (int eid : s.vertexEdges[w])
        for (int p : s.edges[eid].polygons)
            if (p != receiver && p != light &&
                std::find(faces.begin(), faces.end(), p) == faces.end())
                faces.push_back(p);
    if (faces.size() < 2) return false;
    auto behindAll = [&](const Point3& x) {
        for (int f : faces)
            if (side(s.polygons[f], x) >= 0) return false;
        return true;
    };
    return behindAll(m) || behindAll(q);
}

double length3(const Point3& a, const Point3& b) {
    return std::sqrt(CGAL::to_double(CGAL::squared_distance(a, b)));
}

}  // namespace

bool isFacePlane(const Curve& c) {
    return c.type == EdgeType::EV && c.gen.lightVertex < 0 && c.gen.lightEdge < 0 &&
           c.gen.occluderVertex < 0 && c.gen.occluder >= 0;
}

std::vector<Curve> clipHiddenCurves(const ExactScene& s, int receiver, std::vector<Curve> curves,
                                    double& removedLength, double& totalLength) {
    const EventContext cx(s);
    return clipHiddenCurves(cx, receiver, std::move(curves), removedLength, totalLength);
}

std::vector<Curve> clipHiddenCurves(const EventContext& cx, int receiver, std::vector<Curve> curves,
                                    double& removedLength, double& totalLength,
                                    const std::function<void()>* poll) {
    const ExactScene& s = cx.scene;
    const Polygon& rec = s.polygons[receiver];
    struct Seg {
        Point2 a, b;
        CGAL::Bbox_2 box;
        int curve, index;  ///< the curve and the segment's place along it
    };
    std::vector<Seg> all;
    std::vector<Box3> allBoxes;
    for (size_t ci = 0; ci < curves.size(); ++ci)
        for (size_t i = 0; i + 1 < curves[ci].points.size(); ++i) {
            const auto& c = curves[ci];
            all.push_back({c.points[i], c.points[i + 1],
                           c.points[i].bbox() + c.points[i + 1].bbox(), int(ci), int(i)});
            const CGAL::Bbox_2& b = all.back().box;
            Box3 b3;
            b3.lo = {b.xmin(), b.ymin(), 0};
            b3.hi = {b.xmax(), b.ymax(), 0};
            allBoxes.push_back(b3);
        }
    // The segments that can cross a given one, in their order in `all` (the tree answers in
    // increasing id), so the cut points are built in the same order as by a scan of `all`.
    const BoxTree segTree(std::move(allBoxes));
    // Each curve is clipped on its own (against the segments of all), curves in parallel, and
    // the pieces are joined in curve order with their lengths summed in that order.
    const size_t nc = curves.size();
    std::vector<std::vector<Curve>> outs(nc);
    std::vector<double> removedOf(nc, 0.0), totalOf(nc, 0.0);
    auto clipOne = [&](size_t ci, Poller& poller) {
        std::vector<Curve>& out = outs[ci];
        auto& c = curves[ci];
        const bool ev = c.type == EdgeType::EV && c.gen.lightVertex >= 0;
        const bool ve = c.type == EdgeType::VE && c.gen.lightEdge >= 0 && c.gen.occluderVertex >= 0;
        const bool oo = c.type == EdgeType::EV && c.gen.lightVertex < 0 &&
                        c.gen.occluderVertex >= 0 && c.gen.occluderEdge >= 0;
        const bool eee =
            c.type == EdgeType::EEE && c.gen.occluderEdge >= 0 && c.gen.occluderEdge2 >= 0;
        const bool fp = isFacePlane(c);
        if (!ev && !ve && !oo && !eee && !fp) {
            out.push_back(std::move(c));
            return;
        }
        // Polygons allowed on the critical line: those holding the occluder edges or vertex.
        std::vector<int> generators;
        if (ev || oo || eee) generators = s.edges[c.gen.occluderEdge].polygons;
        if (eee)
            for (int p : s.edges[c.gen.occluderEdge2].polygons) generators.push_back(p);
        if (eee && c.gen.occluderEdge3 >= 0)
            for (int p : s.edges[c.gen.occluderEdge3].polygons) generators.push_back(p);
        if (ve || oo)
            for (int eid : s.vertexEdges[c.gen.occluderVertex])
                for (int p : s.edges[eid].polygons) generators.push_back(p);
        // Face plane: the critical lines lie in the face's plane, along the face and over its
        // edges, so the face and its neighbours are allowed on them.
        const Polygon* face = fp ? &s.polygons[c.gen.occluder] : nullptr;
        std::vector<std::pair<Point3, Point3>> chords;
        FacePlaneView view;
        if (fp) {
            generators.push_back(c.gen.occluder);
            generators.push_back(receiver);
            generators.push_back(c.gen.light);
            for (int eid : face->edges)
                for (int p : s.edges[eid].polygons) generators.push_back(p);
            chords = facePlaneChords(s, rec, s.polygons[c.gen.light], *face);
            // Every piece's triangle to the chords lies in the box of the curve and the chords.
            Box3 box;
            auto addApprox = [&](const Point3& p) {
                const IvPoint a = approxPoint(p);
                box.add(std::array<double, 3>{a.x.inf(), a.y.inf(), a.z.inf()});
                box.add(std::array<double, 3>{a.x.sup(), a.y.sup(), a.z.sup()});
            };
            for (const Point2& p : c.points) addApprox(rec.proj.lift(p));
            for (const auto& [l1, l2] : chords) {
                addApprox(l1);
                addApprox(l2);
            }
            view.sections = faceSections(cx, c.gen.occluder, box.padded(), generators,
                                         s.polygons[c.gen.light].plane, poller);
            for (const auto& [l1, l2] : chords)
                view.chords.push_back({face->proj.project(l1), face->proj.project(l2)});
        }
        const Plane3& lightPlane = s.polygons[c.gen.light].plane;
        // The point where a line from m to the light element crosses the light's plane.
        auto toLight = [&](const Point3& m, const Line3& l) -> std::optional<Point3> {
            auto inter = CGAL::intersection(l, lightPlane);
            const Point3* q = inter ? boost::get<Point3>(&*inter) : nullptr;
            if (!q || *q == m) return std::nullopt;
            return *q;
        };
        Curve current;
        current.type = c.type;
        current.gen = c.gen;
        auto flush = [&] {
            if (current.points.size() >= 2) out.push_back(current);
            current.points.clear();
        };
        for (size_t i = 0; i + 1 < c.points.size(); ++i) {
            const Point2& p = c.points[i];
            const Point2& q = c.points[i + 1];
            const CGAL::Bbox_2 bb = p.bbox() + q.bbox();
            // Cut points: crossings with every other curve segment.
            std::vector<Point2> cuts{p, q};
            Box3 q3;
            q3.lo = {bb.xmin(), bb.ymin(), 0};
            q3.hi = {bb.xmax(), bb.ymax(), 0};
            for (int oi : segTree.query(q3)) {
                const Seg& o = all[oi];
                poller.tick();
                if (!CGAL::do_overlap(bb, o.box)) continue;
                // The segment itself, and its neighbours along the curve, which meet it only at
                // the shared end (or along it, which gives no cut point).
                if (o.curve == int(ci) && std::abs(o.index - int(i)) <= 1) continue;
                // The point where the two segments meet, if they meet in one point, decided by
                // orientations (filtered predicates) and built only at a proper crossing; a
                // segment's own end points are cuts already, one along the other gives none.
                const CGAL::Orientation o1 = CGAL::orientation(p, q, o.a);
                const CGAL::Orientation o2 = CGAL::orientation(p, q, o.b);
                if (o1 == CGAL::COLLINEAR && o2 == CGAL::COLLINEAR) {
                    if (o.a == o.b && CGAL::collinear_are_ordered_along_line(p, o.a, q))
                        cuts.push_back(o.a);  // a segment of one point, on this one
                    continue;
                }
                if (o1 * o2 == CGAL::POSITIVE) continue;
                const CGAL::Orientation o3 = CGAL::orientation(o.a, o.b, p);
                const CGAL::Orientation o4 = CGAL::orientation(o.a, o.b, q);
                if (o3 * o4 == CGAL::POSITIVE) continue;
                // p or q on the other segment: the point where they meet is that end.
                if (o3 == CGAL::COLLINEAR || o4 == CGAL::COLLINEAR) continue;
                // An end of the other curve on this segment: one point object, often found
                // from both segments at it, kept once (cheap identity, not an exact test).
                auto addEnd = [&](const Point2& x) {
                    for (const Point2& y : cuts)
                        if (CGAL::identical(x, y)) return;
                    cuts.push_back(x);
                };
                if (o1 == CGAL::COLLINEAR)
                    addEnd(o.a);
                else if (o2 == CGAL::COLLINEAR)
                    addEnd(o.b);
                else {
                    auto inter = CGAL::intersection(Line2(p, q), Line2(o.a, o.b));
                    if (const Point2* x = inter ? boost::get<Point2>(&*inter) : nullptr)
                        cuts.push_back(*x);
                }
            }
            std::sort(cuts.begin(), cuts.end(), [&](const Point2& a, const Point2& b) {
                return !CGAL::identical(a, b) &&
                       CGAL::compare_distance_to_point(p, a, b) == CGAL::SMALLER;
            });
            cuts.erase(std::unique(cuts.begin(), cuts.end(),
                                   [](const Point2& a, const Point2& b) {
                                       return CGAL::identical(a, b) || a == b;
                                   }),
                       cuts.end());
            for (size_t k = 0; k + 1 < cuts.size(); ++k) {
                const Point2 mid = CGAL::midpoint(cuts[k], cuts[k + 1]);
                const Point3 m = rec.proj.lift(mid);
                bool hidden = false;
                if (ev) {
                    hidden = blocked(cx, m, s.points[c.gen.lightVertex], receiver, c.gen.light,
                                     generators, poller);
                } else if (oo) {
                    const Point3& w = s.points[c.gen.occluderVertex];
                    const auto wq = m == w ? std::nullopt : toLight(m, Line3(m, w));
                    hidden = wq && (entersCorner(s, c.gen.occluderVertex, m, *wq, receiver,
                                                 c.gen.light) ||
                                    blocked(cx, m, *wq, receiver, c.gen.light, generators, poller));
                } else if (fp) {
                    hidden = facePlaneEventHidden(*face, m, view, poller);
                } else if (eee) {
                    // The line through m meeting the lines of both occluder edges (m is on a chord
                    // of the conic, so this is the critical line to within the EEE tolerance).
                    const Edge& e1 = s.edges[c.gen.occluderEdge];
                    const Edge& e2 = s.edges[c.gen.occluderEdge2];
                    std::optional<Point3> eq;
                    if (!CGAL::collinear(m, s.points[e1.a], s.points[e1.b]) &&
                        !CGAL::collinear(m, s.points[e2.a], s.points[e2.b])) {
                        auto inter = CGAL::intersection(Plane3(m, s.points[e1.a], s.points[e1.b]),
                                                        Plane3(m, s.points[e2.a], s.points[e2.b]));
                        const Line3* l = inter ? boost::get<Line3>(&*inter) : nullptr;
                        if (l) eq = toLight(m, *l);
                    }
                    hidden = eq && blocked(cx, m, *eq, receiver, c.gen.light, generators, poller);
                } else {
                    const Edge& le = s.edges[c.gen.lightEdge];
                    const Point3& w = s.points[c.gen.occluderVertex];
                    // m lies in the wedge's plane (q1, q2, w) by construction, so the line from
                    // m through w meets the light edge's line unless they are parallel: solved
                    // in that plane, because a general line-line intersection tests coplanarity
                    // first, which intervals never decide here (every call went exact).
                    const Point3& q1 = s.points[le.a];
                    const Point3& q2 = s.points[le.b];
                    const Vector3 n = CGAL::cross_product(w - q1, w - q2);
                    const Vector3 mw = w - m;
                    const FT den = CGAL::cross_product(q2 - q1, mw) * n;
                    std::optional<Point3> lqv;
                    if (CGAL::sign(den) != CGAL::ZERO)
                        lqv = q1 + (-(CGAL::cross_product(q1 - m, mw) * n) / den) * (q2 - q1);
                    const Point3* lq = lqv ? &*lqv : nullptr;
                    hidden = lq && (entersCorner(s, c.gen.occluderVertex, m, *lq, receiver,
                                                 c.gen.light) ||
                                    blocked(cx, m, *lq, receiver, c.gen.light, generators, poller));
                }
                const double len = length3(rec.proj.lift(cuts[k]), rec.proj.lift(cuts[k + 1]));
                totalOf[ci] += len;
                if (hidden) {
                    removedOf[ci] += len;
                    flush();
                    continue;
                }
                if (current.points.empty()) current.points.push_back(cuts[k]);
                current.points.push_back(cuts[k + 1]);
            }
        }
        flush();
    };
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nc),
                      [&](const tbb::blocked_range<size_t>& range) {
                          Poller poller(poll);
                          for (size_t ci = range.begin(); ci != range.end(); ++ci)
                              clipOne(ci, poller);
                      });
    std::vector<Curve> out;
    for (size_t ci = 0; ci < nc; ++ci) {
        removedLength += removedOf[ci];
        totalLength += totalOf[ci];
        for (Curve& piece : outs[ci]) out.push_back(std::move(piece));
    }
    return out;
}

}  // namespace dmesh::exact
