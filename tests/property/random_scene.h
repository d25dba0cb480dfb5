// Seeded random scenes for property tests: boxes, triangles and quads on a coarse grid, so that
// exact coincidences (contact, shared edges and vertices, coplanar overlap) are frequent.
#pragma once

#include <cstdint>
#include <string>

#include "core/scene.h"

namespace dmesh::property {

/// Options of the random scene generator.
struct RandomSceneOptions {
    int minObjects = 1;   ///< objects besides the floor (boxes, triangles, quads), at least
    int maxObjects = 50;  ///< ... and at most; small counts are drawn more often than large ones
};

/// A random scene from `seed` (std::mt19937_64, no implementation-defined distributions, so a
/// seed gives the same scene with any standard library). y is up. Every coordinate is a multiple
/// of 1/8 in [-4, 4], so every input value is exact in double. The scene holds a floor quad
/// (y = 0, facing up), then the objects, then 1 or 2 lights (Ke > 0, Kd in [0, 0.9)), some set
/// into a ceiling quad or touching a box; material 0 is the loader's default material.
/// The scene is normalised exactly as the OBJ loader would leave it (welded positions, faces
/// with fewer than 3 distinct vertices and repeated faces dropped), so that writing it with
/// writeSceneObj and loading it back gives the same scene. Zero-area faces with 3 or more
/// distinct (collinear) vertices and non-planar quads are kept: the mesher warns about them.
/// Scene::path is "random-seed-SEED.obj".
Scene randomScene(uint64_t seed, const RandomSceneOptions& options = {});

/// Writes `scene` as OBJ_PATH (positions in index order, one `o`/`g`/`usemtl` per face, 17
/// significant digits) and its materials as the MTL beside it (same name, .mtl); every material,
/// the default one included, is written under its name. Throws OutputError.
void writeSceneObj(const Scene& scene, const std::string& objPath, const std::string& comment = "");

/// True if the scene has an emitting face of non-zero area (Newell's normal, computed in
/// double: exact for grid coordinates). Without one the mesher must reject the scene.
bool hasUsableLight(const Scene& scene);

/// "" if `a` and `b` are the same scene up to material indices (same positions in the same
/// order, the same faces with the same vertices, materials of equal Kd and Ke, the same object
/// and group names); else a description of the first difference.
std::string sceneDifference(const Scene& a, const Scene& b);

}  // namespace dmesh::property
