// The leak comparison: the same scene on the discontinuity mesh and on a uniform mesh with the
// same node budget, solved alike, measured against the same exact reference.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "mesher/mesher.h"
#include "pipeline/adaptive_mesh.h"
#include "solver/radiosity.h"
#include "study/leak_metrics.h"
#include "study/uniform_mesher.h"

namespace dmesh {

struct CompareOptions {
    MeshOptions mesh;           ///< the discontinuity mesh
    double adaptiveFactor = 0;  ///< > 0: refine it a posteriori to this multiple of its nodes
    SolveOptions solve;         ///< both solves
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
    DiscontinuityMesh discontinuity, uniform;  ///< the uniform one at the first budget
    Solution discontinuitySolution, uniformSolution;
    ReferenceSamples reference;
    CompareEntry discontinuityEntry;
    AdaptiveStats adaptive;
    std::vector<CompareEntry> uniformEntries;  ///< one per budget, in order
};

/// Meshes `scene` both ways, solves both, and measures both against the reference (the shadow
/// leak band is one element size of the uniform mesh at the first budget wide). `log` gets
/// a line per step; `progress` the stages of the mesher and the solver (it may throw to stop).
CompareResult compareScene(const Scene& scene, const CompareOptions& options, Diagnostics& diag,
                           const std::function<void(const std::string&)>& log = {},
                           const ProgressFn& progress = {});

}  // namespace dmesh
