// dmesh export: a solution as a baked glTF (.glb) that any glTF viewer shows as it is.
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli_common.h"
#include "io/gltf_writer.h"
#include "io/mesh_obj_reader.h"
#include "io/solution_ply.h"
#include "options.h"
#include "viewer/camera.h"
#include "viewer/renderer.h"

namespace dmesh::cli {

namespace fs = std::filesystem;

namespace {

/// `dmesh export`.
struct ExportArgs {
    std::string input;
    OutputArgs out;
    std::string meshPath;
    CameraArgs camArgs;
    ViewArgs viewArgs;
    Limits limits;
};

/// The scene folder (for camera.json) from the mesh's JSON report, or "".
std::string sceneDirOf(const std::string& meshPath) {
    const fs::path js = fs::path(meshPath).replace_extension(".json");
    std::ifstream in(js);
    if (!in) return "";
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_object() || !j.contains("scene") || !j["scene"].is_string()) return "";
    fs::path sc(j["scene"].get<std::string>());
    if (!sc.is_absolute()) sc = fs::path(meshPath).parent_path() / sc;
    return sc.parent_path().string();
}

void runExport(ExportArgs& a) {
    const std::string& input = a.input;
    const std::string& output = a.out.path;
    if (fs::path(output).extension() != ".glb")
        throw UsageError("the output must be a .glb file: " + output);
    checkOutputFiles({output});
    Progress progress(a.out.quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag;
    diag.sink = [&](const std::string& w) {
        if (!a.out.quiet) std::fprintf(stderr, "%s\n", w.c_str());
    };
    const SolutionFile sol = readSolutionPly(input);
    std::string meshPath = a.meshPath;
    if (meshPath.empty()) {
        if (sol.mesh.empty())
            throw SolutionFileError({input, 0},
                                    "the solution does not name its mesh: give --mesh MESH.obj");
        const fs::path m(sol.mesh);
        meshPath = m.is_absolute() ? m.string() : (fs::path(input).parent_path() / m).string();
    }
    const DiscontinuityMesh mesh =
        readMeshObj(meshPath, diag, [&](double f) { progress.stage("read", f); });
    if (mesh.nodes.size() != sol.radiosity.size() || mesh.triangles.size() != sol.triangles.size())
        throw SolutionFileError(
            {input, 0}, "the solution has " + std::to_string(sol.radiosity.size()) + " nodes and " +
                            std::to_string(sol.triangles.size()) + " triangles, but " + meshPath +
                            " has " + std::to_string(mesh.nodes.size()) + " and " +
                            std::to_string(mesh.triangles.size()));
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
        if (mesh.triangles[t].node != sol.triangles[t])
            throw SolutionFileError({input, 0},
                                    "the solution's triangle " + std::to_string(t) +
                                        " differs from the mesh's: not the mesh it solves");
    // The exposure of the PNGs: given, or that of the shaded image `dmesh view` would render.
    double exposure = 0;
    std::string from = "--exposure";
    if (a.viewArgs.exposure) {
        exposure = *a.viewArgs.exposure;
    } else {
        std::string where;
        const Camera cam = a.camArgs.resolve(sceneDirOf(meshPath), &mesh, where);
        const SceneView view(mesh, sol.radiosity, sol.irradiance);
        RenderOptions ro = a.viewArgs.render;
        ro.mode = RenderMode::Shaded;
        ro.threads = a.limits.threads;
        ro.progress = [&](double f) { progress.stage("render shaded", f); };
        RenderStats st;
        (void)view.render(cam, ro, &st);
        exposure = st.exposure;
        from = "the shaded image, camera from " + where;
    }
    writeGltf(mesh, sol.radiosity, exposure, output);
    progress.disarm();
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "export %s: %zu polygons, %zu vertices, %zu curves, exposure %.3f stops (%s); "
                  "%.2f s",
                  output.c_str(), mesh.polygons.size(), mesh.nodes.size(), mesh.curves.size(),
                  exposure, from.c_str(), progress.elapsed());
    progress.line(buf);
}

}  // namespace

Command addExportCommand(CLI::App& dmesh) {
    auto a = std::make_shared<ExportArgs>();
    CLI::App* app = dmesh.add_subcommand(
        "export",
        "a solution as a baked glTF (.glb)\n"
        "Writes a solution written by `dmesh solve` as binary glTF 2.0: one node per polygon, "
        "the display colour per vertex (COLOR_0, unlit, the PNGs' exposure), the radiosity "
        "itself (_RADIOSITY), and the curves as lines in nodes d0, ev, ve and eee.");
    addInput(app, a->input, "SOLVED", "a solution PLY written by `dmesh solve`");
    addOutput(app, a->out, "OUT.glb", "the glTF file to write (.glb)");
    app->add_option("--mesh", a->meshPath,
                    "the mesh OBJ the solution belongs to (default: the one the PLY names)")
        ->type_name("MESH.obj")
        ->group(kGroupRendering);
    app->add_option_function<double>(
           "--exposure", [v = &a->viewArgs](const double& x) { v->exposure = x; },
           "exposure in stops (default: that of the shaded PNG, the 99th percentile of the lit "
           "receivers maps to 0.9)")
        ->type_name("STOPS")
        ->check(CLI::Validator([](std::string& s) { return numberProblem(s, anyNumber()); }, ""))
        ->group(kGroupRendering);
    addRenderOptions(app, a->viewArgs, false);
    addCameraOptions(app, a->camArgs);
    a->limits.threads = a->viewArgs.render.threads;
    addLimits(app, a->limits, "render threads (the file does not depend on it)");
    return {app, [a] { runExport(*a); }};
}

}  // namespace dmesh::cli
