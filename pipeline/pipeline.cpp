#include "pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace dmesh::pipeline {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

/// The mesh stage: the exact mesh, its a posteriori refinement, its exact invariants (checked,
/// not judged: the caller decides). Sets r.mesh, r.firstStats, r.adaptive, r.invariants and their
/// seconds.
void meshStage(const Scene& scene, const Options& opt, Diagnostics& diag,
               const ProgressFn& progress, const Hooks& hooks, RunResult& r) {
    const auto t0 = Clock::now();
    auto say = [&](const std::string& s) {
        if (hooks.log) hooks.log(s);
    };
    say("mesh   curves, triangulation, refinement");
    RefinableMesh refinable(scene, opt.mesh, diag, progress);
    r.mesh = refinable.plain(progress);
    r.firstStats = r.mesh.stats;
    if (opt.adaptive > 0 || opt.targetError > 0) {
        AdaptiveOptions ao;
        const double nodes = double(r.mesh.nodes.size());
        ao.threads = opt.solve.threads;
        ao.solve = opt.solve;
        if (opt.adaptive <= 0) ao.indirectRounds = opt.indirectRounds;
        if (opt.adaptive > 0) {
            ao.targetNodes = std::lround(opt.adaptive * nodes);
            say("mesh   a posteriori refinement to " + std::to_string(ao.targetNodes) + " nodes");
        } else {
            ao.targetError = opt.targetError;
            ao.targetNodes =
                opt.maxNodes > 0 ? opt.maxNodes : std::lround(opt.maxNodesFactor * nodes);
            char buf[160];
            std::snprintf(buf, sizeof buf,
                          "mesh   a posteriori refinement to a relative error of %g (at most %ld "
                          "nodes)",
                          ao.targetError, ao.targetNodes);
            say(buf);
        }
        r.mesh = refineByError(refinable, ao, diag, &r.adaptive, progress, &r.refinementSolution);
    }
    r.seconds.adaptive = r.adaptive.seconds;
    const auto tInvariants = Clock::now();
    r.invariants = refinable.invariants(opt.mesh.minAngleDegrees, progress);
    r.seconds.invariants = since(tInvariants);
    r.mesh.stats.tJunctions = r.invariants.tJunctions;
    r.mesh.stats.secondsInvariants = r.seconds.invariants;
    r.mesh.stats.secondsRelease = refinable.release();
    r.seconds.mesh = since(t0);
}

}  // namespace

Images view(const DiscontinuityMesh& mesh, const Solution& solution, const Camera& camera,
            const ViewOptions& v, const ProgressFn& progress) {
    Images im;
    auto t0 = Clock::now();
    const SceneView sv(mesh, solution.radiosity, solution.irradiance);
    im.secondsSetup = since(t0);
    auto stage = [&](const char* name) {
        return [&progress, name](double f) {
            if (progress) progress(name, f);
        };
    };
    RenderOptions ro = v.render;
    ro.mode = RenderMode::Shaded;
    ro.progress = stage("render shaded");
    im.shaded = sv.render(camera, ro, &im.shadedStats);
    im.exposure = v.exposure ? *v.exposure : im.shadedStats.exposure;
    im.shadedStats.exposure = im.exposure;
    {
        RenderOptions wire = ro;
        wire.mode = RenderMode::Wire;
        wire.progress = stage("render wire");
        wire.autoExposure = false;
        wire.background = &im.shaded;  // lines over the shaded image, rendered once
        wire.exposure = im.exposure;
        im.wire = sv.render(camera, wire, &im.wireStats);
    }
    // One pass gives the error map and, on the way, the reference image.
    // The reference costs an exact direct-light evaluation per sample: at most 16 in the
    // pixels of the second pass (the error image compares shaded and reference at the same
    // samples, so it stays exact there).
    ro.mode = RenderMode::Error;
    ro.edgeSamples = std::min(ro.edgeSamples, kReferenceEdgeSamples);
    ro.progress = stage("render reference");
    im.error = sv.render(camera, ro, &im.errorStats, nullptr, &im.reference);
    im.errorStats.exposure = im.exposure;
    im.secondsRender = im.shadedStats.seconds + im.wireStats.seconds + im.errorStats.seconds;
    return im;
}

RunResult run(const Scene& scene, const Options& opt, Diagnostics& diag, const ProgressFn& progress,
              const Hooks& hooks) {
    RunResult r;
    meshStage(scene, opt, diag, progress, hooks, r);
    if (hooks.meshed) hooks.meshed(r);

    auto t0 = Clock::now();
    if (hooks.log) hooks.log("solve  direct light, form factors, gathering");
    if (r.refinementSolution) {
        // The refinement's last round solved this mesh with these options: the same solution.
        r.solution = std::move(*r.refinementSolution);
        r.refinementSolution.reset();
        r.solvedByRefinement = true;
    } else {
        r.solution = solveRadiosity(r.mesh, opt.solve, diag, progress);
    }
    r.seconds.solve = since(t0);
    if (hooks.solved) hooks.solved(r);

    if (!opt.camera) return r;
    t0 = Clock::now();
    r.camera = opt.camera(r.mesh);
    r.images = view(r.mesh, r.solution, r.camera, opt.view, progress);
    r.seconds.view = since(t0);
    return r;
}

}  // namespace dmesh::pipeline
