// dmesh compare: the discontinuity mesh against a uniform mesh of the same node budget.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "core/atomic_file.h"
#include "io/gltf_writer.h"
#include "io/report.h"
#include "io/scene_load.h"
#include "options.h"
#include "page.h"
#include "pipeline/pipeline.h"
#include "study/compare_images.h"
#include "study/leak_compare.h"
#include "viewer/camera.h"
#include "viewer/image.h"
#include "viewer/renderer.h"

namespace dmesh::cli {

namespace fs = std::filesystem;

namespace {

nlohmann::ordered_json figuresJson(const CompareEntry& e) {
    const auto& a = e.metrics.all;
    const auto& b = e.metrics.d0Band;
    return {{"nodes", e.nodes},
            {"triangles", e.triangles},
            {"budget", e.budget},
            {"seconds", e.secondsMesh + e.secondsSolve},
            {"seconds_mesh", e.secondsMesh},
            {"seconds_solve", e.secondsSolve},
            {"l1", a.l1},
            {"rms", a.rms},
            {"max", a.max},
            {"light_leak", a.lightLeak},
            {"shadow_leak", a.shadowLeak},
            {"lit_undershoot", a.litUndershoot},
            {"d0_band",
             {{"l1", b.l1},
              {"light_leak", b.lightLeak},
              {"shadow_leak", b.shadowLeak},
              {"lit_undershoot", b.litUndershoot},
              {"samples", e.metrics.d0BandSamples}}}};
}

std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

std::string ratio(double u, double d) {
    if (d > 0) return fmt(u / d);
    return u > 0 ? "inf" : "-";
}

}  // namespace

namespace {

/// `dmesh compare`.
struct CompareArgs {
    std::vector<std::string> inputs;
    OutputArgs out;
    CompareOptions opt;
    long samples = 0;  ///< 0: the MetricOptions defaults
    bool sweep = false;
    CameraArgs camArgs;
    ViewArgs viewArgs;
    Limits limits;
};

/// compare.md: the scene, then one row per mesh and the ratios uniform / discontinuity.
std::string compareTable(const std::string& input, const CompareOptions& opt,
                         const CompareResult& r) {
    const auto& d = r.discontinuityEntry;
    const auto& u = r.uniformEntries.front();
    std::ostringstream md;
    md << "Scene `" << fs::path(input).filename().string() << "`, "
       << (opt.run.adaptive > 0 ? "discontinuity mesh refined a posteriori, " : "")
       << (opt.run.solve.maxBounces > 0 ? "with interreflection" : "direct light only") << ", "
       << r.reference.samples.size() << " reference samples.\n\n";
    md << "| mesh | nodes | triangles | seconds | L1 | RMS | max | light leak | shadow leak | lit "
          "undershoot | D0 band L1 | D0 band light leak | D0 band shadow leak |\n";
    md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    auto row = [&](const CompareEntry& e) {
        const auto& all = e.metrics.all;
        const auto& band = e.metrics.d0Band;
        md << "| " << e.name << " | " << e.nodes << " | " << e.triangles << " | "
           << fmt(e.secondsMesh + e.secondsSolve) << " | " << fmt(all.l1) << " | " << fmt(all.rms)
           << " | " << fmt(all.max) << " | " << fmt(all.lightLeak) << " | " << fmt(all.shadowLeak)
           << " | " << fmt(all.litUndershoot) << " | " << fmt(band.l1) << " | "
           << fmt(band.lightLeak) << " | " << fmt(band.shadowLeak) << " |\n";
    };
    for (const auto& e : r.uniformEntries) row(e);
    row(d);
    md << "| uniform / discontinuity | " << ratio(u.nodes, d.nodes) << " | "
       << ratio(u.triangles, d.triangles) << " | "
       << ratio(u.secondsMesh + u.secondsSolve, d.secondsMesh + d.secondsSolve) << " | "
       << ratio(u.metrics.all.l1, d.metrics.all.l1) << " | "
       << ratio(u.metrics.all.rms, d.metrics.all.rms) << " | "
       << ratio(u.metrics.all.max, d.metrics.all.max) << " | "
       << ratio(u.metrics.all.lightLeak, d.metrics.all.lightLeak) << " | "
       << ratio(u.metrics.all.shadowLeak, d.metrics.all.shadowLeak) << " | "
       << ratio(u.metrics.all.litUndershoot, d.metrics.all.litUndershoot) << " | "
       << ratio(u.metrics.d0Band.l1, d.metrics.d0Band.l1) << " | "
       << ratio(u.metrics.d0Band.lightLeak, d.metrics.d0Band.lightLeak) << " | "
       << ratio(u.metrics.d0Band.shadowLeak, d.metrics.d0Band.shadowLeak) << " |\n";
    return md.str();
}

/// compare.json without seconds_total (added once everything is written).
nlohmann::ordered_json compareReport(const std::string& input, const CompareOptions& opt,
                                     const CompareResult& r) {
    nlohmann::ordered_json j;
    j["format"] = "dmesh-compare-1";
    j["version"] = kVersion;
    j["scene"] = input;
    j["bounces"] = opt.run.solve.maxBounces;
    j["samples"] = r.reference.samples.size();
    j["seconds_reference"] = r.reference.seconds;
    j["d0_band_rel"] = opt.metrics.d0BandRel;
    j["shadow_band"] = r.reference.shadowBand;
    j["discontinuity"] = figuresJson(r.discontinuityEntry);
    j["uniform"] = figuresJson(r.uniformEntries.front());
    if (r.uniformEntries.size() > 1) {
        nlohmann::ordered_json sw = nlohmann::ordered_json::array();
        for (const auto& e : r.uniformEntries) sw.push_back(figuresJson(e));
        j["uniform_sweep"] = sw;
    }
    return j;
}

/// viewer.html with both meshes at the camera and exposure of the images, the discontinuity mesh
/// shown first; false when this dmesh has no page to write (it warns).
bool comparePage(const std::string& input, const CompareResult& r, Diagnostics& diag,
                 OutputFolder& out) {
    const pipeline::RunResult& d = r.discontinuity;
    const double exposure = d.images.exposure;
    PageData page;
    page.title = fs::path(input).stem().string() + ": uniform and discontinuity meshes";
    page.camera = cameraJson(d.camera);
    page.solutions.push_back(
        {"uniform", "uniform mesh", gltfBinary(r.uniform, r.uniformSolution.radiosity, exposure)});
    page.solutions.push_back({"discontinuity", "discontinuity mesh",
                              gltfBinary(d.mesh, d.solution.radiosity, exposure)});
    return writePage(out.file("viewer.html"), page, diag);
}

/// `dmesh compare`: load, compare (study, the discontinuity side through pipeline::run with its
/// view stage), the table, the images, compare.json and compare.md.
void runCompare(CompareArgs& a) {
    const std::string& input = a.inputs.at(0);  // camera.json is looked for beside it
    const std::string& outDir = a.out.path;
    CompareOptions& opt = a.opt;
    const bool quiet = a.out.quiet;
    const int threads = a.limits.threads;
    if (a.samples > 0) opt.metrics.minSamples = opt.metrics.maxSamples = a.samples;
    if (a.sweep) opt.budgets = {1, 4, 16};
    opt.run.solve.threads = opt.metrics.threads = opt.run.mesh.threads = threads;
    Progress progress(quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag = printingDiagnostics(quiet);
    const std::string sceneDir = fs::path(input).parent_path().string();
    // The camera first: a bad one stops before any work.
    std::string where;
    a.camArgs.resolve(sceneDir, nullptr, where);
    opt.run.camera = [&](const DiscontinuityMesh& m) {
        return a.camArgs.resolve(sceneDir, &m, where);
    };
    RenderOptions& ro = a.viewArgs.render;
    ro.threads = threads;
    opt.run.view.render = ro;
    OutputFolder out(outDir);  // created when the first file is written
    const auto tAll = std::chrono::steady_clock::now();
    progress.line("load   " + sceneFilesText(a.inputs));
    LoadOptions loadOptions;
    loadOptions.progress = [&](double f) { progress.stage("load", f); };
    const Scene scene = loadScenes(a.inputs, diag, loadOptions);
    opt.metrics.progress = [&](const char* s, double f) { progress.stage(s, f); };
    pipeline::Hooks hooks;
    hooks.log = [&](const std::string& s) { progress.line("       " + s); };
    hooks.meshed = [](pipeline::RunResult& r) {
        if (!r.invariants.ok()) throw InternalError("mesh invariants failed");
    };
    const CompareResult r = compareScene(scene, opt, diag, hooks,
                                         [&](const char* s, double f) { progress.stage(s, f); });

    const std::string md = compareTable(input, opt, r);
    if (!quiet) std::cout << md;
    nlohmann::ordered_json j = compareReport(input, opt, r);
    j["scenes"] = a.inputs;
    ro.progress = [&](double f) { progress.stage("render", f); };
    const CompareImages images = compareImages(r, ro, fs::path(input).stem().string());
    j["seconds_total"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - tAll).count();
    writeImage(out.file("side-by-side.png"), images.sideBySide);
    writeImage(out.file("error-uniform.png"), images.errorUniform);
    writeImage(out.file("error-discontinuity.png"), images.errorDiscontinuity);
    if (images.errorVsNodes) writeImage(out.file("error-vs-nodes.png"), *images.errorVsNodes);
    const bool pageWritten = comparePage(input, r, diag, out);
    AtomicFiles files;
    writeReport(files, out.file("compare.json"), j);
    files.open(out.file("compare.md")) << md;
    files.commit();
    out.commit();
    progress.disarm();  // the output is complete: no time limit from here on
    progress.line("done   " + outDir + ": compare.md, side-by-side.png, error-*.png" +
                  (pageWritten ? ", viewer.html" : ""));
}

}  // namespace

Command addCompareCommand(CLI::App& dmesh) {
    auto a = std::make_shared<CompareArgs>();
    CompareOptions& opt = a->opt;
    opt.run.adaptive = 4;
    CLI::App* app = dmesh.add_subcommand(
        "compare",
        "discontinuity mesh against a uniform mesh: leaks\n"
        "Meshes the scene with discontinuity meshing and with a uniform grid of the same node "
        "budget, solves both alike, and measures both against the exact reference over dense "
        "stratified samples on every receiver: relative L1, RMS and maximum error, light leak "
        "(light where the exact direct light is below 1% of the receiver's maximum), shadow "
        "leak (darkness where every light is fully visible), also in a band around the D0 "
        "curves. Writes compare.md, compare.json, side-by-side.png (uniform | discontinuity | "
        "reference, wireframes below), error-uniform.png and error-discontinuity.png (one "
        "colour scale), viewer.html (both meshes in an interactive page, with a switch), and "
        "with --sweep error-vs-nodes.png.");
    addInputs(app, a->inputs, "SCENE", kSceneFilesHelp);
    addOutput(app, a->out, "OUTDIR", "output folder (created if missing)");
    addMeshOptions(app, opt.run.mesh);
    addNumber(app, "--adaptive", opt.run.adaptive, "F",
              "refine the discontinuity mesh a posteriori, where linear interpolation of the "
              "exact direct light is worst, to F times its nodes; the uniform mesh gets the "
              "result's node count",
              atLeast(1))
        ->group(kGroupMeshing);
    addFlag(app, "--no-adaptive", "the discontinuity mesh as dmesh mesh makes it", [&opt] {
        opt.run.adaptive = 0;
        opt.run.targetError = 0;  // nor refined to dmesh run's default target error
    })->group(kGroupMeshing);
    const char* solver = "Solver and measures";
    addNumber(app, "--bounces", opt.run.solve.maxBounces, "N",
              "gathering iterations at most; 0: direct light only", wholeIn(0, 100000))
        ->group(solver);
    addFlag(app, "--sweep", "also uniform meshes at 4 and 16 times the node budget", [a] {
        a->sweep = true;
    })->group(solver);
    addNumber(app, "--samples", a->samples, "N",
              "about N reference samples (default: at least " +
                  std::to_string(opt.metrics.minSamples) + " and " +
                  std::to_string(opt.metrics.samplesPerElement) +
                  " per triangle of the finer mesh, at most " +
                  std::to_string(opt.metrics.maxSamples) + ")",
              wholeIn(1000, 100000000), false)
        ->group(solver);
    addNumber(app, "--band", opt.metrics.d0BandRel, "F",
              "D0 band half-width relative to the receiver", positive())
        ->group(solver);
    addRenderOptions(app, a->viewArgs, false);
    addCameraOptions(app, a->camArgs);
    a->limits.threads = opt.run.solve.threads;
    addLimits(app, a->limits, "threads of every stage (the results do not depend on it)");
    return {app, [a] { runCompare(*a); }};
}

}  // namespace dmesh::cli
