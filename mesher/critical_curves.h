// Discontinuity curves on one receiver, exactly: D0 contact curves and EV/VE critical curves.
// Mesher-internal (exact types).
#pragma once

#include <vector>

#include "exact_scene.h"
#include "mesh.h"

namespace dmesh::exact {

/// A curve in a receiver's 2D chart: a polyline with a type and its generators.
struct Curve {
    EdgeType type = EdgeType::D0;
    CurveGenerators gen;
    std::vector<Point2> points;
};

/// Contact information of one receiver.
struct Contacts {
    std::vector<Curve> curves;     ///< D0 curves (deduplicated, none along the boundary)
    std::vector<int> coveredBy;    ///< coplanar polygons lying on the receiver's front
};

/// D0 curves of `receiver`: where another polygon touches it (an edge in its plane), crosses it,
/// or overlaps it coplanarly (the overlap's boundary). A polygon touching only from behind does
/// not count. Pieces along the receiver's own boundary are left to the boundary.
Contacts contactCurves(const ExactScene& scene, int receiver);

/// Work counters of the event computation.
struct EventCounters {
    long occluders = 0;  ///< occluder polygons left after shaft culling, summed over lights
    long wedges = 0;     ///< EV and VE wedges intersected with the receiver plane
};

/// EV and VE critical curves of `light` on `receiver`: wedges of silhouette generators, beyond
/// the occluder and in front of the light, cut by the receiver plane and clipped to the receiver.
std::vector<Curve> criticalCurves(const ExactScene& scene, int receiver, int light,
                                  EventCounters& counters);

/// Visibility clipping of the EV and VE curves of `receiver` (D0 and light-plane curves are kept
/// as they are): each is split where it crosses any other curve of the receiver (where the
/// visibility of its generators can change), and a piece is kept when the critical line from its
/// midpoint to the generating light element (the light vertex for EV; for VE, the point of the
/// light edge on the line through the occluder vertex) crosses no polygon other than the
/// generators', the light and the receiver. Exact. `removedLength` and `totalLength` (scene
/// units, in double) add the length of the dropped pieces and of all EV/VE curves.
std::vector<Curve> clipHiddenCurves(const ExactScene& scene, int receiver, std::vector<Curve> curves,
                                    double& removedLength, double& totalLength);

/// Parameter intervals [u0, u1] (u0 < u1) where the line p + u d lies in the closed polygon.
std::vector<std::pair<FT, FT>> clipLineToPolygon(const std::vector<Point2>& outline,
                                                 const Point2& p, const Vector2& d);

}  // namespace dmesh::exact
