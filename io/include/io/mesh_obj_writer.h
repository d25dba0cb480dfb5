// The mesh OBJ writer: the discontinuity mesh as OBJ + MTL, with its JSON report.
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/mesh.h"

namespace dmesh {

/// Writes OUT.obj (groups per polygon, `l` curves in groups d0/ev/ve/eee), OUT.mtl beside it,
/// and OUT.json (counts and timings; the members of `extra`, a JSON object, are merged in,
/// objects key by key; anything else is ignored). Each file is written to a temporary name and
/// renamed, so nothing partial is left on failure. Throws OutputError.
void writeMeshObj(const DiscontinuityMesh& mesh, const std::string& objPath,
                  const MeshInvariants* invariants, const nlohmann::ordered_json& extra,
                  const ProgressFn& progress = {});
/// The same with nothing merged into OUT.json.
void writeMeshObj(const DiscontinuityMesh& mesh, const std::string& objPath,
                  const MeshInvariants* invariants, const ProgressFn& progress = {});

}  // namespace dmesh
