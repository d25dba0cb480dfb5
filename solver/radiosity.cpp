#include "solver/radiosity.h"
#include "core/rng.h"
#include "core/tolerances.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

#include "core/geometry.h"
#include "solver/backprojection.h"
#include "solver/embree_scene.h"
#include "solver/form_factor.h"
#include "solver/reconstruction.h"

namespace dmesh {

using namespace geo;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

/// A source patch (or a piece of a light for sampling): a planar triangle or convex quad.
struct Patch {
    std::vector<Vec3d> corners;
    int polygon = -1;
    Vec3d normal{0, 0, 0};
    Vec3d centroid{0, 0, 0};
    double area = 0;
    double offset = 0;  ///< dot(normal, any corner): the plane is dot(normal, q) = offset
    // Sampling: quads as q = c0 + s u + t v + s t w, with the area density bilinear in (s, t).
    Vec3d u{0, 0, 0}, v{0, 0, 0}, w{0, 0, 0};
    double jac[4] = {0, 0, 0, 0};
};

Patch makePatch(std::vector<Vec3d> corners, int polygon) {
    Patch p;
    p.corners = std::move(corners);
    p.polygon = polygon;
    const Vec3d nn = newellNormal(p.corners);
    p.area = 0.5 * norm(nn);
    p.normal = normalize(nn);
    for (const auto& c : p.corners) p.centroid = add(p.centroid, c);
    p.centroid = mul(p.centroid, 1.0 / p.corners.size());
    p.offset = dot(p.normal, p.centroid);
    const auto& c = p.corners;
    if (c.size() == 4) {
        p.u = sub(c[1], c[0]);
        p.v = sub(c[3], c[0]);
        p.w = add(sub(c[0], c[1]), sub(c[2], c[3]));
        const Vec3d e01 = p.u, e03 = p.v, e32 = sub(c[2], c[3]), e12 = sub(c[2], c[1]);
        p.jac[0] = std::abs(dot(p.normal, cross(e01, e03)));
        p.jac[1] = std::abs(dot(p.normal, cross(e01, e12)));
        p.jac[2] = std::abs(dot(p.normal, cross(e32, e03)));
        p.jac[3] = std::abs(dot(p.normal, cross(e32, e12)));
    }
    return p;
}

/// A point of the patch from (s, t) in the unit square, and the patch area per unit square area
/// there (uniform samples of the square, weighted by it, integrate over the patch).
Vec3d samplePatch(const Patch& p, double s, double t, double& jacobian) {
    const auto& c = p.corners;
    if (c.size() == 3) {
        const double r = std::sqrt(s);
        jacobian = p.area;
        const double a = 1 - r, b = r * (1 - t), g = r * t;
        return {a * c[0][0] + b * c[1][0] + g * c[2][0], a * c[0][1] + b * c[1][1] + g * c[2][1],
                a * c[0][2] + b * c[1][2] + g * c[2][2]};
    }
    jacobian =
        (1 - t) * ((1 - s) * p.jac[0] + s * p.jac[1]) + t * ((1 - s) * p.jac[2] + s * p.jac[3]);
    const double st = s * t;
    return {c[0][0] + s * p.u[0] + t * p.v[0] + st * p.w[0],
            c[0][1] + s * p.u[1] + t * p.v[1] + st * p.w[1],
            c[0][2] + s * p.u[2] + t * p.v[2] + st * p.w[2]};
}

/// Splits a polygon into patches whose edges are at most `size` long: convex quads into a grid
/// of quads, other polygons into triangles (ear clipping) subdivided regularly.
void subdivide(const std::vector<Vec3d>& outline, int polygon, double size,
               std::vector<Patch>& out) {
    const Vec3d n = newellNormal(outline);
    if (norm(n) == 0) return;
    auto cells = [&](double len) { return std::max(1, int(std::ceil(len / size - 1e-9))); };
    if (outline.size() == 4 && isConvex(outline, n)) {
        const auto& c = outline;
        const int nu = cells(std::max(norm(sub(c[1], c[0])), norm(sub(c[2], c[3]))));
        const int nv = cells(std::max(norm(sub(c[3], c[0])), norm(sub(c[2], c[1]))));
        auto at = [&](int i, int j) {
            const double s = double(i) / nu, t = double(j) / nv;
            Vec3d q{0, 0, 0};
            q = madd(q, c[0], (1 - s) * (1 - t));
            q = madd(q, c[1], s * (1 - t));
            q = madd(q, c[2], s * t);
            q = madd(q, c[3], (1 - s) * t);
            return q;
        };
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i)
                out.push_back(
                    makePatch({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, polygon));
        return;
    }
    for (const auto& tri : triangulate(outline, n)) {
        const Vec3d& a = outline[tri[0]];
        const Vec3d& b = outline[tri[1]];
        const Vec3d& c = outline[tri[2]];
        const int k = cells(std::max({norm(sub(b, a)), norm(sub(c, b)), norm(sub(a, c))}));
        auto at = [&](int i, int j) {
            return add(a, add(mul(sub(b, a), double(i) / k), mul(sub(c, a), double(j) / k)));
        };
        for (int j = 0; j < k; ++j)
            for (int i = 0; i + j < k; ++i) {
                out.push_back(makePatch({at(i, j), at(i + 1, j), at(i, j + 1)}, polygon));
                if (i + j + 1 < k)
                    out.push_back(
                        makePatch({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, polygon));
            }
    }
}

/// Runs body(begin, end) over [0, n) on the arena's threads, in chunks.
template <class F>
void parallelChunks(tbb::task_arena& arena, int n, int grain, F&& body) {
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, n, grain),
                          [&](const tbb::blocked_range<int>& r) { body(r.begin(), r.end()); });
    });
}

/// Reports progress from worker threads, throttled, from the calling thread's callback.
struct Progress {
    Progress(const SolveProgressFn& f, const char* s, int n) : fn(f), step(s), total(n) {}
    const SolveProgressFn& fn;
    const char* step;
    int total;
    std::atomic<int> done{0};
    std::mutex mutex;
    void add(int k) {
        const int d = done.fetch_add(k) + k;
        if (!fn) return;
        std::unique_lock<std::mutex> lock(mutex, std::try_to_lock);
        if (lock.owns_lock()) fn(step, total > 0 ? double(d) / total : 1.0);
    }
};

}  // namespace

namespace {

/// Per node, where the solve evaluates it and where its shadow rays start; per triangle, its
/// area. Each node is evaluated a tiny, scale-relative distance inside its widest visible
/// corner: at a D0 crack this is the one-sided limit on that side, elsewhere the value at the
/// vertex (to within 1e-6 of the corner's shortest edge). Shadow rays start further in (Embree
/// rounds to single precision), and off the surface.
struct NodeFrame {
    std::vector<Vec3d> evalPoint, rayOrigin;
    std::vector<uint8_t> visible;  ///< the node is a corner of some visible triangle
    std::vector<double> triArea;
};

NodeFrame nodeFrame(const DiscontinuityMesh& mesh, double rayOffset) {
    const int nNodes = int(mesh.nodes.size());
    NodeFrame fr;
    auto pos = [&](int node) -> const Vec3d& { return mesh.vertices[mesh.nodes[node].vertex]; };
    fr.triArea.resize(mesh.triangles.size());
    std::vector<int> cornerStart(nNodes + 1, 0), cornerTri;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        fr.triArea[t] = 0.5 * norm(cross(sub(pos(tri.node[1]), pos(tri.node[0])),
                                         sub(pos(tri.node[2]), pos(tri.node[0]))));
        if (tri.hidden) continue;
        for (int c = 0; c < 3; ++c) ++cornerStart[tri.node[c] + 1];
    }
    for (int i = 0; i < nNodes; ++i) cornerStart[i + 1] += cornerStart[i];
    cornerTri.resize(cornerStart[nNodes]);
    {
        std::vector<int> fill(cornerStart.begin(), cornerStart.end() - 1);
        for (size_t t = 0; t < mesh.triangles.size(); ++t) {
            if (mesh.triangles[t].hidden) continue;
            for (int c = 0; c < 3; ++c) cornerTri[fill[mesh.triangles[t].node[c]]++] = int(t);
        }
    }
    fr.evalPoint.assign(nNodes, Vec3d{0, 0, 0});
    fr.rayOrigin.resize(nNodes);
    fr.visible.assign(nNodes, 0);
    for (int i = 0; i < nNodes; ++i) {
        const Vec3d& p = pos(i);
        fr.evalPoint[i] = p;
        double bestAngle = -1;
        for (int k = cornerStart[i]; k < cornerStart[i + 1]; ++k) {
            const auto& tri = mesh.triangles[cornerTri[k]];
            const int c = tri.node[0] == i ? 0 : tri.node[1] == i ? 1 : 2;
            const Vec3d e1 = sub(pos(tri.node[(c + 1) % 3]), p);
            const Vec3d e2 = sub(pos(tri.node[(c + 2) % 3]), p);
            const double l1 = norm(e1), l2 = norm(e2);
            if (l1 == 0 || l2 == 0) continue;
            const double angle = std::atan2(norm(cross(e1, e2)), dot(e1, e2));
            if (angle <= bestAngle) continue;
            bestAngle = angle;
            const Vec3d bis = normalize(add(mul(e1, 1 / l1), mul(e2, 1 / l2)));
            fr.evalPoint[i] = madd(p, bis, 1e-6 * std::min(l1, l2));
            fr.rayOrigin[i] = madd(p, bis, std::min(rayOffset, 0.25 * std::min(l1, l2)));
        }
        fr.rayOrigin[i] = madd(bestAngle >= 0 ? fr.rayOrigin[i] : p,
                               mesh.polygons[mesh.nodes[i].polygon].normal, rayOffset);
        fr.visible[i] = cornerStart[i + 1] > cornerStart[i];
    }
    return fr;
}

/// A fixed stratified sample of a source patch, located once in the mesh.
struct PatchSample {
    Vec3d pos{0, 0, 0};
    double jac = 0;
    int tri = -1;  ///< visible mesh triangle under the sample, -1 if none (hidden: dark)
    double b1 = 0, b2 = 0;
};

/// Everything the phases of the solve share, built once: bounds, node frames, lights, the
/// occluders and the Embree scene, the source patches (none for direct light only) and their
/// samples. Every patch carries k x k fixed stratified samples, located once in the mesh: the
/// gather reads the reconstructed solution at the samples that a node's shadow rays reach, so
/// light does not leak through patch averages (a patch half under a box is not half lit).
/// `progress` gets stage "setup".
struct Setup {
    Setup(const DiscontinuityMesh& m, const SolveOptions& o, const SolveProgressFn& progress)
        : mesh(m),
          options(o),
          bounds(boxOf(m)),
          rayOffset(tol::rayOffset(bounds)),
          frame(nodeFrame(m, rayOffset)),
          lights(meshLights(m)),
          occluders(m),
          soup(polygonTriangles(m)),
          embree(soup.vertices, soup.triangles),
          k(std::max(1, int(std::ceil(std::sqrt(double(std::max(1, o.gatherRays))))))),
          kk(k * k),
          locator(m, noValues) {
        const double patchSize =
            options.patchSize > 0 ? options.patchSize : options.patchSizeRel * bounds.diagonal();
        for (size_t p = 0; p < mesh.polygons.size(); ++p)
            if (options.maxBounces > 0)
                subdivide(mesh.polygons[p].outline, int(p), patchSize, patches);
        placeSamples(progress);
    }

    static Box3 boxOf(const DiscontinuityMesh& m) {
        Box3 b;
        for (const auto& v : m.vertices) b.add(v);
        return b;
    }

    /// Draws and locates the k x k samples of every patch; a patch none of whose samples lands
    /// on a visible triangle is not usable.
    void placeSamples(const SolveProgressFn& progress) {
        samples.resize(patches.size() * kk);
        patchUsable.assign(patches.size(), 0);
        for (size_t j = 0; j < patches.size(); ++j) {
            // Every patch: it has k x k samples to locate, 65,536 with --gather-rays 65536.
            if (progress) progress("setup", double(j) / double(patches.size()));
            SplitMix64 rng = SplitMix64::stream(options.seed, 0x5A3C9E1Full, uint64_t(j));
            rng.next();
            for (int a = 0; a < k; ++a)
                for (int b = 0; b < k; ++b) {
                    PatchSample& ps = samples[j * kk + a * k + b];
                    ps.pos = samplePatch(patches[j], (a + rng.uniform()) / k,
                                         (b + rng.uniform()) / k, ps.jac);
                    const auto loc = locator.locate(patches[j].polygon, ps.pos, 1e-7);
                    if (loc && !mesh.triangles[loc->triangle].hidden) {
                        ps.tri = loc->triangle;
                        ps.b1 = loc->b1;
                        ps.b2 = loc->b2;
                        patchUsable[j] = 1;
                    }
                }
        }
    }

    const Vec3d& normalOf(int node) const { return mesh.polygons[mesh.nodes[node].polygon].normal; }
    const Material& materialOf(int node) const {
        return mesh.materials[mesh.polygons[mesh.nodes[node].polygon].material];
    }

    const DiscontinuityMesh& mesh;
    const SolveOptions& options;
    Box3 bounds;
    double rayOffset;  ///< shadow rays run in single precision inside Embree: start this far off
    NodeFrame frame;
    std::vector<LightSource> lights;
    OccluderSet occluders;
    TriangleSoup soup;
    EmbreeScene embree;
    std::vector<Patch> patches;
    int k, kk;  ///< samples per patch side, per patch
    std::vector<PatchSample> samples;
    std::vector<uint8_t> patchUsable;
    std::vector<Vec3d> noValues;  ///< the locator's (unused) values
    Reconstruction locator;       ///< finds the mesh triangle under a point of a polygon
};

/// Direct light: sampled visible form factor of one light from node i at x (stratified shadow
/// rays over the light's convex pieces, times the unoccluded factor). Counts the rays in `rays`.
double sampledFormFactor(const Setup& su, int i, size_t l, const std::vector<Patch>& pieces,
                         int64_t& rays) {
    const LightSource& light = su.lights[l];
    const Vec3d& x = su.frame.evalPoint[i];
    const Vec3d& n = su.normalOf(i);
    const double fu = unoccludedFormFactor(x, n, light);
    if (fu <= 0) return -1;
    std::vector<Vec3d> from(16), to(16);
    bool hit[16];
    const Vec3d& o = su.frame.rayOrigin[i];
    double wSum = 0, wVis = 0;
    SplitMix64 rng = SplitMix64::stream(su.options.seed, uint64_t(i), uint64_t(l) + 0x5bd1e995ull);
    rng.next();
    for (const Patch& piece : pieces) {
        const int want =
            std::max(1, int(std::lround(su.options.directRays * piece.area / light.area)));
        const int kPiece = std::max(1, int(std::ceil(std::sqrt(double(want)))));
        int batch = 0;
        std::vector<double> w;
        w.reserve(16);
        auto flush = [&] {
            if (batch == 0) return;
            su.embree.occluded16(batch, from.data(), to.data(), 0, 0, hit);
            for (int b = 0; b < batch; ++b) {
                wSum += w[b];
                if (!hit[b]) wVis += w[b];
            }
            rays += batch;
            batch = 0;
            w.clear();
        };
        for (int a = 0; a < kPiece; ++a)
            for (int b = 0; b < kPiece; ++b) {
                double jac;
                const Vec3d q = samplePatch(piece, (a + rng.uniform()) / kPiece,
                                            (b + rng.uniform()) / kPiece, jac);
                const Vec3d d = sub(q, x);
                const double r2 = dot(d, d);
                const double cx = dot(n, d), cl = -dot(light.normal, d);
                if (cx <= 0 || cl <= 0 || r2 == 0) continue;
                w.push_back(jac * cx * cl / (r2 * r2));
                from[batch] = o;
                // End just off the light, on its front: it must not hit it.
                to[batch] = madd(q, light.normal, su.rayOffset);
                if (++batch == 16) flush();
            }
        flush();
    }
    return wSum > 0 ? fu * wVis / wSum : 0;
}

/// The direct irradiance of every visible node from every light (not its own polygon): exact
/// (backprojection) or sampled. Sets sol.irradiance and the occluder tests, direct rays and
/// seconds of `st`. `progress` gets stage "direct light".
void directLight(const Setup& su, tbb::task_arena& arena, const SolveProgressFn& progress,
                 Solution& sol) {
    const auto t0 = Clock::now();
    const DiscontinuityMesh& mesh = su.mesh;
    const int nNodes = int(mesh.nodes.size());
    sol.irradiance.assign(nNodes, Vec3d{0, 0, 0});
    std::atomic<int64_t> occluderTests{0}, directRays{0};
    std::vector<std::vector<Patch>> lightPieces(su.lights.size());
    for (size_t l = 0; l < su.lights.size(); ++l)
        for (const auto& piece : su.lights[l].convex) {
            const Vec3d n = newellNormal(piece);
            for (const auto& t : triangulate(piece, n))
                lightPieces[l].push_back(
                    makePatch({piece[t[0]], piece[t[1]], piece[t[2]]}, su.lights[l].polygon));
        }
    {
        Progress prog(progress, "direct light", nNodes);
        parallelChunks(arena, nNodes, 64, [&](int begin, int end) {
            int64_t tests = 0, rays = 0;
            for (int i = begin; i < end; ++i) {
                if (!su.frame.visible[i]) continue;
                const Vec3d& x = su.frame.evalPoint[i];
                const Vec3d& n = su.normalOf(i);
                const int polygon = mesh.nodes[i].polygon;
                Vec3d e{0, 0, 0};
                for (size_t l = 0; l < su.lights.size(); ++l) {
                    const LightSource& light = su.lights[l];
                    if (light.polygon == polygon) continue;
                    double f = 0;
                    if (su.options.direct == DirectMethod::Exact) {
                        f = visibleFormFactor(x, n, polygon, light, su.occluders, &tests);
                    } else {
                        f = sampledFormFactor(su, i, l, lightPieces[l], rays);
                        if (f < 0) continue;
                    }
                    for (int c = 0; c < 3; ++c) e[c] += M_PI * light.radiance[c] * f;
                }
                sol.irradiance[i] = e;
            }
            occluderTests += tests;
            directRays += rays;
            prog.add(end - begin);
        });
    }
    sol.stats.occluderTests = occluderTests;
    sol.stats.directRays = directRays;
    sol.stats.secondsDirect = secondsSince(t0);
}

/// Per node: (sample, coefficient) for every patch sample a shadow ray reaches, and (node,
/// coefficient) for the near field (the samples of subdivided near patches, spread onto the
/// corners of the mesh triangle under each); the gathered irradiance is the sum of coefficient x
/// reflected radiosity at the sample, and at the node.
struct GatherRows {
    std::vector<std::vector<std::pair<uint32_t, float>>> samples, nodes;
};

double diameterOf(const Vec3d* c, int n) {
    double d = 0;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) d = std::max(d, norm(sub(c[i], c[j])));
    return d;
}

/// The gather's rows of one point at a time (a node, or any point of a polygon): the form
/// factors from the point to every usable patch in front of it, by shadow rays to the patch's
/// samples in packets of 16, and the near field. Holds the scratch buffers of one thread.
class RowBuilder {
public:
    explicit RowBuilder(const Setup& su) : su_(su), from_(16) {
        nearOptions_.factor = su.options.nearField;
        nearOptions_.depth = su.options.nearDepth;
        nearOptions_.rays = su.options.nearRays;
    }

    /// The rows of the point x (unit normal n) of `polygon`, its shadow rays from o; `stream`
    /// seeds its near-field jitter (the node index for nodes). Returns the sum of its form
    /// factors; counts its pairs and rays.
    double build(uint64_t stream, const Vec3d& x, const Vec3d& n, int polygon, const Vec3d& o,
                 std::vector<std::pair<uint32_t, float>>& row,
                 std::vector<std::pair<uint32_t, float>>& nrow, int& pairs, int64_t& rays) {
        const std::vector<Patch>& patches = su_.patches;
        const int kk = su_.kk;
        const double nearFactor = su_.options.nearField;
        double formFactorSum = 0;
        nodeTerms_.clear();
        pending_.clear();
        to_.clear();
        w_.clear();
        sampleOf_.clear();
        const double nx = dot(n, x);
        for (int j = 0; j < int(patches.size()); ++j) {
            const Patch& p = patches[j];
            if (p.polygon == polygon || !su_.patchUsable[j]) continue;
            // x must be in front of the patch, and the patch partly in front of x.
            if (!(dot(p.normal, x) > p.offset)) continue;
            bool ahead = false;
            for (const auto& c : p.corners) ahead |= dot(n, c) > nx;
            if (!ahead) continue;
            if (nearFactor > 0 &&
                norm(sub(p.centroid, x)) <
                    nearFactor * diameterOf(p.corners.data(), int(p.corners.size()))) {
                const double f = nearField(stream, j, x, n, o, rays);
                if (f > 0) {
                    ++pairs;
                    formFactorSum += f;
                }
                continue;
            }
            Pending pd{j, int(to_.size())};
            for (int s = 0; s < kk; ++s) {
                const PatchSample& ps = su_.samples[size_t(j) * kk + s];
                const Vec3d d = sub(ps.pos, x);
                const double r2 = dot(d, d);
                const double cx = dot(n, d), cp = -dot(p.normal, d);
                if (cx <= 0 || cp <= 0 || r2 == 0) continue;
                w_.push_back(ps.jac * cx * cp / (r2 * r2));
                to_.push_back(madd(ps.pos, p.normal, su_.rayOffset));
                sampleOf_.push_back(uint32_t(size_t(j) * kk + s));
            }
            pd.rayCount = int(to_.size()) - pd.firstRay;
            if (pd.rayCount > 0) pending_.push_back(pd);
        }
        visible_.assign(to_.size(), 0);
        std::fill(from_.begin(), from_.end(), o);
        bool hit[16];
        for (size_t r0 = 0; r0 < to_.size(); r0 += 16) {
            const int batch = int(std::min<size_t>(16, to_.size() - r0));
            su_.embree.occluded16(batch, from_.data(), to_.data() + r0, 0, 0, hit);
            for (int m = 0; m < batch; ++m) visible_[r0 + m] = !hit[m];
        }
        rays += int64_t(to_.size());
        for (Pending& pd : pending_) {
            for (int r = pd.firstRay; r < pd.firstRay + pd.rayCount; ++r) {
                pd.wSum += w_[r];
                if (visible_[r]) pd.wVis += w_[r];
            }
            // The analytic factor only for patches that some ray reaches: in cluttered
            // scenes most candidate patches are hidden.
            if (!(pd.wVis > 0)) continue;
            const Patch& p = patches[pd.patch];
            const double fu =
                pointPolygonFormFactorSmall(x, n, p.corners.data(), int(p.corners.size()));
            if (!(fu * pd.wVis / pd.wSum > 1e-12)) continue;
            ++pairs;
            formFactorSum += fu * pd.wVis / pd.wSum;
            for (int r = pd.firstRay; r < pd.firstRay + pd.rayCount; ++r)
                if (visible_[r] && su_.samples[sampleOf_[r]].tri >= 0)
                    row.push_back({sampleOf_[r], float(fu * w_[r] / pd.wSum)});
        }
        // The near field's terms, one per node.
        std::sort(nodeTerms_.begin(), nodeTerms_.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        for (size_t a = 0; a < nodeTerms_.size();) {
            double f = 0;
            size_t b = a;
            for (; b < nodeTerms_.size() && nodeTerms_[b].first == nodeTerms_[a].first; ++b)
                f += nodeTerms_[b].second;
            nrow.push_back({nodeTerms_[a].first, float(f)});
            a = b;
        }
        return formFactorSum;
    }

private:
    /// The near field of patch j (nearFieldQuadrature): each point's visibility by a shadow
    /// ray, its value from the mesh triangle under it, spread onto that triangle's corners.
    double nearField(uint64_t stream, int j, const Vec3d& x, const Vec3d& n, const Vec3d& o,
                     int64_t& rays) {
        const Patch& p = su_.patches[j];
        const DiscontinuityMesh& mesh = su_.mesh;
        pts_.clear();
        nearFieldQuadrature(x, n, p.corners.data(), int(p.corners.size()), nearOptions_,
                            su_.options.seed, stream * su_.patches.size() + j, pts_);
        nearTo_.resize(pts_.size());
        nearFrom_.assign(pts_.size(), o);
        nearHit_.resize(pts_.size());
        for (size_t r = 0; r < pts_.size(); ++r)
            nearTo_[r] = madd(pts_[r].pos, p.normal, su_.rayOffset);
        bool hit[16];
        for (size_t r0 = 0; r0 < pts_.size(); r0 += 16) {
            const int batch = int(std::min<size_t>(16, pts_.size() - r0));
            su_.embree.occluded16(batch, nearFrom_.data() + r0, nearTo_.data() + r0, 0, 0, hit);
            for (int r = 0; r < batch; ++r) nearHit_[r0 + r] = hit[r];
        }
        rays += int64_t(pts_.size());
        double sum = 0;
        for (size_t r = 0; r < pts_.size(); ++r) {
            if (nearHit_[r]) continue;
            sum += pts_[r].weight;
            // The points of one piece, and of neighbouring pieces, are near each other: the
            // last triangle found is the first one tried.
            const auto loc = su_.locator.locate(p.polygon, pts_[r].pos, 1e-7, lastTriangle_);
            if (!loc) continue;
            lastTriangle_ = loc->triangle;
            if (mesh.triangles[loc->triangle].hidden) continue;
            const auto& tn = mesh.triangles[loc->triangle].node;
            const double bc[3] = {1 - loc->b1 - loc->b2, loc->b1, loc->b2};
            for (int e = 0; e < 3; ++e)
                if (bc[e] != 0) nodeTerms_.push_back({uint32_t(tn[e]), pts_[r].weight * bc[e]});
        }
        return sum;
    }

    struct Pending {
        int patch, firstRay, rayCount = 0;
        double wSum = 0, wVis = 0;
    };
    const Setup& su_;
    NearFieldOptions nearOptions_;
    // Rays of all the patches of one point go out in full packets of 16.
    std::vector<Pending> pending_;
    std::vector<Vec3d> to_, from_;
    std::vector<double> w_;
    std::vector<uint32_t> sampleOf_;
    std::vector<uint8_t> visible_;
    std::vector<std::pair<uint32_t, double>> nodeTerms_;
    std::vector<WeightedPoint> pts_;
    std::vector<Vec3d> nearTo_, nearFrom_;
    std::vector<uint8_t> nearHit_;
    int lastTriangle_ = -1;  ///< the near field's last located triangle
};

/// Form factors from every visible node to every usable patch in front of it (RowBuilder).
/// Sets the pairs, form-factor sums, gather rays and seconds of `st`. `progress` gets stage
/// "form factors".
GatherRows formFactors(const Setup& su, tbb::task_arena& arena, const SolveProgressFn& progress,
                       SolveStats& st) {
    const auto t0 = Clock::now();
    const DiscontinuityMesh& mesh = su.mesh;
    const int nNodes = int(mesh.nodes.size());
    GatherRows rows;
    rows.samples.resize(nNodes);
    rows.nodes.resize(nNodes);
    std::vector<int> pairCount(nNodes, 0);
    std::vector<double> formFactorSum(nNodes, 0);
    std::atomic<int64_t> gatherRays{0};
    if (!su.patches.empty()) {
        Progress prog(progress, "form factors", nNodes);
        parallelChunks(arena, nNodes, 16, [&](int begin, int end) {
            int64_t rays = 0;
            RowBuilder builder(su);
            for (int i = begin; i < end; ++i) {
                if (!su.frame.visible[i]) continue;
                formFactorSum[i] = builder.build(
                    uint64_t(i), su.frame.evalPoint[i], su.normalOf(i), mesh.nodes[i].polygon,
                    su.frame.rayOrigin[i], rows.samples[i], rows.nodes[i], pairCount[i], rays);
                rows.samples[i].shrink_to_fit();
                rows.nodes[i].shrink_to_fit();
            }
            gatherRays += rays;
            prog.add(end - begin);
        });
    }
    double fMin = 1e300, fMax = 0, fSum = 0;
    int counted = 0;
    for (int i = 0; i < nNodes; ++i) {
        st.pairs += pairCount[i];
        if (!su.frame.visible[i] || su.patches.empty()) continue;
        const double f = formFactorSum[i];
        fMin = std::min(fMin, f);
        fMax = std::max(fMax, f);
        fSum += f;
        ++counted;
    }
    if (counted > 0) {
        st.formFactorSumMin = fMin;
        st.formFactorSumMax = fMax;
        st.formFactorSumMean = fSum / counted;
    }
    st.gatherRays = gatherRays;
    st.secondsFormFactors = secondsSince(t0);
    return rows;
}

/// The reflected radiosity at every patch sample, interpolated in the mesh triangle under it.
void sampleValues(const Setup& su, const std::vector<Vec3d>& reflected,
                  std::vector<Vec3d>& sampleValue) {
    sampleValue.resize(su.samples.size());
    for (size_t s = 0; s < su.samples.size(); ++s) {
        const PatchSample& ps = su.samples[s];
        if (ps.tri < 0) {
            sampleValue[s] = {0, 0, 0};
            continue;
        }
        const auto& tn = su.mesh.triangles[ps.tri].node;
        const double b0 = 1 - ps.b1 - ps.b2;
        Vec3d v = mul(reflected[tn[0]], b0);
        v = madd(v, reflected[tn[1]], ps.b1);
        sampleValue[s] = madd(v, reflected[tn[2]], ps.b2);
    }
}

/// The gathered irradiance of one point's rows.
Vec3d gathered(const std::vector<std::pair<uint32_t, float>>& row,
               const std::vector<std::pair<uint32_t, float>>& nrow,
               const std::vector<Vec3d>& sampleValue, const std::vector<Vec3d>& reflected) {
    Vec3d g{0, 0, 0};
    for (const auto& [smp, f] : row) g = madd(g, sampleValue[smp], double(f));
    for (const auto& [nd, f] : nrow) g = madd(g, reflected[nd], double(f));
    return g;
}

/// Gathering iterations (Jacobi: iteration k adds the k-th bounce) from the direct light in
/// sol.irradiance, until the largest relative change is below the tolerance or maxBounces.
/// Sets sol.radiosity, the residuals, iterations and convergence of sol.stats, and `emitted`
/// (per node, pi Ke where visible). Returns true when the iteration diverged (it then keeps the
/// last finite state). `progress` gets stage "gathering".
bool gather(const Setup& su, const GatherRows& rows, tbb::task_arena& arena,
            const SolveProgressFn& progress, Solution& sol, std::vector<Vec3d>& emitted) {
    const DiscontinuityMesh& mesh = su.mesh;
    const SolveOptions& options = su.options;
    const int nNodes = int(mesh.nodes.size());
    SolveStats& st = sol.stats;
    std::vector<Vec3d> reflected(nNodes, Vec3d{0, 0, 0}), next(nNodes);
    std::vector<Vec3d> rho(nNodes);
    emitted.resize(nNodes);
    for (int i = 0; i < nNodes; ++i) {
        const Material& m = su.materialOf(i);
        rho[i] = m.kd;
        emitted[i] = su.frame.visible[i] ? mul(m.ke, M_PI) : Vec3d{0, 0, 0};
        for (int c = 0; c < 3; ++c) reflected[i][c] = rho[i][c] * sol.irradiance[i][c];
    }
    std::vector<Vec3d> sampleValue;
    bool diverged = false;
    for (int it = 0; it < options.maxBounces && !su.patches.empty(); ++it) {
        sampleValues(su, reflected, sampleValue);
        double bMax = 0;
        for (int i = 0; i < nNodes; ++i)
            bMax = std::max(bMax, maxComponent(add(reflected[i], emitted[i])));
        const double floor = 1e-6 * bMax;
        std::vector<double> change(nNodes, 0);
        parallelChunks(arena, nNodes, 1024, [&](int begin, int end) {
            for (int i = begin; i < end; ++i) {
                const Vec3d g = gathered(rows.samples[i], rows.nodes[i], sampleValue, reflected);
                double ch = 0;
                for (int c = 0; c < 3; ++c) {
                    next[i][c] = rho[i][c] * (sol.irradiance[i][c] + g[c]);
                    const double b = next[i][c] + emitted[i][c];
                    ch = std::max(ch, std::abs(next[i][c] - reflected[i][c]) / std::max(b, floor));
                }
                change[i] = ch;
            }
        });
        // With Kd 1 in a closed scene no light is ever absorbed: each bounce adds about as much
        // as the last, and sampling noise in the form factors can make the sum grow without
        // bound. Keep the last finite state rather than overflow into inf and NaN.
        if (!std::all_of(next.begin(), next.end(), [](const Vec3d& v) {
                return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
            })) {
            diverged = true;
            break;
        }
        reflected.swap(next);
        const double residual = floor > 0 ? *std::max_element(change.begin(), change.end()) : 0;
        st.residuals.push_back(residual);
        st.iterations = it + 1;
        if (progress) progress("gathering", double(it + 1) / options.maxBounces);
        if (residual < options.tolerance) {
            st.converged = true;
            break;
        }
    }
    if (options.maxBounces == 0) st.converged = true;
    sol.radiosity.resize(nNodes);
    for (int i = 0; i < nNodes; ++i)
        sol.radiosity[i] = su.frame.visible[i] ? add(reflected[i], emitted[i]) : Vec3d{0, 0, 0};
    return diverged;
}

/// Energy balance: emitted power of the lights; radiosity, reflected and direct power over the
/// visible triangles (each node a third of each triangle it is a corner of).
void energyBalance(const Setup& su, const std::vector<Vec3d>& emitted, Solution& sol) {
    const DiscontinuityMesh& mesh = su.mesh;
    SolveStats& st = sol.stats;
    for (const auto& l : su.lights)
        st.emittedPower = madd(st.emittedPower, l.radiance, M_PI * l.area);
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        if (tri.hidden) continue;
        const double w = su.frame.triArea[t] / 3;
        for (int c = 0; c < 3; ++c) {
            const int nd = tri.node[c];
            st.radiosityPower = madd(st.radiosityPower, sol.radiosity[nd], w);
            st.reflectedPower = madd(st.reflectedPower, sub(sol.radiosity[nd], emitted[nd]), w);
            st.directPower = madd(st.directPower, sol.irradiance[nd], w);
        }
    }
}

/// The warning of a gathering that stopped (or diverged) before the tolerance. Materials that
/// reflect all they receive (Kd 1, accepted from real models) do not let the iteration converge
/// in a closed scene: say so rather than only "raise --bounces".
void warnNotConverged(const DiscontinuityMesh& mesh, const SolveOptions& options,
                      const SolveStats& st, bool diverged, Diagnostics& diag) {
    bool white = false;
    for (const MeshPolygon& p : mesh.polygons)
        if (!p.light)
            for (double kd : mesh.materials[p.material].kd) white |= kd >= 1;
    diag.warn({"", 0},
              std::string(diverged ? "gathering diverged" : "gathering stopped") + " after " +
                  std::to_string(st.iterations) + " iterations with a relative change of " +
                  std::to_string(st.residuals.empty() ? 0 : st.residuals.back()) + " (tolerance " +
                  std::to_string(options.tolerance) + "; " +
                  (white ? "some receivers have Kd 1 and reflect all the light they receive, "
                           "so in a closed scene interreflection does not converge: the "
                           "result holds " +
                               std::to_string(st.iterations) +
                               " bounces; lower Kd below 1 for a converged solution"
                         : "raise --bounces") +
                  ")");
}

/// The irradiance gathered at each probe from the solution's reflected radiosity (RowBuilder:
/// the rows a node there would get, seeded past the nodes' streams). `progress` gets stage
/// "probes".
void gatherProbes(const Setup& su, tbb::task_arena& arena, const SolveProgressFn& progress,
                  const Solution& sol, const std::vector<Vec3d>& emitted,
                  const std::vector<SurfacePoint>& probes, std::vector<Vec3d>& out) {
    const DiscontinuityMesh& mesh = su.mesh;
    const int nNodes = int(mesh.nodes.size());
    std::vector<Vec3d> reflected(nNodes), sampleValue;
    for (int i = 0; i < nNodes; ++i) reflected[i] = sub(sol.radiosity[i], emitted[i]);
    sampleValues(su, reflected, sampleValue);
    const int n = int(probes.size());
    Progress prog(progress, "probes", n);
    parallelChunks(arena, n, 16, [&](int begin, int end) {
        RowBuilder builder(su);
        std::vector<std::pair<uint32_t, float>> row, nrow;
        int pairs = 0;
        int64_t rays = 0;
        for (int q = begin; q < end; ++q) {
            const SurfacePoint& p = probes[q];
            if (p.polygon < 0 || p.polygon >= int(mesh.polygons.size())) continue;
            const Vec3d& normal = mesh.polygons[p.polygon].normal;
            row.clear();
            nrow.clear();
            builder.build(uint64_t(nNodes) + uint64_t(q), p.pos, normal, p.polygon,
                          madd(p.pos, normal, su.rayOffset), row, nrow, pairs, rays);
            out[q] = gathered(row, nrow, sampleValue, reflected);
        }
        prog.add(end - begin);
    });
}

}  // namespace

Solution solveRadiosity(const DiscontinuityMesh& mesh, const SolveOptions& options,
                        Diagnostics& diag, const SolveProgressFn& progress) {
    const auto tStart = Clock::now();
    Solution sol;
    SolveStats& st = sol.stats;
    st.nodes = int(mesh.nodes.size());
    st.triangles = int(mesh.triangles.size());
    st.polygons = int(mesh.polygons.size());
    if (mesh.polygons.empty() || mesh.triangles.empty())
        throw SceneError({"", 0}, "the mesh has no triangles to solve");
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);

    auto t0 = Clock::now();
    const Setup su(mesh, options, progress);
    sol.evalPoint = su.frame.evalPoint;
    st.lights = int(su.lights.size());
    st.patches = int(su.patches.size());
    st.secondsSetup = secondsSince(t0);

    directLight(su, arena, progress, sol);
    const GatherRows rows = formFactors(su, arena, progress, st);

    t0 = Clock::now();
    std::vector<Vec3d> emitted;
    const bool diverged = gather(su, rows, arena, progress, sol, emitted);
    energyBalance(su, emitted, sol);
    st.secondsIterations = secondsSince(t0);  // with the energy balance
    if (!st.converged) warnNotConverged(mesh, options, st, diverged, diag);
    st.secondsTotal = secondsSince(tStart);
    return sol;
}

std::vector<Vec3d> gatherAtPoints(const DiscontinuityMesh& mesh, const Solution& solution,
                                  const SolveOptions& options,
                                  const std::vector<SurfacePoint>& points,
                                  const SolveProgressFn& progress) {
    std::vector<Vec3d> out(points.size(), Vec3d{0, 0, 0});
    if (points.empty() || options.maxBounces <= 0 || mesh.polygons.empty()) return out;
    if (solution.radiosity.size() != mesh.nodes.size())
        throw SceneError({"", 0}, "the solution does not have one value per mesh node");
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    const Setup su(mesh, options, progress);
    if (su.patches.empty()) return out;
    std::vector<Vec3d> emitted(mesh.nodes.size());
    for (size_t i = 0; i < mesh.nodes.size(); ++i)
        emitted[i] = su.frame.visible[i] ? mul(su.materialOf(int(i)).ke, M_PI) : Vec3d{0, 0, 0};
    gatherProbes(su, arena, progress, solution, emitted, points, out);
    return out;
}
}  // namespace dmesh

namespace dmesh {

double rawOcclusionRaysPerSecond(const DiscontinuityMesh& mesh, int64_t rays, int threads,
                                 uint64_t seed) {
    const TriangleSoup soup = polygonTriangles(mesh);
    std::vector<Patch> targets;
    for (size_t t = 0; t < soup.triangles.size(); ++t) {
        const auto& tri = soup.triangles[t];
        targets.push_back(
            makePatch({soup.vertices[tri[0]], soup.vertices[tri[1]], soup.vertices[tri[2]]},
                      soup.polygon[t]));
    }
    if (targets.empty() || mesh.nodes.empty() || rays <= 0) return 0;
    const EmbreeScene embree(soup.vertices, soup.triangles);
    Box3 bounds;
    for (const auto& v : soup.vertices) bounds.add(v);
    const double offset = tol::rayOffset(bounds);
    const int64_t packets = (rays + 15) / 16;
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    std::atomic<int64_t> blocked{0};
    const auto t0 = Clock::now();
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<int64_t>(0, packets, 256),
            [&](const tbb::blocked_range<int64_t>& r) {
                Vec3d from[16], to[16];
                bool hit[16];
                int64_t b = 0;
                for (int64_t k = r.begin(); k < r.end(); ++k) {
                    SplitMix64 rng = SplitMix64::stream(seed, uint64_t(k), 0x1234567ull);
                    rng.next();
                    const int node = int(rng.next() % mesh.nodes.size());
                    const Patch& target = targets[rng.next() % targets.size()];
                    const Vec3d o = madd(mesh.vertices[mesh.nodes[node].vertex],
                                         mesh.polygons[mesh.nodes[node].polygon].normal, offset);
                    for (int i = 0; i < 16; ++i) {
                        double jac;
                        from[i] = o;
                        to[i] = madd(samplePatch(target, rng.uniform(), rng.uniform(), jac),
                                     target.normal, offset);
                    }
                    embree.occluded16(16, from, to, 0, 0, hit);
                    for (int i = 0; i < 16; ++i) b += hit[i];
                }
                blocked += b;
            });
    });
    const double s = secondsSince(t0);
    return s > 0 ? double(packets * 16) / s : 0;
}

}  // namespace dmesh
