// libFuzzer target: dmesh::loadScene on arbitrary OBJ (and MTL) bytes. SceneError is the only
// acceptable failure; any other exception, a crash, a hang or a sanitizer report is a finding.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "core/scene.h"
#include "fuzz_common.h"
#include "io/scene_obj.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string obj = dmesh::fuzz::writeObjAndMtl(data, size, "scene.obj", "scene.mtl");
    dmesh::Diagnostics diag;
    try {
        dmesh::LoadOptions options;
        options.requireLight = size % 2 == 0;  // both paths, chosen by the input
        dmesh::Scene scene = dmesh::loadScene(obj, diag, options);
        // What the loader promises to the mesher (scene.h): valid indices, >= 3 vertices,
        // finite welded positions, material 0 is the default.
        if (scene.materials.empty()) std::abort();
        for (const auto& p : scene.positions)
            for (double c : p)
                if (!std::isfinite(c)) std::abort();
        for (const auto& f : scene.faces) {
            if (f.vertices.size() < 3) std::abort();
            if (f.material < 0 || size_t(f.material) >= scene.materials.size()) std::abort();
            for (int v : f.vertices)
                if (v < 0 || size_t(v) >= scene.positions.size()) std::abort();
        }
        for (const auto& m : scene.materials)
            for (int c = 0; c < 3; ++c)
                if (!(m.kd[c] >= 0 && m.kd[c] <= 1) || !(m.ke[c] >= 0) || !std::isfinite(m.ke[c]))
                    std::abort();
    } catch (const dmesh::SceneError&) {
    } catch (const std::exception& e) {
        std::fprintf(stderr, "FINDING: exception other than SceneError: %s\n", e.what());
        std::abort();
    }
    return 0;
}
