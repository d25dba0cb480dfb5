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
#include "io/scene_obj.h"
#include "options.h"
#include "page.h"
#include "pipeline/pipeline.h"
#include "study/leak_compare.h"
#include "viewer/camera.h"
#include "viewer/image.h"
#include "viewer/renderer.h"

namespace dmesh::cli {

namespace fs = std::filesystem;

namespace {

/// Copies `src` into `dst` with its top-left corner at (x, y).
void blit(Image& dst, const Image& src, int x, int y) {
    for (int j = 0; j < src.height; ++j)
        for (int i = 0; i < src.width; ++i)
            if (x + i < dst.width && y + j < dst.height) dst.at(x + i, y + j) = src.at(i, j);
}

void drawLine(Image& img, double x0, double y0, double x1, double y1, Rgb c, int width) {
    const int steps = int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int s = 0; s <= steps; ++s) {
        const double t = double(s) / steps;
        fillRect(img, int(x0 + t * (x1 - x0)) - width / 2, int(y0 + t * (y1 - y0)) - width / 2,
                 width, width, c);
    }
}

/// L1 error against node count, log-log, for the uniform sweep and the discontinuity mesh.
Image errorPlot(const CompareResult& r, const std::string& title) {
    const int W = 640, H = 420, left = 80, right = 20, top = 40, bottom = 60;
    Image img(W, H, {1, 1, 1});
    std::vector<std::pair<double, double>> pts;
    for (const auto& e : r.uniformEntries) pts.push_back({double(e.nodes), e.metrics.all.l1});
    const auto& d = r.discontinuityEntry;
    double xmin = d.nodes, xmax = d.nodes, ymin = d.metrics.all.l1, ymax = d.metrics.all.l1;
    for (const auto& [x, y] : pts) {
        xmin = std::min(xmin, x), xmax = std::max(xmax, x);
        ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
    const double lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax) + 1e-9);
    const double ly0 = std::floor(std::log10(std::max(ymin, 1e-12))),
                 ly1 = std::ceil(std::log10(std::max(ymax, 1e-12)) + 1e-9);
    auto X = [&](double x) {
        return left + (std::log10(x) - lx0) / std::max(1e-9, lx1 - lx0) * (W - left - right);
    };
    auto Y = [&](double y) {
        return H - bottom -
               (std::log10(std::max(y, 1e-12)) - ly0) / std::max(1e-9, ly1 - ly0) *
                   (H - top - bottom);
    };
    const Rgb black{0, 0, 0}, grey{0.8f, 0.8f, 0.8f}, blue{0.1f, 0.3f, 0.9f},
        red{0.85f, 0.1f, 0.1f};
    for (double e = lx0; e <= lx1 + 1e-9; ++e) {
        drawLine(img, X(std::pow(10, e)), top, X(std::pow(10, e)), H - bottom, grey, 1);
        char b[16];
        std::snprintf(b, sizeof b, "1e%d", int(e));
        drawText(img, int(X(std::pow(10, e))) - textWidth(b) / 2, H - bottom + 6, b, black);
    }
    for (double e = ly0; e <= ly1 + 1e-9; ++e) {
        drawLine(img, left, Y(std::pow(10, e)), W - right, Y(std::pow(10, e)), grey, 1);
        char b[16];
        std::snprintf(b, sizeof b, "1e%d", int(e));
        drawText(img, left - textWidth(b) - 6, int(Y(std::pow(10, e))) - 3, b, black);
    }
    drawLine(img, left, H - bottom, W - right, H - bottom, black, 1);
    drawLine(img, left, top, left, H - bottom, black, 1);
    for (size_t i = 0; i + 1 < pts.size(); ++i)
        drawLine(img, X(pts[i].first), Y(pts[i].second), X(pts[i + 1].first), Y(pts[i + 1].second),
                 blue, 2);
    for (const auto& [x, y] : pts) fillRect(img, int(X(x)) - 4, int(Y(y)) - 4, 9, 9, blue);
    fillRect(img, int(X(d.nodes)) - 5, int(Y(d.metrics.all.l1)) - 5, 11, 11, red);
    drawText(img, left, 4, title, black, 2);
    drawText(img, (W - textWidth("nodes")) / 2, H - 24, "nodes", black);
    drawText(img, 8, top - 12, "relative L1 error", black);
    fillRect(img, W - 220, top + 10, 9, 9, blue);
    drawText(img, W - 205, top + 11, "uniform mesh", black);
    fillRect(img, W - 220, top + 26, 9, 9, red);
    drawText(img, W - 205, top + 27, "discontinuity mesh", black);
    return img;
}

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
    std::string input;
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
       << (opt.adaptiveFactor > 0 ? "discontinuity mesh refined a posteriori, " : "")
       << (opt.solve.maxBounces > 0 ? "with interreflection" : "direct light only") << ", "
       << r.reference.samples.size() << " reference samples.\n\n";
    md << "| mesh | nodes | triangles | seconds | L1 | RMS | max | light leak | shadow leak | D0 "
          "band L1 | D0 band light leak | D0 band shadow leak |\n";
    md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    auto row = [&](const CompareEntry& e) {
        const auto& all = e.metrics.all;
        const auto& band = e.metrics.d0Band;
        md << "| " << e.name << " | " << e.nodes << " | " << e.triangles << " | "
           << fmt(e.secondsMesh + e.secondsSolve) << " | " << fmt(all.l1) << " | " << fmt(all.rms)
           << " | " << fmt(all.max) << " | " << fmt(all.lightLeak) << " | " << fmt(all.shadowLeak)
           << " | " << fmt(band.l1) << " | " << fmt(band.lightLeak) << " | " << fmt(band.shadowLeak)
           << " |\n";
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
    j["bounces"] = opt.solve.maxBounces;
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

/// Draws `text` in white on a black box at the bottom-left corner of the tile at x.
void labelTile(Image& side, int x, int H, int sc, const char* text) {
    fillRect(side, x, H - textHeight(sc) - 6 * sc, textWidth(text, sc) + 8 * sc,
             textHeight(sc) + 6 * sc, {0, 0, 0});
    drawText(side, x + 4 * sc, H - textHeight(sc) - 3 * sc, text, {1, 1, 1}, sc);
}

/// The images of compare: the discontinuity side rendered by the pipeline's view stage, the
/// uniform side alike at its exposure; writes side-by-side.png (uniform | discontinuity |
/// reference, wireframes below), error-uniform.png and error-discontinuity.png on one scale,
/// and error-vs-nodes.png for a sweep. Returns the exposure of the images (stops).
double compareImages(const std::string& input, const CompareOptions& opt, const CompareResult& r,
                     const Camera& camera, int spp, int threads, double errorScale,
                     Progress& progress, OutputFolder& out) {
    RenderOptions ro;
    ro.samples = spp;
    ro.threads = threads;
    ro.errorScale = errorScale;
    pipeline::ViewOptions vo;
    vo.render = ro;
    const pipeline::Images dm =
        pipeline::view(r.discontinuity, r.discontinuitySolution, camera, vo,
                       [&](const char*, double f) { progress.stage("render", f); });
    const SceneView uview(r.uniform, r.uniformSolution.radiosity, r.uniformSolution.irradiance);
    ro.progress = [&](double f) { progress.stage("render", f); };
    ro.mode = RenderMode::Shaded;
    const Image uShaded = uview.render(camera, ro);
    const Image uErr = errorImage(uShaded, dm.reference, errorScale, true);
    ro.mode = RenderMode::Wire;
    ro.autoExposure = false;
    ro.exposure = dm.exposure;
    const Image uWire = uview.render(camera, ro);
    const int W = camera.width, H = camera.height;
    Image side(3 * W, 2 * H);
    blit(side, exposeForDisplay(uShaded, dm.exposure), 0, 0);
    blit(side, exposeForDisplay(dm.shaded, dm.exposure), W, 0);
    blit(side, exposeForDisplay(dm.reference, dm.exposure), 2 * W, 0);
    blit(side, uWire, 0, H);
    blit(side, dm.wire, W, H);
    const int sc = std::max(1, (std::min(W, H) + 300) / 600);
    char label[160];
    std::snprintf(label, sizeof label, "uniform, %ld nodes", r.uniformEntries.front().nodes);
    labelTile(side, 0, H, sc, label);
    std::snprintf(label, sizeof label, "discontinuity, %ld nodes", r.discontinuityEntry.nodes);
    labelTile(side, W, H, sc, label);
    labelTile(side, 2 * W, H, sc,
              opt.solve.maxBounces > 0 ? "reference: exact direct + indirect"
                                       : "reference: exact direct");
    writeImage(out.file("side-by-side.png"), side);
    writeImage(out.file("error-uniform.png"), uErr);
    writeImage(out.file("error-discontinuity.png"), dm.error);
    if (r.uniformEntries.size() > 1)
        writeImage(out.file("error-vs-nodes.png"), errorPlot(r, fs::path(input).stem().string()));
    return dm.exposure;
}

/// viewer.html with both meshes at the images' camera and exposure, the discontinuity mesh
/// shown first; false when this dmesh has no page to write (it warns).
bool comparePage(const std::string& input, const CompareResult& r, const Camera& camera,
                 double exposure, Diagnostics& diag, OutputFolder& out) {
    PageData page;
    page.title = fs::path(input).stem().string() + ": uniform and discontinuity meshes";
    page.camera = cameraJson(camera);
    page.solutions.push_back(
        {"uniform", "uniform mesh", gltfBinary(r.uniform, r.uniformSolution.radiosity, exposure)});
    page.solutions.push_back(
        {"discontinuity", "discontinuity mesh",
         gltfBinary(r.discontinuity, r.discontinuitySolution.radiosity, exposure)});
    return writePage(out.file("viewer.html"), page, diag);
}

/// `dmesh compare`: load, compare (study), the table, the images, compare.json and compare.md.
void runCompare(CompareArgs& a) {
    const std::string& input = a.input;
    const std::string& outDir = a.out.path;
    CompareOptions& opt = a.opt;
    const bool quiet = a.out.quiet;
    const int threads = a.limits.threads;
    if (a.samples > 0) opt.metrics.minSamples = opt.metrics.maxSamples = a.samples;
    if (a.sweep) opt.budgets = {1, 4, 16};
    opt.solve.threads = opt.metrics.threads = opt.mesh.threads = threads;
    Progress progress(quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag;
    diag.sink = [&](const std::string& w) {
        if (!quiet) std::fprintf(stderr, "%s\n", w.c_str());
    };
    const std::string sceneDir = fs::path(input).parent_path().string();
    // The camera first: a bad one stops before any work.
    std::string where;
    a.camArgs.resolve(sceneDir, nullptr, where);
    OutputFolder out(outDir);  // created when the first file is written
    const auto tAll = std::chrono::steady_clock::now();
    progress.line("load   " + input);
    LoadOptions loadOptions;
    loadOptions.progress = [&](double f) { progress.stage("load", f); };
    const Scene scene = loadScene(input, diag, loadOptions);
    opt.metrics.progress = [&](const char* s, double f) { progress.stage(s, f); };
    const CompareResult r = compareScene(
        scene, opt, diag, [&](const std::string& s) { progress.line("       " + s); },
        [&](const char* s, double f) { progress.stage(s, f); });
    const Camera camera = a.camArgs.resolve(sceneDir, &r.discontinuity, where);

    const std::string md = compareTable(input, opt, r);
    if (!quiet) std::cout << md;
    nlohmann::ordered_json j = compareReport(input, opt, r);
    const double exposure = compareImages(input, opt, r, camera, a.viewArgs.render.samples, threads,
                                          a.viewArgs.render.errorScale, progress, out);
    const bool pageWritten = comparePage(input, r, camera, exposure, diag, out);
    j["seconds_total"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - tAll).count();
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
    opt.adaptiveFactor = 4;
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
    addInput(app, a->input, "SCENE", "the scene: an OBJ file (and its MTL)");
    addOutput(app, a->out, "OUTDIR", "output folder (created if missing)");
    addMeshOptions(app, opt.mesh);
    addNumber(app, "--adaptive", opt.adaptiveFactor, "F",
              "refine the discontinuity mesh a posteriori, where linear interpolation of the "
              "exact direct light is worst, to F times its nodes; the uniform mesh gets the "
              "result's node count",
              atLeast(1))
        ->group(kGroupMeshing);
    addFlag(app, "--no-adaptive", "the discontinuity mesh as dmesh mesh makes it", [&opt] {
        opt.adaptiveFactor = 0;
    })->group(kGroupMeshing);
    const char* solver = "Solver and measures";
    addNumber(app, "--bounces", opt.solve.maxBounces, "N",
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
    a->limits.threads = opt.solve.threads;
    addLimits(app, a->limits, "threads of every stage (the results do not depend on it)");
    return {app, [a] { runCompare(*a); }};
}

}  // namespace dmesh::cli
