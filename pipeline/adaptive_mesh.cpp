#include "pipeline/adaptive_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "core/geometry.h"
#include "solver/backprojection.h"

namespace dmesh {

using namespace geo;

DiscontinuityMesh refineByError(RefinableMesh& rm, const AdaptiveOptions& opt, Diagnostics& diag,
                                AdaptiveStats* stats, const ProgressFn& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    AdaptiveStats st;
    // Every step of a round reports under one name, the fraction being that of the rounds.
    int round = 0;
    auto report = [&](const char*, double f) {
        if (progress) progress("adaptive", (round + std::min(f, 1.0)) / opt.maxRounds);
    };
    DiscontinuityMesh mesh = rm.plain(report);
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    auto lum = [](const Vec3d& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; };
    for (; round < opt.maxRounds && long(mesh.nodes.size()) < opt.targetNodes; ++round) {
        SolveOptions so;
        so.maxBounces = 0;
        so.threads = opt.threads;
        const Solution direct = solveRadiosity(mesh, so, diag, report);
        const OccluderSet occ(mesh);
        const std::vector<LightSource> lights = meshLights(mesh);
        std::vector<double> err(mesh.triangles.size(), 0);
        std::vector<Vec3d> centre(mesh.triangles.size());
        arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<size_t>(0, mesh.triangles.size(), 256),
                [&](const tbb::blocked_range<size_t>& r) {
                    report("", 0.5);  // from a worker: a throw cancels the loop
                    for (size_t t = r.begin(); t < r.end(); ++t) {
                        const auto& tri = mesh.triangles[t];
                        if (tri.hidden) continue;
                        const Vec3d& a = mesh.vertices[mesh.nodes[tri.node[0]].vertex];
                        const Vec3d& b = mesh.vertices[mesh.nodes[tri.node[1]].vertex];
                        const Vec3d& c = mesh.vertices[mesh.nodes[tri.node[2]].vertex];
                        const double area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
                        if (!(area > 0)) continue;
                        centre[t] = mul(add(add(a, b), c), 1.0 / 3);
                        const MeshPolygon& poly = mesh.polygons[tri.polygon];
                        Vec3d e{0, 0, 0};
                        for (const auto& l : lights) {
                            if (l.polygon == tri.polygon) continue;
                            e = madd(e, l.radiance,
                                     M_PI * visibleFormFactor(centre[t], poly.normal, tri.polygon,
                                                              l, occ));
                        }
                        double interp = 0;
                        for (int k = 0; k < 3; ++k)
                            interp += lum(direct.irradiance[tri.node[k]]) / 3;
                        err[t] = std::abs(lum(e) - interp) * area;
                    }
                });
        });
        st.estimatedError.push_back(std::accumulate(err.begin(), err.end(), 0.0));
        const long room = opt.targetNodes - long(mesh.nodes.size());
        const long count =
            std::min<long>(room, std::max<long>(1, long(opt.growth * mesh.triangles.size())));
        std::vector<int> order(mesh.triangles.size());
        std::iota(order.begin(), order.end(), 0);
        const long take = std::min<long>(count, long(order.size()));
        std::partial_sort(order.begin(), order.begin() + take, order.end(), [&](int x, int y) {
            return err[x] > err[y] || (err[x] == err[y] && x < y);
        });
        std::vector<std::pair<int, Vec3d>> points;
        for (long i = 0; i < take && err[order[i]] > 0; ++i)
            points.push_back({mesh.triangles[order[i]].polygon, centre[order[i]]});
        const int inserted = rm.insertPoints(points);
        st.inserted += inserted;
        st.rounds = round + 1;
        if (inserted == 0) break;
        mesh = rm.plain(report);
    }
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st;
    return mesh;
}

}  // namespace dmesh
