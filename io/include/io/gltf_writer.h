// The baked glTF export: a solved mesh as one binary glTF 2.0 file (.glb) that any glTF viewer
// shows as it is, unlit, with the solution in its vertex colours.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace dmesh {

/// The display colour of radiosity `b` (W m^-2) at `exposureStops`: the radiance B/pi times
/// 2^exposureStops, clamped to [0, 1], display-linear (the PNGs store its sRGB encoding).
std::array<float, 3> gltfDisplayColour(const Vec3d& b, double exposureStops);

/// The binary glTF 2.0 (.glb) file of a solution, in memory (OutputError if tinygltf fails):
///  - one node per polygon, named after it, with one TRIANGLES primitive: one vertex per node
///    of the polygon (so cracks stay cracks), in node order, with POSITION, COLOR_0 (float VEC3,
///    gltfDisplayColour of the node's radiosity) and _RADIOSITY (float VEC3, B itself), and the
///    polygon's triangles as indices, the visible ones first and then the hidden ones (covered
///    by a coplanar polygon in contact), whose number is the mesh's
///    extras.dmesh_hidden_triangles;
///  - four nodes named d0, ev, ve, eee holding the curves of that type as one LINES primitive
///    (no mesh where there is no such curve);
///  - every material KHR_materials_unlit (white base colour for the polygons, the wire image's
///    curve colours for the curves); asset.extras.dmesh_exposure_stops gives the exposure.
/// `radiosity` has one value per node of `mesh` (std::logic_error otherwise).
std::string gltfBinary(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
                       double exposureStops);

/// Writes gltfBinary to `path`, all or nothing (OutputError on failure).
void writeGltf(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
               double exposureStops, const std::string& path);

}  // namespace dmesh
