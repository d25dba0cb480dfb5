// Exact direct light at a point: the part of a light that the point sees (the backprojection),
// integrated with Lambert's point-to-polygon formula. Double precision: the result
// is a number, not a topology that later steps build on.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/bvh.h"
#include "core/mesh.h"

namespace dmesh {

/// The scene's polygons as convex pieces (non-convex outlines are ear-clipped) in a bounding
/// volume hierarchy: the candidate occluders of a shaft come from a box query, never from a
/// loop over every polygon.
class OccluderSet {
public:
    struct Piece {
        std::vector<Vec3d> corners;  ///< convex, counter-clockwise from the front
        int polygon = -1;            ///< index into DiscontinuityMesh::polygons
        Box3 box;
    };

    explicit OccluderSet(const DiscontinuityMesh& mesh);
    const std::vector<Piece>& pieces() const { return pieces_; }

    /// Calls f(piece index) for every piece whose box overlaps `box` (each at most once).
    template <class F>
    void query(const Box3& box, F&& f) const {
        tree_.visit(box, f);
    }

private:
    std::vector<Piece> pieces_;
    BoxTree tree_;
};

/// A light of the mesh, ready for backprojection.
struct LightSource {
    int polygon = -1;                        ///< index into DiscontinuityMesh::polygons
    std::vector<std::vector<Vec3d>> convex;  ///< convex pieces of its outline (front: emitting)
    Vec3d normal{0, 0, 0};                   ///< unit front normal
    Vec3d origin{0, 0, 0};                   ///< a point of its plane
    Vec3d radiance{0, 0, 0};                 ///< L_e per RGB channel (W sr^-1 m^-2)
    double area = 0;
};

/// The lights of a mesh (polygons with `light` set), with their material's Ke.
std::vector<LightSource> meshLights(const DiscontinuityMesh& mesh);

/// The visible part of `light` seen from x (unit normal n): the light clipped to the front of x,
/// minus the central projection from x of every occluder piece between x and the light's plane.
/// Polygons of `receiverPolygon` are ignored (a point never occludes itself), as are occluder
/// points on the light's plane. Returns convex polygons on the light's plane, counter-clockwise
/// seen from x; empty when x is behind the light or the light behind x. `tests` (optional)
/// counts the occluder pieces clipped and projected.
std::vector<std::vector<Vec3d>> backproject(const Vec3d& x, const Vec3d& n, int receiverPolygon,
                                            const LightSource& light, const OccluderSet& occluders,
                                            int64_t* tests = nullptr);

/// Form factor from x to the visible part of the light (Lambert's formula summed over the
/// pieces of `backproject`); the direct irradiance is pi * L_e times this. Dimensionless.
double visibleFormFactor(const Vec3d& x, const Vec3d& n, int receiverPolygon,
                         const LightSource& light, const OccluderSet& occluders,
                         int64_t* tests = nullptr);

/// Form factor from x to the whole light, ignoring occluders (clipped to the front of x).
double unoccludedFormFactor(const Vec3d& x, const Vec3d& n, const LightSource& light);

}  // namespace dmesh
