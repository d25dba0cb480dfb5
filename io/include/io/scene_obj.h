// The OBJ/MTL scene reader (Wavefront OBJ with its MTL materials: Kd, Ke).
#pragma once

#include <functional>
#include <string>

#include "core/error.h"
#include "core/scene.h"

namespace dmesh {

/// Options of the OBJ/MTL loader.
struct LoadOptions {
    bool requireLight = true;  ///< a scene without any emitting face is an error
    /// Called now and then with the fraction of the OBJ's lines read (for --time-limit and a
    /// progress bar on files of millions of lines); may throw to stop the load.
    std::function<void(double)> progress;
};

/// Reads an OBJ file and the MTL files it names. Throws SceneError ("file:line: ...") on a
/// missing or unreadable file, binary or UTF-16 data, a malformed line, an index out of range
/// or zero, a face with fewer than three vertices, a non-finite coordinate, a negative or
/// non-finite Kd or Ke, or (with requireLight) no light. Kd above 1 is clamped to 1 with a
/// warning. Vertices with exactly equal coordinates are welded into one index. Faces that
/// repeat another face's vertex cycle are dropped with a warning, unless they have another
/// material (two surfaces in contact: both kept). Unknown materials get the default material
/// with a warning; MTL statements other than newmtl, Kd and Ke are ignored.
Scene loadScene(const std::string& path, Diagnostics& diag, const LoadOptions& options = {});

}  // namespace dmesh
