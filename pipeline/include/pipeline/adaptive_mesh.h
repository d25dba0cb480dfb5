// A posteriori refinement of a discontinuity mesh by the exact direct light: points go where
// linear interpolation of the exact values is worst. The discontinuities are already edges, so
// the points only serve the smooth variation between them.
#pragma once

#include <vector>

#include "mesher/mesher.h"
#include "solver/radiosity.h"

namespace dmesh {

struct AdaptiveOptions {
    long targetNodes = 0;  ///< stop at this many nodes (0: no a posteriori refinement)
    int maxRounds = 12;    ///< rounds of (direct light, estimate, insert) at most
    double growth = 0.35;  ///< at most this fraction of the triangle count inserted a round
    int threads = 0;
};

struct AdaptiveStats {
    int rounds = 0;
    long inserted = 0;
    std::vector<double> estimatedError;  ///< per round: sum of |E(centroid) - interpolated| * area
    double seconds = 0;
};

/// Refines `mesh` until it has about `targetNodes` nodes: each round solves the direct light
/// exactly at the nodes, evaluates it exactly at every visible triangle's centroid, and inserts
/// the centroids of the triangles whose interpolation error times area is largest. Returns the
/// plain mesh of the result. `progress` gets stage "adaptive" (it may throw to stop).
DiscontinuityMesh refineByError(RefinableMesh& mesh, const AdaptiveOptions& options,
                                Diagnostics& diag, AdaptiveStats* stats = nullptr,
                                const ProgressFn& progress = {});

}  // namespace dmesh
