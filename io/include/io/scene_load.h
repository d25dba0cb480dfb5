// Scenes from one or several files, each read by the reader of its format: dmesh's OBJ/MTL
// reader for .obj, Assimp for the other formats. Every command that takes a scene loads it here.
#pragma once

#include <string>
#include <vector>

#include "core/error.h"
#include "core/scene.h"
#include "io/scene_obj.h"

namespace dmesh {

/// True when `path` is read by dmesh's own OBJ reader (extension .obj, any case).
bool isObjScenePath(const std::string& path);

/// Reads one scene file with the reader its extension chooses (case-insensitive: .obj the OBJ
/// reader, anything else Assimp). options.requireLight applies to the file.
Scene loadSceneFile(const std::string& path, Diagnostics& diag, const LoadOptions& options = {});

/// Reads every file of `paths` (at least one) and merges them into one scene, in order:
/// positions (exactly equal coordinates welded across files too), faces, materials (material 0
/// stays the default material; a name used by an earlier file gets the suffix "@STEM" of its
/// file's name, and a number after it if still taken). Errors and warnings name the file they
/// come from; options.requireLight applies to the merged scene (a model without a light is
/// lit by a second file). Scene::path is the first file, or the files joined by " + ". A file
/// given twice (under any name) is a SceneError.
Scene loadScenes(const std::vector<std::string>& paths, Diagnostics& diag,
                 const LoadOptions& options = {});

}  // namespace dmesh
