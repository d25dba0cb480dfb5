// Files of a solved mesh: binary PLY (lossless per-node values), an OBJ with per-vertex display
// colours, and a JSON report.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/mesh.h"
#include "solver/radiosity.h"

namespace dmesh {

/// Writes, all or nothing (temporary files renamed into place; OutputError on failure):
///  - `plyPath`: binary little-endian PLY. One vertex per node: float x y z (the node's
///    position), float radiosity_r/g/b (B, W m^-2), float irradiance_r/g/b (direct irradiance);
///    one face per triangle: uchar-count int vertex_indices (3 nodes, counter-clockwise from the
///    front), int polygon, uchar hidden. Header comments: "comment dmesh solution 1" and
///    "comment mesh <meshName>".
///  - `<stem>.obj`: `v x y z r g b` per node with the display colour (radiance B/pi times an
///    exposure k, clamped to [0,1], sRGB-encoded; k maps the 99th percentile, nearest rank, of
///    the largest channel over the nodes of visible receiver triangles to 1, or is 1 when that
///    is 0; a "# exposure k" line gives it), `f` per triangle, one `g NAME` per polygon
///    (white space in names becomes '_'), hidden triangles included.
///  - `<stem>.json`: the report (format "dmesh-solution-1"): counts, rays, rays per second,
///    iterations and residuals, the energy balance, the options and the seconds of each step,
///    plus the members of `extra` (when it is a JSON object; anything else is ignored).
/// `<stem>` is plyPath without its extension. A solution whose sizes do not match the mesh is
/// a caller's bug: std::logic_error.
void writeSolution(const DiscontinuityMesh& mesh, const Solution& solution,
                   const SolveOptions& options, const std::string& plyPath,
                   const std::string& meshName, const nlohmann::ordered_json& extra);
/// The same with nothing added to the report.
void writeSolution(const DiscontinuityMesh& mesh, const Solution& solution,
                   const SolveOptions& options, const std::string& plyPath,
                   const std::string& meshName);

/// A solution read back from a PLY written by writeSolution.
struct SolutionFile {
    std::string mesh;               ///< the "comment mesh" header line: the mesh it solves
    std::vector<Vec3d> position;    ///< per node
    std::vector<Vec3d> radiosity;   ///< per node
    std::vector<Vec3d> irradiance;  ///< per node
    std::vector<std::array<int, 3>> triangles;
    std::vector<int> polygon;     ///< per triangle
    std::vector<uint8_t> hidden;  ///< per triangle
};

/// Reads a PLY written by writeSolution (exactly that layout). Throws SolutionFileError
/// ("file:line" of the header line, or the file alone for the binary body) when the file is
/// missing, not such a PLY, truncated or longer, or has a face that is not a triangle of existing
/// vertices.
SolutionFile readSolutionPly(const std::string& path);

}  // namespace dmesh
