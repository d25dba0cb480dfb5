#include "exact_scene.h"

#include <algorithm>
#include <deque>
#include <map>
#include <numeric>
#include <optional>
#include <set>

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

/// A planar piece of the surface: an input face, a triangle of its fan, or (after a merge round)
/// the union of such pieces.
struct Piece {
    int key = 0;                ///< order: the index of its first original piece
    std::vector<int> faces;     ///< input faces, ascending (the first piece's face first)
    std::vector<int> vertices;  ///< counter-clockwise from the front
    Vector3 normal;             ///< front normal (any length)
    Plane3 plane;
    int material = 0;
    bool light = false;

    void setRing(std::vector<int> ring, const std::vector<Point3>& points);
};

/// q lies strictly inside the segment pr (exact).
bool between(const Point3& p, const Point3& q, const Point3& r) {
    return CGAL::collinear(p, q, r) && CGAL::collinear_are_strictly_ordered_along_line(p, q, r);
}

using DirectedEdge = std::pair<int, int>;

int findRoot(std::vector<int>& parent, int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

/// The pieces of one merge group (one oriented plane, one material) and the combinatorics of
/// their union: which piece lies across each directed edge.
class Group {
public:
    Group(const ExactScene& es, const std::vector<Piece>& pieces, std::vector<int> members)
        : es_(es),
          pieces_(pieces),
          members_(std::move(members)),
          proj_(pieces[members_.front()].plane) {
        for (int p : members_) {
            const auto& v = pieces_[p].vertices;
            for (size_t i = 0; i < v.size(); ++i) {
                auto [it, fresh] = owner_.emplace(DirectedEdge{v[i], v[(i + 1) % v.size()]}, p);
                if (!fresh) it->second = -1;  // two pieces run along it the same way: overlap
            }
        }
    }

    /// The piece across edge i of piece p when that edge is inside the union (used once each
    /// way), else -1.
    int across(int p, size_t i) const {
        const auto& v = pieces_[p].vertices;
        const int a = v[i], b = v[(i + 1) % v.size()];
        if (owner_.at({a, b}) != p) return -1;
        auto it = owner_.find({b, a});
        return it == owner_.end() ? -1 : it->second;
    }

    /// The ring of the union of `subset` (ascending piece ids of this group) when that union is a
    /// disk bounded by one simple polygon: every directed edge used once, one outgoing boundary
    /// edge per vertex, one cycle, and no self-intersection in the plane (exact). The ring starts
    /// at the first vertex on it of the first piece that reaches it.
    std::optional<std::vector<int>> diskRing(const std::vector<int>& subset) const {
        std::map<DirectedEdge, int> count;
        for (int p : subset) {
            const auto& v = pieces_[p].vertices;
            for (size_t i = 0; i < v.size(); ++i)
                if (++count[{v[i], v[(i + 1) % v.size()]}] > 1) return std::nullopt;
        }
        std::map<int, int> next;
        for (const auto& [e, c] : count) {
            if (count.count({e.second, e.first})) continue;                    // inside the union
            if (!next.emplace(e.first, e.second).second) return std::nullopt;  // pinched
        }
        int start = -1;
        for (size_t k = 0; k < subset.size() && start < 0; ++k)
            for (int v : pieces_[subset[k]].vertices)
                if (next.count(v)) {
                    start = v;
                    break;
                }
        if (start < 0) return std::nullopt;
        std::vector<int> ring;
        int v = start;
        do {
            ring.push_back(v);
            auto it = next.find(v);
            if (it == next.end() || ring.size() > next.size()) return std::nullopt;
            v = it->second;
        } while (v != start);
        if (ring.size() != next.size() || ring.size() < 3) return std::nullopt;  // several rings
        std::vector<Point2> chart;
        for (int w : ring) chart.push_back(proj_.project(es_.points[w]));
        if (!CGAL::is_simple_2(chart.begin(), chart.end(), K())) return std::nullopt;
        return ring;
    }

    /// The group cut into hole-free pieces (ascending piece ids each), when its union is not a
    /// disk. Regions grow from the smallest free piece, a neighbour joining only while the region
    /// stays a disk with a simple boundary: the edges it shares with the region are one run of
    /// its boundary, and its other vertices are not in the region yet. A piece refused once is
    /// tried again whenever another of its neighbours joins. Then adjacent regions are merged
    /// wherever their union is still a disk (diskRing), which undoes cuts the greedy growth made
    /// needlessly.
    std::vector<std::vector<int>> diskPieces() const {
        std::map<int, int> region;  // piece -> region
        std::vector<std::vector<int>> regions;
        for (int seed : members_) {
            if (region.count(seed)) continue;
            const int r = int(regions.size());
            regions.push_back({});
            std::map<int, int> uses;  // vertex -> pieces of the region using it
            std::deque<int> queue;
            auto join = [&](int p) {
                region[p] = r;
                regions[r].push_back(p);
                for (int v : pieces_[p].vertices) ++uses[v];
                for (size_t i = 0; i < pieces_[p].vertices.size(); ++i) {
                    const int q = across(p, i);
                    if (q >= 0 && !region.count(q)) queue.push_back(q);
                }
            };
            join(seed);
            while (!queue.empty()) {
                const int f = queue.front();
                queue.pop_front();
                if (region.count(f)) continue;
                const auto& v = pieces_[f].vertices;
                const size_t n = v.size();
                std::vector<char> shared(n);
                size_t k = 0;
                for (size_t i = 0; i < n; ++i) {
                    const int q = across(f, i);
                    auto it = q >= 0 ? region.find(q) : region.end();
                    shared[i] = it != region.end() && it->second == r;
                    k += shared[i];
                }
                if (k == 0 || k == n) continue;
                size_t runs = 0, first = 0;
                for (size_t i = 0; i < n; ++i)
                    if (shared[i] && !shared[(i + n - 1) % n]) {
                        ++runs;
                        first = i;
                    }
                if (runs != 1) continue;
                // Edges first .. first+k-1 are shared; vertices first+k+1 .. first-1 must be new.
                bool fresh = true;
                for (size_t j = k + 1; j < n && fresh; ++j)
                    fresh = uses.count(v[(first + j) % n]) == 0;
                if (fresh) join(f);
            }
            std::sort(regions[r].begin(), regions[r].end());
        }
        for (bool merged = true; merged;) {
            merged = false;
            std::set<std::pair<int, int>> adjacent;
            std::map<int, int> regionOf;
            for (size_t r = 0; r < regions.size(); ++r)
                for (int p : regions[r]) regionOf[p] = int(r);
            for (int p : members_)
                for (size_t i = 0; i < pieces_[p].vertices.size(); ++i) {
                    const int q = across(p, i);
                    if (q < 0) continue;
                    const int a = regionOf[p], b = regionOf[q];
                    if (a != b) adjacent.emplace(std::min(a, b), std::max(a, b));
                }
            for (const auto& [a, b] : adjacent) {
                std::vector<int> both = regions[a];
                both.insert(both.end(), regions[b].begin(), regions[b].end());
                std::sort(both.begin(), both.end());
                if (!diskRing(both)) continue;
                regions[a] = std::move(both);
                regions.erase(regions.begin() + b);
                merged = true;
                break;
            }
        }
        return regions;
    }

    const std::vector<int>& members() const { return members_; }

private:
    const ExactScene& es_;
    const std::vector<Piece>& pieces_;
    std::vector<int> members_;  ///< ascending
    PlaneProjection proj_;
    std::map<DirectedEdge, int> owner_;  ///< directed edge -> piece, -1 when used twice
};

void Piece::setRing(std::vector<int> ring, const std::vector<Point3>& points) {
    vertices = std::move(ring);
    std::vector<Point3> pts;
    for (int v : vertices) pts.push_back(points[v]);
    normal = newellNormal(pts);
    plane = Plane3(points[vertices[0]], normal);
}

/// Whether pieces p and q, which both have the welded edge ab, lie in one oriented plane: a
/// vertex of each off the line ab spans one plane with it, and their normals point the same way.
/// Exact, from filtered predicates on the input points (comparing exact planes would evaluate
/// them in rationals every time, since equal planes are what the test usually finds).
bool sameOrientedPlane(const ExactScene& es, const Piece& p, const Piece& q, int a, int b) {
    const Point3& pa = es.points[a];
    const Point3& pb = es.points[b];
    auto offLine = [&](const Piece& pc) -> const Point3* {
        for (int v : pc.vertices)
            if (v != a && v != b && !CGAL::collinear(pa, pb, es.points[v])) return &es.points[v];
        return nullptr;
    };
    const Point3* cp = offLine(p);
    const Point3* cq = offLine(q);
    return cp && cq && CGAL::orientation(pa, pb, *cp, *cq) == CGAL::COPLANAR &&
           CGAL::sign(p.normal * q.normal) == CGAL::POSITIVE;
}

/// One merge round: unions across every welded edge that exactly two pieces of one oriented
/// plane run along in opposite directions, when their materials (and so light flags) agree, and
/// replaces each group by its disk pieces (Group). Returns whether there are fewer pieces.
bool mergeRound(const ExactScene& es, std::vector<Piece>& pieces) {
    std::vector<int> parent(pieces.size());
    std::iota(parent.begin(), parent.end(), 0);
    bool any = false;
    {
        std::map<std::pair<int, int>, std::vector<std::pair<int, bool>>> uses;  // (piece, a < b)
        for (size_t p = 0; p < pieces.size(); ++p) {
            const auto& v = pieces[p].vertices;
            for (size_t i = 0; i < v.size(); ++i) {
                const int a = v[i], b = v[(i + 1) % v.size()];
                uses[std::minmax(a, b)].emplace_back(int(p), a < b);
            }
        }
        for (const auto& [edge, list] : uses) {
            if (list.size() < 2) continue;
            for (size_t i = 0; i < list.size(); ++i)
                for (size_t j = i + 1; j < list.size(); ++j) {
                    const Piece& p = pieces[list[i].first];
                    const Piece& q = pieces[list[j].first];
                    if (list[i].second == list[j].second || p.material != q.material ||
                        p.light != q.light || !sameOrientedPlane(es, p, q, edge.first, edge.second))
                        continue;
                    int samePlane = 0;  // a third piece of this plane here: they overlap
                    if (list.size() > 2)
                        for (const auto& [r, dir] : list)
                            samePlane +=
                                r == list[i].first ||
                                sameOrientedPlane(es, p, pieces[r], edge.first, edge.second);
                    if (list.size() > 2 && samePlane != 2) continue;
                    parent[findRoot(parent, list[i].first)] = findRoot(parent, list[j].first);
                    any = true;
                }
        }
    }
    if (!any) return false;
    std::map<int, std::vector<int>> groups;  // root -> pieces, ascending
    for (size_t p = 0; p < pieces.size(); ++p) groups[findRoot(parent, int(p))].push_back(int(p));
    std::vector<Piece> out;
    auto unite = [&](const std::vector<int>& members, std::vector<int> ring) {
        Piece pc = pieces[members[0]];
        for (size_t k = 1; k < members.size(); ++k)
            pc.faces.insert(pc.faces.end(), pieces[members[k]].faces.begin(),
                            pieces[members[k]].faces.end());
        std::sort(pc.faces.begin(), pc.faces.end());
        // Pieces come in face order, so the first piece's face stays first and names the polygon.
        pc.faces.erase(std::unique(pc.faces.begin(), pc.faces.end()), pc.faces.end());
        pc.setRing(std::move(ring), es.points);
        out.push_back(std::move(pc));
    };
    for (const auto& [root, members] : groups) {
        if (members.size() == 1) {
            out.push_back(pieces[members[0]]);
            continue;
        }
        const Group group(es, pieces, members);
        if (auto ring = group.diskRing(members)) {
            unite(members, std::move(*ring));
            continue;
        }
        for (const auto& part : group.diskPieces()) {
            if (part.size() > 1)
                if (auto ring = group.diskRing(part)) {
                    unite(part, std::move(*ring));
                    continue;
                }
            // Not a simple polygon even so (faces that overlap or touch): as they are.
            for (int p : part) out.push_back(pieces[p]);
        }
    }
    std::sort(out.begin(), out.end(), [](const Piece& a, const Piece& b) { return a.key < b.key; });
    // A group cut into the same disk pieces as in the previous round is no progress.
    const bool merged = out.size() < pieces.size();
    pieces = std::move(out);
    return merged;
}

/// Removes straight vertices from every ring: exactly two distinct neighbours over all rings, on
/// one line through the vertex, which lies between them. Every polygon keeps its shape and every
/// junction with another polygon stays. Returns whether any vertex went.
bool removeStraight(const ExactScene& es, std::vector<Piece>& pieces) {
    std::map<int, std::set<int>> neighbours;
    for (const Piece& pc : pieces)
        for (size_t i = 0, n = pc.vertices.size(); i < n; ++i) {
            neighbours[pc.vertices[i]].insert(pc.vertices[(i + n - 1) % n]);
            neighbours[pc.vertices[i]].insert(pc.vertices[(i + 1) % n]);
        }
    std::set<int> straight;
    for (const auto& [v, nb] : neighbours)
        if (nb.size() == 2 &&
            between(es.points[*nb.begin()], es.points[v], es.points[*nb.rbegin()]))
            straight.insert(v);
    if (straight.empty()) return false;
    for (Piece& pc : pieces) {
        std::vector<int> ring;
        for (int v : pc.vertices)
            if (!straight.count(v)) ring.push_back(v);
        if (ring.size() != pc.vertices.size()) pc.setRing(std::move(ring), es.points);
    }
    return true;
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

    // Planar pieces: planar faces whole, the others as triangle fans.
    std::vector<Piece> pieces;
    auto addPiece = [&](int face, std::vector<int> vids, const Vector3& normal) {
        Piece pc;
        pc.key = int(pieces.size());
        pc.faces = {face};
        pc.vertices = std::move(vids);
        pc.normal = normal;
        pc.plane = Plane3(es.points[pc.vertices[0]], normal);
        pc.material = scene.faces[face].material;
        pc.light = scene.materials[pc.material].emits();
        pieces.push_back(std::move(pc));
    };
    for (size_t f = 0; f < scene.faces.size(); ++f) {
        if (progress && (f & 63) == 63) progress(double(f) / double(scene.faces.size()));
        const Face& face = scene.faces[f];
        std::vector<Point3> pts;
        for (int v : face.vertices) pts.push_back(es.points[v]);
        // A triangle (the faces of triangulated models and mesh exports) is planar: its normal
        // is one cross product, and no planarity test is needed.
        const Vector3 n = pts.size() == 3 ? CGAL::cross_product(pts[1] - pts[0], pts[2] - pts[0])
                                          : newellNormal(pts);
        if (n == CGAL::NULL_VECTOR) {
            diag.warn(face.where, "face of zero area dropped");
            continue;
        }
        bool planar = true;
        if (pts.size() > 3) {
            const Plane3 plane(pts[0], n);
            for (const auto& p : pts)
                if (!plane.has_on(p)) {
                    planar = false;
                    break;
                }
        }
        if (planar) {
            addPiece(int(f), face.vertices, n);
            continue;
        }
        // Not planar: a fan of triangles from the first vertex, each planar by construction.
        diag.warn(face.where, "face is not planar; split into " +
                                  std::to_string(face.vertices.size() - 2) + " triangles");
        for (size_t i = 1; i + 1 < face.vertices.size(); ++i) {
            std::vector<int> tri{face.vertices[0], face.vertices[i], face.vertices[i + 1]};
            const Vector3 tn = CGAL::cross_product(pts[i] - pts[0], pts[i + 1] - pts[0]);
            if (tn == CGAL::NULL_VECTOR) continue;  // a collinear fan triangle covers nothing
            addPiece(int(f), tri, tn);
        }
    }

    // Merge coplanar pieces, then drop the straight vertices their unions leave; dropping them
    // can make pieces share an edge they only met in at a T-junction, so repeat until nothing
    // changes (two or three rounds).
    for (int round = 0; round < 16; ++round) {
        const bool merged = mergeRound(es, pieces);
        const bool removed = removeStraight(es, pieces);
        if (!merged && !removed) break;
    }

    std::map<std::pair<int, int>, int> edgeIds;
    for (Piece& pc : pieces) {
        Polygon poly;
        poly.face = pc.faces[0];
        poly.faces = std::move(pc.faces);
        poly.vertices = std::move(pc.vertices);
        poly.plane = pc.plane;
        poly.proj = PlaneProjection(poly.plane);
        poly.material = pc.material;
        poly.light = pc.light;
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
    }

    // Flat edges: two polygons of one oriented plane on opposite sides (they run along the edge
    // in opposite directions).
    auto forward = [&](const Polygon& poly, int eid) {
        const size_t i =
            size_t(std::find(poly.edges.begin(), poly.edges.end(), eid) - poly.edges.begin());
        return poly.vertices[i] == es.edges[eid].a;
    };
    for (size_t e = 0; e < es.edges.size(); ++e) {
        Edge& edge = es.edges[e];
        if (edge.polygons.size() != 2) continue;
        const Polygon& p = es.polygons[edge.polygons[0]];
        const Polygon& q = es.polygons[edge.polygons[1]];
        edge.flat = forward(p, int(e)) != forward(q, int(e)) && p.plane == q.plane;
    }
    es.corner.assign(es.points.size(), 0);
    for (size_t v = 0; v < es.points.size(); ++v) {
        std::vector<int> ends;
        for (int eid : es.vertexEdges[v])
            if (!es.edges[eid].flat)
                ends.push_back(es.edges[eid].a == int(v) ? es.edges[eid].b : es.edges[eid].a);
        es.corner[v] =
            !(ends.empty() ||
              (ends.size() == 2 && between(es.points[ends[0]], es.points[v], es.points[ends[1]])));
    }

    std::vector<Box3> boxes;
    for (const auto& p : es.polygons) boxes.push_back(p.box);
    es.tree = BoxTree(std::move(boxes));
    return es;
}

}  // namespace dmesh::exact
