// Axis-aligned boxes and the project's one bounding-volume hierarchy over them (double
// precision, conservative): the mesher's exact scene, the occluders of the solver, the oracle.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace dmesh {

/// Axis-aligned box in double precision.
struct Box3 {
    std::array<double, 3> lo{1e300, 1e300, 1e300};
    std::array<double, 3> hi{-1e300, -1e300, -1e300};

    void add(const std::array<double, 3>& p) {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
        }
    }
    void add(const Box3& b) {
        add(b.lo);
        add(b.hi);
    }
    bool overlaps(const Box3& b) const {
        for (int k = 0; k < 3; ++k)
            if (hi[k] < b.lo[k] || b.hi[k] < lo[k]) return false;
        return true;
    }
    /// The box grown by a rounding margin (1e-12 of its coordinates): a conservative bound of
    /// the exact polygon it was computed from.
    Box3 padded() const {
        Box3 r = *this;
        for (int k = 0; k < 3; ++k) {
            const double m = 1e-12 * std::max(std::abs(lo[k]), std::abs(hi[k]));
            r.lo[k] -= m;
            r.hi[k] += m;
        }
        return r;
    }
    double diagonal() const {
        double s = 0;
        for (int k = 0; k < 3; ++k) s += (hi[k] - lo[k]) * (hi[k] - lo[k]);
        return std::sqrt(s);
    }
};

/// Median-split BVH over item boxes; queries return item ids in increasing order.
class BoxTree {
public:
    BoxTree() = default;
    explicit BoxTree(std::vector<Box3> boxes) : boxes_(std::move(boxes)) {
        std::vector<int> ids(boxes_.size());
        for (size_t i = 0; i < ids.size(); ++i) ids[i] = int(i);
        if (!ids.empty()) {
            nodes_.push_back({});
            buildInto(0, ids, 0, int(ids.size()));
        }
    }

    /// Ids of the items whose boxes overlap `q`, sorted ascending (deterministic).
    std::vector<int> query(const Box3& q) const {
        std::vector<int> out;
        if (nodes_.empty()) return out;
        std::vector<int> stack{0};
        while (!stack.empty()) {
            const Node& n = nodes_[stack.back()];
            stack.pop_back();
            if (!n.box.overlaps(q)) continue;
            if (n.count > 0) {
                for (int i = 0; i < n.count; ++i)
                    if (boxes_[items_[n.first + i]].overlaps(q)) out.push_back(items_[n.first + i]);
            } else {
                stack.push_back(n.first);
                stack.push_back(n.first + 1);
            }
        }
        std::sort(out.begin(), out.end());
        return out;
    }
    /// Calls fn(id) for every item whose box overlaps `q`, each once, in the tree's order (which
    /// depends only on the boxes, so it is the same on every run): no allocation, for hot loops.
    template <class Fn>
    void visit(const Box3& q, Fn&& fn) const {
        if (nodes_.empty()) return;
        int stack[128];  // depth of a median split: log2 of the item count
        int top = 0;
        stack[top++] = 0;
        while (top > 0) {
            const Node& n = nodes_[stack[--top]];
            if (!n.box.overlaps(q)) continue;
            if (n.count > 0) {
                for (int i = 0; i < n.count; ++i)
                    if (boxes_[items_[n.first + i]].overlaps(q)) fn(items_[n.first + i]);
            } else {
                stack[top++] = n.first;
                stack[top++] = n.first + 1;
            }
        }
    }
    const Box3& box(int i) const { return boxes_[i]; }
    size_t size() const { return boxes_.size(); }

    /// Calls fn(id) for the items whose boxes, grown by `pad`, meet the segment ab, until fn
    /// returns true (then returns true). Conservative for pad well above the double rounding of
    /// the slab test (1e-9 of the scene's size is plenty); the visiting order is unspecified.
    template <class Fn>
    bool anyOnSegment(const std::array<double, 3>& a, const std::array<double, 3>& b, double pad,
                      Fn&& fn) const {
        if (nodes_.empty()) return false;
        int stack[128];  // depth of a median split: log2 of the item count
        int top = 0;
        stack[top++] = 0;
        while (top > 0) {
            const Node& n = nodes_[stack[--top]];
            if (!segmentMeets(n.box, a, b, pad)) continue;
            if (n.count > 0) {
                for (int i = 0; i < n.count; ++i) {
                    const int id = items_[n.first + i];
                    if (segmentMeets(boxes_[id], a, b, pad) && fn(id)) return true;
                }
            } else {
                stack[top++] = n.first;
                stack[top++] = n.first + 1;
            }
        }
        return false;
    }

    /// Slab test of segment ab against `box` grown by `pad`.
    static bool segmentMeets(const Box3& box, const std::array<double, 3>& a,
                             const std::array<double, 3>& b, double pad) {
        double t0 = 0, t1 = 1;
        for (int k = 0; k < 3; ++k) {
            const double lo = box.lo[k] - pad, hi = box.hi[k] + pad, d = b[k] - a[k];
            if (d == 0) {
                if (a[k] < lo || a[k] > hi) return false;
                continue;
            }
            double u0 = (lo - a[k]) / d, u1 = (hi - a[k]) / d;
            if (u0 > u1) std::swap(u0, u1);
            t0 = std::max(t0, u0);
            t1 = std::min(t1, u1);
            if (t0 > t1) return false;
        }
        return true;
    }

private:
    struct Node {
        Box3 box;
        int first = 0;  // leaf: first item; inner: first child node
        int count = 0;  // leaf: item count; inner: 0
    };
    void buildInto(int slot, std::vector<int>& ids, int b, int e) {
        Box3 box;
        for (int i = b; i < e; ++i) box.add(boxes_[ids[i]]);
        nodes_[slot].box = box;
        if (e - b <= 4) {
            nodes_[slot].first = int(items_.size());
            nodes_[slot].count = e - b;
            for (int i = b; i < e; ++i) items_.push_back(ids[i]);
            return;
        }
        int axis = 0;
        for (int k = 1; k < 3; ++k)
            if (box.hi[k] - box.lo[k] > box.hi[axis] - box.lo[axis]) axis = k;
        int mid = (b + e) / 2;
        std::nth_element(ids.begin() + b, ids.begin() + mid, ids.begin() + e, [&](int x, int y) {
            double cx = boxes_[x].lo[axis] + boxes_[x].hi[axis];
            double cy = boxes_[y].lo[axis] + boxes_[y].hi[axis];
            return cx < cy || (cx == cy && x < y);
        });
        int left = int(nodes_.size());
        nodes_.push_back({});
        nodes_.push_back({});
        nodes_[slot].first = left;
        buildInto(left, ids, b, mid);
        buildInto(left + 1, ids, mid, e);
    }

    std::vector<Box3> boxes_;
    std::vector<Node> nodes_;
    std::vector<int> items_;
};

}  // namespace dmesh
