// The scene as read from OBJ/MTL, model files (Assimp), several files: plain double data.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"

namespace dmesh {

using Vec3d = std::array<double, 3>;

/// A material from an MTL or model file (or the default one).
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
    SourceLocation where;       ///< the `f` line (the file alone for model files)
};

/// A scene: positions (welded), materials, faces. Material 0 is always the default material.
struct Scene {
    std::string path;  ///< the file it came from (several: their names joined by " + ")
    std::vector<Vec3d> positions;
    std::vector<Material> materials;
    std::vector<Face> faces;

    /// Display name of a face: its group, else its object, else "face<N>".
    std::string faceName(size_t f) const;

    /// Whether some face has an emitting material (Ke > 0).
    bool hasLight() const {
        for (const Face& f : faces)
            if (materials[f.material].emits()) return true;
        return false;
    }
};

}  // namespace dmesh
