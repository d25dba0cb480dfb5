// Discontinuity curves on one receiver, exactly: D0 contact curves, EV/VE critical curves
// (light x occluder and occluder x occluder) and EEE conics. Mesher-internal (exact types).
#pragma once

#include <array>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "exact_scene.h"

namespace dmesh::exact {

/// A curve in a receiver's 2D chart: a polyline with a type and its generators.
struct Curve {
    EdgeType type = EdgeType::D0;
    CurveGenerators gen;
    std::vector<Point2> points;
    /// The chart line every segment lies on, when the curve is straight and its line is known
    /// from input planes (wedge, light or face plane with the receiver's); used to build the
    /// points where other curves cross it in few exact steps.
    std::optional<ChartLine> line;
};

/// Contact information of one receiver.
struct Contacts {
    std::vector<Curve> curves;   ///< D0 curves (deduplicated, none along the boundary)
    std::vector<int> coveredBy;  ///< coplanar polygons lying on the receiver's front
};

/// D0 curves of `receiver`: where another polygon touches it (an edge in its plane), crosses it,
/// or overlaps it coplanarly (the overlap's boundary). A polygon touching only from behind does
/// not count. Pieces along the receiver's own boundary are left to the boundary.
Contacts contactCurves(const ExactScene& scene, int receiver);

/// Options of the event computation.
struct EventOptions {
    double eeeTolerance = 1e-3;  ///< largest chordal deviation of an EEE polyline from its conic,
                                 ///< relative to the receiver's bounding-box diagonal
    /// Called (when set and non-empty) every few hundred candidate tests inside one receiver:
    /// progress reports and the time limit reach into long per-receiver work.
    const std::function<void()>* poll = nullptr;
    /// Leave out the occluder edges and vertices that one polygon hides from the whole light
    /// (EventContext::shadowedFromLight): their events are hidden on every receiver, so the
    /// visibility clipping would drop them. Off when hidden curves are kept.
    bool cullShadowed = true;
};

/// Work counters of the event computation.
struct EventCounters {
    long occluders = 0;      ///< occluder polygons left after shaft culling, summed over lights
    long wedges = 0;         ///< EV and VE wedges intersected with the receiver plane
    long occluderPairs = 0;  ///< (occluder vertex, occluder edge) pairs tested exactly
    long eeeConsidered = 0;  ///< (light edge, occluder edge, occluder edge) triples left after
                             ///< silhouette and shadow-box pruning, computed exactly
    long eeeKept = 0;        ///< ... of which gave at least one curve piece on the receiver
    long eeeOccluderConsidered = 0;  ///< (occluder edge x3) triples left after pruning, exact
    long eeeOccluderKept = 0;        ///< ... of which gave at least one curve piece
    long facePlanes = 0;  ///< (occluder face, light) pairs whose face plane meets the receiver
                          ///< in front of the light, computed exactly

    EventCounters& operator+=(const EventCounters& o) {
        occluders += o.occluders;
        wedges += o.wedges;
        occluderPairs += o.occluderPairs;
        eeeConsidered += o.eeeConsidered;
        eeeKept += o.eeeKept;
        eeeOccluderConsidered += o.eeeOccluderConsidered;
        eeeOccluderKept += o.eeeOccluderKept;
        facePlanes += o.facePlanes;
        return *this;
    }
};

/// Critical curves of `light` on `receiver`, from silhouette generators only, cut by the
/// receiver plane and clipped to the receiver:
/// - EV (light vertex x occluder edge) and VE (light edge x occluder vertex) wedges, beyond the
///   occluder and in front of the light;
/// - occluder-occluder EV: an occluder vertex w and an edge ab of another occluder, the lines
///   through w and ab that meet the light (the boundaries of the overlap of two penumbrae).
///   Typed EV with generators light, occluderVertex w, occluderEdge ab, occluder = the polygon
///   of ab, and lightVertex = lightEdge = -1 (the light is met anywhere in the plane of w, ab);
/// - face plane: where the receiver crosses the plane of an occluder face f that cuts the
///   light, f is seen edge-on (the event of a vertex and an edge of f, in f's own plane): the
///   pieces of plane(f) ∩ receiver from which some segment to the light's chord plane(f) ∩ light
///   passes through f. Typed EV with generators light, occluder = f, occluderEdge = f's first
///   edge, and lightVertex = lightEdge = occluderVertex = -1 (see isFacePlane);
/// - EEE (light edge e0 x occluder edges e1, e2): the conic where the ruled quadric of the lines
///   meeting e0, e1 and e2 cuts the receiver, as a polyline whose vertices lie exactly on the
///   conic (see eee_curves.h); generators light, lightEdge e0, occluderEdge e1 (the nearer the
///   light), occluderEdge2 e2, occluder = the polygon of e1;
/// - EEE of three occluder edges whose lines pass through the light (eeeOccluderCurves):
///   lightEdge -1, occluderEdge, occluderEdge2, occluderEdge3 in order from the light.
std::vector<Curve> criticalCurves(const ExactScene& scene, int receiver, int light,
                                  EventCounters& counters, const EventOptions& options = {});

class EventContext;

/// criticalCurves with the per-scene filters and caches of `context` (built once per scene and
/// shared by all receivers: see event_context.h). Same curves, in the same order.
std::vector<Curve> criticalCurves(const EventContext& context, int receiver, int light,
                                  EventCounters& counters, const EventOptions& options = {});

/// A half-space {x : (x - o) . c >= 0} as (c, o).
using HalfSpace = std::pair<Vector3, Point3>;

/// Appends to `hs` the two half-spaces that bound apex + cone(u1, u2) inside the plane of normal
/// n (u1, u2 orthogonal to n and not parallel; either order): first the one whose boundary runs
/// along u1, unless the result is true (then u2's comes first).
bool addCone(std::vector<HalfSpace>& hs, const Point3& apex, const Vector3& n, Vector3 u1,
             Vector3 u2);

/// Curve ends shared by the curves of one receiver: the point where the line through two input
/// vertices meets the receiver's plane (the shadow of an occluder vertex cast from a light
/// vertex, the point where an occluder edge meets the receiver), one point object per pair of
/// vertices. Every curve that ends there holds that object, so it is evaluated exactly at most
/// once, and the clipping and the triangulation see the curves meet by identity
/// (CGAL::identical) rather than by exact tests. The point is built from the pair alone, so it
/// is the same whichever curve asks first. Thread-safe.
class SharedEnds {
public:
    SharedEnds(const EventContext& context, int receiver);
    /// The point where the line through input vertices i and j (i != j) meets the receiver's
    /// plane, in the receiver's chart. The line must not be parallel to the plane.
    Point2 at(int i, int j);

private:
    /// The value of the receiver's plane equation at input vertex v and v's chart point.
    struct Lifted {
        FT r;
        Point2 p;
    };
    const Lifted& lifted(int v);  // under mutex_

    const EventContext& cx_;
    const int receiver_;
    std::array<FT, 4> plane_;
    std::mutex mutex_;
    std::map<std::pair<int, int>, Point2> points_;
    std::map<int, Lifted> lifted_;
};

/// Appends the trace on the receiver of the planar region {x in plane(apex, n) : every
/// half-space holds, x in front of the light's plane}, clipped to the receiver, as straight
/// curves of `type`. Nothing when the plane is parallel to the receiver's. Exact. With `shared`
/// and `endKeys` (one per half-space): an end set by half-space k whose boundary meets the
/// region's plane in the line through input vertices endKeys[k] is shared->at(endKeys[k])
/// ({-1, -1}: no such pair).
void traceWedge(const Polygon& receiver, const Polygon& light, const Point3& apex, const Vector3& n,
                const std::vector<HalfSpace>& halfspaces, EdgeType type, const CurveGenerators& gen,
                EventCounters& counters, std::vector<Curve>& out, SharedEnds* shared = nullptr,
                const std::vector<std::pair<int, int>>* endKeys = nullptr);

/// The convex hull of a few points as outward face planes, in double with a margin: a
/// conservative test of whether a segment can meet it (shaft culling of generators: a line from
/// a light element to a receiver point stays in the hull of both).
struct HullD {
    std::vector<std::array<double, 4>> planes;  ///< n . x + d <= margin inside; none: everything
    double margin = 0;

    /// Hull of `pts` (brute force: meant for up to a dozen points); `scale` sets the margin.
    /// Planes whose unnormalised normal is shorter than `minNormal` scale^2 are left out (the
    /// hull grows: still conservative); a larger `minNormal` keeps only planes whose direction
    /// the doubles give well within the margin.
    static HullD of(const std::vector<std::array<double, 3>>& pts, double scale,
                    double minNormal = 1e-12);
    /// False only when no point of segment ab is in the hull.
    bool meets(const std::array<double, 3>& a, const std::array<double, 3>& b) const;
    /// False only when every one of `pts` is beyond one plane of the hull (then their convex
    /// hull misses it). A segment that meets() rejects with both ends beyond one plane is
    /// rejected here too (the same arithmetic).
    bool mayMeet(const std::vector<int>& ids, const std::vector<std::array<double, 3>>& pts) const;
};

/// The points whose hull bounds `poly`: its vertices, or its box corners past 12 vertices.
std::vector<std::array<double, 3>> hullPoints(const ExactScene& scene, const Polygon& poly);

/// Conservative silhouette test of edge `e` seen from the points `from`: false only when every
/// face of the edge keeps one strict side for all the points and all the faces agree (then no
/// line from those points through the edge is tangent to the surface there). Free and
/// non-manifold edges are silhouettes; flat edges (Edge::flat) never are. Exact.
bool isSilhouette(const ExactScene& scene, const Edge& e, const std::vector<const Point3*>& from);

/// Conservative double bounds of the points q + u (p - q), u >= 1, in front of the receiver's
/// plane, for q among `from` (light points) and p among `through`: the box of `through` and of
/// the traces on the receiver plane of the rays from `from` through `through` (the shadow
/// volume of their hull, cut at the receiver), intersected with the box of `through` and the
/// receiver. Unbounded rays give the box of `through` and the receiver.
Box3 shadowBox(const ExactScene& scene, const Polygon& receiver,
               const std::vector<std::array<double, 3>>& from,
               const std::vector<std::array<double, 3>>& through);

/// True for a face-plane curve (EV with an occluder face and no vertex generator).
bool isFacePlane(const Curve& c);

/// Visibility clipping of the EV, VE and EEE curves of `receiver` (D0 and light-plane curves are
/// kept as they are): each is split where it crosses any other curve of the receiver (where the
/// visibility of its generators can change), and a piece is kept when the critical line from its
/// midpoint to the generating light element crosses no polygon other than the generators', the
/// light and the receiver. The critical line goes to the light vertex for EV; for VE, to the
/// point of the light edge on the line through the occluder vertex; for occluder-occluder EV,
/// through the occluder vertex to the light's plane; for EEE, along the line through the
/// midpoint that meets the lines of both occluder edges, to the light's plane (three-occluder
/// EEE: the lines of occluderEdge and occluderEdge2, with occluderEdge3's polygons also counted
/// as generators; the light polygon itself is not tested there). A face-plane
/// piece has a whole fan of critical lines (in the face's plane, from the midpoint through the
/// face to the light's chord): it is kept unless the sections of the other polygons with that
/// plane hide all of them (the face and the polygons of its edges are generators). Exact.
/// `removedLength` and `totalLength` (scene units, in double) add the length of the dropped
/// pieces and of all EV/VE/EEE curves. A curve whose critical line at the midpoint of its
/// longest chord is blocked by a polygon that provably blocks it along the whole curve is
/// dropped at once, without its cut points; `hiddenWhole`, when given, adds the number of them.
std::vector<Curve> clipHiddenCurves(const ExactScene& scene, int receiver,
                                    std::vector<Curve> curves, double& removedLength,
                                    double& totalLength, long* hiddenWhole = nullptr);

/// clipHiddenCurves with the scene's per-scene filters built once (see event_context.h), and
/// `poll` (when set and non-empty) called every few hundred tests, so that a caller can report
/// progress and stop at a time limit inside one receiver. Curves are clipped in parallel. With
/// a `sink`, the pieces are handed to it instead of returned, one call at a time and in the
/// order of the returned vector, each as soon as it and every piece before it are known.
std::vector<Curve> clipHiddenCurves(const EventContext& context, int receiver,
                                    std::vector<Curve> curves, double& removedLength,
                                    double& totalLength,
                                    const std::function<void()>* poll = nullptr,
                                    const std::function<void(Curve&&)>* sink = nullptr,
                                    long* hiddenWhole = nullptr);

/// Parameter intervals [u0, u1] (u0 < u1) where the line p + u d lies in the closed polygon.
/// `sources`, when given, receives every parameter made with where it comes from: i for the
/// crossing with edge (outline[i], outline[i + 1]), -(i + 1) for the vertex outline[i].
std::vector<std::pair<FT, FT>> clipLineToPolygon(
    const std::vector<Point2>& outline, const Point2& p, const Vector2& d,
    std::vector<std::pair<FT, int>>* sources = nullptr);

}  // namespace dmesh::exact
