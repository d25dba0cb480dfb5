// Reconstruction of the radiosity between nodes: linear (barycentric) over each triangle, with
// D0 curves as value discontinuities (corners on either side are different nodes), or constant
// per triangle as a comparison mode. Used by the viewer and the error metrics.
#pragma once

#include <optional>
#include <vector>

#include "core/mesh.h"

namespace dmesh {

enum class ReconstructionMode {
    Linear,   ///< barycentric interpolation of the three corner nodes
    Constant  ///< the mean of the three corner nodes over the whole triangle
};

/// A point located on the mesh: triangle and barycentrics of corners 1 and 2.
struct MeshLocation {
    int triangle = -1;
    double b1 = 0, b2 = 0;
};

/// Reconstructs node values (one per mesh node) anywhere on the mesh.
class Reconstruction {
public:
    /// Keeps references: `mesh` and `values` must outlive this object.
    Reconstruction(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& values,
                   ReconstructionMode mode = ReconstructionMode::Linear);

    /// The value at barycentrics (b1, b2) of triangle t (corner 0 gets 1 - b1 - b2).
    Vec3d at(int triangle, double b1, double b2) const;

    /// Locates p (on, or within `tolerance` times the polygon's size of, the polygon's plane) in
    /// the polygon's visible or hidden triangles; empty when p is outside the polygon. `hint`, a
    /// triangle of the polygon that likely contains p (the last one found nearby), is tested
    /// first; -1 for none.
    std::optional<MeshLocation> locate(int polygon, const Vec3d& p, double tolerance = 1e-9,
                                       int hint = -1) const;

    /// The value at a point of a polygon; empty when p is outside it.
    std::optional<Vec3d> at(int polygon, const Vec3d& p) const;

    ReconstructionMode mode() const { return mode_; }

private:
    struct Grid {  // uniform grid over the polygon's triangles in a 2D chart
        int axisU = 0, axisV = 1;
        double u0 = 0, v0 = 0, cell = 1, size = 0;
        int nu = 1, nv = 1;
        std::vector<int> start, items;
    };
    struct Frame {  // of a triangle: corner 0, the edges from it, their cross product
        Vec3d a, e1, e2, nn;
        double d;  ///< |nn|^2
    };
    const DiscontinuityMesh& mesh_;
    const std::vector<Vec3d>& values_;
    ReconstructionMode mode_;
    std::vector<Grid> grids_;
    std::vector<Frame> frames_;  ///< per triangle, so that locate reads one record per test
};

}  // namespace dmesh
