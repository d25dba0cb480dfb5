#include "viewer/renderer.h"
#include "core/rng.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>

#include "core/geometry.h"
#include "solver/backprojection.h"
#include "solver/embree_scene.h"
#include "solver/reconstruction.h"

namespace dmesh {

using namespace geo;

const char* renderModeName(RenderMode m) {
    switch (m) {
        case RenderMode::Shaded:
            return "shaded";
        case RenderMode::Flat:
            return "flat";
        case RenderMode::Wire:
            return "wire";
        case RenderMode::Reference:
            return "reference";
        case RenderMode::Error:
            return "error";
    }
    return "?";
}

bool parseRenderMode(const std::string& name, RenderMode& mode) {
    for (RenderMode m : {RenderMode::Shaded, RenderMode::Flat, RenderMode::Wire,
                         RenderMode::Reference, RenderMode::Error})
        if (name == renderModeName(m)) {
            mode = m;
            return true;
        }
    return false;
}

Rgb overlayColour(EdgeType type) {
    switch (type) {
        case EdgeType::D0:
            return {1.0f, 0.0f, 1.0f};  // magenta
        case EdgeType::EV:
        case EdgeType::VE:
            return {1.0f, 0.85f, 0.0f};  // yellow
        case EdgeType::EEE:
            return {0.0f, 0.9f, 1.0f};  // cyan
        case EdgeType::Boundary:
            return {1.0f, 1.0f, 1.0f};  // white
        case EdgeType::Refinement:
            return {0.35f, 0.35f, 0.35f};
    }
    return {1, 1, 1};
}

namespace {

float luminance(const Vec3d& c) { return float(0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]); }

double segmentDistance(double px, double py, const std::array<double, 2>& a,
                       const std::array<double, 2>& b) {
    const double ex = b[0] - a[0], ey = b[1] - a[1];
    const double len2 = ex * ex + ey * ey;
    double t = len2 > 0 ? ((px - a[0]) * ex + (py - a[1]) * ey) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    const double dx = px - (a[0] + t * ex), dy = py - (a[1] + t * ey);
    return std::sqrt(dx * dx + dy * dy);
}

/// Stops that map the 99th percentile of the brightest channel over pixels whose mask is 1
/// (receivers only, no light) to 0.9.
double exposureOf(const Image& linear, const std::vector<uint8_t>& mask) {
    std::vector<float> v;
    v.reserve(linear.pixels.size());
    for (size_t i = 0; i < linear.pixels.size(); ++i) {
        if (mask[i] != 1) continue;
        const Rgb& c = linear.pixels[i];
        v.push_back(std::max({c[0], c[1], c[2]}));
    }
    if (v.empty()) return 0;
    const size_t k = std::min(v.size() - 1, size_t(0.99 * v.size()));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k] > 0 ? std::log2(0.9 / v[k]) : 0;
}

/// The key of the wire overlay's colours, at the top left.
void drawOverlayLegend(Image& out) {
    const int sc = std::max(1, (std::min(out.width, out.height) + 300) / 600);
    const struct {
        const char* label;
        EdgeType type;
    } items[] = {{"D0 (contact)", EdgeType::D0},
                 {"EV/VE", EdgeType::EV},
                 {"EEE", EdgeType::EEE},
                 {"boundary", EdgeType::Boundary},
                 {"refinement", EdgeType::Refinement}};
    const int line = textHeight(sc) + 3 * sc;
    int wmax = 0;
    for (const auto& it : items) wmax = std::max(wmax, textWidth(it.label, sc));
    fillRect(out, 2 * sc, 2 * sc, wmax + 14 * sc, 5 * line + 4 * sc, {0, 0, 0});
    for (int i = 0; i < 5; ++i) {
        const int yy = 4 * sc + i * line;
        fillRect(out, 4 * sc, yy, 6 * sc, textHeight(sc), overlayColour(items[i].type));
        drawText(out, 12 * sc, yy, items[i].label, {1, 1, 1}, sc);
    }
}

/// Rays, backprojections, front and back hits and densely sampled pixels of a range of rows.
struct SampleCounts {
    int64_t rays = 0, bps = 0, front = 0, back = 0, dense = 0;
};

}  // namespace

void multiJittered(int kk, SplitMix64& rng, std::vector<double>& sx, std::vector<double>& sy) {
    const int n = kk * kk;
    sx.resize(size_t(n));
    sy.resize(size_t(n));
    for (int j = 0; j < kk; ++j)
        for (int i = 0; i < kk; ++i) {
            sx[size_t(j * kk + i)] = (i + (j + rng.uniform()) / kk) / kk;
            sy[size_t(j * kk + i)] = (j + (i + rng.uniform()) / kk) / kk;
        }
    // Shuffle the fine columns within each coarse column, and the fine rows within each coarse
    // row: the points stay in their cells and the fine strata stay filled once each.
    for (int j = 0; j < kk; ++j)
        for (int i = 0; i < kk; ++i) {
            const int k = j + int(rng.uniform() * (kk - j));
            std::swap(sx[size_t(j * kk + i)], sx[size_t(k * kk + i)]);
        }
    for (int i = 0; i < kk; ++i)
        for (int j = 0; j < kk; ++j) {
            const int k = i + int(rng.uniform() * (kk - i));
            std::swap(sy[size_t(j * kk + i)], sy[size_t(j * kk + k)]);
        }
}

struct SceneView::Impl {
    const DiscontinuityMesh& mesh;
    const std::vector<Vec3d>& radiosity;
    const std::vector<Vec3d>& irradiance;
    std::vector<int> primToTriangle;
    std::unique_ptr<EmbreeScene> embree;
    Reconstruction linear, constant;
    std::vector<Vec3d> indirect;  ///< per node: B - pi*Le - rho*E_direct (reflected indirect)
    std::unique_ptr<Reconstruction> indirectRec;
    OccluderSet occluders;
    std::vector<LightSource> lights;
    std::vector<std::array<EdgeType, 3>> overlay;
    double sceneScale = 1;

    Impl(const DiscontinuityMesh& m, const std::vector<Vec3d>& b, const std::vector<Vec3d>& e)
        : mesh(m),
          radiosity(b),
          irradiance(e),
          linear(m, b, ReconstructionMode::Linear),
          constant(m, b, ReconstructionMode::Constant),
          occluders(m),
          lights(meshLights(m)) {
        std::vector<Vec3d> pos(m.nodes.size());
        for (size_t i = 0; i < m.nodes.size(); ++i) pos[i] = m.vertices[m.nodes[i].vertex];
        std::vector<std::array<int, 3>> tris;
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            if (m.triangles[t].hidden) continue;
            tris.push_back(m.triangles[t].node);
            primToTriangle.push_back(int(t));
        }
        embree = std::make_unique<EmbreeScene>(pos, tris);
        Box3 box;
        for (const auto& v : m.vertices) box.add(v);
        sceneScale = m.vertices.empty() ? 1 : norm(sub(box.hi, box.lo));
        indirect.resize(m.nodes.size());
        for (size_t i = 0; i < m.nodes.size(); ++i) {
            const Material& mat = m.materials[m.polygons[m.nodes[i].polygon].material];
            for (int c = 0; c < 3; ++c)
                indirect[i][c] = std::max(0.0, b[i][c] - M_PI * mat.ke[c] - mat.kd[c] * e[i][c]);
        }
        indirectRec = std::make_unique<Reconstruction>(m, indirect, ReconstructionMode::Linear);
        // Overlay types: the curves an edge lies on, by the vertices at its ends. A D0 curve is
        // a contact: it is drawn on both polygons that meet there (receiver -1 in the key).
        std::map<std::tuple<int, int, int>, EdgeType> curveEdge;
        for (const auto& c : m.curves)
            for (size_t k = 0; k + 1 < c.vertices.size(); ++k) {
                const int a = std::min(c.vertices[k], c.vertices[k + 1]);
                const int z = std::max(c.vertices[k], c.vertices[k + 1]);
                const int owner = c.type == EdgeType::D0 ? -1 : c.receiver;
                auto [it, fresh] = curveEdge.emplace(std::make_tuple(owner, a, z), c.type);
                if (!fresh && int(c.type) > int(it->second)) it->second = c.type;
            }
        overlay.resize(m.triangles.size());
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            const auto& tri = m.triangles[t];
            for (int k = 0; k < 3; ++k) {
                const int va = m.nodes[tri.node[k]].vertex,
                          vb = m.nodes[tri.node[(k + 1) % 3]].vertex;
                const int lo = std::min(va, vb), hi = std::max(va, vb);
                auto it = curveEdge.find({-1, lo, hi});
                if (it == curveEdge.end()) it = curveEdge.find({tri.polygon, lo, hi});
                overlay[t][k] = it != curveEdge.end()               ? it->second
                                : tri.edge[k] == EdgeType::Boundary ? EdgeType::Boundary
                                                                    : EdgeType::Refinement;
            }
        }
    }

    /// Closest front-facing hit: triangle, barycentrics, point. Back faces show black.
    bool trace(const Vec3d& eye, const Vec3d& dir, int& tri, double& b1, double& b2, Vec3d& p,
               bool& front) const {
        const RayHit h = embree->intersect(eye, dir, 0, INFINITY);
        if (!h.hit) return false;
        tri = primToTriangle[h.triangle];
        b1 = std::clamp(h.b1, 0.0, 1.0);
        b2 = std::clamp(h.b2, 0.0, 1.0 - b1);
        const auto& t = mesh.triangles[tri];
        const Vec3d& a = mesh.vertices[mesh.nodes[t.node[0]].vertex];
        const Vec3d& b = mesh.vertices[mesh.nodes[t.node[1]].vertex];
        const Vec3d& c = mesh.vertices[mesh.nodes[t.node[2]].vertex];
        p = add(a, add(mul(sub(b, a), b1), mul(sub(c, a), b2)));
        front = dot(dir, mesh.polygons[t.polygon].normal) < 0;
        return true;
    }

    /// Draws over `out` the edges of the triangle seen through each pixel centre, within half
    /// the line width, in the colour of their type (the highest type where edges meet).
    void drawEdges(Image& out, const CameraFrame& frame, double lineWidth) const {
        for (int y = 0; y < out.height; ++y)
            for (int x = 0; x < out.width; ++x) {
                int tri;
                double b1, b2;
                Vec3d p;
                bool front;
                const double px = x + 0.5, py = y + 0.5;
                if (!trace(frame.eye, frame.direction(px, py), tri, b1, b2, p, front)) continue;
                const auto& t = mesh.triangles[tri];
                std::optional<std::array<double, 2>> q[3];
                for (int c = 0; c < 3; ++c)
                    q[c] = frame.project(mesh.vertices[mesh.nodes[t.node[c]].vertex]);
                int best = -1;
                for (int e = 0; e < 3; ++e) {
                    if (!q[e] || !q[(e + 1) % 3]) continue;
                    if (segmentDistance(px, py, *q[e], *q[(e + 1) % 3]) > 0.5 * lineWidth) continue;
                    if (best < 0 || int(overlay[tri][e]) > int(overlay[tri][best])) best = e;
                }
                if (best >= 0) out.at(x, y) = overlayColour(overlay[tri][best]);
            }
    }

    /// The image of `opt.mode` from the passes' shaded and reference images (`mask`: 1 where a
    /// pixel shows receivers only), and the exposure it was made with.
    Image compose(const RenderOptions& opt, const CameraFrame& frame, const Image& shaded,
                  const Image& ref, const std::vector<uint8_t>& mask, double& exposure) const {
        Image out;
        switch (opt.mode) {
            case RenderMode::Shaded:
            case RenderMode::Flat:
                exposure = exposureOf(shaded, mask);
                out = shaded;
                break;
            case RenderMode::Reference:
                exposure = exposureOf(ref, mask);
                out = ref;
                break;
            case RenderMode::Wire: {
                exposure = opt.autoExposure ? exposureOf(shaded, mask) : opt.exposure;
                out = exposeForDisplay(shaded, exposure);
                drawEdges(out, frame, opt.lineWidth);
                if (opt.legend) drawOverlayLegend(out);
                break;
            }
            case RenderMode::Error:
                out = errorImage(shaded, ref, opt.errorScale, opt.legend);
                break;
        }
        return out;
    }

    /// One multi-jittered pass of kk x kk samples over pixel (x, y): the mean shaded (if `shaded`)
    /// and reference (if `withReference`) values, and what the samples saw: the polygon of all
    /// of them, -1 nothing, -2 a back face, -3 different things or shaded values more than
    /// opt.aaContrast apart. `mask` becomes 1 where the pixel shows receivers only, 2 where it
    /// shows a light.
    int samplePixel(const CameraFrame& frame, const RenderOptions& opt, int x, int y, int kk,
                    SplitMix64& rng, SampleCounts& c, uint8_t& mask, bool shaded,
                    bool withReference, Vec3d& sumS, Vec3d& sumR) const {
        sumS = {0, 0, 0};
        sumR = {0, 0, 0};
        int first = -4;
        bool mixed = false;
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        thread_local std::vector<double> ox, oy;
        multiJittered(kk, rng, ox, oy);
        for (size_t i = 0; i < ox.size(); ++i) {
            const double sx = x + ox[i], sy = y + oy[i];
            int tri;
            double b1, b2;
            Vec3d p;
            bool front;
            ++c.rays;
            const bool hit = trace(frame.eye, frame.direction(sx, sy), tri, b1, b2, p, front);
            const int what = !hit ? -1 : front ? mesh.triangles[tri].polygon : -2;
            if (first == -4) first = what;
            mixed |= what != first;
            if (!hit) continue;
            ++(front ? c.front : c.back);
            if (!front) continue;
            mask = mesh.polygons[mesh.triangles[tri].polygon].light ? 2 : (mask == 2 ? 2 : 1);
            const Vec3d lin = mul(linear.at(tri, b1, b2), 1 / M_PI);
            const double l = luminance(lin);
            lo = std::min(lo, l);
            hi = std::max(hi, l);
            if (shaded)
                sumS =
                    add(sumS, opt.mode == RenderMode::Flat ? mul(constant.at(tri, b1, b2), 1 / M_PI)
                                                           : lin);
            if (withReference) sumR = add(sumR, reference(tri, b1, b2, p, c.bps));
        }
        mixed |= hi > lo && hi - lo > opt.aaContrast * hi;
        const double inv = 1.0 / (kk * kk);
        sumS = mul(sumS, inv);
        sumR = mul(sumR, inv);
        return mixed ? -3 : first;
    }

    /// Sets mask to 1 where the ray through a pixel centre sees a receiver's front, 2 a light's;
    /// returns the rays traced.
    int64_t centreMask(const CameraFrame& frame, int W, int H, std::vector<uint8_t>& mask) const {
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                int tri;
                double b1, b2;
                Vec3d p;
                bool front;
                if (trace(frame.eye, frame.direction(x + 0.5, y + 0.5), tri, b1, b2, p, front) &&
                    front)
                    mask[size_t(y) * W + x] =
                        mesh.polygons[mesh.triangles[tri].polygon].light ? 2 : 1;
            }
        return int64_t(W) * H;
    }

    Vec3d reference(int tri, double b1, double b2, const Vec3d& p, int64_t& bps) const {
        const int poly = mesh.triangles[tri].polygon;
        const MeshPolygon& P = mesh.polygons[poly];
        const Material& mat = mesh.materials[P.material];
        Vec3d e{0, 0, 0};
        for (const auto& l : lights) {
            if (l.polygon == poly) continue;
            const double f = visibleFormFactor(p, P.normal, poly, l, occluders);
            ++bps;
            e = madd(e, l.radiance, M_PI * f);
        }
        const Vec3d ind = indirectRec->at(tri, b1, b2);
        Vec3d b;
        for (int c = 0; c < 3; ++c) b[c] = M_PI * mat.ke[c] + mat.kd[c] * e[c] + ind[c];
        return mul(b, 1 / M_PI);
    }
};

SceneView::SceneView(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
                     const std::vector<Vec3d>& irradiance)
    : impl_(std::make_unique<Impl>(mesh, radiosity, irradiance)) {}

SceneView::~SceneView() = default;

EdgeType SceneView::overlayType(int triangle, int edge) const {
    return impl_->overlay[triangle][edge];
}

int SceneView::triangleAt(const Camera& camera, int x, int y) const {
    const CameraFrame f(camera);
    int tri;
    double b1, b2;
    Vec3d p;
    bool front;
    if (!impl_->trace(f.eye, f.direction(x + 0.5, y + 0.5), tri, b1, b2, p, front)) return -1;
    return tri;
}

Image errorImage(const Image& shaded, const Image& ref, double scale, bool legend) {
    const int W = ref.width, H = ref.height;
    // Relative difference of luminance; dark reference pixels are compared against 1% of the
    // image's bright end, so that umbrae do not divide by zero.
    std::vector<float> lum;
    lum.reserve(ref.pixels.size());
    for (const auto& c : ref.pixels) lum.push_back(luminance({c[0], c[1], c[2]}));
    std::vector<float> sorted = lum;
    const size_t q = std::min(sorted.size() - 1, size_t(0.99 * sorted.size()));
    std::nth_element(sorted.begin(), sorted.begin() + q, sorted.end());
    const float floorL = std::max(1e-12f, 0.01f * sorted[q]);
    Image out(W, H);
    for (size_t i = 0; i < out.pixels.size(); ++i) {
        const Rgb& a = shaded.pixels[i];
        const float ls = luminance({a[0], a[1], a[2]});
        const float e = std::abs(ls - lum[i]) / std::max(lum[i], floorL);
        out.pixels[i] = (ls == 0 && lum[i] == 0) ? Rgb{0, 0, 0} : falseColour(e / scale);
    }
    if (legend) {
        // A box at the bottom left: the quantity, the colour bar, its scale.
        const int sc = std::max(1, (std::min(W, H) + 300) / 600);
        const char* what = "|shaded - reference| / reference";
        char top[32];
        std::snprintf(top, sizeof top, "%g%%", scale * 100);
        const int th = textHeight(sc);
        const int barW = std::max(textWidth(what, sc), 60 * sc), barH = 6 * sc;
        const int x0 = 4 * sc, y0 = H - (3 * th + barH + 10 * sc);
        fillRect(out, x0 - 2 * sc, y0 - 2 * sc, barW + 4 * sc, 2 * th + barH + 9 * sc, {0, 0, 0});
        drawText(out, x0, y0, what, {1, 1, 1}, sc);
        const int yb = y0 + th + 2 * sc;
        for (int i = 0; i < barW; ++i)
            fillRect(out, x0 + i, yb, 1, barH, falseColour(double(i) / std::max(1, barW - 1)));
        drawText(out, x0, yb + barH + 2 * sc, "0", {1, 1, 1}, sc);
        drawText(out, x0 + barW - textWidth(top, sc), yb + barH + 2 * sc, top, {1, 1, 1}, sc);
    }
    return out;
}

Image SceneView::render(const Camera& camera, const RenderOptions& opt, RenderStats* stats,
                        Image* shadedOut, Image* referenceOut) const {
    const auto t0 = std::chrono::steady_clock::now();
    const Impl& s = *impl_;
    const CameraFrame frame(camera);
    const int W = camera.width, H = camera.height;
    const int k = std::max(1, int(std::ceil(std::sqrt(double(std::max(1, opt.samples))))));
    const int kFine = int(std::ceil(std::sqrt(double(std::max(0, opt.edgeSamples)))));
    const bool wantShaded = opt.mode != RenderMode::Reference;
    const bool wantReference = opt.mode == RenderMode::Reference || opt.mode == RenderMode::Error;
    Image shaded(W, H), ref(W, H);
    std::vector<uint8_t> receiverMask(size_t(W) * H, 0);  // pixels showing a lit receiver
    std::atomic<int64_t> rays{0}, bps{0}, frontHits{0}, backHits{0}, dense{0};
    std::atomic<int> rowsDone{0};
    std::mutex progressMutex;
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    using Counts = SampleCounts;
    auto pixel = [&](int x, int y, int kk, SplitMix64& rng, Counts& c, Vec3d& sumS, Vec3d& sumR,
                     bool withReference) {
        return s.samplePixel(frame, opt, x, y, kk, rng, c, receiverMask[size_t(y) * W + x],
                             wantShaded, withReference, sumS, sumR);
    };
    auto store = [&](int x, int y, const Vec3d& sumS, const Vec3d& sumR) {
        shaded.at(x, y) = {float(sumS[0]), float(sumS[1]), float(sumS[2])};
        ref.at(x, y) = {float(sumR[0]), float(sumR[1]), float(sumR[2])};
    };
    auto addCounts = [&](const Counts& c) {
        rays += c.rays;
        dense += c.dense;
        bps += c.bps;
        frontHits += c.front;
        backHits += c.back;
    };
    // Runs row(y, counts) over every row in parallel, reporting progress from `from` to
    // `from + span` as rows finish (every row: a reference row at many samples a pixel can
    // take a while).
    auto eachRow = [&](double from, double span, const auto& row) {
        rowsDone = 0;
        arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<int>(0, H, 4), [&](const tbb::blocked_range<int>& r) {
                    Counts c;
                    for (int y = r.begin(); y < r.end(); ++y) {
                        const int done = rowsDone.fetch_add(1);
                        if (opt.progress) {
                            std::unique_lock<std::mutex> lock(progressMutex, std::try_to_lock);
                            if (lock.owns_lock()) opt.progress(from + span * done / H);
                        }
                        row(y, c);
                    }
                    addCounts(c);
                });
        });
    };
    // The reference of a pixel whose samples all saw one polygon, as its neighbours did: the
    // exact direct light once, at the sample through the pixel centre (the light is smooth
    // there: the mesh has an edge at each discontinuity, and such a pixel straddles none), the
    // interpolated interreflection too; the shaded value there replaces the pixel's, so that the
    // error image compares the two at one point. False when that sample sees something else.
    auto centreReference = [&](int x, int y, int polygon, Counts& c, Vec3d& sumR) {
        int tri;
        double b1, b2;
        Vec3d p;
        bool front;
        ++c.rays;
        if (!s.trace(frame.eye, frame.direction(x + 0.5, y + 0.5), tri, b1, b2, p, front) ||
            !front || s.mesh.triangles[tri].polygon != polygon)
            return false;
        sumR = s.reference(tri, b1, b2, p, c.bps);
        const Vec3d lin = mul(s.linear.at(tri, b1, b2), 1 / M_PI);
        shaded.at(x, y) = {float(lin[0]), float(lin[1]), float(lin[2])};
        return true;
    };
    // First pass: `samples` per pixel, and what each pixel saw; the reference comes after, once
    // the pixels of the second pass are known. Wire mode over a given shaded image: none.
    std::vector<int> seen(size_t(W) * H, 0);
    const bool given = opt.mode == RenderMode::Wire && opt.background &&
                       opt.background->width == W && opt.background->height == H;
    const bool second = kFine > k && !given;
    if (given) {
        shaded = *opt.background;
        // Which pixels show a lit receiver (for the exposure): one sample at each centre.
        if (opt.autoExposure) rays += s.centreMask(frame, W, H, receiverMask);
    } else {
        eachRow(0.0, second || wantReference ? 0.5 : 1.0, [&](int y, Counts& c) {
            for (int x = 0; x < W; ++x) {
                SplitMix64 rng = SplitMix64::stream(opt.seed, uint64_t(y) * W + x);
                Vec3d sumS, sumR;
                seen[size_t(y) * W + x] = pixel(x, y, k, rng, c, sumS, sumR, false);
                store(x, y, sumS, sumR);
            }
        });
    }
    // Second pass: edgeSamples in place of those, in the pixels whose samples saw different
    // things or that see something else than one of their eight neighbours (an edge that the
    // first samples of a pixel all missed); and the reference of every pixel: at the pixel
    // centre where the pixel and its neighbours saw one polygon, else at the first samples.
    auto onEdge = [&](int x, int y) {
        const int own = seen[size_t(y) * W + x];
        if (own == -3) return true;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int nx = x + dx, ny = y + dy;
                if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
                if (seen[size_t(ny) * W + nx] != own) return true;
            }
        return false;
    };
    if (second || (wantReference && !given))
        eachRow(0.5, 0.5, [&](int y, Counts& c) {
            for (int x = 0; x < W; ++x) {
                const bool edge = onEdge(x, y);
                if (!edge || !second) {
                    if (!wantReference) continue;
                    const int own = seen[size_t(y) * W + x];
                    Vec3d rv, sumS;
                    if (own < 0 || edge || !centreReference(x, y, own, c, rv)) {
                        // The first pass's samples again, with their reference.
                        SplitMix64 rng = SplitMix64::stream(opt.seed, uint64_t(y) * W + x);
                        pixel(x, y, k, rng, c, sumS, rv, true);
                    }
                    ref.at(x, y) = {float(rv[0]), float(rv[1]), float(rv[2])};
                    continue;
                }
                SplitMix64 rng =
                    SplitMix64::stream(opt.seed, uint64_t(W) * H + uint64_t(y) * W + x);
                Vec3d sumS, sumR;
                pixel(x, y, kFine, rng, c, sumS, sumR, wantReference);
                store(x, y, sumS, sumR);
                ++c.dense;
            }
        });
    double exposure = 0;
    Image out = s.compose(opt, frame, shaded, ref, receiverMask, exposure);
    if (shadedOut) *shadedOut = std::move(shaded);
    if (referenceOut) *referenceOut = std::move(ref);
    if (stats) {
        stats->primaryRays = rays;
        stats->backprojections = bps;
        stats->densePixels = dense;
        const int64_t hits = frontHits + backHits;
        stats->backFaceFraction = hits > 0 ? double(backHits) / double(hits) : 0;
        stats->exposure = exposure;
        stats->seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return out;
}

}  // namespace dmesh
