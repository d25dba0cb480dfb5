#include <CGAL/Polygon_2_algorithms.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "event_context.h"
#include "mesher_internal.h"

namespace dmesh {

const char* edgeTypeName(EdgeType t) {
    switch (t) {
        case EdgeType::Refinement:
            return "refinement";
        case EdgeType::EV:
            return "ev";
        case EdgeType::VE:
            return "ve";
        case EdgeType::EEE:
            return "eee";
        case EdgeType::D0:
            return "d0";
        case EdgeType::Boundary:
            return "boundary";
    }
    return "?";
}

namespace exact {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Runs body(i) for i in [0, n), one item per task: receivers differ in cost by orders of
/// magnitude, so none is batched with another. Results must go to per-item slots; the order in
/// which items run does not change them. An exception (a time limit, a resource bound) stops the
/// loop and reaches the caller.
template <class Body>
void forEachItem(int n, Body&& body) {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, n, 1),
        [&](const tbb::blocked_range<int>& range) {
            for (int i = range.begin(); i != range.end(); ++i) body(i);
        },
        tbb::simple_partitioner());
}

/// Runs body(i) for every i of `order`, in parallel, starting them in that order: each thread
/// takes the next item not yet started. With the costliest items first, the long ones do not
/// start last while the other threads have nothing left to do. An item's own parallel loops
/// are isolated: a thread waiting inside one for help does not start another item meanwhile
/// (which would hold up the long item it came from). An exception stops the items not yet
/// started and reaches the caller.
template <class Body>
void forEachLongestFirst(const std::vector<int>& order, Body&& body) {
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    tbb::task_group group;
    const int workers = std::max(1, tbb::this_task_arena::max_concurrency());
    for (int k = 0; k < workers; ++k)
        group.run([&] {
            while (!failed) {
                const size_t i = next++;
                if (i >= order.size()) break;
                try {
                    tbb::this_task_arena::isolate([&] { body(order[i]); });
                } catch (...) {
                    failed = true;
                    throw;
                }
            }
        });
    group.wait();
}

/// The polygons in decreasing order of a rough cost of their curves (then by index): the
/// polygons whose boxes meet the polygon's, and for a receiver those whose boxes meet the box
/// of the receiver and each light (the shaft culling's first query). Only the order of work
/// depends on it.
std::vector<int> workEstimates(const ExactScene& s) {
    const int n = int(s.polygons.size());
    std::vector<long> cost(n, 0);
    forEachItem(n, [&](int r) {
        const Polygon& p = s.polygons[r];
        long c = 1;
        s.tree.visit(p.box.padded(), [&](int) { ++c; });
        if (!p.light)
            for (int l : s.lights) {
                Box3 box = p.box;
                box.add(s.polygons[l].box);
                s.tree.visit(box.padded(), [&](int) { ++c; });
            }
        cost[r] = c;
    });
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cost[a] > cost[b]; });
    return order;
}

/// The polygons of a meshing in decreasing order of their vertex counts (then by index): the
/// order in which the steps after refinement start them (see forEachLongestFirst).
std::vector<int> largestFirst(const ExactMeshing& m) {
    const int n = int(m.meshes.size());
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return m.meshes[a]->cdt().number_of_vertices() > m.meshes[b]->cdt().number_of_vertices();
    });
    return order;
}

/// Progress of a stage whose items run in parallel: the callback (which may throw to stop the
/// run) is called under a lock, with the fraction of items finished.
class StageProgress {
public:
    StageProgress(const ProgressFn& fn, const char* stage, int items)
        : fn_(fn), stage_(stage), items_(std::max(items, 1)) {}
    /// One more item finished.
    void done() {
        if (!fn_) return;
        std::lock_guard<std::mutex> lock(mutex_);
        ++done_;
        fn_(stage_, double(done_) / items_);
    }
    /// Still working (inside a long item): reports the fraction so far.
    void tick() {
        if (!fn_) return;
        std::lock_guard<std::mutex> lock(mutex_);
        fn_(stage_, double(done_) / items_);
    }

private:
    const ProgressFn& fn_;
    const char* stage_;
    int items_;
    int done_ = 0;
    std::mutex mutex_;
};

struct Point3Less {
    bool operator()(const Point3& a, const Point3& b) const {
        return CGAL::compare_xyz(a, b) == CGAL::SMALLER;
    }
};

/// The vertices of a polygon's mesh that lie on its boundary or D0 curves, lifted to 3D, with a
/// box tree over them: a polygon that touches the floor only looks at the floor's vertices
/// inside its own box, not at every one of them (which made the exchange quadratic in the
/// number of objects standing on one receiver).
struct LiftedShared {
    std::vector<Point3> points;
    BoxTree tree;
};

/// The points `points` of polygon `polygon`'s chart lifted to 3D, with their box tree.
LiftedShared liftedPoints(const ExactScene& s, int polygon, const std::vector<Point2>& points) {
    LiftedShared out;
    const auto& proj = s.polygons[polygon].proj;
    std::vector<Box3> boxes;
    for (const Point2& p : points) {
        out.points.push_back(proj.lift(p));
        boxes.push_back(intervalBox(out.points.back()));
    }
    out.tree = BoxTree(std::move(boxes));
    return out;
}

/// The shared vertices of every polygon, lifted to 3D.
std::vector<LiftedShared> liftedSharedVertices(const ExactMeshing& m) {
    std::vector<LiftedShared> lifted(m.meshes.size());
    forEachLongestFirst(largestFirst(m), [&](int i) {
        std::vector<Point2> points;
        for (auto v : m.meshes[i]->sharedVertices()) points.push_back(v->point());
        lifted[i] = liftedPoints(m.scene, m.meshes[i]->polygon(), points);
    });
    return lifted;
}

/// The shared vertices of the polygons touching polygon b that lie in b's plane, in b's chart.
/// Only points inside b's box can lie on b's boundary or D0 curves; the others are left out
/// before any exact test, and the order of those kept is the same.
std::vector<Point2> incomingShared(const ExactMeshing& m, int b,
                                   const std::vector<LiftedShared>& lifted) {
    const Polygon& pb = m.scene.polygons[b];
    const Box3 box = pb.box.padded();
    std::vector<Point2> incoming;
    for (int a : m.scene.tree.query(box)) {
        if (a == b) continue;
        for (int k : lifted[a].tree.query(box)) {
            const Point3& p = lifted[a].points[k];
            if (pb.plane.has_on(p)) incoming.push_back(pb.proj.project(p));
        }
    }
    return incoming;
}

/// One exchange: every polygon receives the shared vertices of the polygons it touches that
/// lie on its own boundary or D0 segments; `lifted` holds the vertices offered (all shared
/// vertices, or those a previous round added). `inserted[b]` gets the points inserted into
/// polygon b. Returns how many were inserted. `report` gets the fraction of polygons done.
long exchangeOnce(ExactMeshing& m, const std::vector<LiftedShared>& lifted,
                  std::vector<std::vector<Point2>>& inserted,
                  const std::function<void(double)>& report) {
    std::atomic<long> count{0};
    const int n = int(m.meshes.size());
    inserted.assign(size_t(n), {});
    std::mutex mutex;
    int done = 0;
    // Each polygon only receives (into its own mesh) from the vertices lifted before.
    forEachLongestFirst(largestFirst(m), [&](int b) {
        const auto incoming = incomingShared(m, b, lifted);
        if (!incoming.empty()) count += m.meshes[b]->insertOnShared(incoming, &inserted[b]);
        if (report) {
            std::lock_guard<std::mutex> lock(mutex);
            report(double(++done) / n);
        }
    });
    return count;
}

/// Total vertex count; throws LimitError past `maxVertices`.
long totalVertices(const ExactMeshing& m, long maxVertices) {
    long vertices = 0;
    for (const auto& mesh : m.meshes) vertices += long(mesh->cdt().number_of_vertices());
    if (vertices > maxVertices)
        throw LimitError("more than " + std::to_string(maxVertices) +
                         " mesh vertices (--max-vertices); raise it, or raise --max-edge");
    return vertices;
}

/// Makes polygons that touch agree on their shared vertices (no T-junctions). Shared segments
/// were split at common points before refinement; what refinement added on one side is then
/// inserted into the other, without refining again: refining after the exchange lets both
/// sides split the same shared edge in their own way (cluster splits depend on each polygon's
/// chart), which leaves vertices a few ulps apart that refinement cannot resolve. The exchange
/// settles in one round since it adds no vertex of its own; a second round verifies it.
/// Returns the number of rounds, -1 if unsettled.
int exchangeSharedVertices(ExactMeshing& m, const MeshOptions& opt, const ProgressFn& progress) {
    // A vertex offered in one round is, after it, a vertex of every polygon whose shared
    // segments hold it, so a later round offers only the vertices the round before added.
    std::vector<LiftedShared> lifted = liftedSharedVertices(m);
    std::vector<std::vector<Point2>> inserted;
    for (int round = 1; round <= opt.maxSyncRounds; ++round) {
        auto report = [&](double f) {
            if (progress) progress("exchange", (round - 1 + f) / opt.maxSyncRounds);
        };
        if (exchangeOnce(m, lifted, inserted, report) == 0) return round;
        forEachLongestFirst(largestFirst(m), [&](int i) {
            lifted[size_t(i)] = liftedPoints(m.scene, m.meshes[i]->polygon(), inserted[size_t(i)]);
        });
    }
    return -1;
}

/// Exact points closer than double precision can resolve (two curves that meet the same edge a
/// few ulps apart, as decimal input rounded to binary makes common) would give degenerate
/// triangles once rounded. Positions are snapped to a grid of 2^-44 of the scene size and
/// vertices that land on one grid point are merged (an edge collapse: triangles that lose a corner
/// are dropped, and a merged vertex's nodes merge where each had a single node on a polygon;
/// a node left without triangles is dropped where its polygon has another node there).
/// A hash of double points consistent with == (0 and -0 hash alike), for the lookups by
/// rounding below: only found or not, so their order is that of the insertions.
struct Vec3dHash {
    size_t operator()(const Vec3d& p) const {
        size_t h = 0;
        for (double c : p) h = h * 0x9E3779B97F4A7C15ull + std::hash<double>()(c + 0.0);
        return h;
    }
};

void weldNearVertices(DiscontinuityMesh& m, double diagonal,
                      const std::function<void(double)>& report) {
    const double q = std::ldexp(1.0, int(std::ceil(std::log2(std::max(diagonal, 1e-300)))) - 44);
    std::unordered_map<Vec3d, int, Vec3dHash> ids;
    ids.reserve(m.vertices.size());
    std::vector<int> remap(m.vertices.size());
    std::vector<Vec3d> merged;
    for (size_t v = 0; v < m.vertices.size(); ++v) {
        if (report && (v & 4095) == 4095) report(0.5 * double(v) / double(m.vertices.size()));
        Vec3d key = m.vertices[v];
        for (double& c : key) c = std::round(c / q) * q + 0.0;  // + 0.0 turns -0 into 0
        auto [it, fresh] = ids.emplace(key, int(merged.size()));
        if (fresh) merged.push_back(m.vertices[v]);  // the first exact point's rounding
        remap[v] = it->second;
    }
    // Grid rounding misses close points that straddle a cell boundary: where a triangle comes
    // out inverted or flat in double, merge its two closest corners too (a few rounds).
    {
        std::vector<int> parent(merged.size());
        for (size_t i = 0; i < parent.size(); ++i) parent[i] = int(i);
        std::function<int(int)> find = [&](int x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        bool unioned = false;
        for (int round = 0; round < 8; ++round) {
            bool changed = false;
            if (report) report(0.5 + round / 16.0);
            for (const auto& t : m.triangles) {
                int v[3];
                for (int k = 0; k < 3; ++k) v[k] = find(remap[m.nodes[t.node[k]].vertex]);
                if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) continue;
                const Vec3d& a = merged[v[0]];
                const Vec3d& b = merged[v[1]];
                const Vec3d& c = merged[v[2]];
                const Vec3d u{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
                const Vec3d w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
                const Vec3d& n = m.polygons[t.polygon].normal;
                const double orient = n[0] * (u[1] * w[2] - u[2] * w[1]) +
                                      n[1] * (u[2] * w[0] - u[0] * w[2]) +
                                      n[2] * (u[0] * w[1] - u[1] * w[0]);
                if (orient > 0) continue;
                auto d2 = [&](int i, int j) {
                    double s = 0;
                    for (int k = 0; k < 3; ++k)
                        s += (merged[v[i]][k] - merged[v[j]][k]) *
                             (merged[v[i]][k] - merged[v[j]][k]);
                    return s;
                };
                int i = 0, j = 1;
                if (d2(1, 2) < d2(i, j)) i = 1, j = 2;
                if (d2(2, 0) < d2(i, j)) i = 2, j = 0;
                const int keep = std::min(v[i], v[j]), drop = std::max(v[i], v[j]);
                parent[drop] = keep;
                changed = unioned = true;
            }
            if (!changed) break;
        }
        if (unioned) {
            std::vector<int> compact(merged.size(), -1);
            std::vector<Vec3d> kept;
            for (size_t i = 0; i < merged.size(); ++i) {
                const int r = find(int(i));
                if (compact[r] < 0) {
                    compact[r] = int(kept.size());
                    kept.push_back(merged[r]);
                }
            }
            for (auto& r : remap) r = compact[find(r)];
            merged = std::move(kept);
        }
    }
    if (merged.size() == m.vertices.size()) {
        m.vertices = std::move(merged);
        return;
    }
    // (polygon, vertex) pairs as hash keys: these maps and sets are only looked up.
    auto key = [](int polygon, int vertex) {
        return (uint64_t(uint32_t(polygon)) << 32) | uint64_t(uint32_t(vertex));
    };
    // Nodes: (polygon, old vertex) with one node each merge into one node per new vertex.
    std::unordered_map<uint64_t, int> nodesPerOld;
    nodesPerOld.reserve(m.nodes.size());
    for (const auto& n : m.nodes) nodesPerOld[key(n.polygon, n.vertex)]++;
    std::unordered_map<uint64_t, int> mergedNode;
    mergedNode.reserve(m.nodes.size());
    std::vector<int> nodeRemap(m.nodes.size());
    std::vector<MeshNode> nodes;
    for (size_t i = 0; i < m.nodes.size(); ++i) {
        const MeshNode& n = m.nodes[i];
        const int nv = remap[n.vertex];
        if (nodesPerOld[key(n.polygon, n.vertex)] == 1) {
            auto [it, fresh] = mergedNode.emplace(key(n.polygon, nv), int(nodes.size()));
            if (fresh) nodes.push_back({nv, n.polygon});
            nodeRemap[i] = it->second;
        } else {
            nodeRemap[i] = int(nodes.size());
            nodes.push_back({nv, n.polygon});
        }
    }
    std::vector<MeshTriangle> tris;
    for (auto& poly : m.polygons) {
        const int first = int(tris.size());
        for (int t = poly.firstTriangle; t < poly.firstTriangle + poly.triangleCount; ++t) {
            MeshTriangle tri = m.triangles[t];
            for (int& c : tri.node) c = nodeRemap[c];
            const int a = nodes[tri.node[0]].vertex, b = nodes[tri.node[1]].vertex,
                      c = nodes[tri.node[2]].vertex;
            if (a == b || b == c || c == a) continue;
            tris.push_back(tri);
        }
        poly.firstTriangle = first;
        poly.triangleCount = int(tris.size()) - first;
    }
    for (auto& c : m.curves) {
        std::vector<int> vs;
        for (int v : c.vertices)
            if (vs.empty() || vs.back() != remap[v]) vs.push_back(remap[v]);
        c.vertices = std::move(vs);
    }
    // A node whose triangles all collapsed has no area to carry a value: drop it (keeping the
    // order of the others), unless a curve of its polygon passes through its vertex and the
    // polygon has no other node there, so that curves still find a node at each of their
    // vertices.
    std::unordered_set<uint64_t> onCurve;  // (polygon, vertex) of curve vertices
    for (const auto& c : m.curves)
        for (int v : c.vertices) onCurve.insert(key(c.receiver, v));
    std::vector<int> kept(nodes.size(), -1);
    std::unordered_set<uint64_t> covered;  // (polygon, vertex) of the nodes with triangles
    covered.reserve(nodes.size());
    for (const auto& t : tris)
        for (int c : t.node) {
            kept[c] = 0;
            covered.insert(key(nodes[c].polygon, nodes[c].vertex));
        }
    for (size_t i = 0; i < nodes.size(); ++i)
        if (kept[i] < 0 && onCurve.count(key(nodes[i].polygon, nodes[i].vertex)) &&
            covered.insert(key(nodes[i].polygon, nodes[i].vertex)).second)
            kept[i] = 0;
    std::vector<MeshNode> used;
    for (size_t i = 0; i < nodes.size(); ++i)
        if (kept[i] == 0) {
            kept[i] = int(used.size());
            used.push_back(nodes[i]);
        }
    for (auto& t : tris)
        for (int& c : t.node) c = kept[c];
    m.stats.hiddenTriangles = 0;
    for (const auto& t : tris) m.stats.hiddenTriangles += t.hidden;
    m.vertices = std::move(merged);
    m.nodes = std::move(used);
    m.triangles = std::move(tris);
}

/// Polygon p of the exact scene in doubles, without triangles.
MeshPolygon plainPolygon(const ExactScene& s, int p) {
    const Polygon& poly = s.polygons[p];
    MeshPolygon mp;
    mp.face = poly.face;
    mp.faces = poly.faces;
    mp.name = s.polygonName(p);
    mp.material = poly.material;
    mp.light = poly.light;
    mp.outline.reserve(poly.vertices.size());
    for (int v : poly.vertices) mp.outline.push_back(s.pointsD[v]);
    // The plane's normal is (a, b, c).
    const auto pl = toDouble(poly.plane);
    const double nx = pl[0], ny = pl[1], nz = pl[2];
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    mp.normal = {nx / len, ny / len, nz / len};
    const double nk = std::abs(mp.normal[poly.proj.dropAxis]);
    mp.area = std::abs(toDoubleStable(
                  CGAL::polygon_area_2(poly.outline.begin(), poly.outline.end(), K()))) /
              nk;
    return mp;
}

/// Shortest edge of a chart triangle, in scene units along the chart (double).
double shortestEdge(const Point2& a2, const Point2& b2, const Point2& c2) {
    const auto a = toDouble(a2), b = toDouble(b2), c = toDouble(c2);
    auto d2 = [](const std::array<double, 2>& p, const std::array<double, 2>& q) {
        return (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]);
    };
    return std::sqrt(std::min({d2(a, b), d2(b, c), d2(c, a)}));
}

double angleAt(const Point2& a2, const Point2& b2, const Point2& c2) {  // angle at a, degrees
    const auto a = toDouble(a2), b = toDouble(b2), c = toDouble(c2);
    const double ux = b[0] - a[0], uy = b[1] - a[1];
    const double vx = c[0] - a[0], vy = c[1] - a[1];
    return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy) * 180.0 / M_PI;
}

}  // namespace

namespace {

std::unique_ptr<ExactMeshing> meshExactHere(const Scene& scene, const MeshOptions& opt,
                                            Diagnostics& diag, const ProgressFn& progress) {
    auto m = std::make_unique<ExactMeshing>();
    MeshStats& st = m->stats;
    auto t0 = Clock::now();
    m->scene = buildExactScene(scene, diag, [&](double f) {
        if (progress) progress("exact scene", 0.5 * f);
    });
    const ExactScene& s = m->scene;
    st.polygons = int(s.polygons.size());
    st.lights = int(s.lights.size());
    st.receivers = st.polygons - st.lights;
    if (s.lights.empty())
        throw SceneError({scene.path, 0}, "no light: every emitting face was dropped");
    // A light that faces away from every receiver lights nothing: say so (not an error).
    for (size_t li = 0; li < s.lights.size(); ++li) {
        if (progress) progress("exact scene", 0.5 + 0.5 * double(li) / double(s.lights.size()));
        const int l = s.lights[li];
        const Polygon& lit = s.polygons[l];
        bool lights = false;
        for (size_t r = 0; r < s.polygons.size() && !lights; ++r) {
            const Polygon& rec = s.polygons[r];
            if (rec.light) continue;
            bool recInFront = false, lightInFront = false;
            for (int v : rec.vertices) recInFront |= side(lit, s.points[v]) > 0;
            for (int v : lit.vertices) lightInFront |= side(rec, s.points[v]) > 0;
            lights = recInFront && lightInFront;
        }
        if (!lights)
            diag.warn(scene.faces[lit.face].where,
                      "this light faces away from every receiver: it lights nothing");
    }
    st.secondsExactScene = secondsSince(t0);

    const int n = int(s.polygons.size());
    auto checkCurves = [&](long total) {
        if (total > opt.maxCurves)
            throw LimitError(
                "more than " + std::to_string(opt.maxCurves) +
                " discontinuity curves (--max-curves); raise it or simplify the scene");
    };
    RefineCriteria crit;
    crit.minAngleDegrees = opt.minAngleDegrees;
    crit.maxEdge = opt.maxEdge > 0 ? opt.maxEdge : opt.maxEdgeRelative * s.bounds.diagonal();
    crit.minFeature = std::max(opt.minFeatureRelative, 1e-6) * crit.maxEdge;
    if (opt.refine) m->minFeature = crit.minFeature;

    // Each polygon goes through contacts, events, clipping, triangulation and refinement in one
    // task, with no barrier between the steps: the few polygons that take most of the time (a
    // floor under everything) start first and the others fill the remaining threads meanwhile.
    // Each writes only its own slots, so the order of work changes nothing.
    t0 = Clock::now();
    EventOptions eventOptions;
    eventOptions.eeeTolerance = opt.eeeTolerance;
    eventOptions.cullShadowed = opt.clipHidden && opt.cullShadowed;
    const EventContext eventContext(s);
    const double contextSeconds = secondsSince(t0);
    struct PolygonWork {
        EventCounters counters;
        int curvesD0 = 0;
        double lengthRemoved = 0, lengthTotal = 0;
        long hiddenWhole = 0;
        /// Seconds of contacts, events, clipping, triangulation and refinement (the calling
        /// thread's wall time; clipping is helped by other threads when they are free).
        double seconds[5] = {0, 0, 0, 0, 0};
        bool stopped = false;
    };
    std::vector<PolygonWork> work(n);
    m->meshes.resize(n);
    {
        StageProgress contactsStage(progress, "contacts", n);
        StageProgress eventsStage(progress, "events", st.receivers);
        StageProgress triangulationStage(progress, "triangulation", n);
        StageProgress refinementStage(progress, "refinement", n);
        const std::function<void()> poll = [&] { eventsStage.tick(); };
        EventOptions taskOptions = eventOptions;
        taskOptions.poll = progress ? &poll : nullptr;
        RefineCriteria taskCrit = crit;
        if (progress) taskCrit.onSteps = [&](double) { refinementStage.tick(); };
        std::atomic<long> curvesSoFar{0};
        std::atomic<long> vertices{0};
        forEachLongestFirst(workEstimates(s), [&](int r) {
            PolygonWork& w = work[r];
            auto t = Clock::now();
            auto lap = [&](int step) {
                const auto now = Clock::now();
                w.seconds[step] += std::chrono::duration<double>(now - t).count();
                t = now;
            };
            const bool receiver = !s.polygons[r].light;
            std::vector<Curve> curves;
            std::vector<int> covered;
            if (opt.curves) {
                Contacts c = contactCurves(s, r);
                curves = std::move(c.curves);
                covered = std::move(c.coveredBy);
                w.curvesD0 = int(curves.size());
                checkCurves(curvesSoFar += long(curves.size()));
            }
            contactsStage.done();
            lap(0);
            if (opt.curves && receiver) {
                for (int l : s.lights) {
                    auto more = criticalCurves(eventContext, r, l, w.counters, taskOptions);
                    checkCurves(curvesSoFar += long(more.size()));
                    for (auto& c : more) curves.push_back(std::move(c));
                    eventsStage.tick();
                }
            }
            lap(1);
            if (opt.curves && receiver && opt.clipHidden) {
                // The pieces of each curve are inserted as soon as it and the curves before it
                // are clipped, while the clipping of later curves goes on.
                m->meshes[r] = std::make_unique<ReceiverMesh>(s, r, std::move(covered));
                ReceiverMesh& rm = *m->meshes[r];
                double insertSeconds = 0;
                const std::function<void(Curve &&)> insert = [&](Curve&& c) {
                    const auto a = Clock::now();
                    rm.addCurve(std::move(c));
                    insertSeconds += secondsSince(a);
                };
                clipHiddenCurves(eventContext, r, std::move(curves), w.lengthRemoved, w.lengthTotal,
                                 taskOptions.poll, &insert, &w.hiddenWhole);
                lap(2);
                w.seconds[2] -= insertSeconds;
                w.seconds[3] += insertSeconds;
                eventsStage.done();
                rm.finish();
            } else {
                if (receiver) eventsStage.done();
                m->meshes[r] =
                    std::make_unique<ReceiverMesh>(s, r, std::move(curves), std::move(covered));
            }
            triangulationStage.done();
            lap(3);
            if (opt.refine) {
                m->meshes[r]->presplitShared(0.5 * crit.maxEdge);
                w.stopped = !m->meshes[r]->refine(taskCrit);
                vertices += long(m->meshes[r]->cdt().number_of_vertices());
                if (vertices > opt.maxVertices)
                    throw LimitError(
                        "more than " + std::to_string(opt.maxVertices) +
                        " mesh vertices (--max-vertices); raise it, or raise --max-edge");
                refinementStage.done();
            }
            lap(4);
        });
    }
    // Counts and seconds summed in polygon order (the same totals for any thread count).
    EventCounters counters;
    double busy[5] = {0, 0, 0, 0, 0};
    busy[1] = contextSeconds;
    for (int r = 0; r < n; ++r) {
        const PolygonWork& w = work[r];
        counters.occluders += w.counters.occluders;
        counters.eeeConsidered += w.counters.eeeConsidered;
        counters.eeeKept += w.counters.eeeKept;
        counters.eeeOccluderConsidered += w.counters.eeeOccluderConsidered;
        counters.eeeOccluderKept += w.counters.eeeOccluderKept;
        st.curvesD0 += w.curvesD0;
        st.curveLengthRemoved += w.lengthRemoved;
        st.curvesHiddenWhole += w.hiddenWhole;
        st.curveLengthTotal += w.lengthTotal;
        for (int k = 0; k < 5; ++k) busy[k] += w.seconds[k];
        for (const auto& c : m->meshes[r]->curves()) {
            st.curveSegments += long(c.points.size()) - 1;
            if (s.polygons[r].light) continue;
            if (c.type == EdgeType::EV) ++st.curvesEV;
            if (c.type == EdgeType::EV && c.gen.lightVertex < 0 && c.gen.occluderVertex >= 0)
                ++st.curvesEVOccluder;
            if (isFacePlane(c)) ++st.curvesFacePlane;
            if (c.type == EdgeType::VE) ++st.curvesVE;
            if (c.type == EdgeType::EEE) ++st.curvesEEE;
            if (c.type == EdgeType::EEE && c.gen.occluderEdge3 >= 0) ++st.curvesEEEOccluder;
        }
        if (work[r].stopped)
            diag.warn({scene.path, 0}, "refinement of " + s.polygonName(r) +
                                           " stopped at its step budget (features below "
                                           "double precision); its mesh is valid but coarser");
    }
    st.occluderCandidates = int(counters.occluders);
    st.eeeConsidered = counters.eeeConsidered;
    st.eeeKept = counters.eeeKept;
    st.eeeOccluderConsidered = counters.eeeOccluderConsidered;
    st.eeeOccluderKept = counters.eeeOccluderKept;
    // The steps overlap: the wall time of all of them is split by their shares of the work.
    {
        const double wall = secondsSince(t0);
        const double total = busy[0] + busy[1] + busy[2] + busy[3] + busy[4];
        double* out[5] = {&st.secondsContacts, &st.secondsEvents, &st.secondsClipping,
                          &st.secondsTriangulation, &st.secondsRefinement};
        for (int k = 0; k < 5; ++k) *out[k] = total > 0 ? wall * busy[k] / total : 0;
        if (!(total > 0)) st.secondsContacts = wall;
    }

    t0 = Clock::now();
    st.syncRounds = exchangeSharedVertices(*m, opt, progress);
    if (st.syncRounds < 0)
        diag.warn({scene.path, 0}, "vertex exchange along shared edges did not settle in " +
                                       std::to_string(opt.maxSyncRounds) + " rounds");
    totalVertices(*m, opt.maxVertices);
    st.secondsExchange = secondsSince(t0);
    return m;
}

}  // namespace

std::unique_ptr<ExactMeshing> meshExact(const Scene& scene, const MeshOptions& opt,
                                        Diagnostics& diag, const ProgressFn& progress) {
    // Receivers are meshed in parallel, each into its own slot, so the mesh does not depend on
    // the number of threads.
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    std::unique_ptr<ExactMeshing> m;
    arena.execute([&] { m = meshExactHere(scene, opt, diag, progress); });
    m->threads = arena.max_concurrency();
    m->stats.threads = m->threads;
    return m;
}

namespace {

MeshInvariants checkInvariantsHere(const ExactMeshing& m, double minAngleDegrees,
                                   const ProgressFn& progress) {
    const double bound = std::min(minAngleDegrees, 20.7) - 1e-6;
    const int n = int(m.meshes.size());
    std::vector<MeshInvariants> parts(n);
    StageProgress stage(progress, "invariants", 2 * n);
    const std::vector<int> order = largestFirst(m);
    forEachLongestFirst(order, [&](int r) {
        MeshInvariants& inv = parts[r];
        stage.done();
        const ReceiverMesh& rm = *m.meshes[r];
        const CdtPlus& cdt = rm.cdt();
        for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
            if (!f->info().inReceiver) continue;
            const Point2 &a = f->vertex(0)->point(), &b = f->vertex(1)->point(),
                         &c = f->vertex(2)->point();
            if (orientation(a, b, c) != CGAL::LEFT_TURN) ++inv.degenerateTriangles;
            if (f->info().hidden) continue;
            ++inv.visibleTriangles;
            const double angle = std::min({angleAt(a, b, c), angleAt(b, c, a), angleAt(c, a, b)});
            inv.minAngleDegrees = std::min(inv.minAngleDegrees, angle);
            if (angle < bound) {
                ++inv.smallAngleTriangles;
                // Excused: a triangle below the refinement's size floor (its shortest edge is
                // too short to be split for its angle), or a corner at an input vertex (outline
                // vertex or curve end point or crossing) where the input itself forms a small
                // angle, as Ruppert/Shewchuk allow.
                bool excused = shortestEdge(a, b, c) <= m.minFeature * (1 + 1e-9);
                for (int k = 0; k < 3 && !excused; ++k) {
                    auto v = f->vertex(k);
                    if (rm.isReceived(v->point())) {  // forced by a touching polygon's mesh
                        excused = true;
                        break;
                    }
                    int constrainedIncident = 0;
                    double smallest = 180;
                    std::vector<Point2> nbrs;
                    auto ec = cdt.incident_edges(v), done = ec;
                    do {
                        if (cdt.is_infinite(*ec) || !cdt.is_constrained(*ec)) continue;
                        auto fh = ec->first;
                        int i = ec->second;
                        auto w = fh->vertex(CdtPlus::cw(i)) == v ? fh->vertex(CdtPlus::ccw(i))
                                                                 : fh->vertex(CdtPlus::cw(i));
                        nbrs.push_back(w->point());
                        ++constrainedIncident;
                    } while (++ec != done);
                    for (size_t i = 0; i < nbrs.size(); ++i)
                        for (size_t j = i + 1; j < nbrs.size(); ++j)
                            smallest = std::min(smallest, angleAt(v->point(), nbrs[i], nbrs[j]));
                    if (constrainedIncident >= 2 && smallest < 60.0) excused = true;
                }
                if (excused) ++inv.smallAngleExcused;
            }
        }
        // Cover: the triangles of a triangulation do not overlap, so those inside the receiver
        // cover exactly the polygon when the edges with such a triangle on one side only are
        // exactly the pieces of the outline constraint (a boundary of the same region; exact and
        // combinatorial, unlike a sum of exact areas whose denominators grow with the mesh).
        {
            using VPair = std::pair<const void*, const void*>;
            auto key = [](CdtPlus::Vertex_handle u, CdtPlus::Vertex_handle w) {
                const void *pu = &*u, *pw = &*w;
                return pu < pw ? VPair(pu, pw) : VPair(pw, pu);
            };
            std::vector<VPair> outline, boundary;
            CdtPlus::Vertex_handle prev;
            for (auto it = cdt.vertices_in_constraint_begin(rm.boundaryConstraint());
                 it != cdt.vertices_in_constraint_end(rm.boundaryConstraint()); ++it) {
                if (prev != CdtPlus::Vertex_handle() && prev != *it)
                    outline.push_back(key(prev, *it));
                prev = *it;
            }
            for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
                const auto f = e->first;
                const auto g = f->neighbor(e->second);
                const bool inF = f->info().inReceiver;
                const bool inG = !cdt.is_infinite(g) && g->info().inReceiver;
                if (inF != inG)
                    boundary.push_back(
                        key(f->vertex(CdtPlus::cw(e->second)), f->vertex(CdtPlus::ccw(e->second))));
            }
            std::sort(outline.begin(), outline.end());
            std::sort(boundary.begin(), boundary.end());
            if (outline != boundary) ++inv.areaMismatches;
        }
        // Curves: consecutive vertices along each constraint must be constrained mesh edges.
        auto checkConstraint = [&](CdtPlus::Constraint_id cid) {
            if (cid.vl_ptr() == nullptr) return;
            CdtPlus::Vertex_handle prev;
            for (auto it = cdt.vertices_in_constraint_begin(cid);
                 it != cdt.vertices_in_constraint_end(cid); ++it) {
                if (prev != CdtPlus::Vertex_handle() && prev != *it) {
                    CdtPlus::Face_handle fh;
                    int i;
                    if (!cdt.is_edge(prev, *it, fh, i) || !fh->is_constrained(i))
                        ++inv.curvesNotOnEdges;
                }
                prev = *it;
            }
        };
        checkConstraint(rm.boundaryConstraint());
        for (size_t k = 0; k < rm.curves().size(); ++k) checkConstraint(rm.curveConstraint(k));
        // T-junctions: a shared vertex of another polygon lying on a boundary or D0 segment of
        // this one must be a vertex here too (done below, once every polygon is lifted).
    });
    MeshInvariants inv;
    for (const MeshInvariants& p : parts) {
        inv.areaMismatches += p.areaMismatches;
        inv.curvesNotOnEdges += p.curvesNotOnEdges;
        inv.degenerateTriangles += p.degenerateTriangles;
        inv.smallAngleTriangles += p.smallAngleTriangles;
        inv.smallAngleExcused += p.smallAngleExcused;
        inv.visibleTriangles += p.visibleTriangles;
        inv.minAngleDegrees = std::min(inv.minAngleDegrees, p.minAngleDegrees);
    }
    const auto lifted = liftedSharedVertices(m);
    std::atomic<int> tJunctions{0};
    forEachLongestFirst(order, [&](int b) {
        tJunctions += int(m.meshes[b]->missingOnShared(incomingShared(m, b, lifted)).size());
        stage.done();
    });
    inv.tJunctions = tJunctions;
    return inv;
}

}  // namespace

MeshInvariants checkInvariants(const ExactMeshing& m, double minAngleDegrees,
                               const ProgressFn& progress) {
    tbb::task_arena arena(m.threads);
    MeshInvariants inv;
    arena.execute([&] { inv = checkInvariantsHere(m, minAngleDegrees, progress); });
    return inv;
}

namespace {

/// One receiver's vertices (lifted to 3D, and rounded), nodes, triangles and curves, with
/// local indices (see toPlainMesh).
void plainPart(const ExactMeshing& m, int r, std::vector<Point3>& points,
               std::vector<Vec3d>& rounded, std::vector<int>& nodeVertex,
               std::vector<MeshTriangle>& triangles, std::vector<MeshCurve>& curves) {
    const ExactScene& s = m.scene;
    const ReceiverMesh& rm = *m.meshes[r];
    const CdtPlus& cdt = rm.cdt();
    const Polygon& poly = s.polygons[r];
    std::unordered_map<const void*, int> local;
    std::vector<CdtPlus::Vertex_handle> vertices;
    vertices.reserve(cdt.number_of_vertices());
    const size_t first = points.size();
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
        local.emplace(&*v, int(first + vertices.size()));
        vertices.push_back(v);
    }
    // Lifted and rounded in parallel (the exact work of this step; a floor has many).
    points.resize(first + vertices.size());
    rounded.resize(first + vertices.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, vertices.size(), 256),
                      [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t i = range.begin(); i != range.end(); ++i) {
                              points[first + i] = poly.proj.lift(vertices[i]->point());
                              rounded[first + i] = toDouble(points[first + i]);
                          }
                      });
    auto lid = [&](CdtPlus::Vertex_handle v) { return local.at(&*v); };
    std::vector<CdtPlus::Face_handle> faces;
    std::unordered_map<const void*, int> faceIndex;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
        if (f->info().inReceiver) {
            faceIndex.emplace(&*f, int(faces.size()));
            faces.push_back(f);
        }
    // The type of each edge of the faces inside, looked up once.
    const auto constrained = rm.edgeTypes();
    auto typeHere = [&](CdtPlus::Face_handle f, int i) {
        if (!f->is_constrained(i)) return EdgeType::Refinement;
        auto it = constrained.find(
            ReceiverMesh::edgeKey(f->vertex(CdtPlus::cw(i)), f->vertex(CdtPlus::ccw(i))));
        return it != constrained.end() ? it->second : rm.edgeType(f, i);
    };
    std::vector<std::array<EdgeType, 3>> types(faces.size());
    for (size_t fi = 0; fi < faces.size(); ++fi)
        for (int k = 0; k < 3; ++k) types[fi][k] = typeHere(faces[fi], k);
    auto typeOf = [&](CdtPlus::Face_handle f, int i) {
        auto it = faceIndex.find(&*f);
        if (it != faceIndex.end()) return types[it->second][i];
        auto g = f->neighbor(i);
        auto jt = faceIndex.find(&*g);
        if (jt != faceIndex.end()) return types[jt->second][g->index(f)];
        return typeHere(f, i);
    };
    // Nodes: at each vertex, faces are joined across non-D0 edges, except at the end points
    // and crossings of D0 curves, where every corner is its own node (see README, "Output").
    std::vector<std::array<int, 3>> cornerNode(faces.size(), {-1, -1, -1});
    for (size_t fi = 0; fi < faces.size(); ++fi) {
        for (int k = 0; k < 3; ++k) {
            if (cornerNode[fi][k] >= 0) continue;
            auto v = faces[fi]->vertex(k);
            int d0Edges = 0;
            {
                auto ec = cdt.incident_edges(v), done = ec;
                do {
                    if (cdt.is_infinite(*ec)) continue;
                    if (typeOf(ec->first, ec->second) == EdgeType::D0) ++d0Edges;
                } while (++ec != done);
            }
            const bool singular = d0Edges > 0 && (d0Edges != 2 || rm.isD0Endpoint(v->point()));
            const int node = int(nodeVertex.size());
            nodeVertex.push_back(lid(v));
            cornerNode[fi][k] = node;
            if (singular) continue;
            // Flood over faces around v through edges that are not D0.
            std::vector<CdtPlus::Face_handle> stack{faces[fi]};
            while (!stack.empty()) {
                auto f = stack.back();
                stack.pop_back();
                const int i = f->index(v);
                const int fIndex = faceIndex.at(&*f);
                for (int e : {CdtPlus::cw(i), CdtPlus::ccw(i)}) {
                    if (types[fIndex][e] == EdgeType::D0) continue;
                    auto g = f->neighbor(e);
                    auto it = faceIndex.find(&*g);
                    if (it == faceIndex.end()) continue;
                    int& c = cornerNode[it->second][g->index(v)];
                    if (c >= 0) continue;
                    c = node;
                    stack.push_back(g);
                }
            }
        }
    }
    const bool flip = poly.proj.orientationSign() < 0;
    triangles.reserve(faces.size());
    for (size_t fi = 0; fi < faces.size(); ++fi) {
        MeshTriangle t;
        t.hidden = faces[fi]->info().hidden;
        const std::array<int, 3> order =
            flip ? std::array<int, 3>{0, 2, 1} : std::array<int, 3>{0, 1, 2};
        for (int c = 0; c < 3; ++c) {
            t.node[c] = cornerNode[fi][order[c]];
            // The edge from corner c to corner c+1 is opposite the third corner.
            t.edge[c] = types[fi][order[(c + 2) % 3]];
        }
        triangles.push_back(t);
    }
    // Curves as polylines of vertices.
    for (size_t k = 0; k < rm.curves().size(); ++k) {
        auto cid = rm.curveConstraint(k);
        if (cid.vl_ptr() == nullptr) continue;
        MeshCurve mc;
        mc.type = rm.curves()[k].type;
        mc.gen = rm.curves()[k].gen;
        for (auto it = cdt.vertices_in_constraint_begin(cid);
             it != cdt.vertices_in_constraint_end(cid); ++it)
            mc.vertices.push_back(lid(*it));
        curves.push_back(std::move(mc));
    }
}

}  // namespace

void releaseMeshing(std::unique_ptr<ExactMeshing>& m) {
    if (!m) return;
    // The meshes' exact numbers are freed in parallel, the largest first, then the scene's.
    tbb::task_arena arena(std::max(1, m->threads));
    arena.execute(
        [&] { forEachLongestFirst(largestFirst(*m), [&](int r) { m->meshes[r].reset(); }); });
    m.reset();
}

DiscontinuityMesh toPlainMesh(const ExactMeshing& m, const ProgressFn& progress) {
    DiscontinuityMesh out;
    const ExactScene& s = m.scene;
    out.materials = s.source->materials;
    out.stats = m.stats;
    auto t0 = Clock::now();
    // Each receiver's part of the plain mesh, in local indices, receivers in parallel: its
    // vertices lifted to 3D and rounded (most of the exact work of this step), its nodes, its
    // triangles and its curves. Then joined in receiver order.
    struct Part {
        std::vector<Point3> points;
        std::vector<Vec3d> rounded;
        std::vector<int> nodeVertex;          ///< local vertex of each local node
        std::vector<MeshTriangle> triangles;  ///< nodes local
        std::vector<MeshCurve> curves;        ///< vertices local
    };
    std::vector<Part> parts(m.meshes.size());
    {
        tbb::task_arena arena(std::max(1, m.threads));
        std::atomic<int> done{0};
        arena.execute([&] {
            forEachLongestFirst(largestFirst(m), [&](int r) {
                plainPart(m, r, parts[r].points, parts[r].rounded, parts[r].nodeVertex,
                          parts[r].triangles, parts[r].curves);
                const int d = ++done;
                if (progress && tbb::this_task_arena::current_thread_index() == 0)
                    progress("nodes", 0.8 * double(d) / double(m.meshes.size()));
            });
        });
    }
    // Equal exact points round alike, so vertices are told apart by their rounding first and
    // compared exactly only where two roundings coincide (on exact values already computed).
    // By rounding: the first vertex made with it, and per vertex the exact point and the next
    // vertex of the same rounding (-1: none).
    size_t pointCount = 0;
    for (const Part& part : parts) pointCount += part.points.size();
    std::unordered_map<Vec3d, int, Vec3dHash> firstOfRounding;
    firstOfRounding.reserve(pointCount);
    std::vector<const Point3*> pointOf;
    std::vector<int> nextOfRounding;
    pointOf.reserve(pointCount);
    nextOfRounding.reserve(pointCount);
    out.vertices.reserve(pointCount);
    auto vertexId = [&](const Point3& p, const Vec3d& d) {
        const int id = int(out.vertices.size());
        const auto [it, fresh] = firstOfRounding.emplace(d, id);
        if (!fresh) {
            int k = it->second;
            for (;; k = nextOfRounding[size_t(k)]) {
                if (*pointOf[size_t(k)] == p) return k;
                if (nextOfRounding[size_t(k)] < 0) break;
            }
            nextOfRounding[size_t(k)] = id;
        }
        pointOf.push_back(&p);
        nextOfRounding.push_back(-1);
        out.vertices.push_back(d);
        return id;
    };
    for (size_t r = 0; r < m.meshes.size(); ++r) {
        Part& part = parts[r];
        MeshPolygon mp = plainPolygon(s, int(r));
        mp.firstTriangle = int(out.triangles.size());
        std::vector<int> gid(part.points.size());
        for (size_t k = 0; k < part.points.size(); ++k)
            gid[k] = vertexId(part.points[k], part.rounded[k]);
        const int nodeBase = int(out.nodes.size());
        for (int v : part.nodeVertex) out.nodes.push_back({gid[v], int(r)});
        for (MeshTriangle& t : part.triangles) {
            for (int& n : t.node) n += nodeBase;
            t.polygon = int(r);
            out.triangles.push_back(t);
            if (t.hidden) ++out.stats.hiddenTriangles;
        }
        mp.triangleCount = int(out.triangles.size()) - mp.firstTriangle;
        for (MeshCurve& mc : part.curves) {
            mc.receiver = int(r);
            std::vector<int> vs;
            for (int v : mc.vertices)
                if (vs.empty() || vs.back() != gid[v]) vs.push_back(gid[v]);
            mc.vertices = std::move(vs);
            out.curves.push_back(std::move(mc));
        }
        out.polygons.push_back(std::move(mp));
    }
    weldNearVertices(out, s.bounds.diagonal(), [&](double f) {
        if (progress) progress("nodes", 0.8 + 0.2 * f);
    });
    // Each polygon's visible triangles first, then its hidden ones: the order of the OBJ export
    // (a group per part), so that a mesh read back from the files equals this one.
    for (const MeshPolygon& p : out.polygons)
        std::stable_partition(out.triangles.begin() + p.firstTriangle,
                              out.triangles.begin() + p.firstTriangle + p.triangleCount,
                              [](const MeshTriangle& t) { return !t.hidden; });
    out.stats.vertices = int(out.vertices.size());
    out.stats.nodes = int(out.nodes.size());
    out.stats.triangles = int(out.triangles.size());
    out.stats.secondsNodes = secondsSince(t0);
    return out;
}

}  // namespace exact

std::vector<MeshPolygon> scenePolygons(const Scene& scene, Diagnostics& diag) {
    const exact::ExactScene s = exact::buildExactScene(scene, diag);
    std::vector<MeshPolygon> out;
    for (size_t p = 0; p < s.polygons.size(); ++p) out.push_back(exact::plainPolygon(s, int(p)));
    return out;
}

DiscontinuityMesh meshScene(const Scene& scene, const MeshOptions& options, Diagnostics& diag,
                            MeshInvariants* invariants, const ProgressFn& progress) {
    auto m = exact::meshExact(scene, options, diag, progress);
    if (options.checkInvariants || invariants) {
        const auto t0 = std::chrono::steady_clock::now();
        MeshInvariants inv = exact::checkInvariants(*m, options.minAngleDegrees, progress);
        m->stats.tJunctions = inv.tJunctions;
        m->stats.secondsInvariants =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (invariants) *invariants = inv;
    }
    DiscontinuityMesh plain = exact::toPlainMesh(*m, progress);
    const auto t0 = std::chrono::steady_clock::now();
    if (options.freeExact) {
        exact::releaseMeshing(m);  // the exact numbers' DAGs: milliseconds to seconds
    } else {
        // Kept reachable (not a leak) until the process ends.
        static auto* kept = new std::vector<std::unique_ptr<exact::ExactMeshing>>;
        static std::mutex keptMutex;
        const std::lock_guard<std::mutex> lock(keptMutex);
        kept->push_back(std::move(m));
    }
    plain.stats.secondsRelease =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return plain;
}

struct RefinableMesh::Impl {
    std::unique_ptr<exact::ExactMeshing> m;
};

RefinableMesh::RefinableMesh(const Scene& scene, const MeshOptions& options, Diagnostics& diag,
                             const ProgressFn& progress)
    : impl_(std::make_unique<Impl>()) {
    impl_->m = exact::meshExact(scene, options, diag, progress);
}

RefinableMesh::~RefinableMesh() = default;

double RefinableMesh::release() {
    const auto t0 = std::chrono::steady_clock::now();
    exact::releaseMeshing(impl_->m);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

DiscontinuityMesh RefinableMesh::plain(const ProgressFn& progress) const {
    return exact::toPlainMesh(*impl_->m, progress);
}

MeshInvariants RefinableMesh::invariants(double minAngleDegrees, const ProgressFn& progress) const {
    return exact::checkInvariants(*impl_->m, minAngleDegrees, progress);
}

int RefinableMesh::insertPoints(const std::vector<std::pair<int, Vec3d>>& points,
                                bool splitShared) {
    exact::ExactMeshing& m = *impl_->m;
    std::vector<std::vector<exact::Point2>> perPolygon(m.meshes.size());
    for (const auto& [poly, p] : points) {
        if (poly < 0 || poly >= int(m.meshes.size())) continue;
        perPolygon[poly].push_back(
            m.scene.polygons[poly].proj.project(exact::Point3(p[0], p[1], p[2])));
    }
    int inserted = 0;
    // Midpoints of boundary edges and D0 curves, lifted: the polygons that share the segment
    // get the vertex too (as the vertex exchange would give it), so no T-junction appears.
    std::vector<exact::Point3> splits;
    for (size_t i = 0; i < perPolygon.size(); ++i) {
        if (perPolygon[i].empty()) continue;
        std::vector<exact::Point2> shared;
        inserted += m.meshes[i]->insertInterior(perPolygon[i], splitShared ? &shared : nullptr);
        for (const auto& q : shared) splits.push_back(m.scene.polygons[i].proj.lift(q));
    }
    std::vector<std::vector<exact::Point2>> incoming(m.meshes.size());
    for (const exact::Point3& p : splits) {
        const Box3 box = exact::intervalBox(p).padded();
        for (int b : m.scene.tree.query(box))
            if (m.scene.polygons[b].plane.has_on(p))
                incoming[b].push_back(m.scene.polygons[b].proj.project(p));
    }
    // insertOnShared keeps the points on the polygon's own shared segments that are not
    // vertices yet (the polygon that split the segment has it already).
    for (size_t b = 0; b < incoming.size(); ++b)
        if (!incoming[b].empty()) m.meshes[b]->insertOnShared(incoming[b]);
    return inserted;
}

}  // namespace dmesh
