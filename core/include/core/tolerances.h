// The named floating-point tolerances shared by more than one stage. Exact predicates (the
// mesher's CGAL kernel) need none; these are for the double-precision stages that follow it.
// Each is relative to a scale that the caller states (a length, a coordinate magnitude).
#pragma once

#include <algorithm>
#include <cmath>

#include "core/bvh.h"

namespace dmesh::tol {

/// Embree runs in single precision: a shadow or primary ray starts (and ends) this fraction of
/// the scene's size (diagonal plus largest coordinate magnitude) off a surface, well above the
/// float rounding of a hit point (2^-24 ~ 6e-8 of the coordinates) and well below any feature.
constexpr double kRayOffset = 2e-5;

/// Relative rounding margin that makes a double box conservative for the exact polygon it was
/// computed from (see Box3::padded).
constexpr double kBoxPadding = 1e-12;

/// Corners closer than this fraction of a polygon's size squared count as collinear when
/// deciding convexity and when dropping the flat triangles of a fan (geometry.h).
constexpr double kCollinear = 1e-12;

/// Occluder points within this fraction of the light's height above the receiver count as on
/// the light's plane, which cannot hide the light (backprojection).
constexpr double kLightPlane = 1e-9;

/// The ray offset (kRayOffset times diagonal plus magnitude) of a scene with bounds `box`.
inline double rayOffset(const Box3& box) {
    double magnitude = 0;
    for (int k = 0; k < 3; ++k)
        magnitude = std::max({magnitude, std::abs(box.lo[k]), std::abs(box.hi[k])});
    return kRayOffset * (box.diagonal() + magnitude);
}

}  // namespace dmesh::tol
