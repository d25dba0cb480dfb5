// Exact intermediate results of the mesher, for tests and the later stages inside mesher/.
#pragma once

#include <memory>
#include <vector>

#include "mesher/mesher.h"
#include "receiver_mesh.h"

namespace dmesh::exact {

/// Everything the exact mesher computed: the exact scene and one triangulation per polygon.
struct ExactMeshing {
    ExactScene scene;
    std::vector<std::unique_ptr<ReceiverMesh>> meshes;  ///< one per polygon, same index
    MeshStats stats;
    double minFeature = 0;  ///< the refinement's size floor (scene units; 0: not refined)
    int threads = 1;        ///< threads the mesher ran on
};

/// Runs the exact mesher (curves, triangulation, refinement, vertex exchange).
std::unique_ptr<ExactMeshing> meshExact(const Scene& scene, const MeshOptions& options,
                                        Diagnostics& diag, const ProgressFn& progress = {});

/// Checks the invariants exactly (stage "invariants" of `progress`).
MeshInvariants checkInvariants(const ExactMeshing& m, double minAngleDegrees,
                               const ProgressFn& progress = {});

/// Frees the exact meshing (its meshes in parallel, on its threads) and resets `m`.
void releaseMeshing(std::unique_ptr<ExactMeshing>& m);

/// Converts to the plain mesh (the one rounding step), with nodes cracked along D0 curves
/// (stage "nodes" of `progress`).
DiscontinuityMesh toPlainMesh(const ExactMeshing& m, const ProgressFn& progress = {});

}  // namespace dmesh::exact
