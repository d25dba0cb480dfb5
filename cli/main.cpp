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
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "core/scene.h"
#include "io/mesh_obj_reader.h"
#include "io/mesh_obj_writer.h"
#include "io/scene_load.h"
#include "io/solution_ply.h"
#include "mesher/mesher.h"
#include "options.h"
#include "solver/radiosity.h"

namespace dmesh::cli {
const char* kVersion = "0.1.0";
}  // namespace dmesh::cli

namespace {

using namespace dmesh;
using namespace dmesh::cli;

/// `dmesh mesh`: its options, then the work.
struct MeshArgs {
    MeshOptions opt;
    std::vector<std::string> inputs;
    OutputArgs out;
    Limits limits;
};

void runMesh(MeshArgs& a) {
    MeshOptions& opt = a.opt;
    const std::string& input = a.inputs.at(0);
    const std::string& output = a.out.path;
    const bool quiet = a.out.quiet;
    opt.threads = a.limits.threads;
    opt.freeExact = false;  // the process ends once the mesh is written
    // Before any work: a run of minutes must not end at an unwritable output.
    checkOutputFiles({output, withExtension(output, ".mtl"), withExtension(output, ".json")});

    Progress progress(quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag = printingDiagnostics(quiet);
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    progress.line("load   " + sceneFilesText(a.inputs));
    LoadOptions loadOptions;
    loadOptions.progress = [&](double f) { progress.stage("load", f); };
    Scene scene = loadScenes(a.inputs, diag, loadOptions);
    const double tLoad = std::chrono::duration<double>(Clock::now() - t0).count();
    {
        char buf[160];
        std::snprintf(buf, sizeof buf, "load   %zu faces, %zu vertices, %.2f s", scene.faces.size(),
                      scene.positions.size(), tLoad);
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
        std::snprintf(
            buf, sizeof buf,
            "mesh   %d polygons (%d lights): curves d0 %d, ev %d, ve %d, eee %d (hidden "
            "pieces removed: %.3g of %.3g in length); %d vertices, %d nodes, %d "
            "triangles\n"
            "       seconds: exact scene %.2f, contacts %.2f, events %.2f, clipping %.2f, "
            "triangulation %.2f, refinement %.2f, exchange %.2f, invariants %.2f, "
            "nodes %.2f, release %.2f",
            st.polygons, st.lights, st.curvesD0, st.curvesEV, st.curvesVE, st.curvesEEE,
            st.curveLengthRemoved, st.curveLengthTotal, st.vertices, st.nodes, st.triangles,
            st.secondsExactScene, st.secondsContacts, st.secondsEvents, st.secondsClipping,
            st.secondsTriangulation, st.secondsRefinement, st.secondsExchange, st.secondsInvariants,
            st.secondsNodes, st.secondsRelease);
        progress.line(buf);
    }
    if (opt.checkInvariants && !inv.ok()) {
        char buf[300];
        std::snprintf(buf, sizeof buf,
                      "mesh invariants failed (area mismatches %d, curves not on edges %d, "
                      "degenerate triangles %d, T-junctions %d, small angles %d of which "
                      "excused %d)",
                      inv.areaMismatches, inv.curvesNotOnEdges, inv.degenerateTriangles,
                      inv.tJunctions, inv.smallAngleTriangles, inv.smallAngleExcused);
        throw InternalError(buf);
    }
    nlohmann::ordered_json extra = {{"scene", relativeToFolderOf(input, output)},
                                    {"scenes", relativeScenePaths(a.inputs, output)},
                                    {"version", kVersion},
                                    {"seconds_load", tLoad},
                                    {"warnings", diag.warnings.size()}};
    t0 = Clock::now();
    mesh.stats.secondsTotal = progress.elapsed();
    writeMeshObj(mesh, output, opt.checkInvariants ? &inv : nullptr, extra,
                 [&](const char* s, double f) { progress.stage(s, f); });
    progress.disarm();  // the output is complete: no time limit from here on
    char buf[200];
    std::snprintf(buf, sizeof buf, "write  %s (%.2f s)\ndone   %.2f s in all", output.c_str(),
                  std::chrono::duration<double>(Clock::now() - t0).count(), progress.elapsed());
    progress.line(buf);
}

/// `dmesh solve`.
struct SolveArgs {
    SolveOptions opt;
    std::string input;
    OutputArgs out;
    Limits limits;
    long rayBenchmark = 0;
};

void runSolve(SolveArgs& a) {
    SolveOptions& opt = a.opt;
    const std::string& input = a.input;
    const std::string& output = a.out.path;
    const bool quiet = a.out.quiet;
    const long rayBenchmark = a.rayBenchmark;
    opt.threads = a.limits.threads;
    {
        const std::string obj = withExtension(output, ".obj");
        const std::string json = withExtension(output, ".json");
        if (obj == output || json == output)
            throw OutputError("cannot write " + output +
                              ": the solution's OBJ and JSON would overwrite it (use a .ply name)");
        checkOutputFiles({output, obj, json});
    }

    Progress progress(quiet);
    progress.setTimeLimit(a.limits.timeLimit);
    Diagnostics diag = printingDiagnostics(quiet);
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
    nlohmann::ordered_json extra = {
        {"version", kVersion}, {"seconds_read", tRead}, {"warnings", diag.warnings.size()}};
    if (rayBenchmark > 0) {
        const auto tBench = Clock::now();
        const double raw = rawOcclusionRaysPerSecond(mesh, rayBenchmark, opt.threads, opt.seed);
        extra["seconds_ray_benchmark"] =
            std::chrono::duration<double>(Clock::now() - tBench).count();
        extra["raw_rays_per_second"] = raw;
        extra["gather_to_raw_ratio"] = raw > 0 ? gatherRate / raw : 0.0;
        std::snprintf(buf, sizeof buf,
                      "bench  raw Embree occlusion %.3g rays/s; gather at %.2f of it", raw,
                      raw > 0 ? gatherRate / raw : 0);
        progress.line(buf);
    }
    t0 = Clock::now();
    sol.stats.secondsCommand = progress.elapsed();
    writeSolution(mesh, sol, opt, output, relativeToFolderOf(input, output), extra);
    progress.disarm();  // the output is complete: no time limit from here on
    std::snprintf(buf, sizeof buf, "write  %s (%.2f s)\ndone   %.2f s in all", output.c_str(),
                  std::chrono::duration<double>(Clock::now() - t0).count(), progress.elapsed());
    progress.line(buf);
}

}  // namespace

namespace dmesh::cli {

Command addMeshCommand(CLI::App& dmesh) {
    auto a = std::make_shared<MeshArgs>();
    CLI::App* app = dmesh.add_subcommand(
        "mesh",
        "discontinuity mesh of a scene (OBJ/MTL, glTF, ...)\n"
        "Computes, in exact arithmetic, the D0 contact curves and the EV/VE/EEE critical curves "
        "of every light on every receiver, and a constrained Delaunay triangulation of each "
        "polygon along them. Writes OUT.obj (the mesh, grouped by polygon; curves as `l` lines "
        "in groups d0, ev, ve, eee), OUT.mtl and OUT.json (counts, invariants, seconds).");
    addInputs(app, a->inputs, "SCENE", kSceneFilesHelp);
    addOutput(app, a->out, "OUT.obj", "output OBJ; OUT.mtl and OUT.json are written beside it");
    addMeshOptions(app, a->opt);
    addFlag(app, "--no-check",
            "skip the exact invariant check (areas, curves on edges, degenerate triangles, "
            "T-junctions)",
            [opt = &a->opt] { opt->checkInvariants = false; })
        ->group(kGroupMeshing);
    a->limits.threads = a->opt.threads;
    addLimits(app, a->limits, "threads for the receivers (the mesh does not depend on it)");
    return {app, [a] { runMesh(*a); }};
}

Command addSolveCommand(CLI::App& dmesh) {
    auto a = std::make_shared<SolveArgs>();
    SolveOptions& opt = a->opt;
    CLI::App* app = dmesh.add_subcommand(
        "solve",
        "radiosity on a mesh written by `dmesh mesh`\n"
        "Solves radiosity on a discontinuity mesh written by `dmesh mesh`: exact direct light at "
        "every node (the visible part of each light by backprojection, Lambert's formula), then "
        "interreflection by gathering from source patches (form factors with Embree shadow "
        "rays), iterated until the largest relative change is below the tolerance. Writes "
        "OUT.ply (binary; per-node radiosity B and direct irradiance, W/m^2, float), OUT.obj "
        "(per-vertex display colours) and OUT.json (counts, rays, residuals, energy balance, "
        "seconds).");
    addInput(app, a->input, "MESH", "a mesh OBJ written by `dmesh mesh`");
    addOutput(app, a->out, "OUT.ply", "output PLY; OUT.obj and OUT.json are written beside it");
    const char* solver = "Solver";
    addChoice(app, "--direct", "exact|sampled",
              "direct light by backprojection (exact, the default) or by stratified shadow rays "
              "times the unoccluded form factor (sampled)",
              {"exact", "sampled"},
              [&opt](const std::string& v) {
                  opt.direct = v == "exact" ? DirectMethod::Exact : DirectMethod::Sampled;
              })
        ->group(solver);
    addNumber(app, "--direct-rays", opt.directRays, "N",
              "shadow rays per node and light when sampled", wholeIn(1, 1 << 20))
        ->group(solver);
    addNumber(app, "--gather-rays", opt.gatherRays, "N", "shadow rays per node and patch",
              wholeIn(1, 1 << 16))
        ->group(solver);
    addNumber(app, "--patch-size", opt.patchSize, "L",
              "longest source-patch edge in scene units (default: --patch-size-rel)", positive(),
              false)
        ->group(solver);
    addNumber(app, "--patch-size-rel", opt.patchSizeRel, "F",
              "longest source-patch edge relative to the scene's diagonal", positive())
        ->group(solver);
    addNumber(app, "--near-field", opt.nearField, "F",
              "split a source patch nearer to a node than F times its diameter, recursively, "
              "for that node (creases, contacts); 0: fixed samples only",
              between(0, 100))
        ->group(solver);
    addNumber(app, "--bounces", opt.maxBounces, "N",
              "gathering iterations at most; 0: direct light only", wholeIn(0, 100000))
        ->group(solver);
    addNumber(app, "--tolerance", opt.tolerance, "T",
              "stop when no node changes by more than T relative", positive())
        ->group(solver);
    addNumber(app, "--seed", opt.seed, "S", "seed of the stratified jitter", wholeIn(0, 2e9))
        ->group(solver);
    addNumber(app, "--ray-benchmark", a->rayBenchmark, "N",
              "also measure Embree's raw occlusion throughput with N rays (reported in "
              "OUT.json as raw_rays_per_second)",
              wholeIn(1, 2e9), false)
        ->group(solver);
    a->limits.threads = opt.threads;
    addLimits(app, a->limits, "worker threads (the result does not depend on it)");
    return {app, [a] { runSolve(*a); }};
}

}  // namespace dmesh::cli

namespace {

/// " (see dmesh COMMAND --help)" for the command being parsed.
std::string seeHelp(const CLI::App& dmesh) {
    const auto subs = dmesh.get_subcommands();
    return " (see dmesh " + (subs.empty() ? std::string() : subs.front()->get_name() + " ") +
           "--help)";
}

/// The arguments CLI11 left over: an unknown option, command or extra argument.
void rejectExtras(const CLI::App& app, const std::string& command) {
    const std::vector<std::string> extra = app.remaining();
    if (extra.empty()) return;
    const std::string& x = extra.front();
    const std::string see = " (see dmesh " + (command.empty() ? "" : command + " ") + "--help)";
    if (x.size() > 1 && x[0] == '-' && !readNumber(x))
        throw UsageError("unknown option " + x + see);
    if (command.empty()) throw UsageError("unknown command '" + x + "'" + see);
    throw UsageError("unexpected argument '" + x + "'" + see);
}

}  // namespace

int main(int argc, char** argv) {
    try {
        CLI::App app(
            "dmesh " + std::string(kVersion) + ": exact discontinuity meshing for radiosity",
            "dmesh");
        app.formatter(std::make_shared<HelpFormatter>());
        app.set_help_flag("-h,--help", "print this help and exit");
        app.footer(exitCodesHelp());
        app.allow_extras();  // reported by rejectExtras, in dmesh's words
        app.require_subcommand(0, 1);
        app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
        app.set_version_flag("--version", "dmesh " + std::string(kVersion), "print the version");
        std::vector<Command> commands = {
            addMeshCommand(app),    addSolveCommand(app), addViewCommand(app),  addRunCommand(app),
            addCompareCommand(app), addCheckCommand(app), addExportCommand(app)};
        CLI::App* help = app.add_subcommand("help", "this text, or a command's options");
        for (const Command& c : commands) c.app->group("Commands");
        help->group("Commands");
        std::string helpTopic;
        help->add_option("COMMAND", helpTopic, "the command to describe")->type_name("");

        if (argc < 2) {
            std::cout << app.help();
            return kExitUsage;
        }
        try {
            app.parse(argc, argv);
        } catch (const CLI::CallForHelp&) {
            std::cout << app.help();  // the help of the command being parsed
            return kExitOk;
        } catch (const CLI::CallForAllHelp&) {
            std::cout << app.help();
            return kExitOk;
        } catch (const CLI::CallForVersion& e) {
            std::cout << e.what() << "\n";
            return kExitOk;
        } catch (const CLI::ParseError& e) {
            // A typo first: an unknown option often explains the error that follows it.
            rejectExtras(app, "");
            for (const CLI::App* sub : app.get_subcommands()) rejectExtras(*sub, sub->get_name());
            throw UsageError(e.what() + seeHelp(app));
        }
        rejectExtras(app, "");
        if (help->parsed()) {
            rejectExtras(*help, "help");
            if (helpTopic.empty()) {
                std::cout << app.get_formatter()->make_help(&app, "dmesh",
                                                            CLI::AppFormatMode::Normal);
                return kExitOk;
            }
            for (const Command& c : commands)
                if (c.app->get_name() == helpTopic) {
                    std::cout << c.app->help("dmesh");
                    return kExitOk;
                }
            throw UsageError("unknown command '" + helpTopic + "' (see dmesh --help)");
        }
        for (const Command& c : commands)
            if (c.app->parsed()) {
                rejectExtras(*c.app, c.app->get_name());
                c.run();
                return kExitOk;
            }
        std::cout << app.help();  // options only, no command
        return kExitUsage;
    } catch (const UsageError& e) {
        std::fprintf(stderr, "dmesh: %s\n", e.what());
        return kExitUsage;
    } catch (const InputError& e) {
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
    } catch (const InternalError& e) {
        std::fprintf(stderr, "dmesh: internal error: %s\n", e.what());
        return kExitInternal;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dmesh: internal error: %s\n", e.what());
        return kExitInternal;
    }
}
