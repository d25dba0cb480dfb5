// The properties every scene must have: exact mesh invariants, a valid plain mesh, a finite,
// non-negative solution within the energy bound. Shared by property_test and property_minimise.
#pragma once

#include <string>
#include <vector>

#include "core/scene.h"

namespace dmesh::property {

/// What one scene did: failures (empty if it passed) and what happened.
struct Outcome {
    std::vector<std::string> failures;  ///< one line per broken property
    bool rejected = false;              ///< the mesher threw SceneError or LimitError
    std::string rejection;              ///< ... with this message
    double meshSeconds = 0, solveSeconds = 0;
    int triangles = 0, nodes = 0, curvesD0 = 0, hiddenTriangles = 0;
    bool warnedZeroArea = false, warnedNonPlanar = false;  ///< the mesher dropped / split faces
    bool ok() const { return failures.empty(); }
};

/// Which checks to run.
struct CheckOptions {
    bool solve = true;  ///< also solve (maxBounces 3, gatherRays 1, patchSizeRel 0.3) and check
};

/// Meshes `scene` (maxEdgeRelative 0.2) and checks: SceneError/LimitError only without a light
/// of non-zero area (and then SceneError is required); MeshInvariants::ok(); every triangle
/// counter-clockwise from its polygon's front (normal . cross > 0 in double) with valid node
/// indices of its own polygon; every node used; triangle areas summing to each polygon's area
/// (1e-9 relative); then solves and checks every node value finite and non-negative and the
/// radiosity power at most emitted / (1 - max rho) (1e-9 relative), per channel, and every
/// node's evaluation point finite.
Outcome checkScene(const Scene& scene, const CheckOptions& options = {});

/// checkScene in a child process (fork), so that a crash or a hang of the library does not end
/// the caller: a child killed by a signal gives the failure "crash: signal N (NAME) ..." with
/// the last lines the child wrote to stderr; one still running after `timeoutSeconds` (0: no
/// limit) is killed and gives "timeout: ...". The caller must not have started TBB or Embree
/// threads itself (fork copies only the calling thread).
Outcome checkSceneIsolated(const Scene& scene, const CheckOptions& options = {},
                           unsigned timeoutSeconds = 0);

/// The lines as a bulleted list, each on its own line ("\n  - line").
std::string joined(const std::vector<std::string>& lines);

}  // namespace dmesh::property
