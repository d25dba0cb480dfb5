// A pinhole camera: from the command line, from a JSON file beside a scene, or framing a box.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "core/scene.h"

namespace dmesh {

/// A pinhole camera. Image rows go down, columns right; the vertical field of view is `fov`.
struct Camera {
    Vec3d eye{0, 0, 1};
    Vec3d target{0, 0, 0};
    Vec3d up{0, 1, 0};
    double fovDegrees = 40;  ///< vertical field of view, in (0, 180)
    int width = 512, height = 512;
};

/// What is wrong with a camera ("the field of view must be in (0, 180) degrees", ...), or
/// nothing when it is usable.
std::optional<std::string> cameraProblem(const Camera& camera);

/// Reads a camera JSON file: {"eye": [x,y,z], "target": [x,y,z], "up": [x,y,z], "fov": deg,
/// "size": [w, h]}; "up", "fov" and "size" are optional (defaults above). Throws CameraError
/// naming the file for a missing file, malformed JSON, a missing or malformed member, or an
/// unusable camera.
Camera readCameraJson(const std::string& path);

/// A camera that frames the box [lo, hi]: looking at its centre from a raised diagonal
/// direction, far enough that its bounding sphere fits the field of view.
Camera frameBox(const Vec3d& lo, const Vec3d& hi, int width = 512, int height = 512);

/// The camera's frame, ready for generating rays and projecting points.
struct CameraFrame {
    explicit CameraFrame(const Camera& camera);
    /// Direction (not normalised) through image point (x, y) in pixels, (0, 0) the top-left
    /// corner of the top-left pixel.
    Vec3d direction(double x, double y) const;
    /// Image position (pixels) of a point in front of the camera; empty when it is behind.
    std::optional<std::array<double, 2>> project(const Vec3d& p) const;

    Vec3d eye, forward, right, up;
    double tanHalf = 0, aspect = 1;
    int width = 0, height = 0;
};

}  // namespace dmesh
