// Decoding texture images (PNG, JPEG, TGA, BMP, ...) for the scene readers: only the mean
// colour of a texture is used (a diffuse radiosity solution has one reflectance per material).
#pragma once

#include <cstddef>
#include <string>

#include "core/scene.h"

namespace dmesh {

/// The mean over the pixels of the encoded image `bytes` (a PNG, JPEG, TGA, BMP, PSD, GIF, HDR
/// or PNM file in memory), each channel decoded from sRGB to linear first; alpha is ignored.
/// Sets `pixels` to their number. Returns false with `error` set when the image cannot be
/// decoded.
bool meanLinearColour(const unsigned char* bytes, size_t size, Vec3d& mean, long& pixels,
                      std::string& error);

}  // namespace dmesh
