// Reading images back through OpenImageIO: for tests, which check dmesh's PNG and EXR files
// with a reader that is not dmesh's own. The dmesh program does not link it.
#pragma once

#include <string>

#include "viewer/image.h"

namespace dmesh {

/// Reads a PNG or EXR image (EXR: the linear values; PNG: decoded to linear). Throws
/// ImageFileError naming the path when it cannot be read.
Image readImage(const std::string& path);

}  // namespace dmesh
