// The discontinuity mesher's public interface (plain types only).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "core/scene.h"

namespace dmesh {

/// Options of `dmesh mesh`.
struct MeshOptions {
    double maxEdge = 0;             ///< longest mesh edge (scene units); 0: maxEdgeRelative
    double maxEdgeRelative = 0.05;  ///< longest edge as a fraction of the scene's diagonal
    double minAngleDegrees = 20.0;  ///< smallest triangle angle (Delaunay refinement, <= 20.7)
    bool refine = true;             ///< quality refinement; off: the bare constrained mesh
    /// Size floor of the angle refinement, as a fraction of the longest edge: triangles whose
    /// shortest edge is shorter are not split for their angle (see RefineCriteria::minFeature)
    double minFeatureRelative = 0.0625;
    int maxSyncRounds = 3;        ///< rounds of vertex exchange along shared edges
    long maxCurves = 2000000;     ///< stop with an error past this many curves
    long maxVertices = 20000000;  ///< stop with an error past this many mesh vertices
    bool checkInvariants = true;  ///< verify the mesh invariants (exactly) before returning
    int threads = 0;              ///< threads for the receivers; 0: every core
    bool curves = true;           ///< compute curves; off: outlines only (for size
                                  ///< comparisons: the same receivers with no curves)
    bool clipHidden = true;       ///< drop EV/VE/EEE curve pieces whose generators are hidden
    /// With clipHidden: leave out before the events the occluder edges and vertices one polygon
    /// hides from the whole light (their curves would all be clipped away).
    bool cullShadowed = true;
    double eeeTolerance = 1e-3;  ///< largest chordal deviation of an EEE polyline from its
                                 ///< conic, relative to the receiver's bounding-box diagonal
    /// Free the exact numbers before meshScene returns; off: they are kept, reachable, until
    /// the process ends (a command that exits once the mesh is written saves freeing them, up
    /// to seconds on large scenes; memory stays at its peak until then).
    bool freeExact = true;
};

/// Meshes every polygon of the scene along its discontinuity curves. Throws LimitError when a
/// bound of `options` is passed.
DiscontinuityMesh meshScene(const Scene& scene, const MeshOptions& options, Diagnostics& diag,
                            MeshInvariants* invariants = nullptr, const ProgressFn& progress = {});

/// The polygons meshScene meshes, in its order (exact_scene.h: planar faces, fans of the
/// non-planar ones, coplanar pieces of one material merged), with face, faces, name, material,
/// light, normal, area and outline, and no triangles. Warnings as meshScene gives them.
std::vector<MeshPolygon> scenePolygons(const Scene& scene, Diagnostics& diag);

/// A discontinuity mesh kept in exact form, so that points can be added after a first solve
/// (a posteriori refinement). Polygon indices are those of the plain mesh.
class RefinableMesh {
public:
    /// Meshes like meshScene (curves, triangulation, refinement, vertex exchange).
    RefinableMesh(const Scene& scene, const MeshOptions& options, Diagnostics& diag,
                  const ProgressFn& progress = {});
    ~RefinableMesh();
    RefinableMesh(const RefinableMesh&) = delete;
    RefinableMesh& operator=(const RefinableMesh&) = delete;

    /// The plain mesh of the current state (cracked along D0 curves), as meshScene returns.
    DiscontinuityMesh plain(const ProgressFn& progress = {}) const;

    /// The exact invariants of the current state.
    MeshInvariants invariants(double minAngleDegrees = 20.0, const ProgressFn& progress = {}) const;

    /// Inserts each (polygon, point): the point, taken exactly and projected along the polygon's
    /// dropped axis onto its plane, if it falls strictly inside a visible triangle; others are
    /// skipped. A point that encroaches its triangle's longest edge, when that edge is a D1/D2
    /// curve between visible triangles, splits the curve at its midpoint instead, so that the
    /// light along long curve segments is refined too. With `splitShared`, so does a point that
    /// encroaches a boundary edge or a D0 curve: the midpoint is then inserted into every polygon
    /// whose boundary or D0 curves hold it, so no T-junction appears; without, those are never
    /// split. Returns how many points were inserted (the midpoints given to the touching
    /// polygons not counted).
    int insertPoints(const std::vector<std::pair<int, Vec3d>>& points, bool splitShared = false);

    /// Frees the exact structures now (the destructor would), so that the caller can time it;
    /// returns the seconds it took. Nothing but destruction may follow.
    double release();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace dmesh
