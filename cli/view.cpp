// dmesh view and dmesh run: rendering a solution, and the whole pipeline in one process.
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "core/atomic_file.h"
#include "core/geometry.h"
#include "io/gltf_writer.h"
#include "io/mesh_obj_reader.h"
#include "io/mesh_obj_writer.h"
#include "io/report.h"
#include "io/scene_load.h"
#include "io/solution_ply.h"
#include "mesher/mesher.h"
#include "options.h"
#include "page.h"
#include "pipeline/pipeline.h"
#include "solved_input.h"
#include "solver/backprojection.h"
#include "solver/radiosity.h"
#include "viewer/camera.h"
#include "viewer/renderer.h"

namespace dmesh::cli {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

bool displayMode(RenderMode m) { return m == RenderMode::Wire || m == RenderMode::Error; }

void checkImagePath(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& ch : ext) ch = char(std::tolower((unsigned char)ch));
    if (ext != ".png" && ext != ".exr")
        throw UsageError("the image must be a .png or .exr file, got '" + path + "'");
}

/// Renders one mode and writes it; returns the stats.
RenderStats renderTo(const SceneView& view, const Camera& cam, RenderOptions opt,
                     const std::optional<double>& exposure, const std::string& path,
                     Progress& progress, double* secondsWrite = nullptr) {
    const std::string label = std::string("render ") + renderModeName(opt.mode);
    opt.progress = [&](double f) { progress.stage(label.c_str(), f); };
    if (opt.mode == RenderMode::Wire && exposure) {
        opt.autoExposure = false;
        opt.exposure = *exposure;
    }
    RenderStats st;
    const Image img = view.render(cam, opt, &st);
    const auto t0 = Clock::now();
    ToneMap tone;
    tone.exposure = displayMode(opt.mode) ? 0 : (exposure ? *exposure : st.exposure);
    writeImage(path, img, tone);
    if (secondsWrite) *secondsWrite = since(t0);
    if (!displayMode(opt.mode)) st.exposure = tone.exposure;
    return st;
}

void warnBackFaces(const RenderStats& st, const std::string& where, Diagnostics& diag) {
    if (st.backFaceFraction > 0.5)
        diag.warn({where, 0}, "the camera sees mostly back faces (" +
                                  std::to_string(int(100 * st.backFaceFraction)) +
                                  "% of the hits): is it inside an object or behind a wall?");
}

std::string statsLine(const char* what, const std::string& path, const RenderStats& st) {
    char buf[400];
    std::snprintf(buf, sizeof buf, "view   %-9s %s: %.2f s, %lld rays (%.3g rays/s)%s", what,
                  path.c_str(), st.seconds, (long long)st.primaryRays,
                  st.seconds > 0 ? st.primaryRays / st.seconds : 0.0,
                  st.backprojections
                      ? (", " + std::to_string(st.backprojections) + " backprojections").c_str()
                      : "");
    return buf;
}

nlohmann::ordered_json renderJson(const RenderStats& st) {
    return {{"seconds", st.seconds},
            {"primary_rays", st.primaryRays},
            {"rays_per_second", st.seconds > 0 ? st.primaryRays / st.seconds : 0.0},
            {"backprojections", st.backprojections},
            {"dense_pixels", st.densePixels},
            {"exposure_stops", st.exposure}};
}

}  // namespace

Camera CameraArgs::resolve(const std::string& sceneDir, const DiscontinuityMesh* mesh,
                           std::string& where) const {
    Camera c;
    bool fromOptions = false;
    if (!file.empty()) {
        c = readCameraJson(file);
        where = file;
    } else if (eye || target) {
        if (!eye || !target) throw UsageError("--eye and --target go together");
        fromOptions = true;
        where = "command line";
    } else if (!sceneDir.empty() && fs::exists(fs::path(sceneDir) / "camera.json")) {
        where = (fs::path(sceneDir) / "camera.json").string();
        c = readCameraJson(where);
    } else if (mesh) {
        Box3 box;
        for (const auto& v : mesh->vertices) box.add(v);
        c = frameBox(box.lo, box.hi);
        where = "framing the scene";
    }
    if (eye) c.eye = *eye, fromOptions = true;
    if (target) c.target = *target, fromOptions = true;
    if (up) c.up = *up, fromOptions = true;
    if (fov) c.fovDegrees = *fov, fromOptions = true;
    if (size) c.width = size->first, c.height = size->second;
    if (auto problem = cameraProblem(c)) {
        if (fromOptions) throw UsageError("bad camera: " + *problem);
        throw CameraError({where, 0}, "bad camera: " + *problem);
    }
    return c;
}

namespace {

/// `dmesh view`.
struct ViewCommandArgs {
    std::string input, meshPath;
    OutputArgs out;
    CameraArgs camArgs;
    ViewArgs viewArgs;
    Limits limits;
};

void runView(ViewCommandArgs& a) {
    const std::string& input = a.input;
    const std::string& output = a.out.path;
    const CameraArgs& camArgs = a.camArgs;
    ViewArgs& viewArgs = a.viewArgs;
    const bool quiet = a.out.quiet;
    viewArgs.render.threads = a.limits.threads;
    checkImagePath(output);
    checkOutputFiles({output});
    Progress progress(quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag = printingDiagnostics(quiet);
    auto t0 = Clock::now();
    const SolvedInput solved = readSolvedInput(input, a.meshPath, diag, progress);
    const SolutionFile& sol = solved.sol;
    const DiscontinuityMesh& mesh = solved.mesh;
    const std::string& meshPath = solved.meshPath;
    const std::string& sceneDir = solved.sceneDir;
    std::string where;
    const Camera cam = camArgs.resolve(sceneDir, &mesh, where);
    char buf[300];
    std::snprintf(buf, sizeof buf, "read   %s and %s (%.2f s); camera from %s", input.c_str(),
                  meshPath.c_str(), since(t0), where.c_str());
    progress.line(buf);
    t0 = Clock::now();
    const SceneView view(mesh, sol.radiosity, sol.irradiance);
    const double tSetup = since(t0);
    double tWrite = 0;
    const RenderStats st =
        renderTo(view, cam, viewArgs.render, viewArgs.exposure, output, progress, &tWrite);
    progress.disarm();  // the output is complete: no time limit from here on
    warnBackFaces(st, where, diag);
    progress.line(statsLine(renderModeName(viewArgs.render.mode), output, st));
    std::snprintf(buf, sizeof buf,
                  "       seconds: setup %.2f, render %.2f, write %.2f\ndone   %.2f s in all",
                  tSetup, st.seconds, tWrite, progress.elapsed());
    progress.line(buf);
}

/// `dmesh run`.
struct RunArgs {
    std::vector<std::string> inputs;
    OutputArgs out;
    MeshOptions meshOpt;
    SolveOptions solveOpt;
    double adaptive = 0;
    double targetError = pipeline::Options{}.targetError;
    long maxNodes = 0;
    CameraArgs camArgs;
    ViewArgs viewArgs;
    Limits limits;
};

/// The "mesh" section of report.json: counts, settings, and every second of the mesh stage in
/// one of its steps (`tMesh` with the write, `tWrite` the write alone).
nlohmann::ordered_json runMeshReport(const pipeline::RunResult& r, const RunArgs& a, double tLoad,
                                     double tMesh, double tWrite) {
    const MeshStats& first = r.firstStats;  // the stages before any a posteriori refinement
    const MeshStats& ms = r.mesh.stats;
    const nlohmann::ordered_json meshSteps = {{"exact_scene", first.secondsExactScene},
                                              {"contacts", first.secondsContacts},
                                              {"events", first.secondsEvents},
                                              {"clipping", first.secondsClipping},
                                              {"triangulation", first.secondsTriangulation},
                                              {"refinement", first.secondsRefinement},
                                              {"exchange", first.secondsExchange},
                                              {"nodes", first.secondsNodes},
                                              {"adaptive", r.adaptive.seconds},
                                              {"invariants", r.seconds.invariants},
                                              {"release", ms.secondsRelease},
                                              {"write", tWrite}};
    return {
        {"seconds", tMesh},
        {"seconds_load", tLoad},
        {"steps", meshSteps},
        {"polygons", ms.polygons},
        {"curves",
         {{"d0", ms.curvesD0}, {"ev", ms.curvesEV}, {"ve", ms.curvesVE}, {"eee", ms.curvesEEE}}},
        {"vertices", ms.vertices},
        {"nodes", ms.nodes},
        {"triangles", ms.triangles},
        {"max_edge_rel", a.meshOpt.maxEdgeRelative},
        {"adaptive",
         {{"factor", a.adaptive},
          {"target_error", a.adaptive > 0 ? 0.0 : a.targetError},
          {"max_nodes", a.maxNodes},
          {"rounds", r.adaptive.rounds},
          {"inserted", r.adaptive.inserted},
          {"largest_relative_error", r.adaptive.largestRelativeError},
          {"indirect_rounds", r.adaptive.indirectRounds},
          {"largest_relative_error_indirect", r.adaptive.largestIndirectError},
          {"reached_target", r.adaptive.reachedTarget},
          {"reached_budget", r.adaptive.reachedBudget},
          {"seconds", r.adaptive.seconds}}}};
}

/// The "solve" section of report.json (`tSolve` with the write, `tWrite` the write alone).
nlohmann::ordered_json runSolveReport(const pipeline::RunResult& r, const RunArgs& a, double tSolve,
                                      double tWrite) {
    const SolveStats& ss = r.solution.stats;
    // A solution that the refinement's last round computed (the same mesh and options) took
    // no time here: its own seconds are in the mesh stage's adaptive step.
    const nlohmann::ordered_json solveSteps =
        r.solvedByRefinement
            ? nlohmann::ordered_json{{"from_refinement", r.seconds.solve}, {"write", tWrite}}
            : nlohmann::ordered_json{{"setup", ss.secondsSetup},
                                     {"direct", ss.secondsDirect},
                                     {"form_factors", ss.secondsFormFactors},
                                     {"iterations", ss.secondsIterations},
                                     {"write", tWrite}};
    return {{"seconds", tSolve},
            {"steps", solveSteps},
            {"solved_in_refinement", r.solvedByRefinement},
            {"seconds_direct", ss.secondsDirect},
            {"seconds_form_factors", ss.secondsFormFactors},
            {"seconds_iterations", ss.secondsIterations},
            {"nodes", ss.nodes},
            {"patches", ss.patches},
            {"pairs", ss.pairs},
            {"rays", ss.gatherRays + ss.directRays},
            {"iterations", ss.iterations},
            {"converged", ss.converged},
            {"bounces", a.solveOpt.maxBounces},
            {"emitted_w", ss.emittedPower},
            {"radiosity_w", ss.radiosityPower}};
}

/// Writes the pipeline's images into the output folder (shaded.png and .exr, wire.png,
/// reference.png, error.png), one line each; returns the "modes" of report.json's view and adds
/// the seconds spent writing to `tWrite`.
nlohmann::ordered_json writeRunImages(const pipeline::Images& im, OutputFolder& out,
                                      const std::string& where, Progress& progress,
                                      Diagnostics& diag, double& tWrite) {
    auto t0 = Clock::now();
    ToneMap tone;
    tone.exposure = im.exposure;
    writeImage(out.file("shaded.png"), im.shaded, tone);
    writeImage(out.file("shaded.exr"), im.shaded);
    writeImage(out.file("wire.png"), im.wire);  // display values: exposure 0
    writeImage(out.file("reference.png"), im.reference, tone);
    writeImage(out.file("error.png"), im.error);
    tWrite += since(t0);
    warnBackFaces(im.shadedStats, where, diag);
    nlohmann::ordered_json views;
    views["shaded"] = renderJson(im.shadedStats);
    progress.line(statsLine("shaded", out.file("shaded.png"), im.shadedStats));
    views["wire"] = renderJson(im.wireStats);
    progress.line(statsLine("wire", out.file("wire.png"), im.wireStats));
    views["reference"] = renderJson(im.errorStats);
    views["error"] = renderJson(im.errorStats);
    progress.line(statsLine("reference", out.file("reference.png"), im.errorStats));
    progress.line(statsLine("error", out.file("error.png"), im.errorStats));
    return views;
}

/// The "view" section of report.json.
nlohmann::ordered_json runViewReport(const pipeline::RunResult& r, const RunArgs& a,
                                     const std::string& where, const nlohmann::ordered_json& views,
                                     double tView, double tWrite) {
    return {{"seconds", tView},
            {"steps",
             {{"setup", r.seconds.view - r.images.secondsRender},
              {"render", r.images.secondsRender},
              {"write", tWrite}}},
            {"camera_from", where},
            {"camera", cameraJson(r.camera)},
            {"samples_per_pixel", a.viewArgs.render.samples},
            {"edge_samples_per_pixel", a.viewArgs.render.edgeSamples},
            {"modes", views}};
}

/// `dmesh run`: load, then the pipeline (mesh.obj and solved.ply written as soon as each stage
/// ends), the images, and report.json.
void runRun(RunArgs& a) {
    const std::string& input = a.inputs.at(0);  // camera.json is looked for beside it
    const std::string& outDir = a.out.path;
    const bool quiet = a.out.quiet;
    a.viewArgs.render.threads = a.limits.threads;
    a.solveOpt.threads = a.viewArgs.render.threads;
    a.meshOpt.threads = a.viewArgs.render.threads;
    const auto tAll = Clock::now();
    Progress progress(quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag = printingDiagnostics(quiet);
    // Everything that can be checked before the work starts: the camera and the folder.
    const std::string sceneDir = fs::path(input).parent_path().string();
    std::string earlyWhere, where;
    (void)a.camArgs.resolve(sceneDir, nullptr, earlyWhere);
    OutputFolder out(outDir);  // created when the first file is written
    auto file = [&](const char* name) { return out.file(name); };
    nlohmann::ordered_json report;
    report["format"] = "dmesh-run-1";
    report["version"] = kVersion;
    report["scene"] = input;
    report["scenes"] = a.inputs;

    auto stage = [&](const char* s, double f) { progress.stage(s, f); };
    auto t0 = Clock::now();
    progress.line("load   " + sceneFilesText(a.inputs));
    LoadOptions loadOptions;
    loadOptions.progress = [&](double f) { progress.stage("load", f); };
    const Scene scene = loadScenes(a.inputs, diag, loadOptions);
    const double tLoad = since(t0);

    pipeline::Options po;
    po.mesh = a.meshOpt;
    po.adaptive = a.adaptive;
    po.targetError = a.targetError;
    po.maxNodes = a.maxNodes;
    po.solve = a.solveOpt;
    po.camera = [&](const DiscontinuityMesh& m) { return a.camArgs.resolve(sceneDir, &m, where); };
    po.view.render = a.viewArgs.render;
    po.view.exposure = a.viewArgs.exposure;
    pipeline::Hooks hooks;
    hooks.log = [&](const std::string& s) { progress.line(s); };
    double tMesh = 0, tMeshWrite = 0, tSolve = 0, tSolveWrite = 0;
    hooks.meshed = [&](pipeline::RunResult& r) {
        if (!r.invariants.ok()) throw InternalError("mesh invariants failed");
        const auto tStep = Clock::now();
        nlohmann::ordered_json extra = {{"scene", relativeToFolderOf(input, file("mesh.obj"))},
                                        {"scenes", relativeScenePaths(a.inputs, file("mesh.obj"))},
                                        {"version", kVersion}};
        file("mesh.mtl");  // written beside mesh.obj, with mesh.json
        file("mesh.json");
        r.mesh.stats.secondsLoad = tLoad;
        writeMeshObj(r.mesh, file("mesh.obj"), &r.invariants, extra, stage);
        tMeshWrite = since(tStep);
        tMesh = r.seconds.mesh + tMeshWrite;
        const MeshStats& ms = r.mesh.stats;
        char buf[400];
        std::snprintf(
            buf, sizeof buf,
            "mesh   %d polygons, curves d0 %d ev %d ve %d, %d nodes, %d triangles (%.2f s)",
            ms.polygons, ms.curvesD0, ms.curvesEV, ms.curvesVE, ms.nodes, ms.triangles, tMesh);
        progress.line(buf);
    };
    hooks.solved = [&](pipeline::RunResult& r) {
        const auto tStep = Clock::now();
        file("solved.obj");  // written beside solved.ply, with solved.json
        file("solved.json");
        writeSolution(r.mesh, r.solution, a.solveOpt, file("solved.ply"), "mesh.obj");
        tSolveWrite = since(tStep);
        tSolve = r.seconds.solve + tSolveWrite;
        const SolveStats& ss = r.solution.stats;
        char buf[400];
        std::snprintf(buf, sizeof buf,
                      "solve  %d nodes, %d patches, %lld rays, %d iterations%s (%.2f s)", ss.nodes,
                      ss.patches, (long long)(ss.gatherRays + ss.directRays), ss.iterations,
                      ss.converged ? "" : " (not converged)", tSolve);
        progress.line(buf);
    };
    const pipeline::RunResult r = pipeline::run(scene, po, diag, stage, hooks);
    report["mesh"] = runMeshReport(r, a, tLoad, tMesh, tMeshWrite);
    report["solve"] = runSolveReport(r, a, tSolve, tSolveWrite);

    double tImageWrite = 0;
    const nlohmann::ordered_json views =
        writeRunImages(r.images, out, where, progress, diag, tImageWrite);
    const double tView = r.seconds.view + tImageWrite;
    report["view"] = runViewReport(r, a, where, views, tView, tImageWrite);
    // The baked glTF, at the PNGs' exposure, and the viewer page that shows it: the export stage.
    const auto tStep = Clock::now();
    PageData page;
    page.title = fs::path(input).stem().string();
    page.camera = cameraJson(r.camera);
    page.solutions.push_back({"discontinuity", "discontinuity mesh",
                              gltfBinary(r.mesh, r.solution.radiosity, r.images.exposure)});
    {
        AtomicFiles glb;
        glb.open(file("scene.glb")) << page.solutions.back().glb;
        glb.commit();
    }
    const bool pageWritten = writePage(file("viewer.html"), page, diag);
    const double tExport = since(tStep);
    // The stages of the whole run; what is left of seconds_total is the set-up before the load
    // (options, camera, output folder checks) and this report: milliseconds.
    report["seconds"] = {
        {"load", tLoad}, {"mesh", tMesh}, {"solve", tSolve}, {"view", tView}, {"export", tExport}};
    report["seconds_total"] = since(tAll);
    report["warnings"] = diag.warnings;
    writeReport(file("report.json"), report);
    out.commit();
    progress.disarm();  // the output is complete: no time limit from here on
    char buf[400];
    std::snprintf(buf, sizeof buf, "done   %s (%.2f s in all): look at shaded.png and wire.png%s",
                  outDir.c_str(), since(tAll), pageWritten ? ", or open viewer.html" : "");
    progress.line(buf);
}

}  // namespace

Command addViewCommand(CLI::App& dmesh) {
    auto a = std::make_shared<ViewCommandArgs>();
    CLI::App* app = dmesh.add_subcommand(
        "view",
        "render a solution (PNG or EXR)\n"
        "Renders a solution written by `dmesh solve` with Embree camera rays. The mesh is found "
        "from the PLY (or --mesh); the camera from the options, else camera.json beside the "
        "scene, else a view framing the scene. EXR holds linear radiance (W sr^-1 m^-2); PNG is "
        "sRGB after the exposure.");
    addInput(app, a->input, "SOLVED", "a solution PLY written by `dmesh solve`");
    addOutput(app, a->out, "IMAGE", "image to write: .png or .exr");
    app->add_option("--mesh", a->meshPath,
                    "the mesh OBJ the solution belongs to (default: the one the PLY names)")
        ->type_name("MESH.obj")
        ->group(kGroupRendering);
    addChoice(app, "--mode", "MODE",
              "shaded (linear reconstruction, the default), flat (constant per element), wire "
              "(mesh edges over shaded: D0 magenta, EV/VE yellow, EEE cyan, boundary white, "
              "refinement grey), reference (exact direct light per sample + indirect light of "
              "the solution), error (|shaded - reference| / reference)",
              {"shaded", "flat", "wire", "reference", "error"},
              [v = &a->viewArgs](const std::string& m) { parseRenderMode(m, v->render.mode); })
        ->group(kGroupRendering);
    addRenderOptions(app, a->viewArgs, true);
    addCameraOptions(app, a->camArgs);
    a->limits.threads = a->viewArgs.render.threads;
    addLimits(app, a->limits, "render threads (the image does not depend on it)");
    return {app, [a] { runView(*a); }};
}

Command addRunCommand(CLI::App& dmesh) {
    auto a = std::make_shared<RunArgs>();
    CLI::App* app = dmesh.add_subcommand(
        "run",
        "mesh, solve and render in one go\n"
        "Meshes, solves and renders a scene in one process. Writes into OUTDIR: mesh.obj (.mtl, "
        ".json), solved.ply (.obj, .json), shaded.png, shaded.exr, wire.png, reference.png, "
        "error.png, scene.glb (baked glTF), viewer.html (the glTF in an interactive page that "
        "opens "
        "from the file system) and report.json (counts, seconds and settings of every "
        "stage, the version).");
    addInputs(app, a->inputs, "SCENE", kSceneFilesHelp);
    addOutput(app, a->out, "OUTDIR", "output folder (created if missing)");
    addMeshOptions(app, a->meshOpt);
    addNumber(app, "--target-error", a->targetError, "E",
              "refine the mesh a posteriori where linear interpolation of the exact direct "
              "light is worst, until no triangle's relative error (against 1% of the brightest "
              "reflected light at least) is above E, then (with --bounces) two rounds by the "
              "interreflection gathered at the centroids; 0: no refinement",
              between(0, 1))
        ->group(kGroupMeshing);
    addNumber(app, "--max-nodes", a->maxNodes, "N",
              "node budget of the refinement to --target-error (default: 20 times the nodes "
              "before it)",
              wholeIn(1, 1e12), false)
        ->group(kGroupMeshing);
    addNumber(app, "--adaptive", a->adaptive, "F",
              "instead of --target-error: refine to F times the mesh's nodes by absolute error",
              atLeast(1), false)
        ->group(kGroupMeshing);
    const char* solver = "Solver";
    addNumber(app, "--bounces", a->solveOpt.maxBounces, "N",
              "gathering iterations at most; 0: direct light only", wholeIn(0, 100000))
        ->group(solver);
    addNumber(app, "--gather-rays", a->solveOpt.gatherRays, "N", "shadow rays per node and patch",
              wholeIn(1, 1 << 16))
        ->group(solver);
    addNumber(app, "--patch-size-rel", a->solveOpt.patchSizeRel, "F",
              "longest source-patch edge relative to the scene's diagonal", positive())
        ->group(solver);
    addNumber(app, "--near-field", a->solveOpt.nearField, "F",
              "split a source patch nearer to a node than F times its diameter, recursively, "
              "for that node (creases, contacts); 0: fixed samples only",
              between(0, 100))
        ->group(solver);
    addRenderOptions(app, a->viewArgs, true);
    addCameraOptions(app, a->camArgs);
    a->limits.threads = a->viewArgs.render.threads;
    addLimits(app, a->limits, "threads of every stage (the results do not depend on it)");
    return {app, [a] { runRun(*a); }};
}

}  // namespace dmesh::cli
