// The combinatorial structure of the backprojection: which light edges, occluder edges and
// horizon lines bound the part of each light that a point sees, and which of them meet at the
// corners of that visible part. The completeness oracle (`dmesh check`, completeness.h) compares
// it between nearby points: wherever it changes, the illumination has a discontinuity (D0, or a
// critical curve), so the discontinuity mesh must have an edge there.
//
// Double precision with tolerances relative to the light's size (documented in structure.cpp).
// This is a separate, slower labelled variant of backprojection.cpp: the solver's hot path
// computes areas and does not need the labels.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "solver/backprojection.h"

namespace dmesh {

/// The generator line that an edge of a light's visible part lies on.
struct StructureLabel {
    enum Kind : uint8_t {
        LightEdge = 0,      ///< edge b (outline corner b to b + 1) of light a (lights() index)
        Horizon = 1,        ///< the tangent plane of the receiver point cutting light a
        LightPlaneCut = 2,  ///< where polygon a crosses the light's own plane
        OccluderEdge = 3,   ///< the central projection of the scene edge between welded vertices
                            ///< a < b (StructureOracle::vertex); one label for the two polygons
                            ///< that share an edge
        Frame = 4           ///< internal: the clipping frame around the light, never reported
    };
    Kind kind = LightEdge;
    int a = -1, b = -1;

    /// Light edges, the horizon and plane cuts stay put on the light while the point moves.
    bool lightSide() const { return kind != OccluderEdge; }
    friend bool operator==(const StructureLabel& l, const StructureLabel& r) {
        return l.kind == r.kind && l.a == r.a && l.b == r.b;
    }
    friend bool operator!=(const StructureLabel& l, const StructureLabel& r) { return !(l == r); }
    friend bool operator<(const StructureLabel& l, const StructureLabel& r) {
        if (l.kind != r.kind) return l.kind < r.kind;
        if (l.a != r.a) return l.a < r.a;
        return l.b < r.b;
    }
};

/// A corner of the visible part: the sorted labels of the boundary edges that meet there (two in
/// general position: a light vertex is two light edges, an uncovered occluder vertex two occluder
/// edges with a common end, a shadow edge crossing a light edge one of each).
using StructureVertex = std::vector<StructureLabel>;

/// The structure of one light's visible part seen from a point.
struct LightStructure {
    bool behind = false;                    ///< the point is on or behind the light's plane
    std::vector<StructureVertex> vertices;  ///< sorted; empty: nothing of the light is visible
    friend bool operator==(const LightStructure& l, const LightStructure& r) {
        return l.behind == r.behind && l.vertices == r.vertices;
    }
    friend bool operator!=(const LightStructure& l, const LightStructure& r) { return !(l == r); }
};

/// The structure for every light of the mesh, in the order of StructureOracle::lights().
using PointStructure = std::vector<LightStructure>;

/// Labelled backprojection over one mesh (its polygon outlines; triangles are not used).
/// Thread-safe after construction.
class StructureOracle {
public:
    explicit StructureOracle(const DiscontinuityMesh& mesh);

    const std::vector<LightSource>& lights() const { return lights_; }
    const OccluderSet& occluders() const { return occluders_; }

    /// The structure of light `light` seen from x (unit front normal n) on polygon
    /// `receiverPolygon` (which never occludes itself): the light clipped to the front of x,
    /// minus the central projections from x of the occluders between x and the light's plane,
    /// like backproject().
    LightStructure lightStructure(const Vec3d& x, const Vec3d& n, int receiverPolygon,
                                  int light) const;

    /// lightStructure() for every light.
    PointStructure at(const Vec3d& x, const Vec3d& n, int receiverPolygon) const;

    /// Position of a welded vertex id of an OccluderEdge label.
    const Vec3d& vertex(int id) const { return vertices_[id]; }

    /// A label in words, for reports: "light 0 edge 2", "edge (x,y,z)-(x,y,z)", ...
    std::string describe(const StructureLabel& label) const;

    /// The polygons whose outline has the edge of an OccluderEdge label (empty for others).
    const std::vector<int>& facesOf(const StructureLabel& label) const;

    /// Signed distance of p to the plane of polygon `polygon` (positive in front).
    double planeDistance(int polygon, const Vec3d& p) const;

private:
    OccluderSet occluders_;
    std::vector<LightSource> lights_;
    std::vector<std::vector<Vec3d>> lightOutlines_;  ///< outline of each light (its edges)
    std::vector<std::vector<int>> pieceCorners_;     ///< welded ids of each occluder piece corner
    std::vector<Vec3d> vertices_;                    ///< welded positions of polygon corners
    std::vector<std::string> polygonNames_;
    std::vector<std::pair<Vec3d, Vec3d>> planes_;  ///< unit normal and a corner of each polygon
    std::map<std::pair<int, int>, std::vector<int>> edgePolygons_;  ///< outline edge -> polygons
};

}  // namespace dmesh
