#include "pipeline/adaptive_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "core/bvh.h"
#include "core/geometry.h"
#include "solver/backprojection.h"

namespace dmesh {

using namespace geo;

namespace {

double lum(const Vec3d& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

/// One round's estimate: per triangle the absolute error x area (`err`), the relative error
/// against the floor (`rel`), the centroid; and the brightest reflected direct light.
struct Estimate {
    std::vector<double> err, rel, area;
    std::vector<Vec3d> centre;
    std::vector<uint8_t> refinable;  ///< visible, with area, and not below the size floor
};

Estimate estimate(const DiscontinuityMesh& mesh, const AdaptiveOptions& opt, double minSize,
                  Diagnostics& diag, tbb::task_arena& arena,
                  const std::function<void(const char*, double)>& report) {
    SolveOptions so;
    so.maxBounces = 0;
    so.threads = opt.threads;
    const Solution direct = solveRadiosity(mesh, so, diag, report);
    const OccluderSet occ(mesh);
    const std::vector<LightSource> lights = meshLights(mesh);
    const size_t n = mesh.triangles.size();
    Estimate es;
    es.err.assign(n, 0);
    es.rel.assign(n, 0);
    es.area.assign(n, 0);
    es.centre.resize(n);
    es.refinable.assign(n, 0);
    std::vector<double> exactReflected(n, 0), interpReflected(n, 0);
    auto kd = [&](int polygon) -> const Vec3d& {
        return mesh.materials[mesh.polygons[polygon].material].kd;
    };
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& r) {
                report("", 0.5);  // from a worker: a throw cancels the loop
                for (size_t t = r.begin(); t < r.end(); ++t) {
                    const auto& tri = mesh.triangles[t];
                    if (tri.hidden) continue;
                    const Vec3d& a = mesh.vertices[mesh.nodes[tri.node[0]].vertex];
                    const Vec3d& b = mesh.vertices[mesh.nodes[tri.node[1]].vertex];
                    const Vec3d& c = mesh.vertices[mesh.nodes[tri.node[2]].vertex];
                    const double area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
                    if (!(area > 0)) continue;
                    es.area[t] = area;
                    es.centre[t] = mul(add(add(a, b), c), 1.0 / 3);
                    const MeshPolygon& poly = mesh.polygons[tri.polygon];
                    Vec3d e{0, 0, 0};
                    for (const auto& l : lights) {
                        if (l.polygon == tri.polygon) continue;
                        e = madd(e, l.radiance,
                                 M_PI * visibleFormFactor(es.centre[t], poly.normal, tri.polygon, l,
                                                          occ));
                    }
                    Vec3d interp{0, 0, 0};
                    double interpLum = 0;
                    for (int k = 0; k < 3; ++k) {
                        interpLum += lum(direct.irradiance[tri.node[k]]) / 3;
                        interp = madd(interp, direct.irradiance[tri.node[k]], 1.0 / 3);
                    }
                    es.err[t] = std::abs(lum(e) - interpLum) * area;
                    const Vec3d& rho = kd(tri.polygon);
                    exactReflected[t] = lum({rho[0] * e[0], rho[1] * e[1], rho[2] * e[2]});
                    interpReflected[t] =
                        lum({rho[0] * interp[0], rho[1] * interp[1], rho[2] * interp[2]});
                    const double longest =
                        std::max({norm(sub(b, a)), norm(sub(c, b)), norm(sub(a, c))});
                    // The smallest altitude: slivers along a shadow boundary stop too.
                    es.refinable[t] = 2 * area / longest >= minSize;
                }
            });
    });
    double brightest = 0;
    for (size_t t = 0; t < n; ++t) brightest = std::max(brightest, exactReflected[t]);
    for (size_t i = 0; i < mesh.nodes.size(); ++i) {
        const Vec3d& rho = kd(mesh.nodes[i].polygon);
        const Vec3d& e = direct.irradiance[i];
        brightest = std::max(brightest, lum({rho[0] * e[0], rho[1] * e[1], rho[2] * e[2]}));
    }
    const double floor = std::max(1e-300, opt.floorRel * brightest);
    for (size_t t = 0; t < n; ++t)
        es.rel[t] =
            std::abs(exactReflected[t] - interpReflected[t]) / std::max(exactReflected[t], floor);
    return es;
}

}  // namespace

DiscontinuityMesh refineByError(RefinableMesh& rm, const AdaptiveOptions& opt, Diagnostics& diag,
                                AdaptiveStats* stats, const ProgressFn& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    AdaptiveStats st;
    // Every step of a round reports under one name, the fraction being that of the rounds.
    int round = 0;
    auto report = [&](const char*, double f) {
        if (progress) progress("adaptive", (round + std::min(f, 1.0)) / (opt.maxRounds + 1));
    };
    DiscontinuityMesh mesh = rm.plain(report);
    Box3 box;
    for (const auto& v : mesh.vertices) box.add(v);
    const double minSize = opt.minSizeRel * box.diagonal();
    const bool relative = opt.targetError > 0;
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    while (true) {
        // Without a target error the budget alone stops, before the estimate of a round.
        if (!relative && (round >= opt.maxRounds || long(mesh.nodes.size()) >= opt.targetNodes))
            break;
        const Estimate es = estimate(mesh, opt, minSize, diag, arena, report);
        const size_t n = mesh.triangles.size();
        st.estimatedError.push_back(std::accumulate(es.err.begin(), es.err.end(), 0.0));
        double largest = 0;
        for (size_t t = 0; t < n; ++t)
            if (es.refinable[t]) largest = std::max(largest, es.rel[t]);
        if (relative) {
            st.largestRelativeError.push_back(largest);
            if (largest <= opt.targetError) {
                st.reachedTarget = true;
                break;
            }
        }
        const long room = opt.targetNodes - long(mesh.nodes.size());
        if (room <= 0) {
            st.reachedBudget = true;
            break;
        }
        if (round >= opt.maxRounds) break;
        // With a target: the triangles above it, by relative error x area; without: all of
        // them by absolute error x area.
        std::vector<double> key(n, 0);
        for (size_t t = 0; t < n; ++t)
            key[t] = !relative                                        ? es.err[t]
                     : es.refinable[t] && es.rel[t] > opt.targetError ? es.rel[t] * es.area[t]
                                                                      : 0;
        const long count = std::min<long>(room, std::max<long>(1, long(opt.growth * n)));
        std::vector<int> order(n);
        std::iota(order.begin(), order.end(), 0);
        const long take = std::min<long>(count, long(order.size()));
        std::partial_sort(order.begin(), order.begin() + take, order.end(), [&](int x, int y) {
            return key[x] > key[y] || (key[x] == key[y] && x < y);
        });
        std::vector<std::pair<int, Vec3d>> points;
        for (long i = 0; i < take && key[order[i]] > 0; ++i)
            points.push_back({mesh.triangles[order[i]].polygon, es.centre[order[i]]});
        const int inserted = rm.insertPoints(points);
        st.inserted += inserted;
        st.rounds = round + 1;
        ++round;
        if (inserted == 0) break;
        mesh = rm.plain(report);
    }
    st.reachedBudget |= long(mesh.nodes.size()) >= opt.targetNodes;
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st;
    return mesh;
}

}  // namespace dmesh
