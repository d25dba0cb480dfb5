// The scene in exact arithmetic: planar polygons with oriented planes, welded vertices and the
// edge adjacency that silhouette tests need. Mesher-internal (includes the exact kernel).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bvh.h"
#include "kernel.h"
#include "scene.h"

namespace dmesh::exact {

/// A planar polygon of the scene (an input face, or a triangle of a non-planar face).
struct Polygon {
    int face = -1;              ///< index of the input face in Scene::faces
    std::vector<int> vertices;  ///< ids into ExactScene::points, counter-clockwise from the front
    std::vector<int> edges;     ///< edges[i] joins vertices[i] and vertices[i+1]
    Plane3 plane;               ///< oriented: the positive side is the front
    PlaneProjection proj;       ///< exact 2D chart of the plane
    std::vector<Point2> outline;  ///< projected vertices (counter-clockwise in the chart)
    int material = 0;
    bool light = false;
    Box3 box;  ///< double bounds, conservative
};

/// An undirected edge between two welded vertices, with the polygons that use it.
struct Edge {
    int a = -1, b = -1;          ///< vertex ids, a < b
    std::vector<int> polygons;   ///< polygons having this edge (1 = free edge)
};

/// The exact scene built from the loaded scene.
struct ExactScene {
    const Scene* source = nullptr;
    std::vector<Point3> points;
    std::vector<std::array<double, 3>> pointsD;  ///< the input doubles of `points`
    std::vector<Polygon> polygons;
    std::vector<Edge> edges;
    std::vector<std::vector<int>> vertexEdges;  ///< edges incident to each vertex
    std::vector<int> lights;                    ///< polygon ids of the lights
    BoxTree tree;                               ///< over polygon boxes
    Box3 bounds;

    std::string polygonName(int p) const;
};

/// Builds the exact scene. Non-planar faces (tested exactly) are split into a triangle fan with
/// one warning naming the face's line; faces of zero area are dropped with a warning.
/// `progress` gets the fraction of faces done, every 64 faces (it may throw to stop).
ExactScene buildExactScene(const Scene& scene, Diagnostics& diag,
                           const std::function<void(double)>& progress = {});

/// Sign of the exact signed distance of p to the polygon's plane (+1 front, 0 on, -1 behind).
inline int side(const Polygon& poly, const Point3& p) {
    return int(poly.plane.oriented_side(p));
}

}  // namespace dmesh::exact
