// Texture decoding through tinygltf's image loader (stb_image inside Debian's libtinygltf): the
// second file that includes tiny_gltf.h, for the decoder only, so that dmesh needs no image
// library of its own to read the base colour textures of glTF, COLLADA and FBX models.
#include "texture_image.h"

#include <tiny_gltf.h>

#include <array>
#include <climits>
#include <cstdint>
#include <cstring>

#include "core/srgb.h"

namespace dmesh {

bool meanLinearColour(const unsigned char* bytes, size_t size, Vec3d& mean, long& pixels,
                      std::string& error) {
    if (size == 0 || size > size_t(INT_MAX)) {
        error = size == 0 ? "empty image" : "image too large";
        return false;
    }
    tinygltf::Image image;
    std::string err, warn;
    if (!tinygltf::LoadImageData(&image, 0, &err, &warn, 0, 0, bytes, int(size), nullptr)) {
        error = "not an image stb_image can decode (PNG, JPEG, TGA, BMP, PSD, GIF, HDR, PNM)";
        return false;
    }
    const int channels = image.component;
    const long count = long(image.width) * long(image.height);
    const size_t bytesPer = image.bits == 16 ? 2 : 1;
    if (channels < 1 || count <= 0 || image.image.size() < size_t(count) * channels * bytesPer) {
        error = "decoded image has no pixels";
        return false;
    }
    std::array<double, 256> lut8;
    for (int v = 0; v < 256; ++v) lut8[v] = srgbDecode(v / 255.0);
    Vec3d sum{0, 0, 0};
    const unsigned char* p = image.image.data();
    for (long i = 0; i < count; ++i) {
        for (int c = 0; c < 3; ++c) {
            const int k = channels >= 3 ? c : 0;  // grey (and grey with alpha): one channel
            const size_t at = (size_t(i) * channels + k) * bytesPer;
            if (bytesPer == 2) {
                std::uint16_t v;  // stb_image's 16-bit samples are in the machine's order
                std::memcpy(&v, p + at, 2);
                sum[c] += srgbDecode(v / 65535.0);
            } else {
                sum[c] += lut8[p[at]];
            }
        }
    }
    for (int c = 0; c < 3; ++c) mean[c] = sum[c] / double(count);
    pixels = count;
    return true;
}

}  // namespace dmesh
