#include "study/leak_metrics.h"
#include "core/rng.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "core/geometry.h"
#include "solver/backprojection.h"
#include "solver/reconstruction.h"

namespace dmesh {

using namespace geo;

namespace {

double lum(const Vec3d& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

double segmentDistance(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
    const Vec3d ab = sub(b, a);
    const double l2 = dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(dot(sub(p, a), ab) / l2, 0.0, 1.0) : 0.0;
    return norm(sub(p, madd(a, ab, t)));
}

using Clock = std::chrono::steady_clock;

}  // namespace

ReferenceSamples referenceSamples(const DiscontinuityMesh& mesh, const Solution& solution,
                                  bool withIndirect, long elements, const MetricOptions& opt) {
    const auto t0 = Clock::now();
    ReferenceSamples out;
    double total = 0;
    for (const auto& p : mesh.polygons)
        if (!p.light && p.outline.size() >= 3) total += polygonArea(p.outline);
    if (!(total > 0)) return out;
    const long wanted =
        std::min(opt.maxSamples, std::max(opt.minSamples, long(opt.samplesPerElement) * elements));
    // Stratified samples on each receiver's triangles (ear clipping of the outline).
    std::vector<double> diameter(mesh.polygons.size(), 0);
    for (size_t pi = 0; pi < mesh.polygons.size(); ++pi) {
        const MeshPolygon& poly = mesh.polygons[pi];
        if (poly.light || poly.outline.size() < 3) continue;
        for (const auto& a : poly.outline)
            for (const auto& b : poly.outline)
                diameter[pi] = std::max(diameter[pi], norm(sub(a, b)));
        const auto tris = triangulate(poly.outline, poly.normal);
        for (size_t ti = 0; ti < tris.size(); ++ti) {
            const Vec3d& a = poly.outline[tris[ti][0]];
            const Vec3d& b = poly.outline[tris[ti][1]];
            const Vec3d& c = poly.outline[tris[ti][2]];
            const double area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
            if (!(area > 0)) continue;
            const long n = std::max(1L, std::lround(wanted * area / total));
            const int k = std::max(1, int(std::ceil(std::sqrt(double(n)))));
            SplitMix64 rng{
                SplitMix64::mix(opt.seed * 1000003ull + pi * 7919ull + ti + SplitMix64::kGolden)};
            for (int i = 0; i < k; ++i)
                for (int j = 0; j < k; ++j) {
                    const double s = (i + rng.uniform()) / k, t = (j + rng.uniform()) / k;
                    const double r = std::sqrt(s);
                    ReferenceSamples::Sample smp;
                    smp.polygon = int(pi);
                    smp.position = add(mul(a, 1 - r), add(mul(b, r * (1 - t)), mul(c, r * t)));
                    smp.weight = area / (double(k) * k);
                    out.samples.push_back(smp);
                }
        }
    }
    // Exact direct light, the indirect part of the solution, and the flags.
    const OccluderSet occluders(mesh);
    const std::vector<LightSource> lights = meshLights(mesh);
    std::vector<Vec3d> indirect(mesh.nodes.size(), Vec3d{0, 0, 0});
    if (withIndirect)
        for (size_t i = 0; i < mesh.nodes.size(); ++i) {
            const Material& m = mesh.materials[mesh.polygons[mesh.nodes[i].polygon].material];
            for (int c = 0; c < 3; ++c)
                indirect[i][c] = std::max(0.0, solution.radiosity[i][c] - M_PI * m.ke[c] -
                                                   m.kd[c] * solution.irradiance[i][c]);
        }
    const Reconstruction indirectRec(mesh, indirect);
    std::vector<double> directLum(out.samples.size(), 0);
    std::atomic<int64_t> bps{0};
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, out.samples.size(), 256),
            [&](const tbb::blocked_range<size_t>& r) {
                if (opt.progress) opt.progress("reference", double(r.begin()) / out.samples.size());
                int64_t local = 0;
                for (size_t i = r.begin(); i < r.end(); ++i) {
                    auto& s = out.samples[i];
                    const MeshPolygon& poly = mesh.polygons[s.polygon];
                    const Material& mat = mesh.materials[poly.material];
                    Vec3d e{0, 0, 0};
                    bool facing = false, all = true;
                    for (const auto& l : lights) {
                        const double fu = unoccludedFormFactor(s.position, poly.normal, l);
                        if (!(fu > 0)) continue;
                        facing = true;
                        const double fv =
                            visibleFormFactor(s.position, poly.normal, s.polygon, l, occluders);
                        ++local;
                        if (fu - fv > 1e-9 * fu) all = false;
                        e = madd(e, l.radiance, M_PI * fv);
                    }
                    s.fullyLit = facing && all;
                    Vec3d b;
                    for (int c = 0; c < 3; ++c) b[c] = M_PI * mat.ke[c] + mat.kd[c] * e[c];
                    if (withIndirect) {
                        if (const auto v = indirectRec.at(s.polygon, s.position)) b = add(b, *v);
                    }
                    s.reference = lum(b);
                    directLum[i] = lum(e);
                    // The D0 band: distance to this receiver's D0 curves.
                    const double band = opt.d0BandRel * diameter[s.polygon];
                    for (const auto& c : mesh.curves) {
                        if (c.type != EdgeType::D0 || c.receiver != s.polygon || s.d0Band) continue;
                        for (size_t k = 0; k + 1 < c.vertices.size(); ++k)
                            if (segmentDistance(s.position, mesh.vertices[c.vertices[k]],
                                                mesh.vertices[c.vertices[k + 1]]) < band) {
                                s.d0Band = true;
                                break;
                            }
                    }
                }
                bps += local;
            });
    });
    std::vector<double> maxDirect(mesh.polygons.size(), 0);
    for (size_t i = 0; i < out.samples.size(); ++i)
        maxDirect[out.samples[i].polygon] =
            std::max(maxDirect[out.samples[i].polygon], directLum[i]);
    for (size_t i = 0; i < out.samples.size(); ++i)
        out.samples[i].dark = directLum[i] < opt.darkFraction * maxDirect[out.samples[i].polygon];
    out.backprojections = bps;
    out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
}

void markShadowBand(ReferenceSamples& ref, double h, const MetricOptions& opt) {
    ref.shadowBand = h;
    for (auto& s : ref.samples) s.nearShadow = false;
    if (!(h > 0)) return;
    // The samples that are not fully lit, hashed by (receiver, cell of size h).
    struct Key {
        int polygon;
        int64_t x, y, z;
        bool operator==(const Key& o) const {
            return polygon == o.polygon && x == o.x && y == o.y && z == o.z;
        }
    };
    struct KeyHash {
        size_t operator()(const Key& k) const {
            uint64_t v = SplitMix64::mix(uint64_t(k.polygon) + SplitMix64::kGolden);
            v = SplitMix64::mix(v ^ uint64_t(k.x));
            v = SplitMix64::mix(v ^ uint64_t(k.y));
            return size_t(SplitMix64::mix(v ^ uint64_t(k.z)));
        }
    };
    auto cell = [h](double c) { return int64_t(std::floor(c / h)); };
    std::unordered_map<Key, std::vector<Vec3d>, KeyHash> shade;
    for (const auto& s : ref.samples)
        if (!s.fullyLit)
            shade[{s.polygon, cell(s.position[0]), cell(s.position[1]), cell(s.position[2])}]
                .push_back(s.position);
    const double h2 = h * h;
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, ref.samples.size(), 1024),
            [&](const tbb::blocked_range<size_t>& r) {
                for (size_t i = r.begin(); i < r.end(); ++i) {
                    auto& s = ref.samples[i];
                    if (!s.fullyLit) continue;
                    const int64_t cx = cell(s.position[0]), cy = cell(s.position[1]),
                                  cz = cell(s.position[2]);
                    bool near = false;
                    for (int64_t dx = -1; dx <= 1 && !near; ++dx)
                        for (int64_t dy = -1; dy <= 1 && !near; ++dy)
                            for (int64_t dz = -1; dz <= 1 && !near; ++dz) {
                                const auto it = shade.find({s.polygon, cx + dx, cy + dy, cz + dz});
                                if (it == shade.end()) continue;
                                for (const Vec3d& q : it->second) {
                                    const Vec3d d = sub(q, s.position);
                                    if (dot(d, d) < h2) {
                                        near = true;
                                        break;
                                    }
                                }
                            }
                    s.nearShadow = near;
                }
            });
    });
}

MeshMetrics measureMesh(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
                        const ReferenceSamples& ref, const MetricOptions& opt) {
    const auto t0 = Clock::now();
    MeshMetrics m;
    const Reconstruction rec(mesh, radiosity);
    std::vector<double> value(ref.samples.size(), 0);
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, ref.samples.size(), 1024),
                          [&](const tbb::blocked_range<size_t>& r) {
                              if (opt.progress)
                                  opt.progress("measure", double(r.begin()) / ref.samples.size());
                              for (size_t i = r.begin(); i < r.end(); ++i) {
                                  const auto& s = ref.samples[i];
                                  const auto v = rec.at(s.polygon, s.position);
                                  value[i] = v ? lum(*v) : 0;
                              }
                          });
    });
    // Serial sums in sample order: the figures do not depend on the thread count.
    struct Acc {
        double w = 0, ref = 0, abs = 0, sq = 0, maxErr = 0, maxRef = 0, light = 0, shadow = 0,
               undershoot = 0;
        long n = 0;
        void add(const ReferenceSamples::Sample& s, double v) {
            const double d = v - s.reference;
            w += s.weight;
            ref += s.weight * s.reference;
            abs += s.weight * std::abs(d);
            sq += s.weight * d * d;
            maxErr = std::max(maxErr, std::abs(d));
            maxRef = std::max(maxRef, s.reference);
            if (s.dark && d > 0) light += s.weight * d;
            if (s.fullyLit && d < 0) undershoot -= s.weight * d;
            if (s.nearShadow && d < 0) shadow -= s.weight * d;
            ++n;
        }
        ErrorFigures figures() const {
            ErrorFigures f;
            if (!(ref > 0) || !(w > 0)) return f;
            f.l1 = abs / ref;
            f.rms = std::sqrt(sq / w) / (ref / w);
            f.max = maxRef > 0 ? maxErr / maxRef : 0;
            f.lightLeak = light / ref;
            f.shadowLeak = shadow / ref;
            f.litUndershoot = undershoot / ref;
            return f;
        }
    } all, band;
    for (size_t i = 0; i < ref.samples.size(); ++i) {
        all.add(ref.samples[i], value[i]);
        if (ref.samples[i].d0Band) band.add(ref.samples[i], value[i]);
    }
    m.all = all.figures();
    m.d0Band = band.figures();
    m.samples = all.n;
    m.d0BandSamples = band.n;
    m.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return m;
}

}  // namespace dmesh
