// The exact constrained Delaunay triangulation of one receiver (or light) in its 2D chart.
// Mesher-internal.
#pragma once

#include <functional>

#include <map>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "critical_curves.h"

namespace dmesh::exact {

/// Quality refinement settings of a receiver triangulation.
struct RefineCriteria {
    double minAngleDegrees = 20.0;  ///< smallest angle (capped at 20.7, CGAL's termination bound)
    double maxEdge = 0;             ///< longest edge, scene units; 0: no size bound
    /// Size floor, scene units: a triangle whose shortest edge is this short is not split for
    /// its angle, and a constrained segment shorter than this is not split to make room
    /// for a Steiner point. It bounds the triangles spent around curves that meet at tiny
    /// angles or nearly coincide.
    double minFeature = 0;
    /// Called every few hundred refinement steps with the fraction of the step budget used;
    /// it may throw (a time limit) to stop the refinement.
    std::function<void(double)> onSteps;
};

/// The point Delaunay refinement inserts for the triangle (a, b, c): its circumcentre computed
/// in double from the vertices' doubles (toDouble), or, where that cancels (a nearly flat
/// triangle), the exact circumcentre rounded the same way. So it is the same point whatever
/// was evaluated exactly before, and when. False when it is not finite.
bool roundedCircumcentre(const Point2& a, const Point2& b, const Point2& c, Point2& out);

/// Whether c lies inside the simple polygon `poly` (either orientation), by its winding
/// number, when every comparison and orientation the count needs is certain on intervals:
/// 1 inside, 0 outside, -1 undecided (c may be on the boundary, or too close to tell). Where it
/// decides, it is CGAL::bounded_side_2's exact answer. Call it with the rounding mode set
/// (CGAL::Protect_FPU_rounding<true>).
int insideOnIntervals(const std::vector<Point2>& poly, const IvPoint2& c);

/// CdtPlus with a polyline insertion that locates the first point from a given face. CGAL's
/// insert_constraint walks to each polyline's first point from the convex hull, across about
/// the square root of the triangulation's faces: on a floor with thousands of curves, most of
/// its triangulation time. The triangulation built is the same: a walk from anywhere finds the
/// same face or vertex, and a point found on an edge (where the face found could differ) is
/// located again from the hull, as CGAL does. A point object that is already a vertex (curves
/// that share an end or a crossing hold one object) is that vertex, with no location.
class MeshCdt : public CdtPlus {
public:
    /// `near`: where to start looking for the first point (none: from the hull); on return, the
    /// vertex at the last point.
    Constraint_id insertPolyline(const std::vector<Point2>& points, Vertex_handle& near);
    /// Makes insertPolyline find vertex v by its point object.
    void remember(Vertex_handle v);
    /// Forgets the point objects of insertPolyline (after the last one).
    void forgetPoints() {
        std::unordered_map<CGAL::Handle::Id_type, std::pair<Point2, Vertex_handle>>().swap(
            byPoint_);
    }

private:
    /// The vertices made by insertPolyline and remember(), by their point object (whose copy
    /// here keeps the object's address from being reused).
    std::unordered_map<CGAL::Handle::Id_type, std::pair<Point2, Vertex_handle>> byPoint_;
};

/// The triangulation of one polygon with its boundary and curves as constraints.
class ReceiverMesh {
public:
    using Vertex = CdtPlus::Vertex_handle;
    using FaceH = CdtPlus::Face_handle;

    /// Inserts the polygon's outline and every curve as constraints; marks faces.
    ReceiverMesh(const ExactScene& scene, int polygon, std::vector<Curve> curves,
                 std::vector<int> coveredBy);

    /// The same mesh built in steps, so that curves can be inserted while later ones are still
    /// being computed: this constructor inserts the outline, addCurve each curve (in the order
    /// of the one-step constructor's `curves`), and finish() marks the faces. Until finish()
    /// the mesh is incomplete.
    ReceiverMesh(const ExactScene& scene, int polygon, std::vector<int> coveredBy);
    void addCurve(Curve curve);
    void finish();

    int polygon() const { return polygon_; }
    const std::vector<Curve>& curves() const { return curves_; }
    CdtPlus& cdt() { return *cdt_; }
    const CdtPlus& cdt() const { return *cdt_; }

    /// Delaunay refinement of the visible part (inside, not hidden); hidden parts stay coarse.
    /// Returns false if it stopped at its step budget (features below what double-precision
    /// Steiner points resolve); the triangulation is valid either way.
    bool refine(const RefineCriteria& criteria);

    /// Type of the edge (f, i): the highest-priority constraint containing it, else Refinement.
    EdgeType edgeType(FaceH f, int i) const;

    /// Two vertices (lower address first), the key of an edge in edgeTypes.
    using VertexPair = std::pair<const void*, const void*>;
    struct VertexPairHash {
        size_t operator()(const VertexPair& k) const {
            return std::hash<const void*>()(k.first) * 31 + std::hash<const void*>()(k.second);
        }
    };
    static VertexPair edgeKey(Vertex a, Vertex b) {
        const void* pa = &*a;
        const void* pb = &*b;
        return std::less<const void*>()(pa, pb) ? VertexPair{pa, pb} : VertexPair{pb, pa};
    }
    /// The type edgeType gives of every constrained edge, from one pass over the constraints'
    /// vertex lists (edgeType finds an edge's constraints in the hierarchy's map, whose keys
    /// are compared by their points' coordinates).
    std::unordered_map<VertexPair, EdgeType, VertexPairHash> edgeTypes() const;

    /// Constraint id of curve k (its vertices in order: cdt().vertices_in_constraint(...)).
    CdtPlus::Constraint_id curveConstraint(size_t k) const { return curveIds_[k]; }
    CdtPlus::Constraint_id boundaryConstraint() const { return boundaryId_; }

    /// Segments where another polygon may share this one's vertices: the boundary edges and the
    /// D0 curves, in the chart.
    const std::vector<Segment2>& sharedSegments() const { return shared_; }

    /// The points of `points` (this chart) that lie on a shared segment but are not vertices:
    /// where another polygon's vertices would make T-junctions here.
    std::vector<Point2> missingOnShared(const std::vector<Point2>& points) const;

    /// Inserts missingOnShared(points); returns how many vertices were added, and appends
    /// their points to `inserted` when given.
    int insertOnShared(const std::vector<Point2>& points, std::vector<Point2>* inserted = nullptr);

    /// Splits every shared segment (boundary edges, D0 curves) into equal pieces no longer than
    /// `maxEdge`. The points depend only on the segment's 3D end points, so polygons that share
    /// a segment get the same points.
    void presplitShared(double maxEdge);

    /// Vertices lying on a boundary or D0 constraint.
    std::vector<Vertex> sharedVertices() const;

    /// True for the end points of D0 curves (where each triangle corner gets its own node).
    bool isD0Endpoint(const Point2& p) const;

    /// True for vertices received from a touching polygon by insertOnShared.
    bool isReceived(const Point2& p) const;

    /// Inserts the points that lie strictly inside a visible face (not on an edge or a vertex,
    /// not in a hidden or outside face); returns how many were inserted. A point that encroaches
    /// the face's longest edge (lies in its diametral circle), when that edge is a D1/D2 curve
    /// with visible faces on both sides, or (with `sharedSplits`) a boundary edge or a D0 curve,
    /// is replaced by the edge's midpoint; the midpoints of boundary edges and D0 curves, shared
    /// segments, are appended to `sharedSplits` (the touching polygons need them as well). The
    /// faces around a new vertex stay in the visible region of the face it fell in.
    int insertInterior(const std::vector<Point2>& points,
                       std::vector<Point2>* sharedSplits = nullptr);

    /// Recomputes inReceiver / hidden of every face from exact point-in-polygon tests.
    void markFaces();
    /// The same for one face.
    void markFace(FaceH f);

private:
    const ExactScene& scene_;
    int polygon_;
    std::unique_ptr<MeshCdt> cdt_;
    std::vector<Curve> curves_;
    std::vector<CdtPlus::Constraint_id> curveIds_;
    CdtPlus::Constraint_id boundaryId_;
    std::map<const void*, EdgeType> constraintType_;
    std::vector<std::vector<Point2>> covers_;  ///< projected outlines of covering polygons
    BoxTree coverTree_;                        ///< over the covers' boxes (z = 0)
    std::vector<Segment2> shared_;
    BoxTree sharedTree_;               ///< over the shared segments' boxes (z = 0)
    std::vector<Point2> d0Endpoints_;  ///< sorted
    std::vector<Point2> received_;     ///< sorted
    std::vector<int> coveredBy_;       ///< until finish(): the covering polygons
    Vertex near_;                      ///< until finish(): the last curve's last vertex
};

}  // namespace dmesh::exact
