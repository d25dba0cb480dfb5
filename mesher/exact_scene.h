// The scene in exact arithmetic: planar polygons with oriented planes, welded vertices and the
// edge adjacency that silhouette tests need. Mesher-internal (includes the exact kernel).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/bvh.h"
#include "core/scene.h"
#include "kernel.h"

namespace dmesh::exact {

/// A planar polygon of the scene: an input face, a triangle of a non-planar face, or the union
/// of edge-adjacent, exactly coplanar pieces of one material and orientation (a triangulated
/// wall is one polygon). Always simple (one outline ring, no holes); possibly non-convex.
struct Polygon {
    int face = -1;                ///< the first input face it comes from (Scene::faces): its name
    std::vector<int> faces;       ///< every input face merged into it, ascending (faces[0] == face)
    std::vector<int> vertices;    ///< ids into ExactScene::points, counter-clockwise from the front
    std::vector<int> edges;       ///< edges[i] joins vertices[i] and vertices[i+1]
    Plane3 plane;                 ///< oriented: the positive side is the front
    PlaneProjection proj;         ///< exact 2D chart of the plane
    std::vector<Point2> outline;  ///< projected vertices (counter-clockwise in the chart)
    int material = 0;
    bool light = false;
    Box3 box;  ///< double bounds, conservative
};

/// An undirected edge between two welded vertices, with the polygons that use it.
struct Edge {
    int a = -1, b = -1;         ///< vertex ids, a < b
    std::vector<int> polygons;  ///< polygons having this edge (1 = free edge)
    /// Exactly two polygons of one oriented plane, on either side of the edge (a cut between
    /// the pieces of a holed surface, or between two materials): no fold of the surface, so
    /// never a silhouette and no generator of events. Decided exactly.
    bool flat = false;
};

/// The exact scene built from the loaded scene.
struct ExactScene {
    const Scene* source = nullptr;
    std::vector<Point3> points;
    std::vector<std::array<double, 3>> pointsD;  ///< the input doubles of `points`
    std::vector<Polygon> polygons;
    std::vector<Edge> edges;
    std::vector<std::vector<int>> vertexEdges;  ///< edges incident to each vertex
    /// Per welded vertex: 1 where the surface has a corner, i.e. its edges that are not flat are
    /// neither none nor exactly two collinear ones with the vertex between them. Only corners
    /// generate VE and occluder-occluder events (a vertex inside a straight edge does not change
    /// what is seen). Exact.
    std::vector<char> corner;
    std::vector<int> lights;  ///< polygon ids of the lights
    BoxTree tree;             ///< over polygon boxes
    Box3 bounds;

    std::string polygonName(int p) const;
};

/// Builds the exact scene. Non-planar faces (tested exactly) are split into a triangle fan with
/// one warning naming the face's line; faces of zero area are dropped with a warning.
///
/// Pieces (planar faces and fan triangles) that share a welded edge, traverse it in opposite
/// directions, have equal oriented planes (exact) and the same material are merged: their union
/// becomes one polygon, so the edges between them are neither curves nor silhouettes. An edge
/// used by more than two pieces of that plane is not merged across (the pieces overlap). A union
/// that is not a disk bounded by one simple ring (holes, a boundary pinched at a vertex, or a
/// ring that touches itself) is cut into hole-free pieces along its inner edges: grown face by
/// face, keeping each piece a disk, then pieces merged again wherever their union is still a
/// disk. A piece whose ring is still not simple keeps its faces as separate polygons. Merged
/// polygons come in the order of their first piece, and their ring starts at the first vertex on
/// it of the first piece that reaches it, so a quad split into triangles gives back the quad.
///
/// Vertices where the surface is straight (exactly two distinct neighbours over all rings,
/// collinear, the vertex between them: what a mesh export leaves along a polygon's edges) are
/// removed from the rings; vertices where another polygon meets a straight side are kept.
/// Removing them can join two pieces that met at a T-junction there, so merging and removing
/// repeat until nothing changes.
///
/// `progress` gets the fraction of faces done, every 64 faces (it may throw to stop).
ExactScene buildExactScene(const Scene& scene, Diagnostics& diag,
                           const std::function<void(double)>& progress = {});

/// True unless vertex i of the polygon lies on the line through its two ring neighbours (kept
/// only because another polygon meets it there). Exact.
inline bool ringCorner(const ExactScene& s, const Polygon& poly, size_t i) {
    const size_t n = poly.vertices.size();
    return !CGAL::collinear(s.points[poly.vertices[(i + n - 1) % n]], s.points[poly.vertices[i]],
                            s.points[poly.vertices[(i + 1) % n]]);
}

/// Sign of the exact signed distance of p to the polygon's plane (+1 front, 0 on, -1 behind).
inline int side(const Polygon& poly, const Point3& p) { return int(poly.plane.oriented_side(p)); }

}  // namespace dmesh::exact
