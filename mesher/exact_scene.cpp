#include "exact_scene.h"

#include <algorithm>
#include <map>

namespace dmesh::exact {

std::string ExactScene::polygonName(int p) const {
    return source ? source->faceName(size_t(polygons[p].face)) : "polygon" + std::to_string(p);
}

namespace {

/// Newell's normal: exact, area-weighted, and correctly oriented for non-convex polygons.
Vector3 newellNormal(const std::vector<Point3>& pts) {
    FT x = 0, y = 0, z = 0;
    const size_t n = pts.size();
    for (size_t i = 0; i < n; ++i) {
        const Point3& p = pts[i];
        const Point3& q = pts[(i + 1) % n];
        x += (p.y() - q.y()) * (p.z() + q.z());
        y += (p.z() - q.z()) * (p.x() + q.x());
        z += (p.x() - q.x()) * (p.y() + q.y());
    }
    return Vector3(x, y, z);
}

}  // namespace

ExactScene buildExactScene(const Scene& scene, Diagnostics& diag,
                           const std::function<void(double)>& progress) {
    ExactScene es;
    es.source = &scene;
    es.points.reserve(scene.positions.size());
    for (const auto& p : scene.positions) {
        es.points.push_back(toExact(p));
        es.pointsD.push_back(p);
    }
    es.vertexEdges.resize(es.points.size());

    std::map<std::pair<int, int>, int> edgeIds;
    auto addPolygon = [&](int face, std::vector<int> vids, const Vector3& normal) {
        Polygon poly;
        poly.face = face;
        poly.vertices = std::move(vids);
        poly.plane = Plane3(es.points[poly.vertices[0]], normal);
        poly.proj = PlaneProjection(poly.plane);
        const Material& m = scene.materials[scene.faces[face].material];
        poly.material = scene.faces[face].material;
        poly.light = m.emits();
        for (int v : poly.vertices) {
            poly.outline.push_back(poly.proj.project(es.points[v]));
            poly.box.add(es.pointsD[v]);
        }
        if (poly.proj.orientationSign() < 0) std::reverse(poly.outline.begin(), poly.outline.end());
        const int pid = int(es.polygons.size());
        const size_t n = poly.vertices.size();
        for (size_t i = 0; i < n; ++i) {
            int a = poly.vertices[i], b = poly.vertices[(i + 1) % n];
            auto key = std::minmax(a, b);
            auto it = edgeIds.find(key);
            int eid;
            if (it == edgeIds.end()) {
                eid = int(es.edges.size());
                edgeIds.emplace(key, eid);
                es.edges.push_back({key.first, key.second, {}});
                es.vertexEdges[a].push_back(eid);
                es.vertexEdges[b].push_back(eid);
            } else {
                eid = it->second;
            }
            es.edges[eid].polygons.push_back(pid);
            poly.edges.push_back(eid);
        }
        if (poly.light) es.lights.push_back(pid);
        es.bounds.add(poly.box);
        es.polygons.push_back(std::move(poly));
    };

    for (size_t f = 0; f < scene.faces.size(); ++f) {
        if (progress && (f & 63) == 63) progress(double(f) / double(scene.faces.size()));
        const Face& face = scene.faces[f];
        std::vector<Point3> pts;
        for (int v : face.vertices) pts.push_back(es.points[v]);
        const Vector3 n = newellNormal(pts);
        if (n == CGAL::NULL_VECTOR) {
            diag.warn(face.where, "face of zero area dropped");
            continue;
        }
        const Plane3 plane(pts[0], n);
        bool planar = true;
        for (const auto& p : pts)
            if (!plane.has_on(p)) {
                planar = false;
                break;
            }
        if (planar) {
            addPolygon(int(f), face.vertices, n);
            continue;
        }
        // Not planar: a fan of triangles from the first vertex, each planar by construction.
        diag.warn(face.where, "face is not planar; split into " +
                                  std::to_string(face.vertices.size() - 2) + " triangles");
        for (size_t i = 1; i + 1 < face.vertices.size(); ++i) {
            std::vector<int> tri{face.vertices[0], face.vertices[i], face.vertices[i + 1]};
            const Vector3 tn = CGAL::cross_product(pts[i] - pts[0], pts[i + 1] - pts[0]);
            if (tn == CGAL::NULL_VECTOR) continue;  // a collinear fan triangle covers nothing
            addPolygon(int(f), tri, tn);
        }
    }

    std::vector<Box3> boxes;
    for (const auto& p : es.polygons) boxes.push_back(p.box);
    es.tree = BoxTree(std::move(boxes));
    return es;
}

}  // namespace dmesh::exact
