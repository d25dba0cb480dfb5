// The uniform-grid baseline: the exact mesher's polygons (scenePolygons), each cut by a square
// grid in its own plane. Plain doubles from there on; the only tolerance is the welding distance.
#include "study/uniform_mesher.h"
#include "core/geometry.h"

#include "mesher/mesher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>

namespace dmesh {

namespace {

using geo::cross;
using geo::dot;
using geo::norm;
using geo::sub;

using Clock = std::chrono::steady_clock;

/// Diagonal of the bounding box: the size that the tolerances are relative to.
double boxDiagonal(const std::vector<Vec3d>& pts) {
    Vec3d lo = pts[0], hi = pts[0];
    for (const Vec3d& p : pts)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
        }
    return norm(sub(hi, lo));
}

/// Welding distance relative to the grid spacing.
constexpr double kWeld = 1e-9;

struct P2 {
    double x = 0, y = 0;
};
double cross2(const P2& a, const P2& b, const P2& c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/// A polygon of the mesh with its grid frame: origin at the first corner, u along the first
/// edge, v = n x u (so counter-clockwise in (u, v) is counter-clockwise from the front).
struct GridPolygon {
    int face = -1;
    std::vector<int> faces;
    bool light = false;
    int material = 0;
    std::vector<Vec3d> corners;  ///< input doubles
    Vec3d normal{0, 0, 0};
    double area = 0;
    Vec3d u{0, 0, 0}, v{0, 0, 0};
    std::vector<P2> q;                     ///< the corners in the frame
    std::vector<std::vector<int>> convex;  ///< convex pieces (corner indices, counter-clockwise)
    double perimeter = 0;
};

/// A point of a clipped cell; `corner` is the polygon corner it is, or -1.
struct ClipPt {
    double c[2];
    int corner;
};

/// Convex at b (a, b, c counter-clockwise), allowing straight angles up to rounding.
bool convexCorner(const P2& a, const P2& b, const P2& c) {
    const double la = std::hypot(b.x - a.x, b.y - a.y), lc = std::hypot(c.x - b.x, c.y - b.y);
    return cross2(a, b, c) >= -1e-12 * la * lc;
}

/// p strictly inside or on triangle (a, b, c), which is counter-clockwise.
bool inTriangle(const P2& p, const P2& a, const P2& b, const P2& c) {
    return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

/// Cuts a simple counter-clockwise polygon into convex pieces: ear clipping, then merging
/// triangles across their diagonals wherever both ends stay convex (Hertel-Mehlhorn).
std::vector<std::vector<int>> convexPieces(const std::vector<P2>& q) {
    const int n = int(q.size());
    bool convex = true;
    for (int i = 0; i < n && convex; ++i)
        convex = convexCorner(q[(i + n - 1) % n], q[i], q[(i + 1) % n]);
    std::vector<std::vector<int>> pieces;
    if (convex) {
        std::vector<int> all(n);
        for (int i = 0; i < n; ++i) all[i] = i;
        pieces.push_back(std::move(all));
        return pieces;
    }
    // Ear clipping. An ear is a strictly convex corner with no other corner in its triangle.
    std::vector<int> ring(n);
    for (int i = 0; i < n; ++i) ring[i] = i;
    while (ring.size() > 3) {
        const int m = int(ring.size());
        int ear = -1;
        for (int i = 0; i < m && ear < 0; ++i) {
            const int a = ring[(i + m - 1) % m], b = ring[i], c = ring[(i + 1) % m];
            const double cr = cross2(q[a], q[b], q[c]);
            if (cr <= 0) continue;
            bool empty = true;
            for (int j = 0; j < m && empty; ++j) {
                const int p = ring[j];
                if (p == a || p == b || p == c) continue;
                // A corner at the same place as a, b or c (a pinched polygon) does not block.
                auto same = [&](int k) { return q[p].x == q[k].x && q[p].y == q[k].y; };
                if (same(a) || same(b) || same(c)) continue;
                empty = !inTriangle(q[p], q[a], q[b], q[c]);
            }
            if (empty) ear = i;
        }
        if (ear < 0) {
            // Not simple (README: polygons are assumed simple): clip the widest convex corner.
            double best = -std::numeric_limits<double>::infinity();
            for (int i = 0; i < m; ++i) {
                const double cr =
                    cross2(q[ring[(i + m - 1) % m]], q[ring[i]], q[ring[(i + 1) % m]]);
                if (cr > best) best = cr, ear = i;
            }
        }
        const int a = ring[(ear + m - 1) % m], b = ring[ear], c = ring[(ear + 1) % m];
        if (cross2(q[a], q[b], q[c]) > 0) pieces.push_back({a, b, c});
        ring.erase(ring.begin() + ear);
    }
    if (cross2(q[ring[0]], q[ring[1]], q[ring[2]]) > 0) pieces.push_back(ring);

    // Merge across shared edges: piece P has a->b, piece Q has b->a.
    std::map<std::pair<int, int>, int> owner;  // directed edge -> piece
    for (int p = 0; p < int(pieces.size()); ++p)
        for (size_t i = 0; i < pieces[p].size(); ++i)
            owner[{pieces[p][i], pieces[p][(i + 1) % pieces[p].size()]}] = p;
    std::vector<bool> alive(pieces.size(), true);
    for (int p = 0; p < int(pieces.size()); ++p) {
        bool merged = true;
        while (merged && alive[p]) {
            merged = false;
            const std::vector<int>& P = pieces[p];
            for (size_t i = 0; i < P.size() && !merged; ++i) {
                const int a = P[i], b = P[(i + 1) % P.size()];
                auto it = owner.find({b, a});
                if (it == owner.end() || it->second == p) continue;
                const int qi = it->second;
                // P rotated to [a, b, p1..pk], Q to [b, a, q1..qm]; merged [a, q1..qm, b, p1..pk].
                std::vector<int> pr, qr;
                for (size_t k = 0; k < P.size(); ++k) pr.push_back(P[(i + k) % P.size()]);
                const std::vector<int>& Q = pieces[qi];
                const size_t jq = size_t(std::find(Q.begin(), Q.end(), b) - Q.begin());
                for (size_t k = 0; k < Q.size(); ++k) qr.push_back(Q[(jq + k) % Q.size()]);
                const int pk = pr.back(), p1 = pr[2], q1 = qr[2], qm = qr.back();
                if (!convexCorner(q[pk], q[a], q[q1]) || !convexCorner(q[qm], q[b], q[p1]))
                    continue;
                std::vector<int> m{a};
                m.insert(m.end(), qr.begin() + 2, qr.end());
                m.push_back(b);
                m.insert(m.end(), pr.begin() + 2, pr.end());
                owner.erase({a, b});
                owner.erase({b, a});
                for (size_t k = 0; k < m.size(); ++k) owner[{m[k], m[(k + 1) % m.size()]}] = p;
                pieces[p] = std::move(m);
                alive[qi] = false;
                merged = true;
            }
        }
    }
    std::vector<std::vector<int>> out;
    for (size_t p = 0; p < pieces.size(); ++p)
        if (alive[p]) out.push_back(std::move(pieces[p]));
    return out;
}

/// The polygons of the exact mesher (scenePolygons: its exact planarity tests and merging of
/// coplanar faces), each with its grid frame.
std::vector<GridPolygon> buildPolygons(const Scene& scene, Diagnostics& diag) {
    std::vector<GridPolygon> polys;
    for (const MeshPolygon& mp : scenePolygons(scene, diag)) {
        GridPolygon g;
        g.face = mp.face;
        g.faces = mp.faces;
        g.material = mp.material;
        g.light = mp.light;
        g.corners = mp.outline;
        g.area = mp.area;
        g.normal = mp.normal;
        // u: the first edge made orthogonal to n (it is already, up to rounding).
        Vec3d e{0, 0, 0};
        double el = 0;
        for (size_t i = 1; i < g.corners.size() && !(el > 0); ++i) {
            e = sub(g.corners[i], g.corners[0]);
            const double en = dot(e, g.normal);
            for (int k = 0; k < 3; ++k) e[k] -= en * g.normal[k];
            el = norm(e);
        }
        g.u = {e[0] / el, e[1] / el, e[2] / el};
        g.v = cross(g.normal, g.u);
        for (size_t i = 0; i < g.corners.size(); ++i) {
            const Vec3d d = sub(g.corners[i], g.corners[0]);
            g.q.push_back({dot(d, g.u), dot(d, g.v)});
            g.perimeter += norm(sub(g.corners[(i + 1) % g.corners.size()], g.corners[i]));
        }
        g.q[0] = {0, 0};
        g.convex = convexPieces(g.q);
        polys.push_back(std::move(g));
    }
    return polys;
}

/// Sutherland-Hodgman against one axis-parallel half-plane: keeps c[axis] >= at (upper) or
/// <= at. Points cut from an edge get c[axis] = at exactly, so cells that share a grid line
/// compute the same points on it up to rounding of the other coordinate.
void clipHalf(const std::vector<ClipPt>& in, std::vector<ClipPt>& out, int axis, double at,
              bool upper) {
    out.clear();
    const size_t n = in.size();
    if (n == 0) return;
    auto inside = [&](const ClipPt& p) { return upper ? p.c[axis] >= at : p.c[axis] <= at; };
    auto cut = [&](ClipPt a, ClipPt b) {
        // Same result whichever way the edge is walked.
        if (a.c[axis] > b.c[axis]) std::swap(a, b);
        const int o = 1 - axis;
        const double t = (at - a.c[axis]) / (b.c[axis] - a.c[axis]);
        ClipPt r;
        r.c[axis] = at;
        r.c[o] = a.c[o] + t * (b.c[o] - a.c[o]);
        r.corner = -1;
        return r;
    };
    const ClipPt* prev = &in[n - 1];
    bool prevIn = inside(*prev);
    for (size_t i = 0; i < n; ++i) {
        const ClipPt& cur = in[i];
        const bool curIn = inside(cur);
        if (curIn) {
            if (!prevIn) out.push_back(cut(*prev, cur));
            out.push_back(cur);
        } else if (prevIn) {
            out.push_back(cut(*prev, cur));
        }
        prev = &cur;
        prevIn = curIn;
    }
}

/// Nodes and triangles of one polygon in its frame.
struct LocalMesh {
    struct Node {
        double x, y;
        int corner;  ///< polygon corner it is (its 3D point is the input double), or -1
    };
    std::vector<Node> nodes;
    std::vector<std::array<int, 3>> triangles;
};

struct PairHash {
    size_t operator()(const std::pair<int64_t, int64_t>& k) const {
        return std::hash<int64_t>()(k.first * int64_t(0x9E3779B97F4A7C15) ^ k.second);
    }
};

/// Welds points closer than `tol` (in each coordinate) into one node. Buckets are 4 tol wide
/// and centred on multiples of 4 tol (grid points fall in the middle of one), so a point needs
/// the neighbouring bucket only when it lies within tol of a bucket's edge.
class Welder {
public:
    Welder(LocalMesh& mesh, double tol, long& nodeBudget)
        : mesh_(mesh), tol_(tol), width_(4 * tol), budget_(nodeBudget) {}

    int node(const ClipPt& p) {
        const double fx = p.c[0] / width_ + 0.5, fy = p.c[1] / width_ + 0.5;
        const int64_t ix = int64_t(std::floor(fx)), iy = int64_t(std::floor(fy));
        const double rx = fx - double(ix), ry = fy - double(iy);
        const int x0 = rx < 0.25 ? -1 : 0, x1 = rx > 0.75 ? 1 : 0;
        const int y0 = ry < 0.25 ? -1 : 0, y1 = ry > 0.75 ? 1 : 0;
        for (int dx = x0; dx <= x1; ++dx)
            for (int dy = y0; dy <= y1; ++dy) {
                auto it = buckets_.find({ix + dx, iy + dy});
                if (it == buckets_.end()) continue;
                for (int k = it->second; k >= 0; k = next_[k]) {
                    LocalMesh::Node& q = mesh_.nodes[k];
                    if (std::abs(q.x - p.c[0]) <= tol_ && std::abs(q.y - p.c[1]) <= tol_) {
                        if (q.corner < 0 && p.corner >= 0) {
                            q.corner = p.corner;
                            q.x = p.c[0];
                            q.y = p.c[1];
                        }
                        return k;
                    }
                }
            }
        if (--budget_ < 0)
            throw LimitError("uniform mesh: more than " + std::to_string(kUniformMaxNodes) +
                             " nodes; use a larger element size or fewer target nodes");
        const int id = int(mesh_.nodes.size());
        mesh_.nodes.push_back({p.c[0], p.c[1], p.corner});
        auto [it, fresh] = buckets_.emplace(std::make_pair(ix, iy), id);
        next_.push_back(fresh ? -1 : it->second);
        it->second = id;
        return id;
    }

private:
    LocalMesh& mesh_;
    double tol_, width_;
    long& budget_;
    std::unordered_map<std::pair<int64_t, int64_t>, int, PairHash> buckets_;
    std::vector<int> next_;  ///< chain of nodes in the same bucket
};

/// Triangulates one clipped cell (convex, counter-clockwise, possibly with straight corners)
/// by clipping ears: a strictly convex corner whose removal leaves a polygon of positive area,
/// so that no corner ends up inside another triangle's edge (no T-junction with the next
/// cell). Emits triangles of local indices; a full cell gives two.
void triangulateCell(const std::vector<ClipPt>& pts, double tol,
                     std::vector<std::array<int, 3>>& tris) {
    auto P = [&](int i) { return P2{pts[i].c[0], pts[i].c[1]}; };
    // Height of b over the line a-c greater than tol, on the left.
    auto strict = [&](int a, int b, int c) {
        const P2 pa = P(a), pb = P(b), pc = P(c);
        const double l = std::hypot(pc.x - pa.x, pc.y - pa.y);
        return cross2(pa, pb, pc) > tol * l;
    };
    std::vector<int> ring(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) ring[i] = int(i);
    while (ring.size() > 3) {
        const int m = int(ring.size());
        int ear = -1;
        for (int i = 0; i < m && ear < 0; ++i) {
            const int a = ring[(i + m - 1) % m], b = ring[i], c = ring[(i + 1) % m];
            if (!strict(a, b, c)) continue;
            // The rest must keep some corner off the line a-c.
            const P2 pa = P(a), pc = P(c);
            const double l = std::hypot(pc.x - pa.x, pc.y - pa.y);
            for (int j = 0; j < m && ear < 0; ++j) {
                const int p = ring[j];
                if (p != a && p != b && p != c && std::abs(cross2(pa, P(p), pc)) > tol * l) ear = i;
            }
        }
        if (ear < 0) return;  // only a sliver of height below tol is left
        tris.push_back({ring[(ear + m - 1) % m], ring[ear], ring[(ear + 1) % m]});
        ring.erase(ring.begin() + ear);
    }
    if (ring.size() == 3 && strict(ring[0], ring[1], ring[2]))
        tris.push_back({ring[0], ring[1], ring[2]});
}

/// Grids one polygon with spacing h.
void meshPolygon(const GridPolygon& g, double h, long& budget, LocalMesh& out) {
    out.nodes.clear();
    out.triangles.clear();
    const double tol = kWeld * h;
    Welder welder(out, tol, budget);
    // A corner within tol of a grid line is moved onto it (in the frame only; its 3D point
    // stays the input double): a corner meant to be on the line but a rounding error off it
    // would otherwise be cut away from the cell beside it and its node lose the corner's place.
    std::vector<P2> q = g.q;
    for (P2& p : q)
        for (double* c : {&p.x, &p.y}) {
            const double line = std::round(*c / h) * h;
            if (std::abs(*c - line) <= tol) *c = line;
        }
    std::vector<ClipPt> piece, a, b, cell;
    std::vector<std::array<int, 3>> local;
    std::vector<int> ids;
    for (const std::vector<int>& conv : g.convex) {
        piece.clear();
        double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
        for (int k : conv) {
            piece.push_back({{q[k].x, q[k].y}, k});
            ylo = std::min(ylo, q[k].y);
            yhi = std::max(yhi, q[k].y);
        }
        const long j0 = long(std::floor(ylo / h));
        const long j1 = std::max(j0, long(std::ceil(yhi / h)) - 1);
        for (long j = j0; j <= j1; ++j) {
            clipHalf(piece, a, 1, double(j) * h, true);
            clipHalf(a, b, 1, double(j + 1) * h, false);
            if (b.size() < 3) continue;
            const std::vector<ClipPt> strip = b;
            double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo;
            for (const ClipPt& p : strip) {
                xlo = std::min(xlo, p.c[0]);
                xhi = std::max(xhi, p.c[0]);
            }
            const long i0 = long(std::floor(xlo / h));
            const long i1 = std::max(i0, long(std::ceil(xhi / h)) - 1);
            for (long i = i0; i <= i1; ++i) {
                clipHalf(strip, a, 0, double(i) * h, true);
                clipHalf(a, b, 0, double(i + 1) * h, false);
                // Drop consecutive points closer than tol, keeping the corner among them.
                cell.clear();
                for (const ClipPt& p : b) {
                    if (!cell.empty() && std::abs(cell.back().c[0] - p.c[0]) <= tol &&
                        std::abs(cell.back().c[1] - p.c[1]) <= tol) {
                        if (cell.back().corner < 0 && p.corner >= 0) cell.back() = p;
                        continue;
                    }
                    cell.push_back(p);
                }
                while (cell.size() > 1 && std::abs(cell.back().c[0] - cell[0].c[0]) <= tol &&
                       std::abs(cell.back().c[1] - cell[0].c[1]) <= tol) {
                    if (cell[0].corner < 0 && cell.back().corner >= 0) cell[0] = cell.back();
                    cell.pop_back();
                }
                if (cell.size() < 3) continue;
                local.clear();
                triangulateCell(cell, tol, local);
                if (local.empty()) continue;
                ids.assign(cell.size(), -1);
                for (const auto& t : local)
                    for (int c : t)
                        if (ids[c] < 0) ids[c] = welder.node(cell[c]);
                for (const auto& t : local) {
                    const std::array<int, 3> n{ids[t[0]], ids[t[1]], ids[t[2]]};
                    if (n[0] == n[1] || n[1] == n[2] || n[2] == n[0]) continue;
                    out.triangles.push_back(n);
                }
            }
        }
    }
}

struct VecHash {
    size_t operator()(const Vec3d& p) const {
        size_t h = 0;
        for (double c : p) h = h * 1000003u ^ std::hash<double>()(c);
        return h;
    }
};

/// Nodes of all polygons at spacing h (throws LimitError past the bound).
long countNodes(const std::vector<GridPolygon>& polys, double h) {
    long budget = kUniformMaxNodes, total = 0;
    LocalMesh local;
    for (const GridPolygon& g : polys) {
        meshPolygon(g, h, budget, local);
        total += long(local.nodes.size());
    }
    return total;
}

DiscontinuityMesh assemble(const Scene& scene, const std::vector<GridPolygon>& polys, double h) {
    DiscontinuityMesh out;
    out.materials = scene.materials;
    long budget = kUniformMaxNodes;
    LocalMesh local;
    std::unordered_map<Vec3d, int, VecHash> vertexIds;
    std::vector<std::array<int, 4>> edges;  // node a < node b, triangle, edge index
    for (size_t pi = 0; pi < polys.size(); ++pi) {
        const GridPolygon& g = polys[pi];
        meshPolygon(g, h, budget, local);
        MeshPolygon mp;
        mp.face = g.face;
        mp.faces = g.faces;
        mp.name = scene.faceName(size_t(g.face));
        mp.material = g.material;
        mp.light = g.light;
        mp.normal = g.normal;
        mp.area = g.area;
        mp.outline = g.corners;
        mp.firstTriangle = int(out.triangles.size());
        const int firstNode = int(out.nodes.size());
        const Vec3d& o = g.corners[0];
        for (const LocalMesh::Node& n : local.nodes) {
            Vec3d p;
            if (n.corner >= 0) {
                p = g.corners[n.corner];
            } else {
                for (int k = 0; k < 3; ++k) p[k] = o[k] + n.x * g.u[k] + n.y * g.v[k];
            }
            for (double& c : p) c += 0.0;  // -0 and +0: one vertex
            auto [it, fresh] = vertexIds.emplace(p, int(out.vertices.size()));
            if (fresh) out.vertices.push_back(p);
            out.nodes.push_back({it->second, int(pi)});
        }
        edges.clear();
        for (const auto& t : local.triangles) {
            MeshTriangle mt;
            mt.polygon = int(pi);
            for (int c = 0; c < 3; ++c) mt.node[c] = firstNode + t[c];
            const int ti = int(out.triangles.size());
            for (int c = 0; c < 3; ++c) {
                const int a = t[c], b = t[(c + 1) % 3];
                edges.push_back({std::min(a, b), std::max(a, b), ti, c});
            }
            out.triangles.push_back(mt);
        }
        // An edge of one triangle only is on the outline.
        std::sort(edges.begin(), edges.end());
        for (size_t e = 0; e < edges.size();) {
            size_t f = e;
            while (f < edges.size() && edges[f][0] == edges[e][0] && edges[f][1] == edges[e][1])
                ++f;
            const EdgeType type = f - e == 1 ? EdgeType::Boundary : EdgeType::Refinement;
            for (size_t k = e; k < f; ++k) out.triangles[edges[k][2]].edge[edges[k][3]] = type;
            e = f;
        }
        mp.triangleCount = int(out.triangles.size()) - mp.firstTriangle;
        if (g.light)
            ++out.stats.lights;
        else
            ++out.stats.receivers;
        out.polygons.push_back(std::move(mp));
    }
    out.stats.polygons = int(out.polygons.size());
    out.stats.vertices = int(out.vertices.size());
    out.stats.nodes = int(out.nodes.size());
    out.stats.triangles = int(out.triangles.size());
    return out;
}

std::string fmt(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return buf;
}

/// The spacing whose node count is within 5% of `target`: rescaling by sqrt(nodes / target)
/// (nodes grow like 1/h^2), then bisection of the bracket once rescaling stops helping.
double searchSpacing(const std::vector<GridPolygon>& polys, long target) {
    double totalArea = 0, largest = 0;
    for (const GridPolygon& g : polys) {
        totalArea += g.area;
        largest = std::max(largest, boxDiagonal(g.corners));
    }
    auto within = [&](long n) { return std::abs(double(n - target)) <= 0.05 * double(target); };
    double h = std::sqrt(totalArea / double(target));
    double fine = 0, coarse = std::numeric_limits<double>::infinity();  // bracket of h
    long closest = -1;
    double closestH = h;
    for (int it = 0; it < 80; ++it) {
        const long n = countNodes(polys, h);
        if (within(n)) return h;
        if (closest < 0 || std::abs(double(n - target)) < std::abs(double(closest - target)))
            closest = n, closestH = h;
        if (n > target)
            fine = std::max(fine, h);
        else
            coarse = std::min(coarse, h);
        if (n > target && h > 4 * largest) break;  // every polygon is one cell: fewest nodes
        if (coarse < std::numeric_limits<double>::infinity() && coarse - fine <= 1e-12 * coarse)
            break;  // the count jumps over the window here
        double next = h * std::sqrt(double(n) / double(target));
        if (it >= 6 || !(next > fine && next < coarse))
            next = std::isinf(coarse) ? 2 * h : 0.5 * (fine + coarse);
        h = next;
    }
    throw LimitError("uniform mesh: no element size gives " + std::to_string(target) +
                     " nodes within 5% (closest: " + std::to_string(closest) + " nodes at " +
                     fmt(closestH) + ")");
}

}  // namespace

DiscontinuityMesh uniformMesh(const Scene& scene, const UniformMeshOptions& options,
                              Diagnostics& diag, double* elementSize) {
    const auto t0 = Clock::now();
    if (!(options.elementSize >= 0) || std::isinf(options.elementSize))
        throw LimitError("uniform mesh: the element size must be finite and positive (" +
                         fmt(options.elementSize) + ")");
    if (options.elementSize == 0 && options.targetNodes <= 0)
        throw LimitError("uniform mesh: give an element size or a target node count");
    const std::vector<GridPolygon> polys = buildPolygons(scene, diag);
    double h = options.elementSize;
    if (h == 0) {
        const long minimum = 3 * long(polys.size());
        if (options.targetNodes < minimum)
            throw LimitError("uniform mesh: " + std::to_string(options.targetNodes) +
                             " target nodes is below 3 per polygon (" +
                             std::to_string(polys.size()) + " polygons)");
        if (options.targetNodes > kUniformMaxNodes)
            throw LimitError("uniform mesh: more than " + std::to_string(kUniformMaxNodes) +
                             " target nodes");
        h = searchSpacing(polys, options.targetNodes);
    } else {
        // Every node covers at most about h^2: refuse before allocating anything.
        double area = 0;
        for (const GridPolygon& g : polys) area += g.area;
        if (area / (h * h) > double(kUniformMaxNodes))
            throw LimitError("uniform mesh: element size " + fmt(h) + " gives more than " +
                             std::to_string(kUniformMaxNodes) + " nodes");
    }
    if (elementSize) *elementSize = h;
    DiscontinuityMesh out = assemble(scene, polys, h);
    out.stats.secondsTriangulation = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
}

}  // namespace dmesh
