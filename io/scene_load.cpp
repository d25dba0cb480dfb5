// Choosing the reader of each scene file, and merging several files into one scene.
#include "io/scene_load.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>

#include "io/scene_assimp.h"

namespace dmesh {

bool isObjScenePath(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext == ".obj";
}

Scene loadSceneFile(const std::string& path, Diagnostics& diag, const LoadOptions& options) {
    return isObjScenePath(path) ? loadScene(path, diag, options)
                                : loadAssimpScene(path, diag, options);
}

Scene loadScenes(const std::vector<std::string>& paths, Diagnostics& diag,
                 const LoadOptions& options) {
    if (paths.empty()) throw SceneError({"", 0}, "no scene file given");
    const size_t n = paths.size();
    auto fileOptions = [&](size_t i) {
        LoadOptions o;
        o.requireLight = false;  // checked on the merged scene
        if (options.progress)
            o.progress = [&, i](double f) { options.progress((double(i) + f) / double(n)); };
        return o;
    };
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < i; ++j) {
            std::error_code ec;
            if (paths[i] == paths[j] || std::filesystem::equivalent(paths[i], paths[j], ec))
                throw SceneError({paths[i], 0}, "is the same file as " + paths[j] +
                                                    " (each scene file is given once)");
        }
    Scene merged;
    if (n == 1) {
        merged = loadSceneFile(paths[0], diag, fileOptions(0));
    } else {
        merged.path = paths[0];
        for (size_t i = 1; i < n; ++i) merged.path += " + " + paths[i];
        merged.materials.push_back(Material{"default", {0.5, 0.5, 0.5}, {0, 0, 0}});
        std::set<std::string> names{"default"};
        std::map<Vec3d, int> weld;
        for (size_t i = 0; i < n; ++i) {
            const Scene part = loadSceneFile(paths[i], diag, fileOptions(i));
            std::vector<int> position(part.positions.size());
            for (size_t v = 0; v < part.positions.size(); ++v) {
                auto [it, isNew] =
                    weld.try_emplace(part.positions[v], int(merged.positions.size()));
                if (isNew) merged.positions.push_back(part.positions[v]);
                position[v] = it->second;
            }
            std::vector<int> material(part.materials.size(), 0);  // 0: the default material
            const std::string stem = std::filesystem::path(paths[i]).stem().string();
            for (size_t m = 1; m < part.materials.size(); ++m) {
                Material mat = part.materials[m];
                if (names.count(mat.name)) {
                    std::string name = mat.name + "@" + stem;
                    for (int k = 2; names.count(name); ++k)
                        name = mat.name + "@" + stem + "-" + std::to_string(k);
                    mat.name = name;
                }
                names.insert(mat.name);
                material[m] = int(merged.materials.size());
                merged.materials.push_back(std::move(mat));
            }
            for (const Face& f : part.faces) {
                Face face = f;
                for (int& v : face.vertices) v = position[v];
                face.material = material[f.material];
                merged.faces.push_back(std::move(face));
            }
        }
    }
    if (options.requireLight && !merged.hasLight())
        throw SceneError({merged.path, 0},
                         n == 1 ? "no light: no face has a material with Ke > 0"
                                : "no light: no face of these files has a material with Ke > 0 "
                                  "(one of them must hold an emitting face)");
    return merged;
}

}  // namespace dmesh
