// Reads the mesher's OBJ export back into a DiscontinuityMesh, so that each stage can start
// from the files the previous one wrote.
#pragma once

#include <functional>
#include <string>

#include "core/error.h"
#include "core/mesh.h"

namespace dmesh {

/// Reads an OBJ written by `dmesh mesh` (and the MTL it names, relative to the OBJ's folder;
/// materials in MTL order). Nodes are the OBJ's `v` lines (one per node, in file order);
/// vertices are their distinct positions (exactly equal doubles), in order of first use.
/// `#@polygon`, `#@outline`, `#@faces` (merged polygons), `#@hidden` and `#@curve` lines give
/// the structure; curves come in
/// file order (grouped by type: d0, ev, ve, eee). A triangle edge is Boundary if no other
/// triangle of its polygon has the same two vertices (positions, so the two sides of a D0 crack
/// count as one edge), else the largest type of that polygon's curves through it, else
/// Refinement. Normals and areas come from the outline (Newell's method, in double).
/// Throws MeshFileError with "file:line: message" for a missing file, a malformed line, an index
/// out of range, a face that is not a triangle, a face outside a `#@polygon` block, a missing
/// `#@outline`, a material missing from the MTL, a curve on a polygon that does not exist, or a
/// node used by two polygons. Nodes that no triangle uses give one warning through `diag`.
/// `progress` gets the fraction of the file read now and then (it may throw to stop).
DiscontinuityMesh readMeshObj(const std::string& path, Diagnostics& diag,
                              const std::function<void(double)>& progress = {});

}  // namespace dmesh
