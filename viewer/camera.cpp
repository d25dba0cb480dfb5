#include "viewer/camera.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/geometry.h"

namespace dmesh {

using namespace geo;

std::optional<std::string> cameraProblem(const Camera& c) {
    for (const Vec3d* v : {&c.eye, &c.target, &c.up})
        for (double x : *v)
            if (!std::isfinite(x)) return "camera coordinates must be finite numbers";
    if (!(c.fovDegrees > 0 && c.fovDegrees < 180))
        return "the field of view must be in (0, 180) degrees, got " + std::to_string(c.fovDegrees);
    if (c.width < 1 || c.height < 1 || c.width > 16384 || c.height > 16384)
        return "the image size must be between 1x1 and 16384x16384, got " +
               std::to_string(c.width) + "x" + std::to_string(c.height);
    const Vec3d f = sub(c.target, c.eye);
    if (norm(f) == 0) return "the eye and the target are the same point";
    if (norm(c.up) == 0) return "the up vector is zero";
    if (norm(cross(normalize(f), normalize(c.up))) < 1e-9)
        return "the up vector is parallel to the viewing direction";
    return std::nullopt;
}

Camera readCameraJson(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw CameraError({path, 0}, "cannot open camera file");
    std::stringstream buf;
    buf << in.rdbuf();
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(buf.str());
    } catch (const nlohmann::json::parse_error& e) {
        throw CameraError({path, 0}, std::string("malformed camera JSON: ") + e.what());
    }
    if (!j.is_object()) throw CameraError({path, 0}, "a camera file holds a JSON object");
    Camera c;
    auto vec = [&](const char* key, Vec3d& out, bool required) {
        if (!j.contains(key)) {
            if (required)
                throw CameraError({path, 0}, std::string("camera has no \"") + key + "\"");
            return;
        }
        const auto& a = j[key];
        if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() ||
            !a[2].is_number())
            throw CameraError({path, 0}, std::string("camera \"") + key + "\" must be [x, y, z]");
        for (int k = 0; k < 3; ++k) out[k] = a[k].get<double>();
    };
    vec("eye", c.eye, true);
    vec("target", c.target, true);
    vec("up", c.up, false);
    if (j.contains("fov")) {
        if (!j["fov"].is_number()) throw CameraError({path, 0}, "camera \"fov\" must be a number");
        c.fovDegrees = j["fov"].get<double>();
    }
    if (j.contains("size")) {
        const auto& s = j["size"];
        if (!s.is_array() || s.size() != 2 || !s[0].is_number_integer() ||
            !s[1].is_number_integer())
            throw CameraError({path, 0}, "camera \"size\" must be [width, height] in pixels");
        c.width = s[0].get<int>();
        c.height = s[1].get<int>();
    }
    if (auto problem = cameraProblem(c)) throw CameraError({path, 0}, *problem);
    return c;
}

Camera frameBox(const Vec3d& lo, const Vec3d& hi, int width, int height) {
    Camera c;
    c.width = width;
    c.height = height;
    const Vec3d centre = mul(add(lo, hi), 0.5);
    const double radius = std::max(0.5 * norm(sub(hi, lo)), 1e-9);
    const Vec3d dir = normalize(Vec3d{0.6, 0.55, 1.0});
    const double half = 0.5 * c.fovDegrees * M_PI / 180;
    const double aspect = double(width) / height;
    const double fit = std::min(std::tan(half), std::tan(half) * aspect);
    c.target = centre;
    c.eye = madd(centre, dir, radius / std::sin(std::atan(fit)) * 1.05);
    c.up = {0, 1, 0};
    return c;
}

CameraFrame::CameraFrame(const Camera& c) : eye(c.eye), width(c.width), height(c.height) {
    forward = normalize(sub(c.target, c.eye));
    right = normalize(cross(forward, c.up));
    up = cross(right, forward);
    tanHalf = std::tan(0.5 * c.fovDegrees * M_PI / 180);
    aspect = double(c.width) / c.height;
}

Vec3d CameraFrame::direction(double x, double y) const {
    const double u = (2 * x / width - 1) * tanHalf * aspect;
    const double v = (1 - 2 * y / height) * tanHalf;
    return add(forward, add(mul(right, u), mul(up, v)));
}

std::optional<std::array<double, 2>> CameraFrame::project(const Vec3d& p) const {
    const Vec3d d = sub(p, eye);
    const double z = dot(d, forward);
    if (!(z > 0)) return std::nullopt;
    const double u = dot(d, right) / (z * tanHalf * aspect);
    const double v = dot(d, up) / (z * tanHalf);
    return std::array<double, 2>{(u + 1) * 0.5 * width, (1 - v) * 0.5 * height};
}

}  // namespace dmesh
