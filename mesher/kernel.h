// The exact kernel of the mesher. Only mesher/*.cpp (and mesher tests) include this header:
// the mesh that leaves the mesher is plain double data (mesh.h).
#pragma once

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_Delaunay_triangulation_face_base_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include <CGAL/Polygon_2_algorithms.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "core/bvh.h"

namespace dmesh::exact {

/// Exact predicates and exact constructions: every coordinate is a rational (lazily evaluated).
using K = CGAL::Exact_predicates_exact_constructions_kernel;
using FT = K::FT;
using Point3 = K::Point_3;
using Vector3 = K::Vector_3;
using Plane3 = K::Plane_3;
using Line3 = K::Line_3;
using Segment3 = K::Segment_3;
using Point2 = K::Point_2;
using Vector2 = K::Vector_2;
using Segment2 = K::Segment_2;
using Line2 = K::Line_2;

/// Per-face data of a receiver triangulation.
struct FaceInfo {
    bool inReceiver = false;  ///< inside the receiver polygon
    bool hidden = false;      ///< covered by a coplanar polygon in contact (not refined)
};

/// The kernel of the receiver triangulations: Epeck under a type of its own. CGAL turns on
/// "structural filtering" for Epeck itself: point location first walks with doubles taken from
/// the points' current intervals (CGAL::to_double), and only then exactly from where that walk
/// stopped. Those intervals narrow once exact values are computed, so the walk, and with it the
/// order in which faces and vertices are made (the order of the output), would depend on what
/// was evaluated before and on which thread. Under this type, location is exact only.
struct MeshTraits;

/// The orientation of three chart points, exact: on the points' intervals first, and where
/// they cannot decide, on their exact rational coordinates as a determinant of integers (each
/// point (nx / dx, ny / dy) as the homogeneous row (nx dy, ny dx, dx dy)), which makes no
/// rational normalisation (gcd) on the way, unlike the rational formula. Same results as
/// CGAL::orientation.
CGAL::Orientation exactOrientation(const Point2& p, const Point2& q, const Point2& r);

/// A chart point of intervals.
using IvPoint2 = CGAL::Simple_cartesian<CGAL::Interval_nt<false>>::Point_2;

/// CGAL::compare_x (axis 0) or compare_y (axis 1) of two chart points, with the same object
/// equal at once: CGAL's filtered predicate cannot decide a non-degenerate interval against
/// itself and compares exact values.
/// compare_x (axis 0) or compare_y (axis 1) of two chart points where their intervals' bounds
/// decide it (no change of rounding mode); else nothing.
inline std::optional<CGAL::Comparison_result> filteredCompare(const Point2& p, const Point2& q,
                                                              int axis) {
    const auto& a = p.approx()[axis];
    const auto& b = q.approx()[axis];
    if (a.sup() < b.inf()) return CGAL::SMALLER;
    if (b.sup() < a.inf()) return CGAL::LARGER;
    if (a.is_point() && b.is_point()) return CGAL::EQUAL;  // one double
    return std::nullopt;
}

inline CGAL::Comparison_result compareCoordinate(const Point2& p, const Point2& q, int axis) {
    if (CGAL::identical(p, q)) return CGAL::EQUAL;
    if (const auto r = filteredCompare(p, q, axis)) return *r;
    return axis == 0 ? CGAL::compare(CGAL::exact(p).x(), CGAL::exact(q).x())
                     : CGAL::compare(CGAL::exact(p).y(), CGAL::exact(q).y());
}

template <int Axis>
struct CompareCoordinate2 {
    using result_type = CGAL::Comparison_result;
    CGAL::Comparison_result operator()(const Point2& p, const Point2& q) const {
        return compareCoordinate(p, q, Axis);
    }
};

/// The orientation of three chart points where it is cheap: two of them one object, the points
/// doubles (Epick's static filter), or their intervals decide; else nothing.
inline std::optional<CGAL::Orientation> filteredOrientation(const Point2& p, const Point2& q,
                                                            const Point2& r) {
    // Two of the points one object (curves that share an end, a point inserted where it
    // already is): collinear, with no arithmetic.
    if (CGAL::identical(p, q) || CGAL::identical(q, r) || CGAL::identical(p, r))
        return CGAL::COLLINEAR;
    const auto& a = p.approx();
    const auto& b = q.approx();
    const auto& c = r.approx();
    // Points that are doubles (input vertices and their projections): Epick's exact
    // orientation of doubles, whose static filter needs no rounding-mode switch.
    if (a.x().is_point() && a.y().is_point() && b.x().is_point() && b.y().is_point() &&
        c.x().is_point() && c.y().is_point()) {
        using P = CGAL::Epick::Point_2;
        return CGAL::Epick().orientation_2_object()(
            P(a.x().inf(), a.y().inf()), P(b.x().inf(), b.y().inf()), P(c.x().inf(), c.y().inf()));
    }
    {
        CGAL::Protect_FPU_rounding<true> guard;
        const CGAL::Uncertain<CGAL::Orientation> o =
            CGAL::orientationC2(a.x(), a.y(), b.x(), b.y(), c.x(), c.y());
        if (CGAL::is_certain(o)) return CGAL::get_certain(o);
    }
    return std::nullopt;
}

struct ExactOrientation2 {
    using result_type = CGAL::Orientation;
    CGAL::Orientation operator()(const Point2& p, const Point2& q, const Point2& r) const {
        if (const auto o = filteredOrientation(p, q, r)) return *o;
        return exactOrientation(p, q, r);
    }
};

/// Epeck with the orientation and coordinate comparisons above: the triangulation compares a
/// vertex's point with itself in every lookup of its constraint map.
struct MeshTraits : public K {
    using Orientation_2 = ExactOrientation2;
    using Compare_x_2 = CompareCoordinate2<0>;
    using Compare_y_2 = CompareCoordinate2<1>;
    Orientation_2 orientation_2_object() const { return {}; }
    Compare_x_2 compare_x_2_object() const { return {}; }
    Compare_y_2 compare_y_2_object() const { return {}; }
};

/// CGAL::orientation of three chart points with the exact fallback of ExactOrientation2.
inline CGAL::Orientation orientation(const Point2& p, const Point2& q, const Point2& r) {
    return ExactOrientation2()(p, q, r);
}

using Vb = CGAL::Delaunay_mesh_vertex_base_2<MeshTraits>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<
    FaceInfo, MeshTraits, CGAL::Constrained_Delaunay_triangulation_face_base_2<MeshTraits>>;
using Fb = CGAL::Delaunay_mesh_face_base_2<MeshTraits, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<MeshTraits, Tds, CGAL::Exact_intersections_tag>;
/// Constrained Delaunay triangulation that remembers each input constraint (curve) and splits
/// it exactly where constraints cross.
using CdtPlus = CGAL::Constrained_triangulation_plus_2<Cdt>;

/// Exact conversion of a double point (every finite double is a rational).
inline Point3 toExact(const std::array<double, 3>& p) { return Point3(p[0], p[1], p[2]); }

/// Doubles of exact values that do not depend on what was computed before. CGAL::to_double of
/// a lazy number takes the midpoint of its current interval, and that interval narrows once the
/// exact value has been computed for some predicate, so it depends on the order of work (on
/// other threads too). Every double that steers the mesh (refinement measures, Steiner points,
/// sample parameters) or is written comes from these instead. stableDoubles gives the N
/// coordinates `coord(approx, i)` of a lazy object, without making lazy numbers for them: the
/// intervals' values when they are all points (doubles), else the midpoints of the intervals of
/// the exact value, computed first.
template <size_t N, class Lazy, class Coord>
std::array<double, N> stableDoubles(const Lazy& o, Coord coord) {
    for (size_t i = 0; i < N; ++i)
        if (!coord(o.approx(), i).is_point()) {
            o.exact();  // narrows the intervals to those of the exact coordinates
            break;
        }
    std::array<double, N> d;
    for (size_t i = 0; i < N; ++i) d[i] = CGAL::to_double(coord(o.approx(), i));
    return d;
}

/// A lazy number as a double (see stableDoubles).
inline double toDoubleStable(const FT& x) {
    return stableDoubles<1>(x, [](const auto& a, size_t) { return a; })[0];
}

/// A double point of the chart (see stableDoubles).
inline std::array<double, 2> toDouble(const Point2& p) {
    return stableDoubles<2>(p, [](const auto& a, size_t i) { return a[int(i)]; });
}

/// A double point (see stableDoubles): the output's coordinates are these.
inline std::array<double, 3> toDouble(const Point3& p) {
    return stableDoubles<3>(p, [](const auto& a, size_t i) { return a[int(i)]; });
}

/// The coefficients (a, b, c, d) of a plane in double (see stableDoubles).
inline std::array<double, 4> toDouble(const Plane3& pl) {
    return stableDoubles<4>(pl, [](const auto& a, size_t i) {
        return i == 0 ? a.a() : i == 1 ? a.b() : i == 2 ? a.c() : a.d();
    });
}

/// a == b for chart points, exact: the same object, or on the intervals where they decide
/// (apart, or equal doubles), else on the exact values; without the exception that a failed
/// interval filter throws.
inline bool sameChartPoint(const Point2& a, const Point2& b) {
    if (CGAL::identical(a, b)) return true;
    const auto& ia = a.approx();
    const auto& ib = b.approx();
    auto apart = [](const CGAL::Interval_nt<false>& x, const CGAL::Interval_nt<false>& y) {
        return x.sup() < y.inf() || y.sup() < x.inf();
    };
    if (apart(ia.x(), ib.x()) || apart(ia.y(), ib.y())) return false;
    if (ia.x().is_point() && ia.y().is_point() && ib.x().is_point() && ib.y().is_point())
        return true;  // equal doubles
    return CGAL::exact(a) == CGAL::exact(b);
}

/// A conservative double box of an exact point, from its current intervals (chart points get
/// z = 0). For culling only: it may be wider than the exact value's.
inline Box3 intervalBox(const Point2& p) {
    const auto& a = p.approx();
    Box3 box;
    box.add(std::array<double, 3>{a.x().inf(), a.y().inf(), 0.0});
    box.add(std::array<double, 3>{a.x().sup(), a.y().sup(), 0.0});
    return box;
}
inline Box3 intervalBox(const Point3& p) {
    const auto& a = p.approx();
    Box3 box;
    box.add(std::array<double, 3>{a.x().inf(), a.y().inf(), a.z().inf()});
    box.add(std::array<double, 3>{a.x().sup(), a.y().sup(), a.z().sup()});
    return box;
}

/// A plane's coefficients as integers with one common denominator, computed on first use
/// (exact_constructions.cpp).
struct PlaneIntegers;
std::shared_ptr<const PlaneIntegers> planeIntegers(const Plane3& pl);

/// The 3D axes of a chart's (u, v) coordinates when axis `drop` is dropped: (y, z), (z, x) or
/// (x, y), so that the projection keeps or reverses orientation with the normal's sign.
inline std::array<size_t, 2> chartAxes(int drop) {
    return drop == 0 ? std::array<size_t, 2>{1, 2}
                     : (drop == 1 ? std::array<size_t, 2>{2, 0} : std::array<size_t, 2>{0, 1});
}

/// Exact map from a plane to 2D by dropping one coordinate axis, and back through the plane.
struct PlaneProjection {
    Plane3 plane;
    int dropAxis = 2;                               ///< the axis of the largest |normal| component
    std::shared_ptr<const PlaneIntegers> integers;  ///< of `plane`, for lift()

    PlaneProjection() = default;
    explicit PlaneProjection(const Plane3& pl) : plane(pl), integers(planeIntegers(pl)) {
        const FT a = CGAL::abs(pl.a()), b = CGAL::abs(pl.b()), c = CGAL::abs(pl.c());
        dropAxis = (a >= b && a >= c) ? 0 : (b >= c ? 1 : 2);
    }
    /// 2D image of a 3D point (exact, linear).
    Point2 project(const Point3& p) const {
        switch (dropAxis) {
            case 0:
                return Point2(p.y(), p.z());
            case 1:
                return Point2(p.z(), p.x());
            default:
                return Point2(p.x(), p.y());
        }
    }
    /// 2D image of a 3D vector (the linear part of project()).
    Vector2 project(const Vector3& v) const {
        switch (dropAxis) {
            case 0:
                return Vector2(v.y(), v.z());
            case 1:
                return Vector2(v.z(), v.x());
            default:
                return Vector2(v.x(), v.y());
        }
    }
    /// The point of the plane whose projection is q (exact: solves the plane equation). One
    /// lazy node: the dropped coordinate -(B u + C v + D) / A is evaluated in integers from the
    /// plane's integer coefficients and q's exact coordinates, with one rational normalisation.
    Point3 lift(const Point2& q) const;
    /// +1 when the projection keeps the plane's orientation (front-facing CCW stays CCW).
    int orientationSign() const {
        const FT n = dropAxis == 0 ? plane.a() : (dropAxis == 1 ? plane.b() : plane.c());
        return CGAL::sign(n);
    }
};

/// A line a x + b y + c = 0 of a chart, exact. Built once from input data (a plane and the
/// chart's plane, or two chart points) and shared by the points made on it, so that those
/// points are one exact step from the input: meet() is Cramer's rule over the coefficients,
/// whatever made the lines. The line holds the intervals of its coefficients and computes, on
/// first use and once for all its points, integer coefficients (a positive multiple of the
/// rational ones, exact_constructions.cpp), so that a meet() is a few integer products and one
/// rational normalisation per coordinate.
struct ChartLineRep;
struct ChartLine {
    std::shared_ptr<const ChartLineRep> rep;
};

/// The line through the chart points p and q (p != q): coefficients (p.y - q.y, q.x - p.x,
/// p.x q.y - q.x p.y) up to a positive factor.
ChartLine lineThrough(const Point2& p, const Point2& q);

/// Whether two chart lines are the same line, exact: the same object, or coefficients that are
/// proportional, decided on their intervals where they can (a 2x2 minor away from zero:
/// different lines), else on the integer coefficients, with no rational normalisation. False
/// when either is not a line (lineThrough two equal points).
bool sameLine(const ChartLine& l, const ChartLine& m);

/// The point where two chart lines meet (they are not parallel), by Cramer's rule: one lazy
/// node whose interval is Cramer's rule on the coefficients' intervals. The point keeps both
/// lines, for onLine().
Point2 meet(const ChartLine& l, const ChartLine& m);

/// Whether the point x lies on line l, exact, when x was made by meet() and l is a line: 0 on
/// it, 1 not on it, from the determinant of l and x's two lines (integer coefficients, no
/// evaluation of x); -1 when it cannot tell that way.
int onLine(const ChartLine& l, const Point2& x);

/// Whether meet(l, a) and meet(l, b) are one point (a and b cross l, which is a line): the
/// three lines meet in one point, from the determinant of their integer coefficients.
bool sameMeet(const ChartLine& l, const ChartLine& a, const ChartLine& b);

/// CGAL::orientation of four points, exactly, as the sign of an integer determinant of their
/// homogeneous coordinates (no rational normalised at each step).
CGAL::Orientation exactOrientation3(const Point3& p, const Point3& q, const Point3& r,
                                    const Point3& t);

/// CGAL::orientation of four points: on their intervals when those decide, else
/// exactOrientation3.
inline CGAL::Orientation orientation3(const Point3& p, const Point3& q, const Point3& r,
                                      const Point3& t) {
    {
        const auto& a = p.approx();
        const auto& b = q.approx();
        const auto& c = r.approx();
        const auto& d = t.approx();
        CGAL::Protect_FPU_rounding<true> guard;
        const CGAL::Uncertain<CGAL::Orientation> o = CGAL::orientationC3(
            a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z(), d.x(), d.y(), d.z());
        if (CGAL::is_certain(o)) return CGAL::get_certain(o);
    }
    return exactOrientation3(p, q, r, t);
}

/// Whether l is a line (not lineThrough two equal points), exact.
bool isLine(const ChartLine& l);

/// The chart line of the plane P0 x + P1 y + P2 z + P3 = 0 where it cuts the plane of `proj`
/// (the planes are not parallel): P with the dropped coordinate eliminated through the chart's
/// plane, so the coefficients are two products each of input-plane coefficients.
ChartLine planeLine(const PlaneProjection& proj, const std::array<FT, 4>& P);
/// The same for the plane through o with normal n (planeCoefficients(n, o)), evaluated from n
/// and o in integers, and for the plane of another chart (with that chart's plane integers).
ChartLine planeLine(const PlaneProjection& proj, const Vector3& n, const Point3& o);
ChartLine planeLine(const PlaneProjection& proj, const PlaneProjection& other);

/// The exact coefficients (a, b, c) of a chart line, as computed (a positive multiple of the
/// rational ones), and their intervals from construction (for tests).
std::array<FT, 3> coefficients(const ChartLine& l);
std::array<CGAL::Interval_nt<false>, 3> coefficientIntervals(const ChartLine& l);

/// The cross product u x v (CGAL::cross_product), as one lazy node evaluated in integers. A
/// plane line whose normal is such a product takes its integer coordinates without
/// normalising them.
Vector3 cross(const Vector3& u, const Vector3& v);

/// The point R(t) on the plane of `proj` of the line through L = q1 + t (q2 - q1) that meets
/// the lines a1b1 and a2b2 (an EEE curve point), in the chart of `proj`: one lazy node whose
/// intervals are those of the rational formula (the same interval operations in the same order)
/// and whose exact value is evaluated in integers, homogeneous coordinates over one common
/// denominator of the inputs and t, normalised once per coordinate: the same value as the
/// rational formula, which is a DAG of some forty lazy operations. Nothing where the line is
/// not unique or is parallel to the plane.
std::optional<Point2> eeeChartPoint(const Point3& q1, const Point3& q2, const Point3& a1,
                                    const Point3& b1, const Point3& a2, const Point3& b2,
                                    const PlaneProjection& proj, const FT& t);

/// The coefficients of the plane through `o` with normal `n`.
inline std::array<FT, 4> planeCoefficients(const Vector3& n, const Point3& o) {
    return {n.x(), n.y(), n.z(), -(n.x() * o.x() + n.y() * o.y() + n.z() * o.z())};
}
inline std::array<FT, 4> planeCoefficients(const Plane3& pl) {
    return {pl.a(), pl.b(), pl.c(), pl.d()};
}

}  // namespace dmesh::exact
