// Images of the viewer: linear float RGB, written as EXR (linear) or PNG (sRGB), and the 2D
// drawing the overlays need (text in a built-in bitmap font, boxes, colour bars).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace dmesh {

using Rgb = std::array<float, 3>;

/// A linear RGB image, row-major from the top-left pixel.
struct Image {
    int width = 0, height = 0;
    std::vector<Rgb> pixels;  ///< width * height

    Image() = default;
    Image(int w, int h, Rgb fill = {0, 0, 0}) : width(w), height(h), pixels(size_t(w) * h, fill) {}
    Rgb& at(int x, int y) { return pixels[size_t(y) * width + x]; }
    const Rgb& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

/// Settings of the conversion of linear radiance to an 8-bit PNG.
struct ToneMap {
    double exposure = 0;  ///< stops: values are multiplied by 2^exposure, clamped, sRGB-encoded
};

/// The sRGB transfer function of a linear value in [0, 1] (IEC 61966-2-1).
float srgbEncode(float linear);
/// Its inverse: the linear value of an encoded value in [0, 1].
float srgbDecode(float encoded);

/// Writes the image; the format follows the extension: ".exr" (32-bit float RGB, ZIP
/// compressed, the linear values as they are; `tone` is ignored) or ".png" (8-bit RGB: each
/// value times 2^exposure,
/// clamped to [0, 1], sRGB-encoded, rounded to nearest). Any other extension, or a
/// failed write, throws OutputError naming the path. The file appears whole or not at all
/// (written under a temporary name in the same folder, then renamed).
void writeImage(const std::string& path, const Image& image, const ToneMap& tone = {});

/// The image times 2^exposure, clamped to [0, 1] (display-linear; write it with exposure 0).
Image exposeForDisplay(const Image& linear, double exposure);

/// Height in pixels of text drawn at `scale` (the font is 5x7 pixels plus spacing, times scale).
int textHeight(int scale = 1);
/// Width in pixels of `text` drawn at `scale`: each character advances 6 pixels (5 of glyph, 1
/// of spacing) and the last has no spacing after it, so (6 * chars - 1) * scale; 0 when empty.
int textWidth(const std::string& text, int scale = 1);

/// Draws `text` (printable ASCII; others drawn as '?') with its top-left corner at (x, y), in
/// the built-in 5x7 bitmap font magnified `scale` times; pixels outside the image are skipped.
/// The colour is written as is: draw overlays on an image already scaled for display (see
/// exposeForDisplay), so that their colours do not depend on the exposure.
void drawText(Image& image, int x, int y, const std::string& text, Rgb colour, int scale = 1);

/// Fills the rectangle [x, x+w) x [y, y+h), clipped to the image.
void fillRect(Image& image, int x, int y, int w, int h, Rgb colour);

/// A colour map from [0, 1] to RGB in [0, 1] (perceptually ordered: black-blue-magenta-orange-
/// yellow-white, like "inferno"); values outside [0, 1] are clamped. The result is linear RGB
/// whose sRGB encoding is inferno's; its luminance increases strictly from black at 0.
Rgb falseColour(double t);

}  // namespace dmesh
