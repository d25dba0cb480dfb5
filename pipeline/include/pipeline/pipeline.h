// The stages in order, once for every caller (dmesh run, dmesh compare, the tests): mesh the
// scene exactly, refine the mesh a posteriori, check its invariants, solve radiosity, and render
// the solution (shaded, wire, reference and error images).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "mesher/mesher.h"
#include "pipeline/adaptive_mesh.h"
#include "solver/radiosity.h"
#include "viewer/camera.h"
#include "viewer/image.h"
#include "viewer/renderer.h"

namespace dmesh::pipeline {

/// The reference and error images take at most this many samples in the pixels of the
/// renderer's second pass (RenderOptions::edgeSamples): each is an exact direct-light evaluation.
constexpr int kReferenceEdgeSamples = 9;

/// What to render once the mesh is solved.
struct ViewOptions {
    RenderOptions render;            ///< samples, threads, line width, legend, error scale
    std::optional<double> exposure;  ///< stops for the shaded and reference images (default: auto)
};

/// The four images of a solved mesh, linear (shaded, reference) or display values (wire, error),
/// with the stats of their renderings.
struct Images {
    Image shaded, wire, reference, error;
    RenderStats shadedStats, wireStats, errorStats;  ///< errorStats: the reference's too
    double exposure = 0;  ///< stops used for shaded, reference and wire (given or automatic)
    double secondsSetup = 0, secondsRender = 0;
};

struct Options {
    MeshOptions mesh;
    /// A posteriori refinement (adaptive_mesh.h): with `adaptive` > 0, to that multiple of the
    /// mesh's nodes (a fixed factor, by absolute error x area); otherwise with `targetError` >
    /// 0, until no triangle's estimated relative error of the direct light is above it or the
    /// mesh has `maxNodes` nodes (0: `maxNodesFactor` times the nodes before refinement);
    /// `targetError` 0 and `adaptive` 0: none.
    double adaptive = 0;
    double targetError = 0.01;
    long maxNodes = 0;
    double maxNodesFactor = 20;
    /// With `targetError` and interreflection: rounds driven by the reflected light with
    /// interreflection after the direct ones, at most (AdaptiveOptions::indirectRounds).
    int indirectRounds = 2;
    SolveOptions solve;
    /// The camera, from the mesh (it may frame it); empty: no view stage.
    std::function<Camera(const DiscontinuityMesh&)> camera;
    ViewOptions view;
};

/// Seconds of each stage; every second of `mesh` is in one of its steps (with the mesher's own
/// steps in RunResult::firstStats).
struct Seconds {
    double mesh = 0, adaptive = 0, invariants = 0, solve = 0, view = 0;
};

struct RunResult {
    DiscontinuityMesh mesh;  ///< the final mesh (after any a posteriori refinement)
    MeshStats firstStats;    ///< the mesher's stats before any a posteriori refinement
    AdaptiveStats adaptive;  ///< rounds, inserted points (zero without refinement)
    MeshInvariants invariants;
    Solution solution;
    /// The solution came from the refinement's last round (the same mesh and solve options):
    /// the solve stage did not solve again, and the solution's seconds are in `adaptive`.
    bool solvedByRefinement = false;
    std::optional<Solution> refinementSolution;  ///< until the solve stage takes it
    Camera camera;                               ///< when viewed
    Images images;                               ///< when viewed
    Seconds seconds;
};

/// Called between the stages with the result so far (to write each output as it is ready, or
/// print a line); `log` gets a line as each stage starts.
struct Hooks {
    std::function<void(const std::string&)> log;
    std::function<void(RunResult&)> meshed;  ///< mesh, invariants and their seconds are set
    std::function<void(RunResult&)> solved;  ///< the solution is set
};

/// Renders a solved mesh: shaded (exposure `view.exposure` or automatic), wire at that exposure,
/// and error with the reference on the way. The render options' mode and progress are set here;
/// `progress` gets stages "render shaded", "render wire" and "render reference".
Images view(const DiscontinuityMesh& mesh, const Solution& solution, const Camera& camera,
            const ViewOptions& view, const ProgressFn& progress = {});

/// The whole pipeline on a loaded scene: mesh (RefinableMesh), a posteriori refinement when
/// `options.adaptive` > 0, the exact invariants (in the result: the caller judges them, before
/// the solve in `hooks.meshed`), solve,
/// and view when `options.camera` is set. Deterministic: the result does not depend on the
/// number of threads. `progress` gets every stage's progress (it may throw to stop).
RunResult run(const Scene& scene, const Options& options, Diagnostics& diag,
              const ProgressFn& progress = {}, const Hooks& hooks = {});

}  // namespace dmesh::pipeline
