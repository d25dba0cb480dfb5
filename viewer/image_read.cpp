// Reading images through OpenImageIO (tests only; see image_read.h).
#include "viewer/image_read.h"

#include <OpenImageIO/imageio.h>

#include <cctype>
#include <vector>

#include "core/error.h"

namespace dmesh {

namespace {

std::string oiioError(const std::string& own, const char* fallback) {
    std::string global = OIIO::geterror();
    std::string message = !own.empty() ? own : global;
    while (!message.empty() && std::isspace(static_cast<unsigned char>(message.back())))
        message.pop_back();
    return message.empty() ? fallback : message;
}

}  // namespace

Image readImage(const std::string& path) {
    auto fail = [&](const std::string& reason) {
        return ImageFileError(SourceLocation{path, 0}, "cannot read image: " + reason);
    };
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw fail(oiioError("", "no OpenImageIO reader"));
    const OIIO::ImageSpec& spec = in->spec();
    const int w = spec.width, h = spec.height, n = spec.nchannels;
    if (w <= 0 || h <= 0 || n <= 0) throw fail("empty image");
    std::vector<float> data(size_t(w) * h * n);
    if (!in->read_image(0, 0, 0, n, OIIO::TypeDesc::FLOAT, data.data()))
        throw fail(oiioError(in->geterror(), "read failed"));
    // Integer pixels (PNG) hold display codes: sRGB-decode them. Float pixels (EXR) are linear.
    const bool encoded = !spec.format.is_floating_point();
    in->close();

    Image image(w, h);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        const float* p = &data[i * n];
        Rgb rgb = n >= 3 ? Rgb{p[0], p[1], p[2]} : Rgb{p[0], p[0], p[0]};  // grey: 1 or 2 ch.
        if (encoded)
            for (float& v : rgb) v = srgbDecode(v);
        image.pixels[i] = rgb;
    }
    return image;
}

}  // namespace dmesh
