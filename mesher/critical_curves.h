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

/// Parameter intervals [u0, u1] (u0 < u1) where the line p + u d lies in the closed polygon.
std::vector<std::pair<FT, FT>> clipLineToPolygon(const std::vector<Point2>& outline,
                                                 const Point2& p, const Vector2& d);

}  // namespace dmesh::exact
