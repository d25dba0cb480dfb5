// dmesh check: the completeness oracle (recall and precision of the discontinuity curves, per
// type) and the exact mesh invariants, on a scene meshed in-process or on a mesh file.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "check/completeness.h"
#include "cli_common.h"
#include "core/scene.h"
#include "io/mesh_obj_reader.h"
#include "io/report.h"
#include "io/scene_load.h"
#include "mesher/mesher.h"
#include "options.h"

namespace dmesh::cli {

namespace {

/// A mesh written by `dmesh mesh` carries `#@polygon` lines; a scene does not.
bool isMeshFile(const std::string& path) {
    if (!isObjScenePath(path)) return false;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line))
        if (line.compare(0, 9, "#@polygon") == 0) return true;
    return false;
}

std::string ratioText(double v) {
    if (std::isnan(v)) return "    -";
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.4f", v);
    return buf;
}

/// `dmesh check`.
struct CheckArgs {
    MeshOptions opt;
    CompletenessOptions copt;
    std::vector<std::string> inputs;
    OutputArgs out;  ///< -q only: the report goes to standard output
    bool json = false;
    Limits limits;
};

/// The mesh to check: read when `input` is a mesh written by `dmesh mesh`, else the scene
/// meshed in-process with the exact invariants into `inv`; `tMesh` the seconds it took. Prints
/// the mesh line.
DiscontinuityMesh checkedMesh(CheckArgs& a, bool fromMesh, Progress& progress, Diagnostics& diag,
                              MeshInvariants& inv, double& tMesh) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    DiscontinuityMesh mesh;
    if (fromMesh) {
        progress.line("read   " + a.inputs[0]);
        mesh = readMeshObj(a.inputs[0], diag, [&](double f) { progress.stage("read", f); });
    } else {
        progress.line("load   " + sceneFilesText(a.inputs));
        LoadOptions loadOptions;
        loadOptions.progress = [&](double f) { progress.stage("load", f); };
        const Scene scene = loadScenes(a.inputs, diag, loadOptions);
        progress.line("mesh   curves, triangulation, refinement");
        a.opt.checkInvariants = true;
        mesh = meshScene(scene, a.opt, diag, &inv,
                         [&](const char* s, double f) { progress.stage(s, f); });
    }
    tMesh = std::chrono::duration<double>(Clock::now() - t0).count();
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "mesh   %zu polygons, %zu triangles; curves d0 %d, ev %d, ve %d, eee %d "
                  "(%.2f s)",
                  mesh.polygons.size(), mesh.triangles.size(), mesh.stats.curvesD0,
                  mesh.stats.curvesEV, mesh.stats.curvesVE, mesh.stats.curvesEEE, tMesh);
    progress.line(buf);
    return mesh;
}

/// The --json report: the oracle's figures, the invariants (null for a mesh file), seconds.
nlohmann::ordered_json checkReport(const CompletenessReport& rep, const MeshInvariants& inv,
                                   bool fromMesh, double tMesh) {
    nlohmann::ordered_json j = completenessJson(rep);
    if (fromMesh) {
        j["invariants"] = nullptr;  // exact invariants need the exact mesh: mesh the scene
    } else {
        j["invariants"] = {{"ok", inv.ok()},
                           {"area_mismatches", inv.areaMismatches},
                           {"curves_not_on_edges", inv.curvesNotOnEdges},
                           {"degenerate_triangles", inv.degenerateTriangles},
                           {"t_junctions", inv.tJunctions},
                           {"small_angle_triangles", inv.smallAngleTriangles},
                           {"small_angle_excused", inv.smallAngleExcused},
                           {"visible_triangles", inv.visibleTriangles},
                           {"min_angle_degrees", inv.minAngleDegrees}};
    }
    j["seconds"]["mesh"] = tMesh;
    j["version"] = kVersion;
    return j;
}

/// The plain-text report: recall and precision per type, counts, invariants, and the listed
/// misses and spurious edges.
void printCheckTable(const CompletenessReport& rep, const MeshInvariants& inv, bool fromMesh,
                     const DiscontinuityMesh& mesh) {
    static const char* names[5] = {"d0", "ev", "ve", "eee", "all"};
    std::printf("%-5s %9s %9s %8s %9s %9s %9s\n", "type", "changes", "found", "recall", "edges",
                "real", "precision");
    for (int k = 0; k < 5; ++k) {
        const CompletenessCounts& c = rep.counts[k];
        std::printf("%-5s %9ld %9ld %8s %9ld %9ld %9s\n", names[k], c.changes, c.found,
                    ratioText(c.recall()).c_str(), c.edges, c.real,
                    ratioText(c.precision()).c_str());
    }
    std::printf(
        "%ld segments, %ld samples; %ld edges skipped (side points off the receiver); "
        "%.2f s recall, %.2f s precision\n",
        rep.segments, rep.samples, rep.skippedEdges, rep.secondsRecall, rep.secondsPrecision);
    std::printf("changes by kind (found/all):");
    for (int k = 0; k < CompletenessReport::kKinds; ++k)
        if (rep.changesByKind[k] > 0)
            std::printf(" %s %ld/%ld", CompletenessReport::kindNames[k], rep.foundByKind[k],
                        rep.changesByKind[k]);
    std::printf(
        "\nspurious edges in full shadow on both sides: ev %ld, ve %ld, eee %ld; EEE "
        "edges real only beyond the first step (chords): %ld, at up to %.2g of the "
        "receiver's diagonal\n",
        rep.counts[1].spuriousDark, rep.counts[2].spuriousDark, rep.counts[3].spuriousDark,
        rep.counts[3].real - rep.counts[3].realFirstStep, rep.eeeLargestStepRel);
    if (fromMesh) {
        std::printf("invariants: not checked (a mesh file; check the scene for them)\n");
    } else {
        std::printf(
            "invariants: %s (area mismatches %d, curves not on edges %d, degenerate "
            "triangles %d, T-junctions %d; smallest angle %.2f deg, %d below the "
            "bound of which %d excused)\n",
            inv.ok() ? "ok" : "FAILED", inv.areaMismatches, inv.curvesNotOnEdges,
            inv.degenerateTriangles, inv.tJunctions, inv.minAngleDegrees, inv.smallAngleTriangles,
            inv.smallAngleExcused);
    }
    for (const auto& m : rep.misses)
        std::printf("missed %s (%s) on %s between (%.6g %.6g %.6g) and (%.6g %.6g %.6g): %s\n",
                    names[CompletenessReport::index(m.type)], CompletenessReport::kindNames[m.kind],
                    mesh.polygons[m.polygon].name.c_str(), m.from[0], m.from[1], m.from[2], m.to[0],
                    m.to[1], m.to[2], m.change.c_str());
    for (const auto& s : rep.spurious)
        std::printf(
            "spurious %s%s on %s from (%.6g %.6g %.6g) to (%.6g %.6g %.6g): light %d "
            "light vertex %d light edge %d occluder %d occluder vertex %d occluder "
            "edge %d\n",
            names[CompletenessReport::index(s.type)], s.dark ? " (dark)" : "",
            mesh.polygons[s.polygon].name.c_str(), s.from[0], s.from[1], s.from[2], s.to[0],
            s.to[1], s.to[2], s.gen.light, s.gen.lightVertex, s.gen.lightEdge, s.gen.occluder,
            s.gen.occluderVertex, s.gen.occluderEdge);
}

/// `dmesh check`: the mesh, the oracle, then the report (JSON or text) on standard output.
void runCheck(CheckArgs& a) {
    CompletenessOptions& copt = a.copt;
    const bool quiet = a.out.quiet;
    copt.threads = a.opt.threads = a.limits.threads;
    copt.eeeSlackRel = a.opt.eeeTolerance;

    Progress progress(quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag = printingDiagnostics(quiet);
    MeshInvariants inv;
    bool fromMesh = false;
    for (const std::string& input : a.inputs)
        if (isMeshFile(input)) {
            if (a.inputs.size() > 1)
                throw UsageError(input + " is a mesh written by `dmesh mesh`: check it alone");
            fromMesh = true;
        }
    double tMesh = 0;
    const DiscontinuityMesh mesh = checkedMesh(a, fromMesh, progress, diag, inv, tMesh);
    progress.line("check  " + std::to_string(copt.segments) + " segments x " +
                  std::to_string(copt.samples) + " samples");
    const CompletenessReport rep =
        checkCompleteness(mesh, copt, [&](const char* s, double f) { progress.stage(s, f); });
    progress.disarm();  // the work is done: printing the report is not limited

    if (a.json)
        writeReport(std::cout, checkReport(rep, inv, fromMesh, tMesh));
    else
        printCheckTable(rep, inv, fromMesh, mesh);
    if (!fromMesh && !inv.ok()) throw InternalError("mesh invariants failed");
}

}  // namespace

Command addCheckCommand(CLI::App& dmesh) {
    auto a = std::make_shared<CheckArgs>();
    CompletenessOptions& c = a->copt;
    CLI::App* app = dmesh.add_subcommand(
        "check",
        "completeness oracle: recall, precision per type\n"
        "Meshes the scene (as `dmesh mesh` would; a mesh written by `dmesh mesh` is read as it "
        "is) and checks it against the completeness oracle. Recall: on random segments across "
        "the receivers, wherever the combinatorial structure of some light's visible part "
        "(which light edges, occluder edges and horizon bound it, and which meet at its "
        "corners) changes between two consecutive samples, a D0, EV, VE or EEE curve must cross "
        "the segment there (within one sample spacing). Precision: every EV, VE and EEE mesh "
        "edge must have different structures on its two sides (D0 edges are real by "
        "definition). Prints recall and precision per curve type and the exact mesh invariants "
        "(areas, curves on edges, degenerate triangles, T-junctions). EEE edges count as real "
        "when the structure changes within --eee-tolerance of the receiver's diagonal: they are "
        "chords of a conic.");
    addInputs(app, a->inputs, "SCENE",
              std::string(kSceneFilesHelp) + "; or one mesh OBJ written by `dmesh mesh`");
    app->add_flag("--json", a->json,
                  "print one JSON object: {\"recall\": {\"d0\", \"ev\", \"ve\", \"eee\", "
                  "\"all\"}, \"precision\": {...}, \"counts\", \"invariants\", \"misses\", "
                  "\"spurious\", ...}; a ratio with nothing to count is null")
        ->group(kGroupOutput);
    addOutput(app, a->out, "", "", false, "no progress (the report is still printed)");
    const char* oracle = "Oracle";
    addNumber(app, "--segments", c.segments, "N", "random segments over all receivers, by area",
              wholeIn(1, 10000000))
        ->group(oracle);
    addNumber(app, "--samples", c.samples, "N", "samples per segment", wholeIn(2, 100000000))
        ->group(oracle);
    addNumber(app, "--seed", c.seed, "S", "seed of the segments", wholeIn(0, 2e9))->group(oracle);
    addNumber(app, "--list", c.maxListed, "N",
              "list at most N missed changes and N spurious edges per type, with coordinates",
              wholeIn(0, 1000000))
        ->group(kGroupOutput);
    addMeshOptions(app, a->opt);
    a->limits.threads = c.threads;
    addLimits(app, a->limits, "worker threads (the result does not depend on it)");
    return {app, [a] { runCheck(*a); }};
}

}  // namespace dmesh::cli
