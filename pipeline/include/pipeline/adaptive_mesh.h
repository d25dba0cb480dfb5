// A posteriori refinement of a discontinuity mesh by the exact direct light: points go where
// linear interpolation of the exact values is worst. The discontinuities are already edges, so
// the points only serve the smooth variation between them.
#pragma once

#include <vector>

#include "mesher/mesher.h"
#include "solver/radiosity.h"

namespace dmesh {

struct AdaptiveOptions {
    long targetNodes = 0;  ///< node budget: stop at this many nodes (0: no refinement)
    /// > 0: stop as soon as no visible triangle's estimated relative error is above it (the
    /// budget stays the safety bound); 0: refine until the budget, by absolute error x area.
    double targetError = 0;
    /// Relative errors are against max(E, floor x the brightest reflected direct light of the
    /// scene), so that umbrae do not divide by zero while dim penumbrae still count.
    double floorRel = 0.01;
    /// Triangles whose smallest altitude is below this fraction of the scene's diagonal are not
    /// refined for a relative target (about a pixel of a 512x512 view of the whole scene: a
    /// discontinuity that is not an edge of the mesh would otherwise take every round).
    double minSizeRel = 1e-3;
    int maxRounds = 12;    ///< rounds of (direct light, estimate, insert) at most
    double growth = 0.35;  ///< at most this fraction of the triangle count inserted a round
    int threads = 0;
};

struct AdaptiveStats {
    int rounds = 0;
    long inserted = 0;
    /// Per round: sum of |E(centroid) - interpolated| x area, and (with a relative target) the
    /// largest relative error over the triangles that may still be refined, before the round's
    /// insertions; after the last round the final estimate is appended to both.
    std::vector<double> estimatedError, largestRelativeError;
    bool reachedTarget = false;  ///< the last estimate is at most the target error
    bool reachedBudget = false;  ///< stopped at the node budget
    double seconds = 0;
};

/// Refines `mesh` by rounds: each round solves the direct light exactly at the nodes, evaluates
/// it exactly at every visible triangle's centroid, and inserts the centroids of the triangles
/// whose interpolation error is largest (relative error x area with a target error, absolute
/// error x area without), until the target error is met, the node budget is reached or a round
/// inserts nothing. Returns the plain mesh of the result. `progress` gets stage "adaptive" (it
/// may throw to stop).
DiscontinuityMesh refineByError(RefinableMesh& mesh, const AdaptiveOptions& options,
                                Diagnostics& diag, AdaptiveStats* stats = nullptr,
                                const ProgressFn& progress = {});

}  // namespace dmesh
