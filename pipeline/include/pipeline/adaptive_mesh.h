// A posteriori refinement of a discontinuity mesh by the exact direct light: points go where
// linear interpolation of the exact values is worst. The discontinuities are already edges, so
// the points only serve the smooth variation between them.
#pragma once

#include <optional>
#include <vector>

#include "mesher/mesher.h"
#include "solver/radiosity.h"

namespace dmesh {

struct AdaptiveOptions {
    static SolveOptions directOnly() {
        SolveOptions so;
        so.maxBounces = 0;
        return so;
    }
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
    int maxRounds = 12;  ///< rounds of (direct light, estimate, insert) at most
    /// With a relative target and interreflection (solve.maxBounces > 0): after the direct
    /// rounds, at most this many rounds driven by the whole reflected light (a solve with
    /// interreflection, the irradiance gathered at each centroid by the solver's probes).
    int indirectRounds = 0;
    /// Shadow rays per (node, patch) of the indirect rounds' solves, at most (0: those of
    /// `solve`): their estimate locates the error, the final solve computes the light.
    int estimateGatherRays = 4;
    /// The same for the near field's samples per piece side (SolveOptions::nearRays).
    int estimateNearRays = 1;
    /// The solve of the mesh (its direct light, and the interreflection of the indirect
    /// rounds); maxBounces 0: direct rounds only.
    SolveOptions solve = directOnly();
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
    /// The same largest relative error of the indirect rounds (AdaptiveOptions::indirectRounds),
    /// reflected light with interreflection.
    std::vector<double> largestIndirectError;
    int indirectRounds = 0;
    /// Shadow rays per (node, patch) of the indirect rounds' solves, at most (0: those of
    /// `solve`): their estimate locates the error, the final solve computes the light.
    int estimateGatherRays = 4;
    /// The same for the near field's samples per piece side (SolveOptions::nearRays).
    int estimateNearRays = 1;    ///< of `rounds`, those driven by the indirect estimate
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
/// With `options.indirectRounds` > 0 and interreflection, the rounds that follow estimate the
/// error of the reflected light with interreflection (AdaptiveOptions::indirectRounds). When
/// the last estimate was of the returned mesh with the options of its final solve
/// (`options.solve`), its solution is moved into `solution` (if given; empty otherwise).
DiscontinuityMesh refineByError(RefinableMesh& mesh, const AdaptiveOptions& options,
                                Diagnostics& diag, AdaptiveStats* stats = nullptr,
                                const ProgressFn& progress = {},
                                std::optional<Solution>* solution = nullptr);

}  // namespace dmesh
