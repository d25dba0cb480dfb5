// The sRGB transfer function (IEC 61966-2-1), used by the PNG images and the PLY vertex colours.
#pragma once

#include <cmath>

namespace dmesh {

/// Linear [0, 1] to sRGB-encoded [0, 1].
inline double srgbEncode(double linear) {
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
}

/// sRGB-encoded [0, 1] to linear [0, 1].
inline double srgbDecode(double encoded) {
    return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

}  // namespace dmesh
