#include "pipeline/adaptive_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <unordered_map>

#include "core/bvh.h"
#include "core/geometry.h"
#include "solver/backprojection.h"

namespace dmesh {

using namespace geo;

namespace {

double lum(const Vec3d& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

/// One round's estimate: per triangle the absolute error x area (`err`), the relative error
/// against the floor (`rel`), the centroid; and the brightest reflected light.
struct Estimate {
    std::vector<double> err, rel, area;
    std::vector<Vec3d> centre;
    std::vector<uint8_t> refinable;  ///< visible, with area, and not below the size floor
};

/// The exact direct irradiance at the centroids of the triangles of earlier rounds, by polygon
/// and centroid: most triangles of a round are those of the last one.
struct CentroidKey {
    int polygon;
    Vec3d centre;
    bool operator==(const CentroidKey& o) const {
        return polygon == o.polygon && centre == o.centre;
    }
};
struct CentroidHash {
    size_t operator()(const CentroidKey& k) const {
        uint64_t h = uint64_t(k.polygon) * 0x9E3779B97F4A7C15ull;
        for (double v : k.centre) {
            uint64_t bits;
            std::memcpy(&bits, &v, sizeof bits);
            h = (h ^ bits) * 0xBF58476D1CE4E5B9ull;
            h ^= h >> 31;
        }
        return size_t(h);
    }
};
using CentroidCache = std::unordered_map<CentroidKey, Vec3d, CentroidHash>;

/// Per triangle: whether the mesher splits its longest edge at the midpoint instead of inserting
/// its centroid (RefinableMesh::insertPoints with splitShared; the centroid always lies in the
/// diametral circle of the longest edge, so the edge's type decides): a boundary edge, a D0
/// curve, or a D1/D2 curve with a visible triangle on its other side. In doubles, the mesher
/// decides exactly in its chart: where two edges are about as long, it may split the other one
/// or insert the centroid.
std::vector<uint8_t> splitsLongestEdge(const DiscontinuityMesh& mesh) {
    const size_t n = mesh.triangles.size();
    auto pos = [&](int node) -> const Vec3d& { return mesh.vertices[mesh.nodes[node].vertex]; };
    // An edge of a polygon: its two vertices (the smaller first) and the polygon.
    using EdgeKey = std::pair<uint64_t, int>;
    auto key = [&](const MeshTriangle& tri, int k) {
        const uint32_t u = uint32_t(mesh.nodes[tri.node[k]].vertex);
        const uint32_t v = uint32_t(mesh.nodes[tri.node[(k + 1) % 3]].vertex);
        return EdgeKey{uint64_t(std::min(u, v)) << 32 | std::max(u, v), tri.polygon};
    };
    std::vector<int> longest(n, -1);
    std::map<EdgeKey, int> visibleSides;  ///< of the curve edges that are some triangle's longest
    for (size_t t = 0; t < n; ++t) {
        const auto& tri = mesh.triangles[t];
        if (tri.hidden) continue;
        double best = -1;
        for (int k = 0; k < 3; ++k) {
            const Vec3d d = sub(pos(tri.node[(k + 1) % 3]), pos(tri.node[k]));
            if (dot(d, d) > best) {
                best = dot(d, d);
                longest[t] = k;
            }
        }
        const EdgeType e = tri.edge[longest[t]];
        if (e == EdgeType::EV || e == EdgeType::VE || e == EdgeType::EEE)
            visibleSides.emplace(key(tri, longest[t]), 0);
    }
    for (size_t t = 0; t < n; ++t) {
        const auto& tri = mesh.triangles[t];
        if (tri.hidden) continue;
        for (int k = 0; k < 3; ++k) {
            const auto it = visibleSides.find(key(tri, k));
            if (it != visibleSides.end()) ++it->second;
        }
    }
    std::vector<uint8_t> out(n, 0);
    for (size_t t = 0; t < n; ++t) {
        if (longest[t] < 0) continue;
        const auto& tri = mesh.triangles[t];
        const EdgeType e = tri.edge[longest[t]];
        if (e == EdgeType::Boundary || e == EdgeType::D0)
            out[t] = 1;
        else if (e != EdgeType::Refinement)
            out[t] = visibleSides.at(key(tri, longest[t])) == 2;
    }
    return out;
}

/// The triangles worth a probe of the indirect rounds: where the gradient of the linearly
/// interpolated interreflection `g` jumps across an edge to a neighbour (the same nodes, so never
/// across a crack), by J. Linear interpolation of a field of curvature H over a triangle of
/// longest edge h errs by about H h^2 / 8 and the gradient jumps by about H h, so the error is
/// about J h / 8: a triangle is marked when that is above half the target relative to its light
/// (the interpolated `value`, at least `floor`).
std::vector<uint8_t> curvedIndirect(const DiscontinuityMesh& mesh, const Estimate& es,
                                    const std::vector<double>& g, const std::vector<double>& value,
                                    double target, double floor) {
    const size_t n = mesh.triangles.size();
    auto pos = [&](int node) -> const Vec3d& { return mesh.vertices[mesh.nodes[node].vertex]; };
    std::vector<Vec3d> grad(n, Vec3d{0, 0, 0});
    std::vector<double> longest(n, 0);
    std::unordered_map<uint64_t, std::array<int, 2>> byEdge;
    for (size_t t = 0; t < n; ++t) {
        if (!(es.area[t] > 0)) continue;
        const auto& tn = mesh.triangles[t].node;
        const Vec3d nn = normalize(cross(sub(pos(tn[1]), pos(tn[0])), sub(pos(tn[2]), pos(tn[0]))));
        for (int k = 0; k < 3; ++k) {
            const Vec3d e = sub(pos(tn[(k + 2) % 3]), pos(tn[(k + 1) % 3]));
            grad[t] = madd(grad[t], cross(nn, e), g[tn[k]] / (2 * es.area[t]));
            longest[t] = std::max(longest[t], norm(e));
            const uint32_t lo = uint32_t(std::min(tn[(k + 1) % 3], tn[(k + 2) % 3]));
            const uint32_t hi = uint32_t(std::max(tn[(k + 1) % 3], tn[(k + 2) % 3]));
            auto [it, fresh] =
                byEdge.try_emplace(uint64_t(lo) << 32 | hi, std::array<int, 2>{int(t), -1});
            if (!fresh) it->second[1] = int(t);
        }
    }
    std::vector<double> jump(n, 0);
    for (const auto& [key, tris] : byEdge) {
        if (tris[1] < 0) continue;
        const double j = norm(sub(grad[tris[0]], grad[tris[1]]));
        jump[tris[0]] = std::max(jump[tris[0]], j);
        jump[tris[1]] = std::max(jump[tris[1]], j);
    }
    std::vector<uint8_t> marked(n, 0);
    for (size_t t = 0; t < n; ++t) {
        if (!(es.area[t] > 0)) continue;
        const auto& tn = mesh.triangles[t].node;
        const double light = (value[tn[0]] + value[tn[1]] + value[tn[2]]) / 3;
        marked[t] = jump[t] * longest[t] / 8 > 0.5 * target * std::max(light, floor);
    }
    return marked;
}

/// The estimate of one round. Direct (`indirect` false): a direct-only solve, the exact direct
/// light at each centroid against the interpolated irradiance of the corners. Indirect: a
/// solve with interreflection (opt.solve, with at most opt.estimateGatherRays per patch and
/// opt.estimateNearRays per near-field piece side); the
/// triangles whose corners' interreflected light spans more than the target relative to their
/// light are probed: the exact direct light plus the irradiance gathered at the centroid
/// (gatherAtPoints), reflected, against the interpolated reflected radiosity of the corners.
/// Others keep a zero estimate. The solution is kept in `solved`.
Estimate estimate(const DiscontinuityMesh& mesh, const AdaptiveOptions& opt, double minSize,
                  bool indirect, Diagnostics& diag, tbb::task_arena& arena,
                  const std::function<void(const char*, double)>& report, Solution& solved,
                  CentroidCache& cache) {
    const size_t n = mesh.triangles.size();
    Estimate es;
    es.err.assign(n, 0);
    es.rel.assign(n, 0);
    es.area.assign(n, 0);
    es.centre.resize(n);
    es.refinable.assign(n, 0);
    const std::vector<uint8_t> splits = splitsLongestEdge(mesh);
    for (size_t t = 0; t < n; ++t) {
        const auto& tri = mesh.triangles[t];
        if (tri.hidden) continue;
        const Vec3d& a = mesh.vertices[mesh.nodes[tri.node[0]].vertex];
        const Vec3d& b = mesh.vertices[mesh.nodes[tri.node[1]].vertex];
        const Vec3d& c = mesh.vertices[mesh.nodes[tri.node[2]].vertex];
        const double area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
        if (!(area > 0)) continue;
        es.area[t] = area;
        es.centre[t] = mul(add(add(a, b), c), 1.0 / 3);
        const double longest = std::max({norm(sub(b, a)), norm(sub(c, b)), norm(sub(a, c))});
        // The smallest altitude: slivers along a shadow boundary stop too, unless the insertion
        // splits their longest edge (a curve, boundary or D0 edge), which halves it.
        es.refinable[t] = 2 * area / longest >= minSize || (splits[t] && longest / 2 >= minSize);
    }
    SolveOptions so = opt.solve;
    so.threads = opt.threads;
    if (!indirect) so.maxBounces = 0;
    if (indirect && opt.estimateGatherRays > 0) {
        so.gatherRays = std::min(so.gatherRays, opt.estimateGatherRays);
        if (opt.estimateNearRays > 0) so.nearRays = std::min(so.nearRays, opt.estimateNearRays);
    }
    solved = solveRadiosity(mesh, so, diag, report);
    const Solution& sol = solved;
    auto kd = [&](int polygon) -> const Vec3d& {
        return mesh.materials[mesh.polygons[polygon].material].kd;
    };
    auto reflect = [](const Vec3d& rho, const Vec3d& e) {
        return lum({rho[0] * e[0], rho[1] * e[1], rho[2] * e[2]});
    };
    // The node values that interpolation spreads, as luminance: the irradiance (direct) or the
    // reflected radiosity (indirect), and the reflected interreflection alone.
    std::vector<double> nodeValue(mesh.nodes.size(), 0), nodeIndirect(mesh.nodes.size(), 0);
    double brightest = 0;
    for (size_t i = 0; i < mesh.nodes.size(); ++i) {
        const int polygon = mesh.nodes[i].polygon;
        const Vec3d& rho = kd(polygon);
        const double direct = reflect(rho, sol.irradiance[i]);
        if (indirect) {
            const Vec3d& ke = mesh.materials[mesh.polygons[polygon].material].ke;
            const double b = lum(sol.radiosity[i]);
            nodeValue[i] = b > 0 ? b - M_PI * lum(ke) : 0;
            nodeIndirect[i] = nodeValue[i] - direct;
            brightest = std::max(brightest, nodeValue[i]);
        } else {
            nodeValue[i] = lum(sol.irradiance[i]);
            brightest = std::max(brightest, direct);
        }
    }
    std::vector<SurfacePoint> probes;
    std::vector<int> probeOf(n, -1);
    std::vector<Vec3d> gathered;
    if (indirect) {
        const double floor = std::max(1e-300, opt.floorRel * brightest);
        const std::vector<uint8_t> curved =
            curvedIndirect(mesh, es, nodeIndirect, nodeValue, opt.targetError, floor);
        for (size_t t = 0; t < n; ++t) {
            if (!es.refinable[t] || !curved[t]) continue;
            probeOf[t] = int(probes.size());
            probes.push_back({mesh.triangles[t].polygon, es.centre[t]});
        }
        gathered = gatherAtPoints(mesh, sol, so, probes, report);
    }
    const OccluderSet occ(mesh);
    const std::vector<LightSource> lights = meshLights(mesh);
    std::vector<double> exactReflected(n, 0), interpReflected(n, 0);
    // The exact direct light at the centroids of earlier rounds' triangles that are still there.
    std::vector<Vec3d> known(n);
    std::vector<uint8_t> isKnown(n, 0);
    for (size_t t = 0; t < n; ++t) {
        if (!(es.area[t] > 0)) continue;
        const auto it = cache.find({mesh.triangles[t].polygon, es.centre[t]});
        if (it == cache.end()) continue;
        known[t] = it->second;
        isKnown[t] = 1;
    }
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& r) {
                report("", 0.5);  // from a worker: a throw cancels the loop
                for (size_t t = r.begin(); t < r.end(); ++t) {
                    if (!(es.area[t] > 0) || (indirect && probeOf[t] < 0)) continue;
                    const auto& tri = mesh.triangles[t];
                    const MeshPolygon& poly = mesh.polygons[tri.polygon];
                    Vec3d e = known[t];
                    if (!isKnown[t]) {
                        e = {0, 0, 0};
                        for (const auto& l : lights) {
                            if (l.polygon == tri.polygon) continue;
                            e = madd(e, l.radiance,
                                     M_PI * visibleFormFactor(es.centre[t], poly.normal,
                                                              tri.polygon, l, occ));
                        }
                        known[t] = e;
                    }
                    double interp = 0;
                    for (int k = 0; k < 3; ++k) interp += nodeValue[tri.node[k]] / 3;
                    const Vec3d& rho = kd(tri.polygon);
                    if (indirect) {
                        exactReflected[t] = reflect(rho, add(e, gathered[probeOf[t]]));
                        interpReflected[t] = interp;
                        es.err[t] = std::abs(exactReflected[t] - interp) * es.area[t];
                    } else {
                        es.err[t] = std::abs(lum(e) - interp) * es.area[t];
                        Vec3d ie{0, 0, 0};
                        for (int k = 0; k < 3; ++k)
                            ie = madd(ie, sol.irradiance[tri.node[k]], 1.0 / 3);
                        exactReflected[t] = reflect(rho, e);
                        interpReflected[t] = reflect(rho, ie);
                    }
                }
            });
    });
    for (size_t t = 0; t < n; ++t)
        if (es.area[t] > 0 && !isKnown[t] && (!indirect || probeOf[t] >= 0))
            cache[{mesh.triangles[t].polygon, es.centre[t]}] = known[t];
    for (size_t t = 0; t < n; ++t) brightest = std::max(brightest, exactReflected[t]);
    const double floor = std::max(1e-300, opt.floorRel * brightest);
    for (size_t t = 0; t < n; ++t)
        es.rel[t] =
            std::abs(exactReflected[t] - interpReflected[t]) / std::max(exactReflected[t], floor);
    return es;
}

}  // namespace

DiscontinuityMesh refineByError(RefinableMesh& rm, const AdaptiveOptions& opt, Diagnostics& diag,
                                AdaptiveStats* stats, const ProgressFn& progress,
                                std::optional<Solution>* solution) {
    const auto t0 = std::chrono::steady_clock::now();
    AdaptiveStats st;
    // Every step of a round reports under one name, the fraction being that of the rounds.
    int round = 0;
    auto report = [&](const char*, double f) {
        if (progress)
            progress("adaptive", std::min(1.0, (round + std::min(f, 1.0)) /
                                                   (opt.maxRounds + opt.indirectRounds + 1)));
    };
    DiscontinuityMesh mesh = rm.plain(report);
    Box3 box;
    for (const auto& v : mesh.vertices) box.add(v);
    const double minSize = opt.minSizeRel * box.diagonal();
    const bool relative = opt.targetError > 0;
    // After the direct rounds (at their target or their round limit), rounds driven by the
    // whole reflected light, interreflection included.
    const bool withIndirect = relative && opt.solve.maxBounces > 0 && opt.indirectRounds > 0;
    bool indirect = false;
    int phaseRound = 0;
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    Solution solved;
    CentroidCache cache;
    bool solvedIsFinal = false;  ///< `solved` is of `mesh`, with the final solve's options
    // Ends the direct phase: true when the indirect phase starts.
    auto nextPhase = [&] {
        if (indirect || !withIndirect) return false;
        indirect = true;
        phaseRound = 0;
        return true;
    };
    while (true) {
        // Without a target error the budget alone stops, before the estimate of a round.
        if (!relative && (round >= opt.maxRounds || long(mesh.nodes.size()) >= opt.targetNodes))
            break;
        // The indirect rounds' estimate is a solve of its own: none after the last round.
        if (indirect && phaseRound >= opt.indirectRounds) break;
        const Estimate es =
            estimate(mesh, opt, minSize, indirect, diag, arena, report, solved, cache);
        // The estimate's solve is the final one when its options are the final solve's.
        const bool sameRays =
            (opt.estimateGatherRays <= 0 || opt.estimateGatherRays >= opt.solve.gatherRays) &&
            (opt.estimateNearRays <= 0 || opt.estimateNearRays >= opt.solve.nearRays);
        solvedIsFinal = indirect ? sameRays : opt.solve.maxBounces == 0;
        const size_t n = mesh.triangles.size();
        st.estimatedError.push_back(std::accumulate(es.err.begin(), es.err.end(), 0.0));
        double largest = 0;
        for (size_t t = 0; t < n; ++t)
            if (es.refinable[t]) largest = std::max(largest, es.rel[t]);
        if (relative) {
            (indirect ? st.largestIndirectError : st.largestRelativeError).push_back(largest);
            if (largest <= opt.targetError) {
                if (nextPhase()) continue;
                st.reachedTarget = true;
                break;
            }
        }
        const long room = opt.targetNodes - long(mesh.nodes.size());
        if (room <= 0) {
            st.reachedBudget = true;
            break;
        }
        if (phaseRound >= (indirect ? opt.indirectRounds : opt.maxRounds)) {
            if (nextPhase()) continue;
            break;
        }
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
        // To a relative target, boundary edges and D0 curves are split too (their slivers are
        // refinable, see splitsLongestEdge); the refinement to a node budget keeps to the
        // interior and D1/D2 curves.
        const int inserted = rm.insertPoints(points, relative);
        st.inserted += inserted;
        st.rounds = round + 1;
        if (indirect) ++st.indirectRounds;
        ++round;
        ++phaseRound;
        if (inserted == 0) {
            if (nextPhase()) continue;
            break;
        }
        mesh = rm.plain(report);
        solvedIsFinal = false;
    }
    st.reachedBudget |= long(mesh.nodes.size()) >= opt.targetNodes;
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st;
    if (solution) {
        solution->reset();
        if (solvedIsFinal) *solution = std::move(solved);
    }
    return mesh;
}

}  // namespace dmesh
