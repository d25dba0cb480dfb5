// The discontinuity mesh as it leaves the mesher: plain double data, no exact types.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/scene.h"

namespace dmesh {

/// Type of a mesh edge or curve, in increasing priority (an edge on two curves takes the larger).
enum class EdgeType : uint8_t {
    Refinement = 0,  ///< added by the triangulation or quality refinement
    EV = 1,          ///< critical curve: light vertex x occluder edge, or occluder vertex x
                     ///< another occluder's edge (D1/D2); also the trace of a light's own plane
                     ///< on a receiver that crosses it (D1; no vertex, no occluder in its
                     ///< generators), and the trace of an occluder face's plane where the face
                     ///< is seen edge-on (D1; an occluder and one of its edges, no vertex)
    VE = 2,          ///< critical curve: light edge x occluder vertex (D1/D2)
    EEE = 3,         ///< critical curve: conic of three edges (D1/D2)
    D0 = 4,          ///< value discontinuity: contact or intersection curve
    Boundary = 5     ///< boundary of a receiver polygon
};

/// Lower-case name used in exports ("d0", "ev", ...).
const char* edgeTypeName(EdgeType t);

/// What generated a curve. Vertex and edge ids index the mesher's welded vertices and edges;
/// -1 where not applicable.
struct CurveGenerators {
    int light = -1;           ///< polygon id of the light
    int lightVertex = -1;     ///< EV: the light vertex
    int lightEdge = -1;       ///< VE/EEE: the light edge
    int occluder = -1;        ///< polygon id of the occluder (D0: the touching polygon; EV, EEE:
                              ///< a polygon of occluderEdge; face-plane EV: the face whose plane
                              ///< it is, with occluderEdge its first edge and no vertex)
    int occluderVertex = -1;  ///< VE: the occluder vertex; occluder-occluder EV (lightVertex -1):
                              ///< the vertex of the other occluder
    int occluderEdge = -1;    ///< EV: the occluder edge; EEE: the occluder edge nearer the light
    int occluderEdge2 = -1;   ///< EEE: the second occluder edge (farther from the light)
    int occluderEdge3 = -1;   ///< EEE of three occluder edges (lightEdge -1): the third, farthest
};

/// A discontinuity curve on one receiver, as the polyline of mesh vertices along it.
struct MeshCurve {
    EdgeType type = EdgeType::D0;
    int receiver = -1;
    CurveGenerators gen;
    std::vector<int> vertices;  ///< indices into DiscontinuityMesh::vertices
};

/// One meshed polygon of the scene (a receiver, or a light: lights are meshed, not lit).
struct MeshPolygon {
    int face = -1;           ///< input face (Scene::faces); the first one of a merged polygon
    std::vector<int> faces;  ///< every input face merged into it, ascending (faces[0] == face)
    std::string name;        ///< group or object name of the face
    int material = 0;        ///< index into DiscontinuityMesh::materials
    bool light = false;
    Vec3d normal{0, 0, 0};       ///< unit front normal
    double area = 0;             ///< polygon area
    std::vector<Vec3d> outline;  ///< the polygon's corners (input doubles), counter-clockwise
                                 ///< from the front; occluders and patches are built from it
    int firstTriangle = 0;       ///< triangles [firstTriangle, firstTriangle + triangleCount)
    int triangleCount = 0;
};

/// A triangle; corners are nodes (cracked along D0 curves), counter-clockwise from the front.
struct MeshTriangle {
    std::array<int, 3> node{};       ///< indices into DiscontinuityMesh::nodes
    std::array<EdgeType, 3> edge{};  ///< edge i joins corner i and corner (i+1)%3
    int polygon = -1;                ///< index into DiscontinuityMesh::polygons
    bool hidden = false;             ///< covered by a coplanar polygon in contact
};

/// A node: one value of the solution. Several nodes share a vertex where the mesh is cracked.
struct MeshNode {
    int vertex = -1;   ///< index into DiscontinuityMesh::vertices
    int polygon = -1;  ///< the polygon whose triangles use it
};

/// Counts and timings of a meshing run.
struct MeshStats {
    int polygons = 0, receivers = 0, lights = 0;
    int curvesD0 = 0, curvesEV = 0, curvesVE = 0, curvesEEE = 0;
    int occluderCandidates = 0;  ///< (light, receiver, occluder) triples after shaft culling
    int curvesEVOccluder = 0;    ///< of curvesEV, occluder vertex x occluder edge
    int curvesEEEOccluder = 0;   ///< of curvesEEE, three occluder edges (no light edge)
    int curvesFacePlane = 0;     ///< of curvesEV, traces of occluder face planes (face edge-on)
    long eeeConsidered = 0;      ///< (light edge, edge, edge) triples computed exactly, after
                                 ///< silhouette and shadow-box pruning, over receivers
    long eeeKept = 0;            ///< ... of which gave an EEE curve (before visibility clipping)
    long eeeOccluderConsidered = 0;  ///< (occluder edge x3) triples computed exactly, after pruning
    long eeeOccluderKept = 0;        ///< ... of which gave an EEE curve (before clipping)
    long curvesHiddenWhole = 0;      ///< curves found hidden whole by one polygon in clipping, with
                                     ///< no cut points computed
    int vertices = 0, nodes = 0, triangles = 0, hiddenTriangles = 0;
    int threads = 1;                ///< threads the mesher ran on
    long curveSegments = 0;         ///< polyline segments of the curves as computed (after
                                    ///< visibility clipping, before the triangulation splits them)
    int tJunctions = 0;             ///< must be 0
    int syncRounds = 0;             ///< rounds of the final vertex exchange along shared edges
    double curveLengthTotal = 0;    ///< EV/VE/EEE curve length before visibility clipping
    double curveLengthRemoved = 0;  ///< ... of which hidden (generators not visible), dropped
    /// Seconds per stage, in the order they run: every second of `dmesh mesh` is in one of
    /// them (secondsLoad is set by the caller that read the scene, secondsWrite by
    /// writeMeshObj).
    double secondsLoad = 0, secondsExactScene = 0, secondsContacts = 0, secondsEvents = 0;
    double secondsClipping = 0;  ///< visibility clipping of the curves (not in secondsEvents)
    double secondsTriangulation = 0, secondsRefinement = 0, secondsExchange = 0;
    double secondsInvariants = 0, secondsNodes = 0;
    double secondsRelease = 0;  ///< freeing the exact structures (their number DAGs) at the end
    double secondsWrite = 0;
    /// The command's seconds before writing, from its start (set by the caller; writeMeshObj
    /// adds its own and reports the sum as "command"; 0: not reported).
    double secondsTotal = 0;
};

/// The discontinuity mesh.
struct DiscontinuityMesh {
    std::vector<Material> materials;
    std::vector<Vec3d> vertices;  ///< unique positions (welded by exact equality)
    std::vector<MeshNode> nodes;
    std::vector<MeshTriangle> triangles;
    std::vector<MeshPolygon> polygons;
    std::vector<MeshCurve> curves;
    MeshStats stats;
};

/// Exact invariants of a mesh, checked before export (all must be zero / true).
struct MeshInvariants {
    int areaMismatches = 0;        ///< receivers whose triangles do not cover the polygon exactly
    int curvesNotOnEdges = 0;      ///< curve pieces that are not mesh edges
    int degenerateTriangles = 0;   ///< zero-area (collinear) triangles
    int tJunctions = 0;            ///< vertices inside an edge of another receiver they share
    int smallAngleTriangles = 0;   ///< visible triangles below the angle bound
    int smallAngleExcused = 0;     ///< ... of which touch a small input angle or a vertex
                                   ///< forced by a touching polygon
    int visibleTriangles = 0;      ///< triangles inside receivers and not hidden
    double minAngleDegrees = 180;  ///< smallest angle over visible triangles
    /// The exact invariants (the angle bound is a quality target, reported separately).
    bool ok() const {
        return areaMismatches == 0 && curvesNotOnEdges == 0 && degenerateTriangles == 0 &&
               tJunctions == 0;
    }
};

/// Progress callback: stage name and fraction done in [0, 1]. Every stage calls it at least
/// every few milliseconds of work, so that a callback that throws (a time limit) stops the run
/// soon. Stages of meshScene: "exact scene", "contacts", "events", "triangulation",
/// "refinement", "exchange", "invariants", "nodes"; of writeMeshObj: "write".
using ProgressFn = std::function<void(const char* stage, double fraction)>;

}  // namespace dmesh
