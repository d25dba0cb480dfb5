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

/// The outline (chart, counter-clockwise or not) and its box of the polygon being refined on
/// this thread (set by ReceiverMesh::refine; null outside refinement). See MeshTraits.
struct RefinementChart {
    const std::vector<Point2>* outline = nullptr;
    CGAL::Bbox_2 box;
};
inline thread_local const RefinementChart* refinementChart = nullptr;

/// The kernel seen by the receiver triangulations: Epeck, except that Delaunay refinement's
/// circumcentres are rounded to the nearest double point. A Steiner point only has to lie near
/// the circumcentre, and rounding keeps the bit size of refined coordinates bounded (without
/// it, each circumcentre of circumcentres multiplies the size of the exact numbers). Points on
/// constraints (midpoints, crossings, cluster splits) stay exact, so curves are kept exactly.
///
/// A nearly flat triangle next to an encroached segment that cluster refinement leaves alone
/// (two curves meeting at a tiny angle) can have its circumcentre far outside the polygon, even
/// beyond the range of a double. Inserting it there (as Delaunay refinement would) builds more
/// flat triangles outside the domain whose circumcentres are further still and exact, and the
/// exact coordinates then grow by half their size at every step, until one predicate takes
/// hours. A circumcentre outside the polygon's chart box (padded by its size) is replaced by the
/// triangle's centroid, which is inside the triangle and so in the domain.
struct MeshTraits : public K {
    struct Construct_circumcenter_2 {
        using result_type = Point2;
        Point2 operator()(const Point2& p, const Point2& q, const Point2& r) const {
            const Point2 c = K().construct_circumcenter_2_object()(p, q, r);
            const double x = CGAL::to_double(c.x()), y = CGAL::to_double(c.y());
            const RefinementChart* chart = refinementChart;
            bool outside = !std::isfinite(x) || !std::isfinite(y);
            if (!outside && chart) {
                const CGAL::Bbox_2& b = chart->box;
                outside = x <= b.xmin() || x >= b.xmax() || y <= b.ymin() || y >= b.ymax() ||
                          CGAL::bounded_side_2(chart->outline->begin(), chart->outline->end(),
                                               Point2(x, y), K()) != CGAL::ON_BOUNDED_SIDE;
            }
            if (!outside) return Point2(x, y);
            const Point2 g = K().construct_centroid_2_object()(p, q, r);
            const Point2 gd(CGAL::to_double(g.x()), CGAL::to_double(g.y()));
            // The rounded centroid where it stays strictly inside the triangle, else the exact one.
            const auto o = CGAL::orientation(p, q, r);
            if (CGAL::orientation(p, q, gd) == o && CGAL::orientation(q, r, gd) == o &&
                CGAL::orientation(r, p, gd) == o)
                return gd;
            return g;
        }
    };
    Construct_circumcenter_2 construct_circumcenter_2_object() const { return {}; }
};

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

/// A double for an exact number that does not depend on what was computed before: the value
/// itself when its interval is a point, else the midpoint of the exact value's interval.
/// (CGAL::to_double of a lazy number takes the midpoint of its current interval, which narrows
/// once the exact value has been computed for some predicate, so it could depend on the order
/// of work.)
inline double toDoubleStable(const FT& x) {
    const CGAL::Interval_nt<false>& a = x.approx();
    if (a.inf() == a.sup()) return a.inf();
    x.exact();  // narrows the interval to the exact value's
    return CGAL::to_double(x.approx());
}

/// A double point (the only rounding step of the mesher, done once on export).
inline std::array<double, 3> toDouble(const Point3& p) {
    return {toDoubleStable(p.x()), toDoubleStable(p.y()), toDoubleStable(p.z())};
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
