// The exact kernel of the mesher. Only mesher/*.cpp (and mesher tests) include this header:
// the mesh that leaves the mesher is plain double data (mesh.h).
#pragma once

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_Delaunay_triangulation_face_base_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include <CGAL/Polygon_2_algorithms.h>

#include <array>
#include <cmath>
#include <vector>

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
struct MeshTraits : public K {};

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
/// other threads too). These take the value itself when its interval is a point (a double),
/// else the midpoint of the interval of the exact value, computing that first. Every double
/// that steers the mesh (refinement measures, Steiner points, sample parameters) or is written
/// comes from them.
inline double toDoubleStable(const FT& x) {
    const CGAL::Interval_nt<false>& a = x.approx();
    if (a.is_point()) return a.inf();
    x.exact();  // narrows the interval to the exact value's
    return CGAL::to_double(x.approx());
}

/// A double point of the chart (see toDoubleStable): the same doubles as toDoubleStable of each
/// coordinate, without making lazy numbers for them.
inline std::array<double, 2> toDouble(const Point2& p) {
    {
        const auto& a = p.approx();
        if (a.x().is_point() && a.y().is_point()) return {a.x().inf(), a.y().inf()};
    }
    p.exact();  // narrows the point's intervals to those of its exact coordinates
    const auto& a = p.approx();
    return {CGAL::to_double(a.x()), CGAL::to_double(a.y())};
}

/// A double point (the only rounding step of the mesher, done once on export).
inline std::array<double, 3> toDouble(const Point3& p) {
    {
        const auto& a = p.approx();
        if (a.x().is_point() && a.y().is_point() && a.z().is_point())
            return {a.x().inf(), a.y().inf(), a.z().inf()};
    }
    p.exact();
    const auto& a = p.approx();
    return {CGAL::to_double(a.x()), CGAL::to_double(a.y()), CGAL::to_double(a.z())};
}

/// The coefficients (a, b, c, d) of a plane in double (see toDoubleStable).
inline std::array<double, 4> toDouble(const Plane3& pl) {
    {
        const auto& a = pl.approx();
        if (a.a().is_point() && a.b().is_point() && a.c().is_point() && a.d().is_point())
            return {a.a().inf(), a.b().inf(), a.c().inf(), a.d().inf()};
    }
    pl.exact();
    const auto& a = pl.approx();
    return {CGAL::to_double(a.a()), CGAL::to_double(a.b()), CGAL::to_double(a.c()),
            CGAL::to_double(a.d())};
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

}  // namespace dmesh::exact
