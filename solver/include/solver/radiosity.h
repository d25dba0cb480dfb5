// The radiosity solution on a discontinuity mesh: exact direct light at the nodes by
// backprojection, interreflection by gathering from coarse source patches.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"

namespace dmesh {

/// How direct light from the lights is computed at the nodes.
enum class DirectMethod {
    Exact,   ///< backprojection + Lambert's formula: no sampling noise
    Sampled  ///< stratified Embree shadow rays times the analytic unoccluded form factor
};

/// Options of the solver, with their defaults.
struct SolveOptions {
    DirectMethod direct = DirectMethod::Exact;
    int directRays = 256;       ///< sampled direct light: shadow rays per node and light
    int gatherRays = 16;        ///< shadow rays per (node, patch) pair (rounded up to a square)
    double patchSizeRel = 0.1;  ///< longest source-patch edge, relative to the scene diagonal
    double patchSize = 0;       ///< longest source-patch edge in scene units (> 0 overrides)
    /// Near field of the gather: a source patch nearer to a node than `nearField` times its
    /// diameter is split in four, recursively (at most `nearDepth` times), while the node is
    /// nearer to a piece than that; each piece gets Lambert's unoccluded factor and
    /// `nearRays` x `nearRays` stratified shadow rays. 0: every patch by its fixed samples.
    double nearField = 2;
    int nearDepth = 4;
    int nearRays = 2;
    int maxBounces = 100;     ///< gathering iterations at most; 0 gives direct light only
    double tolerance = 1e-4;  ///< stop when the largest relative change of a node is below
    int threads = 0;          ///< worker threads (0: all cores); results do not depend on it
    uint64_t seed = 1;        ///< of the stratified jitter (per node and patch, not per thread)
};

/// Counts, timings and the energy balance of a solve.
struct SolveStats {
    int nodes = 0, triangles = 0, polygons = 0, lights = 0, patches = 0;
    int64_t pairs = 0;             ///< (node, patch) pairs with a non-zero form factor
    int64_t directRays = 0;        ///< shadow rays cast for sampled direct light
    int64_t gatherRays = 0;        ///< shadow rays cast for the gather's visibility
    int64_t occluderTests = 0;     ///< exact direct light: occluder polygons projected
    double formFactorSumMin = 0;   ///< over nodes, of the sum of node-to-patch form factors
    double formFactorSumMean = 0;  ///< (with visibility): 1 for a node inside a closed box
    double formFactorSumMax = 0;
    int iterations = 0;             ///< gathering iterations done
    bool converged = false;         ///< the last change was below the tolerance
    std::vector<double> residuals;  ///< largest relative change, per iteration
    Vec3d emittedPower{0, 0, 0};    ///< sum of A * pi * Le over the lights (W)
    Vec3d radiosityPower{0, 0, 0};  ///< integral of B over every visible surface (W)
    Vec3d reflectedPower{0, 0, 0};  ///< integral of B - pi*Le over every visible surface (W)
    Vec3d directPower{0, 0, 0};     ///< integral of the direct irradiance (W), before reflection
    double secondsSetup = 0;        ///< evaluation points, occluder tree, Embree scene, patches
    double secondsDirect = 0;       ///< direct light at every node
    double secondsFormFactors = 0;  ///< node-to-patch form factors and their visibility rays
    double secondsIterations = 0;   ///< the gathering iterations and the energy balance
    double secondsTotal = 0;        ///< of solveRadiosity
    double secondsRead = 0;         ///< reading the mesh (set by the caller)
    double secondsCommand = 0;      ///< the command before writing, from its start (set by the
                                    ///< caller; writeSolution adds its own, 0: not reported)
};

/// Radiosity per node of a DiscontinuityMesh (same indexing as mesh.nodes).
struct Solution {
    std::vector<Vec3d> radiosity;   ///< B = pi * L (W m^-2), per RGB channel
    std::vector<Vec3d> irradiance;  ///< direct irradiance from the lights (W m^-2) per channel
    std::vector<Vec3d> evalPoint;   ///< where each node was evaluated (inside its corner fan)
    SolveStats stats;
};

/// Progress of a long step: (step name, fraction done in [0, 1]): "setup", "direct light",
/// "form factors", "gathering". Called at least every few milliseconds of work; it may throw
/// (a time limit) to stop the solve.
using SolveProgressFn = std::function<void(const char*, double)>;

/// Solves the radiosity equation B = pi*Le + rho * (E_direct + sum_patches F * B_patch) at every
/// node. Hidden triangles (covered by a coplanar polygon in contact) receive nothing. Throws
/// SceneError for a mesh that cannot be solved (no polygons, a light-less mesh is fine).
Solution solveRadiosity(const DiscontinuityMesh& mesh, const SolveOptions& options,
                        Diagnostics& diag, const SolveProgressFn& progress = {});

/// A point of one of the mesh's polygons (on its plane).
struct SurfacePoint {
    int polygon = -1;
    Vec3d pos{0, 0, 0};
};

/// The irradiance gathered at each point from the reflected radiosity of `solution` (a solve of
/// `mesh` with `options`): the solver's gather for one point, as a node placed there would
/// receive it in one more iteration (the same patches and their samples, the near field with
/// its own jitter, shadow rays from just off the polygon's front at the point: unlike a node's,
/// they are not moved into a corner, so a point on a crease or a contact, where the neighbouring
/// polygon is within that offset, sees too little; the refinement probes centroids). All zero
/// without interreflection (options.maxBounces 0). Throws SceneError when the solution is not of
/// the mesh. `progress` gets stages "setup" and "probes".
std::vector<Vec3d> gatherAtPoints(const DiscontinuityMesh& mesh, const Solution& solution,
                                  const SolveOptions& options,
                                  const std::vector<SurfacePoint>& points,
                                  const SolveProgressFn& progress = {});

}  // namespace dmesh

namespace dmesh {

/// The raw Embree occlusion throughput on this mesh's occluders (rays per second): `rays`
/// shadow rays in packets of 16 between random mesh nodes and random points of the polygons,
/// without any form-factor work, on `threads` threads (0: all). Benchmarks compare the gather's
/// rays per second with it.
double rawOcclusionRaysPerSecond(const DiscontinuityMesh& mesh, int64_t rays, int threads = 0,
                                 uint64_t seed = 1);

}  // namespace dmesh
