// The input of the commands that read a solution (view, export): the solution PLY, the mesh it
// solves (named by the PLY or given), checked to belong together, and the scene folder the
// mesh's JSON report names (where camera.json is looked for).
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_common.h"
#include "io/mesh_obj_reader.h"
#include "io/solution_ply.h"

namespace dmesh::cli {

struct SolvedInput {
    SolutionFile sol;
    std::string meshPath;  ///< as given, or the PLY's, relative to the PLY's folder
    DiscontinuityMesh mesh;
    std::string sceneDir;  ///< from the mesh's JSON report, or ""
};

/// Reads `input` and its mesh (`meshPath`, or the one the PLY names). Throws SolutionFileError
/// (naming `input`) when the PLY names no mesh and none is given, or when the two do not match.
inline SolvedInput readSolvedInput(const std::string& input, const std::string& meshPath,
                                   Diagnostics& diag, Progress& progress) {
    namespace fs = std::filesystem;
    SolvedInput in;
    in.sol = readSolutionPly(input);
    const SolutionFile& sol = in.sol;
    in.meshPath = meshPath;
    if (in.meshPath.empty()) {
        if (sol.mesh.empty())
            throw SolutionFileError({input, 0},
                                    "the solution does not name its mesh: give --mesh MESH.obj");
        const fs::path m(sol.mesh);
        in.meshPath = m.is_absolute() ? m.string() : (fs::path(input).parent_path() / m).string();
    }
    in.mesh = readMeshObj(in.meshPath, diag, [&](double f) { progress.stage("read", f); });
    const DiscontinuityMesh& mesh = in.mesh;
    if (mesh.nodes.size() != sol.radiosity.size() || mesh.triangles.size() != sol.triangles.size())
        throw SolutionFileError(
            {input, 0}, "the solution has " + std::to_string(sol.radiosity.size()) + " nodes and " +
                            std::to_string(sol.triangles.size()) + " triangles, but " +
                            in.meshPath + " has " + std::to_string(mesh.nodes.size()) + " and " +
                            std::to_string(mesh.triangles.size()));
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
        if (mesh.triangles[t].node != sol.triangles[t])
            throw SolutionFileError({input, 0},
                                    "the solution's triangle " + std::to_string(t) +
                                        " differs from the mesh's: not the mesh it solves");
    std::ifstream js(fs::path(in.meshPath).replace_extension(".json"));
    if (js) {
        const auto j = nlohmann::json::parse(js, nullptr, false);
        if (j.is_object() && j.contains("scene") && j["scene"].is_string()) {
            fs::path sc(j["scene"].get<std::string>());
            if (!sc.is_absolute()) sc = fs::path(in.meshPath).parent_path() / sc;
            in.sceneDir = sc.parent_path().string();
        }
    }
    return in;
}

}  // namespace dmesh::cli
