#include "solver/reconstruction.h"

#include <algorithm>
#include <cmath>

#include "core/geometry.h"

namespace dmesh {

using namespace geo;

Reconstruction::Reconstruction(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& values,
                               ReconstructionMode mode)
    : mesh_(mesh), values_(values), mode_(mode), grids_(mesh.polygons.size()) {
    auto pos = [&](int node) -> const Vec3d& { return mesh.vertices[mesh.nodes[node].vertex]; };
    frames_.resize(mesh.triangles.size());
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        Frame& f = frames_[t];
        f.a = pos(tri.node[0]);
        f.e1 = sub(pos(tri.node[1]), f.a);
        f.e2 = sub(pos(tri.node[2]), f.a);
        f.nn = cross(f.e1, f.e2);
        f.d = dot(f.nn, f.nn);
    }
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        const MeshPolygon& poly = mesh.polygons[p];
        Grid& g = grids_[p];
        // Chart: drop the dominant axis of the normal.
        int drop = 0;
        for (int k = 1; k < 3; ++k)
            if (std::abs(poly.normal[k]) > std::abs(poly.normal[drop])) drop = k;
        g.axisU = drop == 0 ? 1 : 0;
        g.axisV = drop == 2 ? 1 : 2;
        double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
        for (int t = poly.firstTriangle; t < poly.firstTriangle + poly.triangleCount; ++t)
            for (int c = 0; c < 3; ++c) {
                const Vec3d& q = pos(mesh.triangles[t].node[c]);
                lo[0] = std::min(lo[0], q[g.axisU]);
                hi[0] = std::max(hi[0], q[g.axisU]);
                lo[1] = std::min(lo[1], q[g.axisV]);
                hi[1] = std::max(hi[1], q[g.axisV]);
            }
        if (poly.triangleCount == 0) continue;
        g.size = std::max(hi[0] - lo[0], hi[1] - lo[1]);
        // About two triangles per cell.
        const double area = std::max((hi[0] - lo[0]) * (hi[1] - lo[1]), 1e-300);
        g.cell = std::max(std::sqrt(2 * area / poly.triangleCount), g.size * 1e-6);
        g.u0 = lo[0];
        g.v0 = lo[1];
        g.nu = std::max(1, std::min(4096, int(std::ceil((hi[0] - lo[0]) / g.cell)) + 1));
        g.nv = std::max(1, std::min(4096, int(std::ceil((hi[1] - lo[1]) / g.cell)) + 1));
        std::vector<std::vector<int>> cells(size_t(g.nu) * g.nv);
        for (int t = poly.firstTriangle; t < poly.firstTriangle + poly.triangleCount; ++t) {
            double a0 = 1e300, a1 = -1e300, c0 = 1e300, c1 = -1e300;
            for (int c = 0; c < 3; ++c) {
                const Vec3d& q = pos(mesh.triangles[t].node[c]);
                a0 = std::min(a0, q[g.axisU]);
                a1 = std::max(a1, q[g.axisU]);
                c0 = std::min(c0, q[g.axisV]);
                c1 = std::max(c1, q[g.axisV]);
            }
            auto idx = [&](double x, double o, int n) {
                return std::clamp(int(std::floor((x - o) / g.cell)), 0, n - 1);
            };
            for (int j = idx(c0, g.v0, g.nv); j <= idx(c1, g.v0, g.nv); ++j)
                for (int i = idx(a0, g.u0, g.nu); i <= idx(a1, g.u0, g.nu); ++i)
                    cells[size_t(j) * g.nu + i].push_back(t);
        }
        g.start.assign(cells.size() + 1, 0);
        for (size_t c = 0; c < cells.size(); ++c)
            g.start[c + 1] = g.start[c] + int(cells[c].size());
        g.items.reserve(g.start.back());
        for (const auto& c : cells) g.items.insert(g.items.end(), c.begin(), c.end());
    }
}

Vec3d Reconstruction::at(int triangle, double b1, double b2) const {
    const MeshTriangle& t = mesh_.triangles[triangle];
    const Vec3d& a = values_[t.node[0]];
    const Vec3d& b = values_[t.node[1]];
    const Vec3d& c = values_[t.node[2]];
    if (mode_ == ReconstructionMode::Constant) b1 = b2 = 1.0 / 3;
    const double b0 = 1 - b1 - b2;
    return {b0 * a[0] + b1 * b[0] + b2 * c[0], b0 * a[1] + b1 * b[1] + b2 * c[1],
            b0 * a[2] + b1 * b[2] + b2 * c[2]};
}

std::optional<MeshLocation> Reconstruction::locate(int polygon, const Vec3d& p, double tolerance,
                                                   int hint) const {
    if (polygon < 0 || polygon >= int(grids_.size())) return std::nullopt;
    const Grid& g = grids_[polygon];
    if (g.start.empty()) return std::nullopt;
    const MeshPolygon& poly = mesh_.polygons[polygon];
    const Vec3d& n = poly.normal;
    const double tol = tolerance * g.size;
    // Off the plane by more than the tolerance: not on this polygon.
    const Vec3d& any =
        mesh_.vertices[mesh_.nodes[mesh_.triangles[poly.firstTriangle].node[0]].vertex];
    if (std::abs(dot(n, sub(p, any))) > tol) return std::nullopt;
    const int i = int(std::floor((p[g.axisU] - g.u0) / g.cell));
    const int j = int(std::floor((p[g.axisV] - g.v0) / g.cell));
    std::optional<MeshLocation> best;
    double bestScore = -1e300;
    // Tests triangle t; true when p is inside it.
    auto test = [&](int t) {
        const Frame& f = frames_[t];
        if (f.d == 0) return false;
        const Vec3d q = sub(p, f.a);
        const double b1 = dot(cross(q, f.e2), f.nn) / f.d;
        const double b2 = dot(cross(f.e1, q), f.nn) / f.d;
        const double score = std::min({1 - b1 - b2, b1, b2});  // >= 0 inside
        if (score > bestScore) {
            bestScore = score;
            best = MeshLocation{t, b1, b2};
        }
        return score >= 0;
    };
    if (hint >= poly.firstTriangle && hint < poly.firstTriangle + poly.triangleCount && test(hint))
        return best;
    // Tests the triangles listed in cell (ci, cj); true when p is inside one of them.
    auto search = [&](int ci, int cj) {
        if (ci < 0 || cj < 0 || ci >= g.nu || cj >= g.nv) return false;
        const size_t cell = size_t(cj) * g.nu + ci;
        for (int k = g.start[cell]; k < g.start[cell + 1]; ++k)
            if (test(g.items[k])) return true;
        return false;
    };
    // A triangle is listed in every cell its bounding box meets, so one that contains p is in
    // p's own cell: the neighbours only matter for a point just outside, within rounding.
    if (search(i, j)) return best;
    for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
            if ((di != 0 || dj != 0) && search(i + di, j + dj)) return best;
    // On an edge, within rounding: accept the nearest triangle.
    if (best && bestScore > -1e-9) return best;
    return std::nullopt;
}

std::optional<Vec3d> Reconstruction::at(int polygon, const Vec3d& p) const {
    const auto loc = locate(polygon, p);
    if (!loc) return std::nullopt;
    return at(loc->triangle, loc->b1, loc->b2);
}

}  // namespace dmesh
