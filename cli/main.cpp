// dmesh: the command line. Parses options and calls the stage libraries; the only place that
// catches errors and turns them into exit codes.
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mesher/mesher.h"
#include "mesher/scene.h"
#include "solver/mesh_reader.h"
#include "solver/radiosity.h"
#include "solver/solution_io.h"
#include "cli_common.h"

namespace dmesh::cli {
const char* kVersion = "0.1.0";
const char* kExitCodes =
    "Exit codes:\n"
    "  0   success\n"
    "  1   bad command line (including an unusable camera given as options)\n"
    "  2   bad input: unreadable or malformed scene, mesh, solution or camera file, or a\n"
    "      scene with no light\n"
    "  3   an output file could not be written (checked before any work starts; nothing\n"
    "      partial is left behind)\n"
    "  4   a resource bound was reached (--max-curves, --max-vertices, --time-limit)\n"
    "  70  internal error (a bug in dmesh: please report it with the scene)\n";
}  // namespace dmesh::cli

namespace {

using namespace dmesh;
using namespace dmesh::cli;

void printMainHelp() {
    std::cout << "dmesh " << kVersion
              << ": exact discontinuity meshing for radiosity\n\n"
                 "Usage: dmesh COMMAND [OPTIONS]\n\n"
                 "Commands:\n"
                 "  mesh SCENE.obj -o OUT.obj   discontinuity mesh of an OBJ/MTL scene\n"
                 "  solve MESH.obj -o OUT.ply   radiosity on a mesh written by `dmesh mesh`\n"
                 "  view SOLVED.ply -o IMG.png  render a solution (PNG or EXR)\n"
                 "  run SCENE.obj -o OUTDIR     mesh, solve and render in one go\n"
                 "  compare SCENE.obj -o OUTDIR discontinuity mesh against a uniform mesh: leaks\n"
                 "  check SCENE.obj             completeness oracle: recall, precision per type\n"
                 "  help [COMMAND]              this text, or a command's options\n\n"
                 "Options for every command:\n"
                 "  -h, --help      show help\n"
                 "  --version       print the version\n\n"
              << kExitCodes;
}

void printMeshHelp() {
    const MeshOptions d;
    std::cout
        << "Usage: dmesh mesh SCENE.obj -o OUT.obj [OPTIONS]\n\n"
           "Computes, in exact arithmetic, the D0 contact curves and the EV/VE/EEE critical\n"
           "curves of every light on every receiver, and a constrained Delaunay triangulation of\n"
           "each polygon along them. Writes OUT.obj (the mesh, grouped by polygon; curves as `l`\n"
           "lines in groups d0, ev, ve, eee), OUT.mtl and OUT.json (counts, invariants, seconds).\n\n"
           "Options:\n"
           "  -o, --output PATH        output OBJ (required)\n"
           "  --max-edge L             longest mesh edge in scene units (default: --max-edge-rel\n"
           "                           times the scene's bounding-box diagonal)\n"
           "  --max-edge-rel F         longest edge relative to the scene diagonal (default "
        << d.maxEdgeRelative
        << ")\n"
           "  --min-angle DEG          smallest triangle angle, at most 20.7 (default "
        << d.minAngleDegrees
        << ")\n"
           "  --min-feature F          size floor of the angle refinement, relative to the longest\n"
           "                           edge: shorter triangles are not split for their angle\n"
           "                           (default "
        << d.minFeatureRelative
        << ")\n"
           "  --no-refine              no quality refinement: the bare constrained triangulation\n"
           "  --no-curves              outlines only, no curves (the size of the same receivers\n"
           "                           refined with nothing to follow)\n"
           "  --max-curves N           stop past N curves (default "
        << d.maxCurves
        << ")\n"
           "  --max-vertices N         stop past N mesh vertices (default "
        << d.maxVertices
        << ")\n"
           "  --eee-tolerance F        largest deviation of an EEE polyline from its conic,\n"
           "                           relative to the receiver's diagonal (default "
        << d.eeeTolerance
        << ")\n"
           "  --no-check               skip the exact invariant check (areas, curves on edges,\n"
           "                           degenerate triangles, T-junctions)\n"
           "  --threads N              threads for the receivers, 0 for all cores (default); the\n"
           "                           mesh does not depend on it\n"
           "  --time-limit S          stop (exit code 4) when a stage is still running after S s\n"
           "  -q, --quiet              print errors only\n"
           "  -h, --help               this text\n\n"
        << kExitCodes;
}

void printSolveHelp() {
    const SolveOptions d;
    std::cout
        << "Usage: dmesh solve MESH.obj -o OUT.ply [OPTIONS]\n\n"
           "Solves radiosity on a discontinuity mesh written by `dmesh mesh`: exact direct light\n"
           "at every node (the visible part of each light by backprojection, Lambert's formula),\n"
           "then interreflection by gathering from source patches (form factors with Embree\n"
           "shadow rays), iterated until the largest relative change is below the tolerance.\n"
           "Writes OUT.ply (binary; per-node radiosity B and direct irradiance, W/m^2, float),\n"
           "OUT.obj (per-vertex display colours) and OUT.json (counts, rays, residuals, energy\n"
           "balance, seconds).\n\n"
           "Options:\n"
           "  -o, --output PATH        output PLY (required)\n"
           "  --direct exact|sampled   direct light by backprojection (default) or by stratified\n"
           "                           shadow rays times the unoccluded form factor\n"
           "  --direct-rays N          shadow rays per node and light when sampled (default "
        << d.directRays
        << ")\n"
           "  --gather-rays N          shadow rays per node and patch (default "
        << d.gatherRays
        << ")\n"
           "  --patch-size L           longest source-patch edge in scene units\n"
           "  --patch-size-rel F       ... relative to the scene diagonal (default "
        << d.patchSizeRel
        << ")\n"
           "  --bounces N              gathering iterations at most; 0: direct light only\n"
           "                           (default "
        << d.maxBounces
        << ")\n"
           "  --tolerance T            stop when no node changes by more than T relative\n"
           "                           (default "
        << d.tolerance
        << ")\n"
           "  --threads N              worker threads, 0 for all cores (default 0); the result\n"
           "                           does not depend on it\n"
           "  --seed S                 seed of the stratified jitter (default "
        << d.seed
        << ")\n"
           "  --ray-benchmark N        also measure Embree's raw occlusion throughput with N rays\n"
           "                           (reported in OUT.json as raw_rays_per_second)\n"
           "  --time-limit S          stop (exit code 4) when a stage is still running after S s\n"
           "  -q, --quiet              print errors only\n"
           "  -h, --help               this text\n\n"
        << kExitCodes;
}

int runMesh(const std::vector<std::string>& args) {
    MeshOptions opt;
    std::string input, output;
    bool quiet = false;
    double timeLimit = 0;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= args.size()) throw UsageError(a + " expects a value");
            return args[++i].c_str();
        };
        if (a == "-h" || a == "--help") {
            printMeshHelp();
            return kExitOk;
        } else if (a == "-o" || a == "--output") {
            output = value();
        } else if (parseMeshOption(a, value, opt)) {
        } else if (a == "--threads") {
            opt.threads = parseCount(a, value(), 0, 4096);
        } else if (a == "--no-check") {
            opt.checkInvariants = false;
        } else if (a == "--time-limit") {
            timeLimit = parseNumber(a, value());
            if (timeLimit <= 0) throw UsageError("--time-limit must be positive");
        } else if (a == "-q" || a == "--quiet") {
            quiet = true;
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option " + a + " (see dmesh mesh --help)");
        } else if (input.empty()) {
            input = a;
        } else {
            throw UsageError("unexpected argument '" + a + "'");
        }
    }
    if (input.empty()) throw UsageError("no scene given (see dmesh mesh --help)");
    if (output.empty()) throw UsageError("no output given: -o OUT.obj");
    // Before any work: a run of minutes must not end at an unwritable output.
    checkOutputFiles({output, withExtension(output, ".mtl"), withExtension(output, ".json")});

    Progress progress(quiet);
    progress.setTimeLimit(timeLimit);
    Diagnostics diag;
    diag.sink = [&](const std::string& w) {
        if (!quiet) std::fprintf(stderr, "%s\n", w.c_str());
    };
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    progress.line("load   " + input);
    LoadOptions loadOptions;
    loadOptions.progress = [&](double f) { progress.stage("load", f); };
    Scene scene = loadScene(input, diag, loadOptions);
    const double tLoad = std::chrono::duration<double>(Clock::now() - t0).count();
    {
        char buf[160];
        std::snprintf(buf, sizeof buf, "load   %zu faces, %zu vertices, %.2f s",
                      scene.faces.size(), scene.positions.size(), tLoad);
        progress.line(buf);
    }
    progress.line("mesh   curves, triangulation, refinement");
    MeshInvariants inv;
    DiscontinuityMesh mesh = meshScene(scene, opt, diag, opt.checkInvariants ? &inv : nullptr,
                                       [&](const char* s, double f) { progress.stage(s, f); });
    mesh.stats.secondsLoad = tLoad;
    const MeshStats& st = mesh.stats;
    {
        char buf[600];
        std::snprintf(buf, sizeof buf,
                      "mesh   %d polygons (%d lights): curves d0 %d, ev %d, ve %d, eee %d (hidden "
                      "pieces removed: %.3g of %.3g in length); %d vertices, %d nodes, %d "
                      "triangles\n"
                      "       seconds: exact scene %.2f, contacts %.2f, events %.2f, "
                      "triangulation %.2f, refinement %.2f, exchange %.2f, invariants %.2f, "
                      "nodes %.2f",
                      st.polygons, st.lights, st.curvesD0, st.curvesEV, st.curvesVE, st.curvesEEE,
                      st.curveLengthRemoved, st.curveLengthTotal, st.vertices,
                      st.nodes, st.triangles, st.secondsExactScene, st.secondsContacts,
                      st.secondsEvents, st.secondsTriangulation, st.secondsRefinement,
                      st.secondsExchange, st.secondsInvariants, st.secondsNodes);
        progress.line(buf);
    }
    if (opt.checkInvariants && !inv.ok()) {
        std::fprintf(stderr,
                     "dmesh: internal error: mesh invariants failed (area mismatches %d, curves "
                     "not on edges %d, degenerate triangles %d, T-junctions %d, small angles "
                     "%d of which excused %d)\n",
                     inv.areaMismatches, inv.curvesNotOnEdges, inv.degenerateTriangles,
                     inv.tJunctions, inv.smallAngleTriangles, inv.smallAngleExcused);
        return kExitInternal;
    }
    nlohmann::ordered_json extra = {{"scene", relativeToFolderOf(input, output)},
                                    {"version", kVersion},
                                    {"seconds_load", tLoad},
                                    {"warnings", diag.warnings.size()}};
    t0 = Clock::now();
    mesh.stats.secondsTotal = progress.elapsed();
    writeMeshObj(mesh, output, opt.checkInvariants ? &inv : nullptr, extra.dump(),
                 [&](const char* s, double f) { progress.stage(s, f); });
    progress.disarm();  // the output is complete: no time limit from here on
    char buf[200];
    std::snprintf(buf, sizeof buf, "write  %s (%.2f s)\ndone   %.2f s in all", output.c_str(),
                  std::chrono::duration<double>(Clock::now() - t0).count(), progress.elapsed());
    progress.line(buf);
    return kExitOk;
}

int runSolve(const std::vector<std::string>& args) {
    SolveOptions opt;
    std::string input, output;
    bool quiet = false;
    double timeLimit = 0;
    long rayBenchmark = 0;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= args.size()) throw UsageError(a + " expects a value");
            return args[++i].c_str();
        };
        if (a == "-h" || a == "--help") {
            printSolveHelp();
            return kExitOk;
        } else if (a == "-o" || a == "--output") {
            output = value();
        } else if (a == "--direct") {
            const std::string v = value();
            if (v == "exact")
                opt.direct = DirectMethod::Exact;
            else if (v == "sampled")
                opt.direct = DirectMethod::Sampled;
            else
                throw UsageError("--direct expects exact or sampled, got '" + v + "'");
        } else if (a == "--direct-rays") {
            opt.directRays = parseCount(a, value(), 1, 1 << 20);
        } else if (a == "--gather-rays") {
            opt.gatherRays = parseCount(a, value(), 1, 1 << 16);
        } else if (a == "--patch-size") {
            opt.patchSize = parseNumber(a, value());
            if (opt.patchSize <= 0) throw UsageError("--patch-size must be positive");
        } else if (a == "--patch-size-rel") {
            opt.patchSizeRel = parseNumber(a, value());
            if (opt.patchSizeRel <= 0) throw UsageError("--patch-size-rel must be positive");
        } else if (a == "--bounces") {
            opt.maxBounces = parseCount(a, value(), 0, 100000);
        } else if (a == "--tolerance") {
            opt.tolerance = parseNumber(a, value());
            if (opt.tolerance <= 0) throw UsageError("--tolerance must be positive");
        } else if (a == "--threads") {
            opt.threads = parseCount(a, value(), 0, 4096);
        } else if (a == "--seed") {
            opt.seed = uint64_t(parseCount(a, value(), 0, 2000000000));
        } else if (a == "--ray-benchmark") {
            rayBenchmark = parseCount(a, value(), 1, 2000000000);
        } else if (a == "--time-limit") {
            timeLimit = parseNumber(a, value());
            if (timeLimit <= 0) throw UsageError("--time-limit must be positive");
        } else if (a == "-q" || a == "--quiet") {
            quiet = true;
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option " + a + " (see dmesh solve --help)");
        } else if (input.empty()) {
            input = a;
        } else {
            throw UsageError("unexpected argument '" + a + "'");
        }
    }
    if (input.empty()) throw UsageError("no mesh given (see dmesh solve --help)");
    if (output.empty()) throw UsageError("no output given: -o OUT.ply");
    {
        const std::string obj = withExtension(output, ".obj");
        const std::string json = withExtension(output, ".json");
        if (obj == output || json == output)
            throw OutputError("cannot write " + output +
                              ": the solution's OBJ and JSON would overwrite it (use a .ply name)");
        checkOutputFiles({output, obj, json});
    }

    Progress progress(quiet);
    progress.setTimeLimit(timeLimit);
    Diagnostics diag;
    diag.sink = [&](const std::string& w) {
        if (!quiet) std::fprintf(stderr, "%s\n", w.c_str());
    };
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    progress.line("read   " + input);
    const DiscontinuityMesh mesh =
        readMeshObj(input, diag, [&](double f) { progress.stage("read", f); });
    const double tRead = std::chrono::duration<double>(Clock::now() - t0).count();
    char buf[600];
    std::snprintf(buf, sizeof buf, "read   %zu polygons, %zu nodes, %zu triangles, %.2f s",
                  mesh.polygons.size(), mesh.nodes.size(), mesh.triangles.size(), tRead);
    progress.line(buf);
    Solution sol =
        solveRadiosity(mesh, opt, diag, [&](const char* s, double f) { progress.stage(s, f); });
    sol.stats.secondsRead = tRead;
    const SolveStats& st = sol.stats;
    const double gatherRate = st.secondsFormFactors > 0 ? st.gatherRays / st.secondsFormFactors : 0;
    std::snprintf(buf, sizeof buf,
                  "solve  %d nodes, %d patches, %lld pairs; direct %s %.2f s (%.0f nodes/s); "
                  "form factors %.2f s (%lld rays, %.3g rays/s)\n"
                  "       %d iterations, last change %.2g%s; emitted %.4g W, radiosity %.4g W "
                  "(green channel)\n"
                  "       seconds: setup %.2f, direct %.2f, form factors %.2f, iterations %.2f",
                  st.nodes, st.patches, (long long)st.pairs,
                  opt.direct == DirectMethod::Exact ? "exact" : "sampled", st.secondsDirect,
                  st.secondsDirect > 0 ? st.nodes / st.secondsDirect : 0.0, st.secondsFormFactors,
                  (long long)st.gatherRays, gatherRate, st.iterations,
                  st.residuals.empty() ? 0.0 : st.residuals.back(),
                  st.converged ? " (converged)" : " (NOT converged)", st.emittedPower[1],
                  st.radiosityPower[1], st.secondsSetup, st.secondsDirect, st.secondsFormFactors,
                  st.secondsIterations);
    progress.line(buf);
    for (size_t k = 0; k < st.residuals.size(); ++k) {
        std::snprintf(buf, sizeof buf, "gather iteration %3zu: largest relative change %.3e", k + 1,
                      st.residuals[k]);
        progress.line(buf);
    }
    std::ostringstream extra;
    extra.precision(6);
    extra << "{\"version\": \"" << kVersion << "\", \"seconds_read\": " << tRead
          << ", \"warnings\": " << diag.warnings.size();
    if (rayBenchmark > 0) {
        const auto tBench = Clock::now();
        const double raw = rawOcclusionRaysPerSecond(mesh, rayBenchmark, opt.threads, opt.seed);
        extra << ", \"seconds_ray_benchmark\": "
              << std::chrono::duration<double>(Clock::now() - tBench).count();
        extra << ", \"raw_rays_per_second\": " << raw << ", \"gather_to_raw_ratio\": "
              << (raw > 0 ? gatherRate / raw : 0);
        std::snprintf(buf, sizeof buf, "bench  raw Embree occlusion %.3g rays/s; gather at %.2f of it",
                      raw, raw > 0 ? gatherRate / raw : 0);
        progress.line(buf);
    }
    extra << "}";
    t0 = Clock::now();
    sol.stats.secondsCommand = progress.elapsed();
    writeSolution(mesh, sol, opt, output, relativeToFolderOf(input, output), extra.str());
    progress.disarm();  // the output is complete: no time limit from here on
    std::snprintf(buf, sizeof buf, "write  %s (%.2f s)\ndone   %.2f s in all", output.c_str(),
                  std::chrono::duration<double>(Clock::now() - t0).count(), progress.elapsed());
    progress.line(buf);
    return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    try {
        if (args.empty() || args[0] == "-h" || args[0] == "--help") {
            printMainHelp();
            return args.empty() ? kExitUsage : kExitOk;
        }
        if (args[0] == "--version") {
            std::cout << "dmesh " << kVersion << "\n";
            return kExitOk;
        }
        const std::string cmd = args[0];
        std::vector<std::string> rest(args.begin() + 1, args.end());
        if (cmd == "help") {
            if (!rest.empty() && rest[0] == "mesh")
                printMeshHelp();
            else if (!rest.empty() && rest[0] == "solve")
                printSolveHelp();
            else if (!rest.empty() && rest[0] == "view")
                printViewHelp();
            else if (!rest.empty() && rest[0] == "run")
                printRunHelp();
            else if (!rest.empty() && rest[0] == "compare")
                printCompareHelp();
            else if (!rest.empty() && rest[0] == "check")
                printCheckHelp();
            else
                printMainHelp();
            return kExitOk;
        }
        if (cmd == "mesh") return runMesh(rest);
        if (cmd == "solve") return runSolve(rest);
        if (cmd == "view") return runView(rest);
        if (cmd == "run") return runRun(rest);
        if (cmd == "compare") return runCompare(rest);
        if (cmd == "check") return runCheck(rest);
        throw UsageError("unknown command '" + cmd + "' (see dmesh --help)");
    } catch (const UsageError& e) {
        std::fprintf(stderr, "dmesh: %s\n", e.what());
        return kExitUsage;
    } catch (const SceneError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitInput;
    } catch (const OutputError& e) {
        std::fprintf(stderr, "dmesh: %s\n", e.what());
        return kExitOutput;
    } catch (const LimitError& e) {
        std::fprintf(stderr, "dmesh: %s\n", e.what());
        return kExitLimit;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "dmesh: out of memory (lower --max-vertices or raise --max-edge)\n");
        return kExitLimit;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dmesh: internal error: %s\n", e.what());
        return kExitInternal;
    }
}
