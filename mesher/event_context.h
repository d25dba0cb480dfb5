// What the event computation needs to know about the scene that depends on no receiver:
// filtered predicates on the input coordinates and interval bounds of the polygons, built once
// per scene and shared by every (receiver, light) pair. Mesher-internal (exact types).
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Interval_nt.h>
#include <tbb/concurrent_unordered_map.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <vector>

#include "exact_scene.h"

namespace dmesh::exact {

/// Interval arithmetic without its own rounding-mode switch: callers hold a
/// CGAL::Protect_FPU_rounding<true> while they compute with it (as Epeck's filters do).
using Iv = CGAL::Interval_nt<false>;

/// Interval bounds of a point (each coordinate contains the exact one).
struct IvPoint {
    Iv x, y, z;
};

/// The interval approximation that Epeck keeps of an exact point (no exact evaluation).
IvPoint approxPoint(const Point3& p);

/// A polygon in forms that decide most tests without exact arithmetic.
struct PolygonFilter {
    std::array<int, 3> tri{};  ///< three non-collinear vertices spanning the plane
    /// The first vertex, the one farthest from it and the one farthest from their line
    /// (distances in long double from the input doubles): a well-conditioned basis for error
    /// bounds on values of the plane's function computed from vertices.
    std::array<int, 3> span{};
    int triSign = 1;      ///< side(q) = triSign * orientation(tri, q)
    Iv a, b, c, d;        ///< interval bounds of the exact plane's coefficients
    int dropAxis = 2;     ///< as the polygon's PlaneProjection
    bool convex = false;  ///< the chart outline turns left (or goes straight) everywhere
    std::vector<std::array<double, 2>> outline;  ///< the chart outline (input doubles, exact)
    double lo0 = 0, hi0 = 0, lo1 = 0, hi1 = 0;   ///< its box in the chart
};

/// Per-scene data of the event computation (see the file comment).
class EventContext {
public:
    /// Builds the filters of every polygon of `scene` (which must outlive the context).
    explicit EventContext(const ExactScene& scene);

    const ExactScene& scene;

    /// Exact side of input vertex `v` with respect to polygon `p`'s oriented plane (+1 front,
    /// 0 on, -1 behind), equal to side(polygon, points[v]) but from a filtered orientation
    /// predicate on the input doubles (exact: they are rationals) instead of Epeck's planes.
    int side(int p, int v) const {
        const PolygonFilter& f = filters_[p];
        return f.triSign *
               int(CGAL::orientation(pts_[f.tri[0]], pts_[f.tri[1]], pts_[f.tri[2]], pts_[v]));
    }
    /// Exact orientation of four input vertices (sign of det[b - a, c - a, d - a]).
    int orientation(int a, int b, int c, int d) const {
        return int(CGAL::orientation(pts_[a], pts_[b], pts_[c], pts_[d]));
    }
    const PolygonFilter& filter(int p) const { return filters_[p]; }

    /// Polygons of one class lie in one plane (either orientation), exactly; polygons of one
    /// plane nearly always share a class (grouped by a rounding of the plane first).
    int planeClass(int p) const { return planeClass_[size_t(p)]; }

    /// isSilhouette (critical_curves.h) seen from input vertices: false only when both faces
    /// of the edge keep one common strict side for all of `from`. Free and non-manifold edges
    /// are silhouettes; flat edges (Edge::flat) never are.
    template <class Ids>
    bool silhouette(const Edge& e, const Ids& from) const {
        if (e.flat) return false;  // between two pieces of one plane: no fold, even seen edge-on
        if (e.polygons.size() != 2) return true;
        int common = 0;
        for (int pid : e.polygons)
            for (int v : from) {
                const int sd = side(pid, v);
                if (sd == 0) return true;
                if (common == 0) common = sd;
                if (sd != common) return true;
            }
        return false;
    }
    bool silhouette(const Edge& e, std::initializer_list<int> from) const {
        return silhouette<std::initializer_list<int>>(e, from);
    }

    /// True when every vertex of polygon `poly` lies strictly on one side of the plane through
    /// input vertices a, b, c (then that plane does not meet the polygon). Exact.
    bool planeMisses(int a, int b, int c, const Polygon& poly) const {
        int first = 0;
        for (int v : poly.vertices) {
            const int o = orientation(a, b, c, v);
            if (o == 0 || (first != 0 && o != first)) return false;
            first = o;
        }
        return true;
    }
    /// True when every vertex of `poly` lies strictly on one side of polygon f's plane. Exact.
    bool planeMisses(int f, const Polygon& poly) const {
        int first = 0;
        for (int v : poly.vertices) {
            const int o = side(f, v);
            if (o == 0 || (first != 0 && o != first)) return false;
            first = o;
        }
        return true;
    }
    /// True when some vertex of polygon `poly` is strictly in front of polygon `of`.
    bool anyStrictlyInFront(const Polygon& poly, int of) const {
        for (int v : poly.vertices)
            if (side(of, v) > 0) return true;
        return false;
    }

    /// A triple of edges for an EEE event from one light: (light polygon, light edge or -1,
    /// three edge ids; for a light edge, the third is -1).
    using TripleKey = std::array<int, 5>;
    /// The receiver-independent answer `compute()` for `key`, computed once for all receivers
    /// (thread-safe; two threads may both compute it, which gives the same answer).
    template <class Compute>
    bool tripleMemo(const TripleKey& key, Compute&& compute) const {
        return memoized(tripleMemo_, key, compute);
    }

    /// True when one convex polygon blocks every segment from the light polygon `light` to the
    /// point or edge (input vertices b0, b1; b0 == b1 for a point): its plane strictly
    /// separates them, and the line of every segment from a light vertex to b0 or b1 passes
    /// inside each of its sides (orientations of input vertices). The hull of the light and
    /// the point or edge then crosses the polygon's plane inside it: every critical line from
    /// the light through that vertex or edge is blocked before it, for every receiver. Exact;
    /// memoized per (light, b0, b1) (thread-safe).
    bool shadowedFromLight(int light, int b0, int b1) const;

private:
    bool computeShadowed(int light, int b0, int b1) const;
    struct KeyHash {
        size_t operator()(const TripleKey& k) const {
            uint64_t h = 1469598103934665603ull;
            for (int v : k) h = (h ^ uint64_t(uint32_t(v))) * 1099511628211ull;
            return size_t(h ^ (h >> 29));
        }
    };
    /// Boolean answers that depend on no receiver, keyed by five ids.
    using Memo = tbb::concurrent_unordered_map<TripleKey, bool, KeyHash>;
    template <class Compute>
    static bool memoized(Memo& memo, const TripleKey& key, Compute&& compute) {
        const auto it = memo.find(key);
        if (it != memo.end()) return it->second;
        const bool value = compute();
        memo.emplace(key, value);
        return value;
    }
    mutable Memo tripleMemo_;
    mutable Memo shadowMemo_;  ///< shadowedFromLight: (light, b0, b1, 0, 0), b0 <= b1
    std::vector<CGAL::Epick::Point_3> pts_;
    std::vector<PolygonFilter> filters_;
    std::vector<int> planeClass_;
};

/// True when the open segment (a, b) passes through the interior of polygon `poly` of scene
/// `s`, exactly: from the orientations of (a, b) with the sides and fan diagonals of the
/// polygon, and by constructing the crossing point where one of them is zero.
bool crossesPolygon(const ExactScene& s, const Polygon& poly, const Point3& a, const Point3& b);

/// Answer of a filtered test: decided, or left to exact arithmetic.
enum class Decided { No, Yes, Unknown };

/// Whether the open segment (a, b) passes through the interior of polygon `f` (the test of
/// crossesPolygon), decided from interval bounds of a and b where they suffice. Conservative:
/// No and Yes are exact answers.
Decided crossesFiltered(const PolygonFilter& f, const IvPoint& a, const IvPoint& b);

/// Calls `poll` every `every` calls of tick(): a cheap hook for progress reports and the time
/// limit inside long loops.
class Poller {
public:
    Poller(const std::function<void()>* poll, int every = 256) : poll_(poll), every_(every) {}
    void tick() {
        if (poll_ && *poll_ && ++count_ % every_ == 0) (*poll_)();
    }

    const std::function<void()>* hook() const { return poll_; }

private:
    const std::function<void()>* poll_;
    int every_;
    long count_ = 0;
};

/// The loop `for k in [0, n): body(k, out, counters, poller)`, run in parallel chunks of `grain`
/// items when there are more than one chunk's worth: each chunk appends to curves and adds to
/// counters of its own, joined afterwards in the order of k (counters with +=), so the result
/// is that of the loop. `body` must write nothing else.
template <class Item, class Counters, class Body>
void forEachInOrder(size_t n, size_t grain, std::vector<Item>& out, Counters& counters,
                    Poller& poller, Body&& body) {
    if (n <= grain) {
        for (size_t k = 0; k < n; ++k) body(k, out, counters, poller);
        return;
    }
    const size_t chunks = (n + grain - 1) / grain;
    std::vector<std::vector<Item>> outs(chunks);
    std::vector<Counters> parts(chunks);
    tbb::enumerable_thread_specific<Poller> pollers([&] { return Poller(poller.hook()); });
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
        Poller& local = pollers.local();
        const size_t last = std::min(n, (c + 1) * grain);
        for (size_t k = c * grain; k < last; ++k) body(k, outs[c], parts[c], local);
    });
    for (size_t c = 0; c < chunks; ++c) {
        for (Item& item : outs[c]) out.push_back(std::move(item));
        counters += parts[c];
    }
}

}  // namespace dmesh::exact
