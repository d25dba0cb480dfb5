// EEE critical curves: where the ruled quadric of the lines meeting a light edge and two
// occluder edges cuts a receiver (a conic arc), as polylines whose vertices lie exactly on the
// conic. Mesher-internal (exact types).
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "critical_curves.h"
#include "event_context.h"

namespace dmesh::exact {

/// EEE curves of `light` on `receiver`, appended to `out`. For each light edge e0 = q1q2 and
/// each pair of occluder edges e1, e2 among `edges` ((edge id, polygon id), silhouettes from the
/// light) that are silhouettes from e0, do not share a vertex or a face, and pass the
/// shadow-box test (one lies in the other's shadow box from e0) and have lines through both
/// that can meet the light's plane on e0 (a double test with a margin), the critical lines are the
/// lines through L(t) = q1 + t (q2 - q1), t in [0, 1], that meet e1 and e2. A line is valid
/// where it crosses both segments, between the light (going to its front) and the receiver,
/// with both edges silhouettes from L(t); its trace R(t) on the receiver plane runs along the
/// conic. The valid t-intervals are bounded exactly where a condition is linear in t (a line
/// through an end point of e1 or e2, L(t) on a face plane of e1 or e2 or on the receiver plane)
/// and by bisection in double elsewhere. Each interval is sampled adaptively in long double
/// until the chordal deviation is below options.eeeTolerance times the receiver's diagonal,
/// then every sample t (a double, or an exact bound) is mapped to R(t) in exact arithmetic, so
/// every polyline vertex is exactly on the conic; chords are clipped to the receiver exactly.
/// Coplanar e1, e2 (the quadric degenerates into their plane) give the straight trace of the
/// lines in that plane through the point where e0 crosses it, typed EEE too.
void eeeCurves(const EventContext& context, int receiver, int light,
               const std::vector<std::pair<int, int>>& edges, const EventOptions& options,
               EventCounters& counters, std::vector<Curve>& out);

/// EEE curves of three occluder edges lit through `light`, on `receiver`, appended to `out`:
/// the lines meeting three occluder edges e0, e1, e2 among `edges` (silhouettes from the light)
/// that also pass through the light polygon's interior, grazing all three (the critical surface
/// of the triple where it meets the light). Parametrised along e0 (L(t) on e0, the line through
/// L(t) meeting the lines of e1 and e2, as in eeeCurves); valid where the line crosses the three
/// segments, reaches the light's interior at its front, beyond all three edges, the edges are
/// silhouettes seen along it and the receiver point is beyond them. The ends of a valid range
/// on the light's boundary meet the light-edge EEE curves (eeeCurves). Pruned in double before
/// any exact work: the edges in the shaft of light and receiver, each in the shadow box of the
/// previous one from the light and in the hull of it and the receiver, silhouettes from each
/// other, every two with lines through both that can meet the light's plane inside the light;
/// triples with two coplanar edges are left out. Generators: lightEdge -1, occluderEdge,
/// occluderEdge2, occluderEdge3 in order from the light, occluder = a polygon of occluderEdge.
/// Polyline vertices are R(t) exactly (on the quadric of the three edges).
void eeeOccluderCurves(const EventContext& context, int receiver, int light,
                       const std::vector<std::pair<int, int>>& edges, const EventOptions& options,
                       EventCounters& counters, std::vector<Curve>& out);

/// The cull of EEE triples on one pair of edges, in double: false only when no line through a
/// point of segment ab and a point of segment cd meets the plane `light` (a, b, c, d of
/// a x + b y + c z + d = 0) inside the convex hull of `target` (points of that plane: the light
/// polygon, or a light edge's two end points).
bool eeePairMayReachLight(const std::array<double, 4>& light, const std::array<double, 3>& a,
                          const std::array<double, 3>& b, const std::array<double, 3>& c,
                          const std::array<double, 3>& d,
                          const std::vector<std::array<double, 3>>& target);

/// The t in (0, 1) where the cubic c[0] + c[1] t + c[2] t^2 + c[3] t^3 changes sign, ascending:
/// regula falsi between its turning points, in long double. The EEE rejection bounds its
/// intervals with these where a line's trace crosses the light's or the receiver's outline.
std::vector<double> cubicSignChanges(const std::array<double, 4>& c);

/// R(t): the point of `plane` on the line through q1 + t (q2 - q1) that meets the lines a1b1 and
/// a2b2, exactly; nullopt where that line is not unique or is parallel to the plane.
std::optional<Point3> eeePoint(const Point3& q1, const Point3& q2, const Point3& a1,
                               const Point3& b1, const Point3& a2, const Point3& b2,
                               const Plane3& plane, const FT& t);

}  // namespace dmesh::exact
