// Visibility clipping: the pieces of the critical curves that are really critical (their line
// to the light is not blocked), with the face-plane visibility test; see critical_curves.h.
#include <CGAL/FPU.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <unordered_map>

#include "critical_curves.h"
#include "curve_geometry.h"
#include "eee_curves.h"
#include "event_context.h"

namespace dmesh::exact {

namespace {

/// A section of a polygon with a face's plane, in the face's chart, with its interval bounds.
struct FaceSection {
    Point2 s0, s1;
    CGAL::Simple_cartesian<Iv>::Point_2 a0, a1;       ///< approximations of s0, s1 (enclosing them)
    bool onChordLine0 = false, onChordLine1 = false;  ///< s0, s1 in the light's plane
    int id0 = -1, id1 = -1;  ///< keys of s0, s1: equal keys are equal points (sections that meet)
};

/// The centre of an interval.
double centre(const Iv& x) { return 0.5 * (x.inf() + x.sup()); }

/// A convex region of f's chart (counter-clockwise, input-double precision) that holds every
/// triangle from a curve point to the chords, and a distance beyond the rounding of the tests
/// below: a section certainly outside it cannot hide any event of the curve.
struct SectionRegion {
    std::vector<std::array<double, 2>> hull;
    double margin = 0;
};

/// The convex hull (counter-clockwise) of points in the plane, in double.
std::vector<std::array<double, 2>> convexHull2(std::vector<std::array<double, 2>> p) {
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
    if (p.size() < 3) return p;
    auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a,
                    const std::array<double, 2>& b) {
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    };
    std::vector<std::array<double, 2>> h(2 * p.size());
    size_t k = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
        h[k++] = p[i - 1];
    }
    h.resize(k - 1);
    return h;
}

/// True when the points `pts` (a section's crossings, in f's chart) certainly lie apart from
/// `region`: beyond one side of its hull, or with the whole hull on one side of their line, by
/// more than its margin.
bool apartFrom(const SectionRegion& region, const std::vector<std::array<double, 2>>& pts) {
    const auto& h = region.hull;
    if (h.size() < 3 || pts.empty()) return false;
    auto dist = [](const std::array<double, 2>& a, const std::array<double, 2>& b,
                   const std::array<double, 2>& x) {
        const double ex = b[0] - a[0], ey = b[1] - a[1], len = std::hypot(ex, ey);
        return len > 0 ? (ex * (x[1] - a[1]) - ey * (x[0] - a[0])) / len : 0.0;
    };
    for (size_t i = 0; i < h.size(); ++i) {
        bool allOut = true;
        for (const auto& x : pts)
            if (!(dist(h[i], h[(i + 1) % h.size()], x) < -region.margin)) allOut = false;
        if (allOut) return true;
    }
    if (pts.size() >= 2) {
        const auto &a = pts.front(), &b = pts.back();
        if (std::hypot(b[0] - a[0], b[1] - a[1]) > 0) {
            bool above = true, below = true;
            for (const auto& x : h) {
                const double d = dist(a, b, x);
                above = above && d > region.margin;
                below = below && d < -region.margin;
            }
            if (above || below) return true;
        }
    }
    return false;
}

/// The sections with f's plane of the polygons that may hide face-plane events of f: the pieces
/// of plane(q) ∩ plane(f) inside q, for the polygons q whose boxes meet `box` other than `skip`,
/// in increasing polygon id. They do not depend on the receiver point, so one list serves every
/// piece of a curve (each piece's triangle to the light lies in `box`). Exact; polygons certainly
/// apart from `region` are skipped in double first.
std::vector<FaceSection> faceSections(const EventContext& cx, int fid, const Box3& box,
                                      const std::vector<int>& skip, const Plane3& lightPlane,
                                      const SectionRegion& region, Poller& poller) {
    const ExactScene& s = cx.scene;
    const Polygon& f = s.polygons[fid];
    // f's plane and chart in double, for the region test.
    const PolygonFilter& ff = cx.filter(fid);
    const double fA = centre(ff.a), fB = centre(ff.b), fC = centre(ff.c), fD = centre(ff.d);
    const double fN = std::abs(fA) + std::abs(fB) + std::abs(fC);
    const auto [cu, cv] = chartAxes(f.proj.dropAxis);
    std::vector<std::array<double, 2>> crossD;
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
        // In double first: the section's crossings far from the region rule q out (a vertex
        // near f's plane leaves it to the exact test).
        {
            crossD.clear();
            bool near = false;
            const size_t n = q.vertices.size();
            for (size_t i = 0; i < n && !near; ++i) {
                const auto& u = s.pointsD[size_t(q.vertices[i])];
                const auto& w = s.pointsD[size_t(q.vertices[(i + 1) % n])];
                const double hu = fA * u[0] + fB * u[1] + fC * u[2] + fD;
                const double hw = fA * w[0] + fB * w[1] + fC * w[2] + fD;
                const double scale = fN * (std::abs(u[0]) + std::abs(u[1]) + std::abs(u[2]) +
                                           std::abs(w[0]) + std::abs(w[1]) + std::abs(w[2]) + 1);
                if (std::abs(hu) <= 1e-9 * scale || std::abs(hw) <= 1e-9 * scale) {
                    near = true;
                    break;
                }
                if ((hu > 0) == (hw > 0)) continue;
                const double t = hu / (hu - hw);
                crossD.push_back({u[cu] + t * (w[cu] - u[cu]), u[cv] + t * (w[cv] - u[cv])});
            }
            if (!near && apartFrom(region, crossD)) continue;
        }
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
            if (CGAL::bounded_side_2(q.outline.begin(), q.outline.end(), mid, MeshTraits()) ==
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

/// An interval that encloses a result also when an input was unbounded (no NaN bounds).
Iv sane(const Iv& x) { return x.inf() <= x.sup() ? x : Iv::largest(); }

/// orient2 on intervals (under Protect_FPU_rounding).
Iv orient2Iv(const IvPoint2& a, const IvPoint2& b, const IvPoint2& x) {
    return (b.x() - a.x()) * (x.y() - a.y()) - (b.y() - a.y()) * (x.x() - a.x());
}

/// chordParameter on intervals (under Protect_FPU_rounding): unbounded when the denominator's
/// interval holds 0.
Iv chordParameterIv(const IvPoint2& x, const IvPoint2& y, const IvPoint2& l1, const IvPoint2& l2) {
    const Iv den = (y.x() - x.x()) * (l2.y() - l1.y()) - (y.y() - x.y()) * (l2.x() - l1.x());
    return sane(-orient2Iv(x, y, l1) / den);
}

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
        for (size_t j = 0; j < poly.size(); ++j) o[j] = orientation(a, b, poly[j].p);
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
    // The area's sign on the points' intervals first, exactly when they cannot decide.
    {
        CGAL::Protect_FPU_rounding<true> guard;
        Iv area(0);
        const IvPoint2& p0 = CGAL::approx(poly[0].p);
        for (size_t j = 0; j < poly.size(); ++j)
            area +=
                orient2Iv(p0, CGAL::approx(poly[j].p), CGAL::approx(poly[(j + 1) % poly.size()].p));
        if (area.inf() > 0 || area.sup() < 0) return poly;
    }
    FT area = 0;
    for (size_t j = 0; j < poly.size(); ++j)
        area += orient2(poly[0].p, poly[j].p, poly[(j + 1) % poly.size()].p);
    if (CGAL::sign(area) == CGAL::ZERO) return {};
    return poly;
}

/// A number of facePlaneEventHidden (a chord parameter, or a parameter along a section): an
/// interval that encloses it, and what it is made of, to compute it exactly only when intervals
/// cannot decide a comparison.
struct FilteredParam {
    enum class Kind : unsigned char {
        Constant,       ///< the integer iv.inf() (0 or 1)
        Seen,           ///< chordParameter(m, *p, a, b)
        ChordCrossing,  ///< the chord parameter of the meeting of the chord's line and sec
        Clip,           ///< the parameter along sec where triangle side `side` crosses it
    };
    Iv iv;
    Kind kind = Kind::Constant;
    const Point2* p = nullptr;
    const FaceSection* sec = nullptr;
    int side = -1;
    std::optional<FT> exact;
};

/// The numbers of one chord of facePlaneEventHidden and their exact comparison, on intervals
/// first.
class ChordParams {
public:
    ChordParams(const Point2& m, const Point2& a, const Point2& b, const std::array<Point2, 3>& tri)
        : m_(m), a_(a), b_(b), tri_(tri) {
        ps_.push_back({Iv(0), FilteredParam::Kind::Constant, nullptr, nullptr, -1, {}});
        ps_.push_back({Iv(1), FilteredParam::Kind::Constant, nullptr, nullptr, -1, {}});
    }
    static constexpr int zero = 0, one = 1;  ///< the constants 0 and 1

    int add(const FilteredParam& p) {
        ps_.push_back(p);
        return int(ps_.size()) - 1;
    }

    /// Whether number i < number j, exactly.
    bool less(int i, int j) {
        if (i == j) return false;
        const CGAL::Uncertain<bool> r = ps_[size_t(i)].iv < ps_[size_t(j)].iv;
        if (CGAL::is_certain(r)) return CGAL::get_certain(r);
        return exact(i) < exact(j);
    }

private:
    const FT& exact(int i) {
        FilteredParam& p = ps_[size_t(i)];
        if (!p.exact) p.exact = compute(p);
        return *p.exact;
    }

    FT compute(const FilteredParam& p) const {
        switch (p.kind) {
            case FilteredParam::Kind::Constant:
                return FT(int(p.iv.inf()));
            case FilteredParam::Kind::Seen:
                return chordParameter(m_, *p.p, a_, b_);
            case FilteredParam::Kind::ChordCrossing: {
                // The point a + t (b - a) on the line of the section: orient2 is affine in
                // its last point.
                const FT oa = orient2(p.sec->s0, p.sec->s1, a_);
                const FT ob = orient2(p.sec->s0, p.sec->s1, b_);
                return oa / (oa - ob);
            }
            case FilteredParam::Kind::Clip: {
                const Point2& ta = tri_[size_t(p.side)];
                const Point2& tb = tri_[size_t(p.side + 1) % 3];
                const bool chord = p.side == 1;
                const FT f0 = chord && p.sec->onChordLine0 ? FT(0) : orient2(ta, tb, p.sec->s0);
                const FT f1 = chord && p.sec->onChordLine1 ? FT(0) : orient2(ta, tb, p.sec->s1);
                return f0 / (f0 - f1);
            }
        }
        return FT(0);
    }

    const Point2 &m_, &a_, &b_;
    const std::array<Point2, 3>& tri_;
    std::vector<FilteredParam> ps_;
};

/// Visibility of a face-plane event at receiver point m (in plane(f)): whether m is strictly
/// outside f and, through f, sees a chord (the event exists: see facePlanePoint), and the
/// sections of the other polygons with f's plane hide every chord point that m sees through f.
/// The chord points m sees through f form an interval of the chord parameter (the projection
/// of f's overlap with the triangle from m); it is hidden when the sections, clipped to the
/// triangle and projected from m the same way, cover it. Exact. Parameters of points on the two
/// sides through m are the chord ends' (0 or 1) without construction, sections on the chord's
/// line are known from their set-up, and signs come from filtered predicates. The parameters
/// are only compared with each other: they are intervals from the points' approximations, and
/// a parameter's exact value is computed only when a comparison is uncertain on them.
bool facePlaneEventHidden(const Polygon& f, const Point3& m, const FacePlaneView& view,
                          Poller& poller) {
    const Point2 m2 = f.proj.project(m);
    if (CGAL::bounded_side_2(f.outline.begin(), f.outline.end(), m2, MeshTraits()) !=
        CGAL::ON_UNBOUNDED_SIDE)
        return false;  // m on f: no event here
    bool event = false;
    // A cover of the chord parameter (numbers of ChordParams), with the class of the section
    // end that bounds it on each side (-1: a point made by clipping).
    struct Cover {
        int lo, hi;
        int loId, hiId;
    };
    std::vector<Cover> covers;
    for (const auto& chord : view.chords) {
        const Point2& a2 = chord.a;
        const Point2& b2 = chord.b;
        const CGAL::Orientation turn = orientation(m2, a2, b2);
        if (turn == CGAL::COLLINEAR) continue;
        const bool swapped = turn == CGAL::RIGHT_TURN;
        const std::array<Point2, 3> tri{m2, swapped ? b2 : a2, swapped ? a2 : b2};
        const auto poly = overlapWithSides(f, tri);
        if (poly.empty()) continue;
        event = true;
        const std::array<IvPoint2, 3> triA{CGAL::approx(tri[0]), CGAL::approx(tri[1]),
                                           CGAL::approx(tri[2])};
        const IvPoint2& mA = triA[0];
        const IvPoint2& aA = swapped ? triA[2] : triA[1];
        const IvPoint2& bA = swapped ? triA[1] : triA[2];
        ChordParams ps(m2, a2, b2, tri);
        // The chord parameter of a point made on side 0 (m to tri[1]) or side 2 (tri[2] to m).
        const int tEnd1 = swapped ? ChordParams::one : ChordParams::zero;
        const int tEnd2 = swapped ? ChordParams::zero : ChordParams::one;
        auto seen = [&](const Point2& p, const IvPoint2& pa) {
            FilteredParam fp;
            fp.kind = FilteredParam::Kind::Seen;
            fp.p = &p;
            CGAL::Protect_FPU_rounding<true> guard;
            fp.iv = chordParameterIv(mA, pa, aA, bA);
            return ps.add(fp);
        };
        auto paramOf = [&](const OverlapVertex& v) {
            if (v.side == 0) return tEnd1;
            if (v.side == 2) return tEnd2;
            return seen(v.p, CGAL::approx(v.p));
        };
        int tlo = paramOf(poly[0]), thi = tlo;
        for (size_t j = 1; j < poly.size(); ++j) {
            const int t = paramOf(poly[j]);
            if (ps.less(t, tlo)) tlo = t;
            if (ps.less(thi, t)) thi = t;
        }
        covers.clear();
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
                for (int i = 0; i < 3 && !outside; ++i)
                    outside = orient2Iv(triA[i], triA[(i + 1) % 3], sec.a0).sup() < 0 &&
                              orient2Iv(triA[i], triA[(i + 1) % 3], sec.a1).sup() < 0;
            }
            if (outside) continue;
            // The section s0 + u (s1 - s0), u in [lo, hi], clipped to the triangle; loSide and
            // hiSide: the side that set each bound (-1: the section's own end).
            const Point2& s0 = sec.s0;
            const Point2& s1 = sec.s1;
            int lo = ChordParams::zero, hi = ChordParams::one;
            int loSide = -1, hiSide = -1;
            bool empty = false;
            for (int i = 0; i < 3 && !empty; ++i) {
                const Point2& ta = tri[i];
                const Point2& tb = tri[(i + 1) % 3];
                // The chord's side: the section's ends on the chord's line are known.
                const bool c0 = i == 1 && sec.onChordLine0, c1 = i == 1 && sec.onChordLine1;
                const CGAL::Orientation o0 = c0 ? CGAL::COLLINEAR : orientation(ta, tb, s0);
                const CGAL::Orientation o1 = c1 ? CGAL::COLLINEAR : orientation(ta, tb, s1);
                if (o0 != CGAL::RIGHT_TURN && o1 != CGAL::RIGHT_TURN) continue;  // inside
                if (o0 != CGAL::LEFT_TURN && o1 != CGAL::LEFT_TURN) {
                    empty = true;  // outside, or touching at one end only
                    break;
                }
                // A strict crossing at u = f0 / (f0 - f1), f the side's orient2.
                FilteredParam fu;
                fu.kind = FilteredParam::Kind::Clip;
                fu.sec = &sec;
                fu.side = i;
                {
                    CGAL::Protect_FPU_rounding<true> guard;
                    const IvPoint2& ia = triA[i];
                    const IvPoint2& ib = triA[(i + 1) % 3];
                    const Iv f0 = c0 ? Iv(0) : orient2Iv(ia, ib, sec.a0);
                    const Iv f1 = c1 ? Iv(0) : orient2Iv(ia, ib, sec.a1);
                    fu.iv = sane(f0 / (f0 - f1));
                }
                const int u = ps.add(fu);
                if (o0 == CGAL::RIGHT_TURN) {  // entering
                    if (loSide == -1 || ps.less(lo, u)) {
                        lo = u;
                        loSide = i;
                    }
                } else if (hiSide == -1 || ps.less(u, hi)) {
                    hi = u;
                    hiSide = i;
                }
            }
            if (empty || !ps.less(lo, hi)) continue;
            // Seen edge-on from m: a cover of zero width, which cannot change the outcome.
            if (orientation(s0, s1, m2) == CGAL::COLLINEAR) continue;
            // The chord parameter of the clipped section's end: its own end, its meeting with
            // the chord's line (side 1), or a chord end (sides 0 and 2).
            auto endParam = [&](int side, const Point2& s, const IvPoint2& sa) {
                if (side == -1) return seen(s, sa);
                if (side == 0) return tEnd1;
                if (side == 2) return tEnd2;
                FilteredParam fc;
                fc.kind = FilteredParam::Kind::ChordCrossing;
                fc.sec = &sec;
                {
                    CGAL::Protect_FPU_rounding<true> guard;
                    const Iv oa = orient2Iv(sec.a0, sec.a1, aA);
                    const Iv ob = orient2Iv(sec.a0, sec.a1, bA);
                    fc.iv = sane(oa / (oa - ob));
                }
                return ps.add(fc);
            };
            const int t0 = endParam(loSide, s0, sec.a0);
            const int t1 = endParam(hiSide, s1, sec.a1);
            const int id0 = loSide == -1 ? sec.id0 : -1, id1 = hiSide == -1 ? sec.id1 : -1;
            if (ps.less(t1, t0))
                covers.push_back({t1, t0, id1, id0});
            else
                covers.push_back({t0, t1, id0, id1});
        }
        // Equal ids: the same point, so the same parameter.
        auto same = [](int a, int b) { return a >= 0 && a == b; };
        std::sort(covers.begin(), covers.end(), [&](const Cover& x, const Cover& y) {
            return !same(x.loId, y.loId) && ps.less(x.lo, y.lo);
        });
        int reach = tlo;
        int reachId = -1;
        for (const Cover& cv : covers) {
            if (!same(reachId, cv.loId) && ps.less(reach, cv.lo)) break;
            if (!same(reachId, cv.hiId) && ps.less(reach, cv.hi)) {
                reach = cv.hi;
                reachId = cv.hiId;
            }
        }
        if (ps.less(reach, thi)) return false;  // part of the chord is seen through f
    }
    return event;
}

}  // namespace

bool crossesPolygon(const ExactScene& s, const Polygon& poly, const Point3& a, const Point3& b) {
    const CGAL::Oriented_side sa = poly.plane.oriented_side(a), sb = poly.plane.oriented_side(b);
    if (sa == CGAL::ON_ORIENTED_BOUNDARY || sb == CGAL::ON_ORIENTED_BOUNDARY || sa == sb)
        return false;
    // Where ab meets the plane, at X, without constructing X: X is strictly inside the fan
    // triangle (v0, vi, vi+1) when the line ab passes its three directed sides on one hand,
    // the orientations of (a, b, u, v) for the sides uv all equal; X is inside the polygon when
    // the signed count of the triangles holding it is not zero. A zero orientation (X on a side
    // or a diagonal's line) is left to the construction below.
    {
        const size_t n = poly.vertices.size();
        auto P = [&](size_t i) -> const Point3& { return s.points[size_t(poly.vertices[i])]; };
        bool decided = n >= 3;
        std::vector<int> side(n);  // side[i]: of (vi, vi+1)
        for (size_t i = 0; i < n && decided; ++i) {
            side[i] = int(orientation3(a, b, P(i), P((i + 1) % n)));
            decided = side[i] != 0;
        }
        int winding = 0;
        int diagonal = decided ? side[0] : 0;  // of (v0, vi); (v0, v1) is side 0
        for (size_t i = 1; decided && i + 1 < n; ++i) {
            const int next = i + 2 == n ? -side[n - 1] : int(orientation3(a, b, P(0), P(i + 1)));
            if (next == 0) {
                decided = false;
                break;
            }
            if (diagonal == side[i] && side[i] == -next) winding += side[i];
            diagonal = next;
        }
        if (decided) return winding != 0;
    }
    auto inter = CGAL::intersection(poly.plane, Segment3(a, b));
    if (!inter) return false;
    const Point3* p = boost::get<Point3>(&*inter);
    if (!p) return false;
    return CGAL::bounded_side_2(poly.outline.begin(), poly.outline.end(), poly.proj.project(*p),
                                MeshTraits()) == CGAL::ON_BOUNDED_SIDE;
}

namespace {

/// The intersection of two interval boxes of one point, coordinate by coordinate.
IvPoint narrower(const IvPoint& p, const IvPoint& q) {
    auto meet = [](const Iv& x, const Iv& y) {
        const double lo = std::max(x.inf(), y.inf()), hi = std::min(x.sup(), y.sup());
        return lo <= hi ? Iv(lo, hi) : x;
    };
    return {meet(p.x, q.x), meet(p.y, q.y), meet(p.z, q.z)};
}

/// Whether the segment ab, from a point a of the receiver's plane, crosses a polygon other
/// than the receiver, the light and the generators. Candidates come from the box tree along the
/// segment (not its box); each is decided from interval bounds where they suffice, exactly
/// otherwise. `ia`, `ib`: interval bounds of a and b; `a()`, `b()`: the exact points, asked for
/// only by the exact fallback.
template <class ExactA, class ExactB>
bool blocked(const EventContext& cx, const IvPoint& ia, const IvPoint& ib, const ExactA& a,
             const ExactB& b, int receiver, int light, const std::vector<int>& generators,
             Poller& poller, int* blocker = nullptr) {
    const ExactScene& s = cx.scene;
    std::array<double, 3> da, db;
    double pad = 1e-9 * s.bounds.diagonal();
    int k = 0;
    for (const auto& [pa, pb] :
         {std::make_pair(ia.x, ib.x), std::make_pair(ia.y, ib.y), std::make_pair(ia.z, ib.z)}) {
        da[k] = centre(pa);
        db[k] = centre(pb);
        pad = std::max({pad, pa.sup() - pa.inf(), pb.sup() - pb.inf()});
        ++k;
    }
    if (!std::isfinite(pad)) pad = 1e300;  // unbounded intervals: every box is a candidate
    // The intervals the candidates are filtered with. After an exact test, the exact points'
    // own intervals, which that test may have narrowed (ends far from the input, or
    // ill-conditioned ones such as a line from a receiver point through an occluder vertex
    // right next to it, can be wide enough to leave every candidate to the exact test).
    IvPoint fa = ia, fb = ib;
    return s.tree.anyOnSegment(da, db, pad, [&](int c) {
        if (c == receiver || c == light) return false;
        if (std::find(generators.begin(), generators.end(), c) != generators.end()) return false;
        // a is on the receiver's plane: the segment meets the plane of a polygon of that plane
        // only at a, which is no crossing (crossesPolygon), though a's intervals leave the
        // filter undecided and the exact test evaluates both ends (on models with coplanar
        // neighbours, such as regr01, three quarters of the exact tests).
        if (cx.planeClass(c) == cx.planeClass(receiver)) return false;
        poller.tick();
        switch (crossesFiltered(cx.filter(c), fa, fb)) {
            case Decided::No:
                return false;
            case Decided::Yes:
                if (blocker) *blocker = c;
                return true;
            default: {
                const Point3& ea = a();
                const Point3& eb = b();
                const bool crosses = crossesPolygon(s, s.polygons[c], ea, eb);
                fa = narrower(fa, approxPoint(ea));
                fb = narrower(fb, approxPoint(eb));
                if (crosses && blocker) *blocker = c;
                return crosses;
            }
        }
    });
}

bool blocked(const EventContext& cx, const Point3& a, const Point3& b, int receiver, int light,
             const std::vector<int>& generators, Poller& poller, int* blocker = nullptr) {
    return blocked(
        cx, approxPoint(a), approxPoint(b), [&]() -> const Point3& { return a; },
        [&]() -> const Point3& { return b; }, receiver, light, generators, poller, blocker);
}

/// Interval bounds of the receiver point with chart coordinates (u, v); `plane`: interval
/// bounds of the receiver plane's coefficients a, b, c, d. Under a
/// CGAL::Protect_FPU_rounding<true>.
IvPoint liftIv(const PlaneProjection& proj, const std::array<Iv, 4>& plane, const Iv& u,
               const Iv& v) {
    const auto& [A, B, C, D] = plane;
    auto sane = [](const Iv& x) { return x.inf() <= x.sup() ? x : Iv::largest(); };
    switch (proj.dropAxis) {
        case 0:  // (y, z) = (u, v)
            return {sane(-(B * u + C * v + D) / A), u, v};
        case 1:  // (z, x) = (u, v)
            return {v, sane(-(A * v + C * u + D) / B), u};
        default:
            return {u, v, sane(-(A * u + B * v + D) / C)};
    }
}

/// The midpoint of a piece of a curve (chart points a and b) lifted to the receiver's plane:
/// interval bounds at once (from the points' and the plane's), the exact point only when a test
/// asks for it.
class PieceMidpoint {
public:
    /// `plane`: interval bounds of the receiver plane's coefficients a, b, c, d.
    PieceMidpoint(const PlaneProjection& proj, const std::array<Iv, 4>& plane, const Point2& a,
                  const Point2& b)
        : proj_(proj), a_(a), b_(b) {
        CGAL::Protect_FPU_rounding<true> guard;
        const auto& ia = a.approx();
        const auto& ib = b.approx();
        iv_ = liftIv(proj, plane, (ia.x() + ib.x()) / 2, (ia.y() + ib.y()) / 2);
    }
    const IvPoint& approx() const { return iv_; }
    const Point3& exact() const {
        if (!m_) m_ = proj_.lift(CGAL::midpoint(a_, b_));
        return *m_;
    }

private:
    const PlaneProjection& proj_;
    const Point2 &a_, &b_;
    IvPoint iv_;
    mutable std::optional<Point3> m_;
};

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

/// The 3D length of the chart segment ab of a polygon, in double from the intervals of the
/// points and the plane: it is only reported (the removed and total lengths of the curves), so
/// neither a lifted point nor an exact value is made for it.
double chartLength(const PlaneProjection& proj, const Point2& a, const Point2& b) {
    const auto& ia = a.approx();
    const auto& ib = b.approx();
    const double du = centre(ia.x()) - centre(ib.x()), dv = centre(ia.y()) - centre(ib.y());
    // The plane's normal components along the chart's axes (u, v) and the dropped one.
    const double n[3] = {centre(proj.plane.a().approx()), centre(proj.plane.b().approx()),
                         centre(proj.plane.c().approx())};
    const auto [iu, iv] = chartAxes(proj.dropAxis);
    const double dw = -(n[iu] * du + n[iv] * dv) / n[proj.dropAxis];
    return std::sqrt(du * du + dv * dv + dw * dw);
}

/// A segment of a curve to clip, with its box: the curve and the segment's place along it.
struct CurveSegment {
    Point2 a, b;
    CGAL::Bbox_2 box;
    int curve, index;
    ChartLine line;  ///< a line holding ab: the curve's when known, else through a and b
};

/// The kind of a curve, for its visibility test: EV from a light vertex, VE from a light edge,
/// occluder-occluder EV, EEE of occluder edges, face plane.
struct ClipKind {
    bool ev, ve, oo, eee, fp;
    bool any() const { return ev || ve || oo || eee || fp; }  ///< clipped at all
    /// EEE of a light edge and two coplanar occluder edges: every critical line lies in their
    /// plane and passes through this point, where the light edge crosses it (see eeeCurves).
    std::optional<Point3> apex;
};

/// ClipKind::apex of curve c (nothing unless its occluder edges are coplanar).
std::optional<Point3> coplanarEeeApex(const ExactScene& s, const Curve& c) {
    if (c.gen.lightEdge < 0 || c.gen.occluderEdge3 >= 0) return std::nullopt;
    const Edge& e1 = s.edges[size_t(c.gen.occluderEdge)];
    const Edge& e2 = s.edges[size_t(c.gen.occluderEdge2)];
    const Point3 &a1 = s.points[e1.a], &b1 = s.points[e1.b];
    const Point3 &a2 = s.points[e2.a], &b2 = s.points[e2.b];
    if (!CGAL::coplanar(a1, b1, a2, b2)) return std::nullopt;
    Vector3 n = CGAL::cross_product(b1 - a1, a2 - a1);
    if (n == CGAL::NULL_VECTOR) n = CGAL::cross_product(b1 - a1, b2 - a1);
    if (n == CGAL::NULL_VECTOR) return std::nullopt;
    const Edge& le = s.edges[size_t(c.gen.lightEdge)];
    const Point3 &q1 = s.points[le.a], &q2 = s.points[le.b];
    const Vector3 d1 = q1 - a1, d2 = q2 - a1;
    const FT f1 = d1 * n, f2 = d2 * n;
    if (CGAL::sign(f1) == CGAL::ZERO || CGAL::sign(f1) == CGAL::sign(f2)) return std::nullopt;
    return q1 + (f1 / (f1 - f2)) * (q2 - q1);
}

ClipKind clipKindOf(const Curve& c) {
    const bool ev = c.type == EdgeType::EV && c.gen.lightVertex >= 0;
    const bool ve = c.type == EdgeType::VE && c.gen.lightEdge >= 0 && c.gen.occluderVertex >= 0;
    const bool oo = c.type == EdgeType::EV && c.gen.lightVertex < 0 && c.gen.occluderVertex >= 0 &&
                    c.gen.occluderEdge >= 0;
    const bool eee = c.type == EdgeType::EEE && c.gen.occluderEdge >= 0 && c.gen.occluderEdge2 >= 0;
    return {ev, ve, oo, eee, isFacePlane(c), std::nullopt};
}

/// What a curve's critical lines pass through, for telling which curves can change its
/// visibility: the light, the light and occluder vertices, the light and occluder edges; `all`
/// for the curves that bound every curve's runs (D0 and face-plane curves), and a face-plane
/// curve's face.
struct CurveFeatures {
    int light = -1;
    bool all = false;
    std::array<int, 2> vertices{-1, -1};
    std::array<int, 4> edges{-1, -1, -1, -1};
    const Polygon* face = nullptr;  ///< a face-plane curve's face
};

CurveFeatures featuresOf(const ExactScene& s, const Curve& c) {
    CurveFeatures f;
    f.light = c.gen.light;
    const bool facePlane = isFacePlane(c);
    f.all = c.type == EdgeType::D0 || facePlane;
    if (facePlane) f.face = &s.polygons[size_t(c.gen.occluder)];
    f.vertices = {c.gen.lightVertex, c.gen.occluderVertex};
    f.edges = {c.gen.lightEdge, c.gen.occluderEdge, c.gen.occluderEdge2, c.gen.occluderEdge3};
    return f;
}

/// Whether a crossing with curve b can change the visibility of curve a. The critical line of
/// a at receiver point m meets a's generators; it becomes blocked or unblocked where, m moving
/// along a, the line passes over the edge E of a blocker (or leaves the light over a light
/// edge). There it is also the critical line of a curve b generated by E and all but one of b's
/// generators taken from a's (EV with the same light vertex or edge, occluder-occluder EV with
/// the same occluder vertex, EEE with two of a's edges), and b crosses a at m. Where m crosses
/// a contact (D0) curve, or the line comes to lie in a face's plane (the face-plane curve), the
/// blockers change for any curve. A face-plane curve of face f is seen through f from the
/// receiver point: what it sees changes where the lines from there through f's vertices and
/// over f's edges reach the light's chord, on the curves made by f's vertices and edges.
/// Curves of another light never change it.
bool related(const CurveFeatures& a, const CurveFeatures& b) {
    if (b.all) return true;
    if (a.light != b.light) return false;
    if (a.face) {
        const auto& fv = a.face->vertices;
        const auto& fe = a.face->edges;
        for (int x : b.vertices)
            if (x >= 0 && std::find(fv.begin(), fv.end(), x) != fv.end()) return true;
        for (int x : b.edges)
            if (x >= 0 && std::find(fe.begin(), fe.end(), x) != fe.end()) return true;
        return false;
    }
    if (a.all) return true;
    int own = 0, shared = 0;
    for (int x : b.vertices)
        if (x >= 0) {
            ++own;
            shared += x == a.vertices[0] || x == a.vertices[1];
        }
    for (int x : b.edges)
        if (x >= 0) {
            ++own;
            shared += std::find(a.edges.begin(), a.edges.end(), x) != a.edges.end();
        }
    return shared > 0 && shared + 1 >= own;
}

/// The point where a line from m to the light element crosses the light's plane.
std::optional<Point3> toLight(const Plane3& lightPlane, const Point3& m, const Line3& l) {
    auto inter = CGAL::intersection(l, lightPlane);
    const Point3* q = inter ? boost::get<Point3>(&*inter) : nullptr;
    if (!q || *q == m) return std::nullopt;
    return *q;
}

/// Orders the points of segment pq from p, exactly: by one coordinate, the one along which pq
/// runs furthest (in the points' intervals), in the direction from p to q. Points on the line
/// of pq are equal when that coordinate is.
class AlongSegment {
public:
    AlongSegment(const Point2& p, const Point2& q) {
        const auto& ap = p.approx();
        const auto& aq = q.approx();
        const double dx = std::abs(centre(aq.x()) - centre(ap.x()));
        const double dy = std::abs(centre(aq.y()) - centre(ap.y()));
        axis_ = dx >= dy ? 0 : 1;
        CGAL::Comparison_result r = compare(p, q);
        if (r == CGAL::EQUAL) {  // pq is parallel to the other axis
            axis_ = 1 - axis_;
            r = compare(p, q);
        }
        increasing_ = r == CGAL::SMALLER;
    }
    /// The order of a and b from p where their intervals decide it; else nothing.
    std::optional<CGAL::Comparison_result> filtered(const Point2& a, const Point2& b) const {
        const auto r = filteredCompare(a, b, axis_);
        if (!r) return std::nullopt;
        return increasing_ ? *r : CGAL::opposite(*r);
    }
    /// The order of a and b from p (SMALLER: a nearer p).
    CGAL::Comparison_result compare(const Point2& a, const Point2& b) const {
        const CGAL::Comparison_result r = compareCoordinate(a, b, axis_);
        return increasing_ ? r : CGAL::opposite(r);
    }

private:
    int axis_ = 0;
    bool increasing_ = true;
};

/// The points where two curve segments cross, one object per pair of segments: both segments
/// cut at the same object, which is then evaluated exactly at most once and inserted into the
/// triangulation once. Built from the pair alone (the meeting of the lines of the segment of
/// lower index and of higher index), so the same whichever segment asks first. A crossing is
/// kept only until the second segment takes it (the test that finds it is symmetric, so each
/// segment asks once), and not at all when the other segment will not ask (`mutual` false: its
/// curve is not clipped, or not cut by this one's; see related). Thread-safe.
class Crossings {
public:
    explicit Crossings(const std::vector<CurveSegment>& all) : all_(all) {}
    /// The crossing of segment `self` of `all` with segment `other` (not parallel).
    Point2 at(size_t self, size_t other, bool mutual) {
        const size_t i = std::min(self, other), j = std::max(self, other);
        if (!mutual) return build(i, j);
        const uint64_t key = (uint64_t(i) << 32) | uint64_t(j);
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            const auto it = points_.find(key);
            if (it != points_.end()) {
                Point2 x = std::move(it->second);
                points_.erase(it);
                return x;
            }
        }
        const Point2 x = build(i, j);
        const std::lock_guard<std::mutex> lock(mutex_);
        const auto [it, made] = points_.emplace(key, x);
        if (made) return x;
        // The other segment built it meanwhile: take that one.
        Point2 y = std::move(it->second);
        points_.erase(it);
        return y;
    }

private:
    /// The meeting of the lines of segments i and j. Two lines at a tiny angle can give
    /// unbounded intervals (Cramer's denominator straddles zero); the exact value then narrows
    /// them, for the lengths and the midpoint tests that read them.
    Point2 build(size_t i, size_t j) const {
        Point2 x = meet(all_[i].line, all_[j].line);
        const auto& a = x.approx();
        if (!std::isfinite(a.x().inf()) || !std::isfinite(a.x().sup()) ||
            !std::isfinite(a.y().inf()) || !std::isfinite(a.y().sup()))
            CGAL::exact(x);
        return x;
    }

    const std::vector<CurveSegment>& all_;
    std::mutex mutex_;
    std::unordered_map<uint64_t, Point2> points_;
};

/// orientation(a, b, x) where `line` holds a and b. A point x that the filters cannot place
/// is most often exactly on the line (an end of another curve there, or a crossing of three
/// curves at one point: common in scenes of boxes), and when x was made by meet() that is found
/// from the lines' coefficients, with no exact evaluation of x.
CGAL::Orientation orientationOn(const ChartLine& line, const Point2& a, const Point2& b,
                                const Point2& x) {
    if (const auto o = filteredOrientation(a, b, x)) return *o;
    if (onLine(line, x) == 0) return CGAL::COLLINEAR;
    return exactOrientation(a, b, x);
}

/// Whether a and b lie strictly on one side of the line with coefficient intervals l, certainly
/// (false when the intervals cannot tell).
bool apartOnIntervals(const std::array<Iv, 3>& l, const Point2& a, const Point2& b) {
    const auto& ia = a.approx();
    const auto& ib = b.approx();
    CGAL::Protect_FPU_rounding<true> guard;
    const Iv sa = l[0] * ia.x() + l[1] * ia.y() + l[2];
    const Iv sb = l[0] * ib.x() + l[1] * ib.y() + l[2];
    return (sa.inf() > 0 && sb.inf() > 0) || (sa.sup() < 0 && sb.sup() < 0);
}

/// A cut point of a segment and the line of the other segment it is on (null: none known).
struct Cut {
    Point2 p;
    const ChartLine* line;
};

/// The points where the segment pq (segment i of curve ci, all[self]) meets the segments of the
/// curves related to it (`related`, on `features` by curve), with p and q, ordered from p and
/// each once: between two of them the curve's visibility does not change. The meeting point of two
/// segments is decided by orientations (filtered predicates) and built only at a proper crossing,
/// once for both segments (`crossings`), as the meeting of the two segments' chart lines (Cramer's
/// rule: when the lines come from input planes, the point is a few exact steps from the input
/// whatever made the segments' ends); the cuts are ordered and merged along pq by one coordinate
/// (AlongSegment).
std::vector<Point2> cutPoints(const std::vector<CurveSegment>& all, const BoxTree& segTree,
                              const std::vector<CurveFeatures>& features,
                              const std::vector<char>& clipped, int ci, int i, const Point2& p,
                              const Point2& q, size_t self, Crossings& crossings, Poller& poller) {
    const CGAL::Bbox_2 bb = p.bbox() + q.bbox();
    if (sameChartPoint(p, q)) return {p};
    // Cut points strictly between p and q: crossings with the segments of the related curves,
    // and the ends of related curves on pq. (p and q are the first and last cuts; a cut known to be
    // strictly inside is never compared with them.)
    std::vector<Cut> cuts;
    bool atEnd = false;               // a cut of a one-point segment that may be p or q
    const Point2* lastEnd = nullptr;  // the second end of the last segment tested, and its side
    CGAL::Orientation lastSide = CGAL::COLLINEAR;
    const CurveSegment& self_ = all[self];
    Box3 q3;
    q3.lo = {bb.xmin(), bb.ymin(), 0};
    q3.hi = {bb.xmax(), bb.ymax(), 0};
    const std::array<Iv, 3> selfCoeffs = coefficientIntervals(self_.line);
    for (int oi : segTree.query(q3)) {
        const CurveSegment& o = all[oi];
        poller.tick();
        if (!CGAL::do_overlap(bb, o.box)) continue;
        if (!related(features[size_t(ci)], features[size_t(o.curve)])) continue;
        // The segment itself, and its neighbours along the curve, which meet it only at
        // the shared end (or along it, which gives no cut point).
        if (o.curve == int(ci) && std::abs(o.index - int(i)) <= 1) continue;
        // A segment with an end at p or q (the same point object: curves that share an end)
        // meets pq there or along it, which gives no cut point other than p or q.
        if (CGAL::identical(o.a, p) || CGAL::identical(o.a, q) || CGAL::identical(o.b, p) ||
            CGAL::identical(o.b, q))
            continue;
        // Both ends of o certainly on one side of pq's line, or p and q on one side of o's:
        // the segments do not meet. Decided on the lines' coefficient intervals, before the
        // tests below that may need exact values; most candidates of the box tree end here.
        if (apartOnIntervals(selfCoeffs, o.a, o.b) ||
            apartOnIntervals(coefficientIntervals(o.line), p, q))
            continue;
        // The same for an end equal to p or q as another object (curves built differently
        // that end at the same place, often): tested first, since the orientations below
        // would each need the exact points and a determinant to find it.
        if (sameChartPoint(o.a, p) || sameChartPoint(o.a, q) || sameChartPoint(o.b, p) ||
            sameChartPoint(o.b, q))
            continue;
        // The point where the two segments meet, if they meet in one point, decided by
        // orientations (filtered predicates) and built only at a proper crossing; a
        // segment's own end points are cuts already, one along the other gives none.
        // Consecutive candidates are often consecutive segments of one curve, whose shared
        // end (one point object) needs one orientation test, not two. Two segments on the same
        // line (curves from different planes, or a straight EEE curve along an EV one: such
        // coincidences are common in scenes of boxes) are found from their lines'
        // coefficients.
        const bool alongSelf = sameLine(self_.line, o.line);
        const CGAL::Orientation o1 = alongSelf ? CGAL::COLLINEAR
                                     : lastEnd && CGAL::identical(*lastEnd, o.a)
                                         ? lastSide
                                         : orientationOn(self_.line, p, q, o.a);
        const CGAL::Orientation o2 =
            alongSelf ? CGAL::COLLINEAR : orientationOn(self_.line, p, q, o.b);
        lastEnd = &o.b;
        lastSide = o2;
        if (o1 == CGAL::COLLINEAR && o2 == CGAL::COLLINEAR) {
            if (sameChartPoint(o.a, o.b) && CGAL::collinear_are_ordered_along_line(p, o.a, q)) {
                cuts.push_back({o.a, nullptr});  // a segment of one point, on this one
                atEnd = true;
            }
            continue;
        }
        if (o1 * o2 == CGAL::POSITIVE) continue;
        const CGAL::Orientation o3 = orientationOn(o.line, o.a, o.b, p);
        const CGAL::Orientation o4 = orientationOn(o.line, o.a, o.b, q);
        if (o3 * o4 == CGAL::POSITIVE) continue;
        // p or q on the other segment: the point where they meet is that end.
        if (o3 == CGAL::COLLINEAR || o4 == CGAL::COLLINEAR) continue;
        // An end of the other curve on this segment: one point object, often found
        // from both segments at it, kept once (cheap identity, not an exact test).
        auto addEnd = [&](const Point2& x) {
            for (const Cut& y : cuts)
                if (CGAL::identical(x, y.p)) return;
            cuts.push_back({x, &o.line});
        };
        if (o1 == CGAL::COLLINEAR)
            addEnd(o.a);
        else if (o2 == CGAL::COLLINEAR)
            addEnd(o.b);
        else
            cuts.push_back(
                {crossings.at(self, size_t(oi),
                              clipped[size_t(o.curve)] &&
                                  related(features[size_t(o.curve)], features[size_t(ci)])),
                 &o.line});  // a proper crossing
    }
    // Every cut is on pq and on the line of its other segment: two cuts that the intervals
    // cannot order are most often one point (three curves through it), which the three lines'
    // coefficients show without evaluating either point.
    const AlongSegment along(p, q);
    const bool selfLine = !cuts.empty() && isLine(self_.line);
    auto compare = [&](const Cut& a, const Cut& b) {
        if (CGAL::identical(a.p, b.p)) return CGAL::EQUAL;
        if (const auto r = along.filtered(a.p, b.p)) return *r;
        if (selfLine && a.line && b.line && sameMeet(self_.line, *a.line, *b.line))
            return CGAL::EQUAL;
        return along.compare(a.p, b.p);
    };
    std::sort(cuts.begin(), cuts.end(),
              [&](const Cut& a, const Cut& b) { return compare(a, b) == CGAL::SMALLER; });
    cuts.erase(
        std::unique(cuts.begin(), cuts.end(),
                    [&](const Cut& a, const Cut& b) { return compare(a, b) == CGAL::EQUAL; }),
        cuts.end());
    std::vector<Point2> out;
    out.reserve(cuts.size() + 2);
    out.push_back(p);
    for (Cut& c : cuts)
        if (!atEnd ||
            (along.compare(c.p, p) != CGAL::EQUAL && along.compare(c.p, q) != CGAL::EQUAL))
            out.push_back(std::move(c.p));
    out.push_back(q);
    return out;
}

/// Interval vector operations (under a CGAL::Protect_FPU_rounding<true>).
Iv detIv(const IvPoint& a, const IvPoint& b, const IvPoint& c) {
    return a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) +
           a.z * (b.x * c.y - b.y * c.x);
}
IvPoint subIv(const IvPoint& a, const IvPoint& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
IvPoint crossIv(const IvPoint& a, const IvPoint& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Iv dotIv(const IvPoint& a, const IvPoint& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/// Interval bounds of the point where the line through receiver point m (bounds `m`) meeting
/// the lines of edges e1 and e2 meets the light's plane, when the intervals show that this
/// line is unique, not parallel to that plane, and m is off it; nullopt otherwise.
std::optional<IvPoint> eeeLightPointIv(const ExactScene& s, const Plane3& lightPlane,
                                       const IvPoint& m, const Edge& e1, const Edge& e2) {
    CGAL::Protect_FPU_rounding<true> guard;
    auto input = [&](int v) {
        const auto& p = s.pointsD[size_t(v)];
        return IvPoint{Iv(p[0]) - m.x, Iv(p[1]) - m.y, Iv(p[2]) - m.z};
    };
    const IvPoint n1 = crossIv(input(e1.a), input(e1.b)), n2 = crossIv(input(e2.a), input(e2.b));
    const IvPoint d = crossIv(n1, n2);
    const Iv a = lightPlane.a().approx(), b = lightPlane.b().approx(), c = lightPlane.c().approx();
    const Iv h = a * m.x + b * m.y + c * m.z + lightPlane.d().approx();
    const Iv den = a * d.x + b * d.y + c * d.z;
    auto certain = [](const Iv& x) { return x.inf() > 0 || x.sup() < 0; };
    if (!certain(h) || !certain(den)) return std::nullopt;
    const Iv lambda = -h / den;
    const IvPoint q{m.x + lambda * d.x, m.y + lambda * d.y, m.z + lambda * d.z};
    for (const Iv& x : {q.x, q.y, q.z})
        if (!std::isfinite(x.inf()) || !std::isfinite(x.sup())) return std::nullopt;
    return q;
}

/// Whether the critical line of curve c at receiver point m is blocked, so that the piece of c
/// at m is not a discontinuity: the test of the curve's kind. `generators`: the polygons
/// allowed on the line; `face` and `view`: the face-plane set-up (face-plane curves only).
bool pieceHidden(const EventContext& cx, int receiver, const Curve& c, const ClipKind& kind,
                 const PieceMidpoint& mid, const std::vector<int>& generators, const Polygon* face,
                 const FacePlaneView& view, Poller& poller, int* blocker = nullptr) {
    const ExactScene& s = cx.scene;
    const Plane3& lightPlane = s.polygons[c.gen.light].plane;
    const bool ev = kind.ev, oo = kind.oo, fp = kind.fp, eee = kind.eee;
    if (ev) {  // on the midpoint's intervals: its exact point is rarely needed
        const Point3& l = s.points[c.gen.lightVertex];
        return blocked(
            cx, mid.approx(), approxPoint(l), [&]() -> const Point3& { return mid.exact(); },
            [&]() -> const Point3& { return l; }, receiver, c.gen.light, generators, poller,
            blocker);
    }
    if (eee && kind.apex) {  // the line from m through the apex, which is on the light edge
        const Point3& p = *kind.apex;
        return blocked(
            cx, mid.approx(), approxPoint(p), [&]() -> const Point3& { return mid.exact(); },
            [&]() -> const Point3& { return p; }, receiver, c.gen.light, generators, poller,
            blocker);
    }
    if (eee) {
        const Edge& e1 = s.edges[c.gen.occluderEdge];
        const Edge& e2 = s.edges[c.gen.occluderEdge2];
        // The critical line at m (below) meets the light's plane at m + lambda d, d = n1 x n2 for
        // the normals n1, n2 of the planes through m and each edge, lambda = -h(m) / (nl . d) for
        // the light's plane h: in intervals straight from m's, tight where Epeck's chain (two
        // planes, their line, its meet with the light's plane) spreads wide enough to leave every
        // candidate to an exact test; the exact point is built only for such a test.
        if (const auto iq = eeeLightPointIv(s, lightPlane, mid.approx(), e1, e2)) {
            std::optional<Point3> eq;
            return blocked(
                cx, mid.approx(), *iq, [&]() -> const Point3& { return mid.exact(); },
                [&]() -> const Point3& {
                    if (!eq) {
                        const Point3& me = mid.exact();
                        auto inter = CGAL::intersection(Plane3(me, s.points[e1.a], s.points[e1.b]),
                                                        Plane3(me, s.points[e2.a], s.points[e2.b]));
                        eq = toLight(lightPlane, me, boost::get<Line3>(*inter));
                    }
                    return *eq;
                },
                receiver, c.gen.light, generators, poller, blocker);
        }
    }
    const Point3& m = mid.exact();
    bool hidden = false;
    if (oo) {
        const Point3& w = s.points[c.gen.occluderVertex];
        const auto wq = m == w ? std::nullopt : toLight(lightPlane, m, Line3(m, w));
        hidden = wq && (entersCorner(s, c.gen.occluderVertex, m, *wq, receiver, c.gen.light) ||
                        blocked(cx, m, *wq, receiver, c.gen.light, generators, poller, blocker));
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
            if (l) eq = toLight(lightPlane, m, *l);
        }
        hidden = eq && blocked(cx, m, *eq, receiver, c.gen.light, generators, poller, blocker);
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
        hidden = lq && (entersCorner(s, c.gen.occluderVertex, m, *lq, receiver, c.gen.light) ||
                        blocked(cx, m, *lq, receiver, c.gen.light, generators, poller, blocker));
    }
    return hidden;
}

/// The sign that a quadratic f keeps on [s0, s1], +1 or -1, from its Bernstein coefficients on
/// intervals (f0 = f(s0), f1 = f(s1)), halving the range up to `depth` times; 0 when they do
/// not show one. For linear functions too.
template <class F>
int keptSign(const F& f, double s0, double s1, const Iv& f0, const Iv& f1, int depth) {
    const double sm = 0.5 * (s0 + s1);
    const Iv fm = f(sm);
    const Iv b1 = 2 * fm - (f0 + f1) / 2;
    if (f0.inf() > 0 && f1.inf() > 0 && b1.inf() > 0) return 1;
    if (f0.sup() < 0 && f1.sup() < 0 && b1.sup() < 0) return -1;
    if (depth == 0 || !(f0.inf() > 0 || f0.sup() < 0)) return 0;
    const int left = keptSign(f, s0, sm, f0, fm, depth - 1);
    return left != 0 && left == keptSign(f, sm, s1, fm, f1, depth - 1) ? left : 0;
}

/// Whether polygon `q`, which blocks the critical line of curve c (EV, VE, occluder-occluder EV
/// or EEE; see pieceHidden) at one point, blocks it at every point of c; decided on intervals,
/// false when they do not tell. `pts`: interval bounds of c's points, lifted to the receiver's
/// plane. With q on one closed side of the receiver's plane and of the light's (not in either),
/// q meets them only on its boundary, so as m moves along c the segment from m to its light point
/// stops crossing q only where that crossing passes over an edge uw of q (an end of the segment
/// reaching q's plane inside q would put it on q's boundary), or where its light point jumps
/// through infinity. Along a chord of c those happen where a function of m vanishes: EV, the
/// orientation of (l, u, w, m) for light vertex l; VE and occluder-occluder EV, the orientation
/// of (v, u, w, m) for occluder vertex v (the line through m and v meets uw's line), and for the
/// jump a linear function too; EEE, where the line through m meeting the lines of both occluder
/// edges meets uw's line or runs parallel to the light's plane, two quadratics. Each must keep
/// one sign along every chord.
bool blocksWhole(const EventContext& cx, int receiver, const Curve& c, const ClipKind& kind, int q,
                 const std::vector<IvPoint>& pts) {
    const ExactScene& s = cx.scene;
    const Polygon& poly = s.polygons[size_t(q)];
    const int light = c.gen.light;
    // q on one closed side of each plane (touching it, as a neighbour of the receiver does, is
    // fine), and not in it.
    for (const int plane : {receiver, light}) {
        bool pos = false, neg = false;
        for (int v : poly.vertices) {
            const int sd = cx.side(plane, v);
            pos |= sd > 0;
            neg |= sd < 0;
        }
        if (pos == neg) return false;
    }
    CGAL::Protect_FPU_rounding<true> guard;
    auto input = [&](int v) {
        const auto& p = s.pointsD[size_t(v)];
        return IvPoint{Iv(p[0]), Iv(p[1]), Iv(p[2])};
    };
    const IvPoint nl = [&] {
        const Plane3& pl = s.polygons[size_t(light)].plane;
        return IvPoint{pl.a().approx(), pl.b().approx(), pl.c().approx()};
    }();
    std::vector<std::pair<IvPoint, IvPoint>> sides;
    for (size_t i = 0; i < poly.vertices.size(); ++i)
        sides.emplace_back(input(poly.vertices[i]),
                           input(poly.vertices[(i + 1) % poly.vertices.size()]));
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
        const IvPoint &p0 = pts[i], &p1 = pts[i + 1];
        const IvPoint dp = subIv(p1, p0);
        auto at = [&](double t) {
            return IvPoint{p0.x + t * dp.x, p0.y + t * dp.y, p0.z + t * dp.z};
        };
        // One sign on the chord: a linear function's at both ends, a quadratic's from its
        // Bernstein coefficients.
        auto steady = [&](const auto& f, bool linear) {
            const Iv f0 = f(0.0), f1 = f(1.0);
            if (linear) return (f0.inf() > 0 && f1.inf() > 0) || (f0.sup() < 0 && f1.sup() < 0);
            return keptSign(f, 0.0, 1.0, f0, f1, 3) != 0;
        };
        if (kind.ev || kind.ve || kind.oo || kind.apex) {
            // (coplanar EEE: the lines through the apex on the light edge, as from a light
            // vertex)
            const IvPoint apex = kind.apex
                                     ? approxPoint(*kind.apex)
                                     : input(kind.ev ? c.gen.lightVertex : c.gen.occluderVertex);
            for (const auto& [u, w] : sides) {
                const IvPoint uu = subIv(u, apex), ww = subIv(w, apex);
                if (!steady([&](double t) { return detIv(uu, ww, subIv(at(t), apex)); }, true))
                    return false;
            }
            if (kind.ve) {  // the light point on the light edge's line, from the wedge's plane
                const Edge& le = s.edges[size_t(c.gen.lightEdge)];
                const IvPoint q1 = input(le.a), q2 = input(le.b);
                const IvPoint n = crossIv(subIv(apex, q1), subIv(apex, q2)), e = subIv(q2, q1);
                if (!steady([&](double t) { return dotIv(crossIv(e, subIv(apex, at(t))), n); },
                            true))
                    return false;
            } else if (kind.oo) {  // the light point where the line meets the light's plane
                if (!steady([&](double t) { return dotIv(nl, subIv(apex, at(t))); }, true))
                    return false;
            }
            continue;
        }
        // EEE: n1 = (a1 - m) x (b1 - m) and n2 are the normals of the planes through m and each
        // occluder edge; the line is their meet, with direction n1 x n2. It meets uw's line where
        // X, the point of that line in the first plane, lies in the second:
        // den (n2 . u - n2 . m) - (n1 . u - n1 . m) (n2 . (w - u)) = 0, den = n1 . (w - u).
        const Edge& e1 = s.edges[size_t(c.gen.occluderEdge)];
        const Edge& e2 = s.edges[size_t(c.gen.occluderEdge2)];
        const IvPoint a1 = input(e1.a), b1 = input(e1.b), a2 = input(e2.a), b2 = input(e2.b);
        auto normals = [&](double t, IvPoint& m, IvPoint& n1, IvPoint& n2) {
            m = at(t);
            n1 = crossIv(subIv(a1, m), subIv(b1, m));
            n2 = crossIv(subIv(a2, m), subIv(b2, m));
        };
        if (!steady(
                [&](double t) {
                    IvPoint m, n1, n2;
                    normals(t, m, n1, n2);
                    return dotIv(nl, crossIv(n1, n2));
                },
                false))
            return false;
        for (const auto& [u, w] : sides) {
            const IvPoint wu = subIv(w, u);
            if (!steady(
                    [&](double t) {
                        IvPoint m, n1, n2;
                        normals(t, m, n1, n2);
                        const IvPoint um = subIv(u, m);
                        return dotIv(n1, wu) * dotIv(n2, um) - dotIv(n1, um) * dotIv(n2, wu);
                    },
                    false))
                return false;
        }
    }
    return true;
}

}  // namespace

bool isFacePlane(const Curve& c) {
    return c.type == EdgeType::EV && c.gen.lightVertex < 0 && c.gen.lightEdge < 0 &&
           c.gen.occluderVertex < 0 && c.gen.occluder >= 0;
}

std::vector<Curve> clipHiddenCurves(const ExactScene& s, int receiver, std::vector<Curve> curves,
                                    double& removedLength, double& totalLength, long* hiddenWhole) {
    const EventContext cx(s);
    return clipHiddenCurves(cx, receiver, std::move(curves), removedLength, totalLength, nullptr,
                            nullptr, hiddenWhole);
}

std::vector<Curve> clipHiddenCurves(const EventContext& cx, int receiver, std::vector<Curve> curves,
                                    double& removedLength, double& totalLength,
                                    const std::function<void()>* poll,
                                    const std::function<void(Curve&&)>* sink, long* hiddenWhole) {
    const ExactScene& s = cx.scene;
    const Polygon& rec = s.polygons[receiver];
    const std::array<Iv, 4> recPlane{rec.proj.plane.a().approx(), rec.proj.plane.b().approx(),
                                     rec.proj.plane.c().approx(), rec.proj.plane.d().approx()};
    std::vector<CurveSegment> all;
    std::vector<Box3> allBoxes;
    std::vector<size_t> firstSegment(curves.size());  // of each curve in `all`
    for (size_t ci = 0; ci < curves.size(); ++ci) {
        firstSegment[ci] = all.size();
        for (size_t i = 0; i + 1 < curves[ci].points.size(); ++i) {
            const auto& c = curves[ci];
            all.push_back({c.points[i], c.points[i + 1],
                           c.points[i].bbox() + c.points[i + 1].bbox(), int(ci), int(i),
                           c.line ? *c.line : lineThrough(c.points[i], c.points[i + 1])});
            const CGAL::Bbox_2& b = all.back().box;
            Box3 b3;
            b3.lo = {b.xmin(), b.ymin(), 0};
            b3.hi = {b.xmax(), b.ymax(), 0};
            allBoxes.push_back(b3);
        }
    }
    // The segments that can cross a given one, in their order in `all` (the tree answers in
    // increasing id), so the cut points are built in the same order as by a scan of `all`.
    const BoxTree segTree(std::move(allBoxes));
    std::vector<char> clipped(curves.size());
    for (size_t ci = 0; ci < curves.size(); ++ci) clipped[ci] = clipKindOf(curves[ci]).any();
    Crossings crossings(all);
    std::vector<CurveFeatures> features;
    features.reserve(curves.size());
    for (const Curve& c : curves) features.push_back(featuresOf(s, c));
    // Each curve is clipped on its own (against the segments of all), curves in parallel, and
    // the pieces are joined in curve order with their lengths summed in that order.
    const size_t nc = curves.size();
    std::vector<std::vector<Curve>> outs(nc);
    std::vector<double> removedOf(nc, 0.0), totalOf(nc, 0.0);
    std::atomic<long> wholeCount{0};
    auto clipOne = [&](size_t ci, Poller& poller) {
        std::vector<Curve>& out = outs[ci];
        auto& c = curves[ci];
        ClipKind kind = clipKindOf(c);
        if (kind.eee) kind.apex = coplanarEeeApex(s, c);
        const bool ev = kind.ev, ve = kind.ve, oo = kind.oo, eee = kind.eee, fp = kind.fp;
        if (!kind.any()) {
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
            // The same points in f's chart, whose hull holds those triangles.
            SectionRegion region;
            std::vector<std::array<double, 2>> chartPts;
            double spread = 0;
            const auto [du, dv] = chartAxes(face->proj.dropAxis);
            auto addApprox = [&](const Point3& p) {
                const IvPoint a = approxPoint(p);
                box.add(std::array<double, 3>{a.x.inf(), a.y.inf(), a.z.inf()});
                box.add(std::array<double, 3>{a.x.sup(), a.y.sup(), a.z.sup()});
                const Iv* xyz[3] = {&a.x, &a.y, &a.z};
                chartPts.push_back({centre(*xyz[du]), centre(*xyz[dv])});
                for (const Iv* x : xyz) spread = std::max(spread, x->sup() - x->inf());
            };
            for (const Point2& p : c.points) addApprox(rec.proj.lift(p));
            for (const auto& [l1, l2] : chords) {
                addApprox(l1);
                addApprox(l2);
            }
            region.hull = convexHull2(chartPts);
            region.margin = 1e-7 * s.bounds.diagonal() + 2 * spread;
            if (!std::isfinite(region.margin)) region.hull.clear();
            view.sections = faceSections(cx, c.gen.occluder, box.padded(), generators,
                                         s.polygons[c.gen.light].plane, region, poller);
            for (const auto& [l1, l2] : chords)
                view.chords.push_back({face->proj.project(l1), face->proj.project(l2)});
        }
        // Most curves are hidden whole by one polygon (regr01: 93k of 128k): the polygon that
        // blocks the line at the midpoint of the longest chord, when it blocks every line of the
        // curve (blocksWhole), spares the cut points and the test of each run.
        if (!fp && c.points.size() >= 2) {
            size_t longest = 0;
            std::vector<double> lengths;
            for (size_t i = 0; i + 1 < c.points.size(); ++i) {
                lengths.push_back(chartLength(rec.proj, c.points[i], c.points[i + 1]));
                if (lengths[i] > lengths[longest]) longest = i;
            }
            const PieceMidpoint mid(rec.proj, recPlane, c.points[longest], c.points[longest + 1]);
            // The polygons blocking the line there, one after another (each found with those
            // before it among the allowed ones), until one blocks the whole curve.
            std::vector<int> allowed = generators;
            std::vector<IvPoint> pts;
            for (int attempt = 0; attempt < 3; ++attempt) {
                int blocker = -1;
                if (!pieceHidden(cx, receiver, c, kind, mid, allowed, face, view, poller,
                                 &blocker) ||
                    blocker < 0)
                    break;
                if (pts.empty()) {
                    CGAL::Protect_FPU_rounding<true> guard;
                    for (const Point2& p : c.points)
                        pts.push_back(liftIv(rec.proj, recPlane, p.approx().x(), p.approx().y()));
                }
                if (blocksWhole(cx, receiver, c, kind, blocker, pts)) {
                    ++wholeCount;
                    for (double l : lengths) {
                        totalOf[ci] += l;
                        removedOf[ci] += l;
                    }
                    return;
                }
                allowed.push_back(blocker);
            }
        }
        Curve current;
        current.type = c.type;
        current.gen = c.gen;
        auto flush = [&] {
            if (current.points.size() >= 2) out.push_back(current);
            current.points.clear();
        };
        // The pieces of the curve between its cut points, in runs: a run ends at a cut, not at
        // a vertex of the curve's polyline (the critical line passes over no new edge there),
        // so the visibility is tested once per run, at the midpoint of its longest piece.
        struct Piece {
            const Point2 *a, *b;
            double length;
            bool opensRun;
        };
        std::vector<std::vector<Point2>> segmentCuts(c.points.size() > 1 ? c.points.size() - 1 : 0);
        std::vector<Piece> pieces;
        for (size_t i = 0; i + 1 < c.points.size(); ++i) {
            segmentCuts[i] =
                cutPoints(all, segTree, features, clipped, int(ci), int(i), c.points[i],
                          c.points[i + 1], firstSegment[ci] + i, crossings, poller);
            const std::vector<Point2>& cuts = segmentCuts[i];
            for (size_t k = 0; k + 1 < cuts.size(); ++k)
                pieces.push_back({&cuts[k], &cuts[k + 1],
                                  chartLength(rec.proj, cuts[k], cuts[k + 1]),
                                  k > 0 || pieces.empty()});
        }
        for (size_t r = 0; r < pieces.size();) {
            size_t end = r + 1, longest = r;
            for (; end < pieces.size() && !pieces[end].opensRun; ++end)
                if (pieces[end].length > pieces[longest].length) longest = end;
            const PieceMidpoint mid(rec.proj, recPlane, *pieces[longest].a, *pieces[longest].b);
            const bool hidden =
                pieceHidden(cx, receiver, c, kind, mid, generators, face, view, poller);
            for (; r < end; ++r) {
                totalOf[ci] += pieces[r].length;
                if (hidden) {
                    removedOf[ci] += pieces[r].length;
                    continue;
                }
                if (current.points.empty()) current.points.push_back(*pieces[r].a);
                current.points.push_back(*pieces[r].b);
            }
            if (hidden) flush();
        }
        flush();
    };
    // Chunks of curves are clipped in parallel and handed over in curve order, as each is done
    // and those before it: the caller can insert a curve's pieces while later curves are
    // still being clipped. The lengths are summed in curve order.
    std::vector<Curve> out;
    const std::function<void(Curve &&)> keep = [&](Curve&& piece) {
        out.push_back(std::move(piece));
    };
    const std::function<void(Curve &&)>& give = sink ? *sink : keep;
    if (nc <= 4) {  // a few curves: not worth a pipeline
        Poller poller(poll);
        for (size_t ci = 0; ci < nc; ++ci) {
            clipOne(ci, poller);
            removedLength += removedOf[ci];
            totalLength += totalOf[ci];
            for (Curve& piece : outs[ci]) give(std::move(piece));
        }
        if (hiddenWhole) *hiddenWhole += wholeCount;
        return out;
    }
    tbb::enumerable_thread_specific<Poller> pollers([&] { return Poller(poll); });
    const size_t chunk = std::clamp<size_t>(nc / 512, 1, 32);
    size_t nextCurve = 0;
    tbb::parallel_pipeline(
        size_t(4 * tbb::this_task_arena::max_concurrency()),
        tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order,
                                       [&](tbb::flow_control& fc) -> size_t {
                                           if (nextCurve >= nc) {
                                               fc.stop();
                                               return 0;
                                           }
                                           const size_t first = nextCurve;
                                           nextCurve = std::min(nc, first + chunk);
                                           return first;
                                       }) &
            tbb::make_filter<size_t, size_t>(tbb::filter_mode::parallel,
                                             [&](size_t first) {
                                                 Poller& poller = pollers.local();
                                                 const size_t last = std::min(nc, first + chunk);
                                                 for (size_t ci = first; ci < last; ++ci)
                                                     clipOne(ci, poller);
                                                 return first;
                                             }) &
            tbb::make_filter<size_t, void>(tbb::filter_mode::serial_in_order, [&](size_t first) {
                const size_t last = std::min(nc, first + chunk);
                for (size_t ci = first; ci < last; ++ci) {
                    removedLength += removedOf[ci];
                    totalLength += totalOf[ci];
                    for (Curve& piece : outs[ci]) give(std::move(piece));
                    std::vector<Curve>().swap(outs[ci]);
                }
            }));
    if (hiddenWhole) *hiddenWhole += wholeCount;
    return out;
}

}  // namespace dmesh::exact
