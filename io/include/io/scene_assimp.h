// Scenes in the formats Assimp reads (glTF 2.0, PLY, COLLADA, 3DS, FBX, STL, ...), into the same
// Scene as the OBJ/MTL reader.
#pragma once

#include <string>

#include "core/error.h"
#include "core/scene.h"
#include "io/scene_obj.h"

namespace dmesh {

/// Reads one model file through Assimp. Node transforms are composed in double precision from
/// Assimp's float matrices and applied to the vertices (a node that mirrors reverses its faces,
/// so that they keep their front); vertices with exactly equal world coordinates are welded;
/// points and lines are skipped, degenerate and repeated faces dropped, with one warning per
/// mesh. Materials: Kd is the base colour (glTF baseColorFactor, times the mean of its texture
/// over the texture's pixels when there is one; other formats: the diffuse colour, or the mean
/// of the diffuse texture), Ke the emissive colour times its strength (glTF
/// KHR_materials_emissive_strength, read from the file's JSON; Assimp's emissive intensity for
/// other formats). Throws SceneError naming the file (and Assimp's message) for a file Assimp
/// cannot read, a non-finite coordinate, a negative or non-finite colour, or no faces.
/// options.requireLight is applied to this file alone (loadScenes applies it to the merge).
Scene loadAssimpScene(const std::string& path, Diagnostics& diag, const LoadOptions& options = {});

}  // namespace dmesh
