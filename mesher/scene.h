// The scene as read from OBJ/MTL: plain double data, no exact types.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "error.h"

namespace dmesh {

using Vec3d = std::array<double, 3>;

/// A material from an MTL file (or the default one).
struct Material {
    std::string name;
    Vec3d kd{0.5, 0.5, 0.5};  ///< diffuse reflectance rho per RGB channel, in [0, 1]
    Vec3d ke{0.0, 0.0, 0.0};  ///< emitted radiance L_e (W sr^-1 m^-2) per RGB channel
    /// A material with any Ke > 0 makes its faces lights (see README, "Input").
    bool emits() const { return ke[0] > 0 || ke[1] > 0 || ke[2] > 0; }
};

/// One input face, vertex indices into Scene::positions (welded: equal coordinates, one index).
struct Face {
    std::vector<int> vertices;  ///< counter-clockwise seen from the front
    int material = 0;           ///< index into Scene::materials
    std::string object;         ///< name of the enclosing `o` (may be empty)
    std::string group;          ///< name of the enclosing `g` (may be empty)
    SourceLocation where;       ///< the `f` line
};

/// A scene: positions (welded), materials, faces. Material 0 is always the default material.
struct Scene {
    std::string path;  ///< the OBJ file it came from
    std::vector<Vec3d> positions;
    std::vector<Material> materials;
    std::vector<Face> faces;

    /// Display name of a face: its group, else its object, else "face<N>".
    std::string faceName(size_t f) const;
};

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
