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

struct ExactOrientation2 {
    using result_type = CGAL::Orientation;
    CGAL::Orientation operator()(const Point2& p, const Point2& q, const Point2& r) const {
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
            return CGAL::Epick().orientation_2_object()(P(a.x().inf(), a.y().inf()),
                                                        P(b.x().inf(), b.y().inf()),
                                                        P(c.x().inf(), c.y().inf()));
        }
        {
            CGAL::Protect_FPU_rounding<true> guard;
            const CGAL::Uncertain<CGAL::Orientation> o =
                CGAL::orientationC2(a.x(), a.y(), b.x(), b.y(), c.x(), c.y());
            if (CGAL::is_certain(o)) return CGAL::get_certain(o);
        }
        return exactOrientation(p, q, r);
    }
};

struct MeshTraits : public K {
    using Orientation_2 = ExactOrientation2;
    Orientation_2 orientation_2_object() const { return {}; }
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

/// Exact map from a plane to 2D by dropping one coordinate axis, and back through the plane.
struct PlaneProjection {
    Plane3 plane;
    int dropAxis = 2;  ///< the axis of the largest |normal| component

    PlaneProjection() = default;
    explicit PlaneProjection(const Plane3& pl) : plane(pl) {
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
    /// The point of the plane whose projection is q (exact: solves the plane equation).
    Point3 lift(const Point2& q) const {
        const FT& A = plane.a();
        const FT& B = plane.b();
        const FT& C = plane.c();
        const FT& D = plane.d();
        switch (dropAxis) {
            case 0: {  // (y, z) = (q.x, q.y)
                FT y = q.x(), z = q.y();
                return Point3(-(B * y + C * z + D) / A, y, z);
            }
            case 1: {  // (z, x) = (q.x, q.y)
                FT z = q.x(), x = q.y();
                return Point3(x, -(A * x + C * z + D) / B, z);
            }
            default: {
                FT x = q.x(), y = q.y();
                return Point3(x, y, -(A * x + B * y + D) / C);
            }
        }
    }
    /// +1 when the projection keeps the plane's orientation (front-facing CCW stays CCW).
    int orientationSign() const {
        const FT n = dropAxis == 0 ? plane.a() : (dropAxis == 1 ? plane.b() : plane.c());
        return CGAL::sign(n);
    }
};

/// A line a x + b y + c = 0 of a chart, with exact coefficients. Built once from input data (a
/// plane and the chart's plane, or two chart points) and shared by the points made on it, so
/// that those points are a few exact steps from the input: meet() is one level of Cramer's
/// rule over the coefficients, whatever made the lines.
struct ChartLine {
    FT a, b, c;
};

/// The line through the chart points p and q (p != q).
inline ChartLine lineThrough(const Point2& p, const Point2& q) {
    return {p.y() - q.y(), q.x() - p.x(), p.x() * q.y() - q.x() * p.y()};
}

/// The point where two chart lines meet (they are not parallel), by Cramer's rule.
inline Point2 meet(const ChartLine& l, const ChartLine& m) {
    const FT den = l.a * m.b - m.a * l.b;
    return Point2((l.b * m.c - m.b * l.c) / den, (l.c * m.a - m.c * l.a) / den);
}

/// The chart line of the plane P0 x + P1 y + P2 z + P3 = 0 where it cuts the plane of `proj`
/// (the planes are not parallel): P with the dropped coordinate eliminated through the chart's
/// plane, so the coefficients are two products each of input-plane coefficients.
inline ChartLine planeLine(const PlaneProjection& proj, const std::array<FT, 4>& P) {
    const Plane3& R = proj.plane;
    const std::array<FT, 4> r{R.a(), R.b(), R.c(), R.d()};
    const int k = proj.dropAxis;
    const int iu = k == 0 ? 1 : k == 1 ? 2 : 0;
    const int iv = k == 0 ? 2 : k == 1 ? 0 : 1;
    return {r[k] * P[iu] - P[k] * r[iu], r[k] * P[iv] - P[k] * r[iv], r[k] * P[3] - P[k] * r[3]};
}

/// The coefficients of the plane through `o` with normal `n`.
inline std::array<FT, 4> planeCoefficients(const Vector3& n, const Point3& o) {
    return {n.x(), n.y(), n.z(), -(n.x() * o.x() + n.y() * o.y() + n.z() * o.z())};
}
inline std::array<FT, 4> planeCoefficients(const Plane3& pl) {
    return {pl.a(), pl.b(), pl.c(), pl.d()};
}

}  // namespace dmesh::exact
