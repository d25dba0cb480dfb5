// The leak comparison: the same scene on the discontinuity mesh and on a uniform mesh with the
// same node budget, solved alike, measured against the same exact reference.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "mesher/mesher.h"
#include "pipeline/pipeline.h"
#include "solver/radiosity.h"
#include "study/leak_metrics.h"
#include "study/uniform_mesher.h"

namespace dmesh {

struct CompareOptions {
    /// The discontinuity mesh, exactly as `dmesh run` makes and solves it (mesh, a posteriori
    /// refinement, invariants, solve, and the view stage when `run.camera` is set); the uniform
    /// meshes are solved with `run.solve`.
    pipeline::Options run;
    MetricOptions metrics;
    std::vector<double> budgets{1.0};  ///< uniform meshes at these multiples of the DM's nodes
};

/// One mesh of the comparison and its figures.
struct CompareEntry {
    std::string name;   ///< "discontinuity" or "uniform" (xN for the sweep)
    double budget = 1;  ///< multiple of the discontinuity mesh's node count
    long nodes = 0, triangles = 0;
    double secondsMesh = 0, secondsSolve = 0;
    double elementSize = 0;  ///< uniform meshes: the grid spacing h
    MeshMetrics metrics;
};

struct CompareResult {
    /// The discontinuity side: `pipeline::run`'s result (mesh, solution, a posteriori
    /// refinement, invariants; camera and images when viewed).
    pipeline::RunResult discontinuity;
    DiscontinuityMesh uniform;  ///< the uniform mesh at the first budget
    Solution uniformSolution;
    ReferenceSamples reference;
    CompareEntry discontinuityEntry;
    std::vector<CompareEntry> uniformEntries;  ///< one per budget, in order
    bool interreflection = false;              ///< solved with bounces (else direct light only)
};

/// Meshes `scene` both ways, solves both, and measures both against the reference (the shadow
/// leak band is one element size of the uniform mesh at the first budget wide). `hooks` are
/// passed to `pipeline::run` for the discontinuity side (its `log` gets a line per step of the
/// whole comparison); `progress` gets the stages of the mesher and the solver (it may throw to
/// stop).
CompareResult compareScene(const Scene& scene, const CompareOptions& options, Diagnostics& diag,
                           const pipeline::Hooks& hooks = {}, const ProgressFn& progress = {});

}  // namespace dmesh
