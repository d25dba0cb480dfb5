// The classic radiosity baseline: every polygon cut into a regular grid of square elements,
// with no discontinuity curves. Plain doubles (the polygons come from the exact mesher's scene
// builder, so that both meshes have the same polygons); the output is the same
// DiscontinuityMesh as the exact mesher's, so the solver, reconstruction and viewer run on it
// unchanged and the two meshes compare polygon by polygon.
#pragma once

#include "core/mesh.h"
#include "core/scene.h"

namespace dmesh {

/// Options of the uniform mesher.
struct UniformMeshOptions {
    double elementSize = 0;  ///< grid spacing in scene units; 0: chosen from targetNodes
    long targetNodes = 0;    ///< wanted node count (within 5%) when elementSize is 0
};

/// The most nodes uniformMesh makes before it stops with a LimitError.
constexpr long kUniformMaxNodes = 50000000;

/// Each polygon cut into a regular grid of square elements of one size, clipped to the polygon,
/// no discontinuity curves.
///
/// Polygons are the exact mesher's (scenePolygons in mesher.h: faces that are not exactly planar
/// split into triangle fans, zero-area faces dropped, both with a warning, and edge-adjacent
/// coplanar pieces of one material merged), in its order. In each polygon's plane the grid has u
/// along the polygon's first edge, v = n x u, and lines at multiples of the spacing h from the
/// first vertex. Every cell is clipped to the polygon (non-convex polygons are first cut into
/// convex pieces), a full cell gives two triangles, a clipped cell a fan; triangles are
/// counter-clockwise from the front and their areas sum to the polygon's area (up to rounding).
/// Nodes are welded within a polygon (tolerance 1e-9 h), never shared between polygons; edges are
/// Boundary on the polygon's outline, Refinement elsewhere; no curves, no hidden triangles. With
/// elementSize 0, h is searched so that the node count is within 5% of targetNodes. Throws
/// LimitError when both options are 0, when elementSize is negative or not finite, when targetNodes
/// is below 3 per polygon or cannot be reached within 5%, or past kUniformMaxNodes nodes.
/// stats.secondsTriangulation holds the time of the whole call. `elementSize`, when given,
/// receives the spacing h used.
DiscontinuityMesh uniformMesh(const Scene& scene, const UniformMeshOptions& options,
                              Diagnostics& diag, double* elementSize = nullptr);

}  // namespace dmesh
