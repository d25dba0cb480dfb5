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
#include "page.h"
#include "solved_input.h"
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

void runExport(ExportArgs& a) {
    const std::string& input = a.input;
    const std::string& output = a.out.path;
    if (fs::path(output).extension() != ".glb")
        throw UsageError("the output must be a .glb file: " + output);
    const std::string pagePath = fs::path(output).replace_extension(".html").string();
    checkOutputFiles({output, pagePath});
    Progress progress(a.out.quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag = printingDiagnostics(a.out.quiet);
    const SolvedInput solved = readSolvedInput(input, a.meshPath, diag, progress);
    const SolutionFile& sol = solved.sol;
    const DiscontinuityMesh& mesh = solved.mesh;
    // The exposure of the PNGs: given, or that of the shaded image `dmesh view` would render.
    // The camera, for the page and the exposure.
    std::string where;
    const Camera cam = a.camArgs.resolve(solved.sceneDir, &mesh, where);
    double exposure = 0;
    std::string from = "--exposure";
    if (a.viewArgs.exposure) {
        exposure = *a.viewArgs.exposure;
    } else {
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
    // The .glb and, beside it, the viewer page (OUT.html) that shows it.
    PageData page;
    page.title = fs::path(output).stem().string();
    page.camera = cameraJson(cam);
    page.solutions.push_back(
        {"discontinuity", "discontinuity mesh", gltfBinary(mesh, sol.radiosity, exposure)});
    {
        AtomicFiles glb;
        glb.open(output) << page.solutions.back().glb;
        glb.commit();
    }
    const bool pageWritten = writePage(pagePath, page, diag);
    progress.disarm();
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "export %s%s%s: %zu polygons, %zu vertices, %zu curves, exposure %.3f stops "
                  "(%s); %.2f s",
                  output.c_str(), pageWritten ? " and " : "", pageWritten ? pagePath.c_str() : "",
                  mesh.polygons.size(), mesh.nodes.size(), mesh.curves.size(), exposure,
                  from.c_str(), progress.elapsed());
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
        "itself (_RADIOSITY), and the curves as lines in nodes d0, ev, ve and eee; beside it "
        "OUT.html, the same in an interactive page that opens from the file system.");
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
