// Random scenes on a 1/8 grid: see random_scene.h.
#include "random_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <vector>

namespace dmesh::property {

namespace {

/// A grid point: coordinates in units of 1/8.
using G = std::array<int, 3>;

constexpr int kGrid = 8;    // grid steps per scene unit
constexpr int kLimit = 32;  // |coordinate| <= 4 scene units

G operator+(const G& a, const G& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
G operator-(const G& a, const G& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
G operator*(int k, const G& a) { return {k * a[0], k * a[1], k * a[2]}; }
long long dot(const G& a, const G& b) {
    return 1LL * a[0] * b[0] + 1LL * a[1] * b[1] + 1LL * a[2] * b[2];
}
std::array<long long, 3> cross(const G& a, const G& b) {
    return {1LL * a[1] * b[2] - 1LL * a[2] * b[1], 1LL * a[2] * b[0] - 1LL * a[0] * b[2],
            1LL * a[0] * b[1] - 1LL * a[1] * b[0]};
}
bool isZero(const std::array<long long, 3>& v) { return v[0] == 0 && v[1] == 0 && v[2] == 0; }
/// Cyclic permutation of the axes (a rotation, so orientation is kept).
G cycle(const G& a, int times) {
    G r = a;
    for (int t = 0; t < times; ++t) r = {r[2], r[0], r[1]};
    return r;
}

/// Random numbers from mt19937_64 alone: std's distributions differ between libraries.
class Rng {
public:
    explicit Rng(uint64_t seed) : engine_(seed) {}
    /// Uniform integer in [lo, hi] (modulo bias is irrelevant here).
    int range(int lo, int hi) { return lo + int(engine_() % uint64_t(hi - lo + 1)); }
    double unit() { return double(engine_() >> 11) * 0x1p-53; }
    bool chance(double p) { return unit() < p; }
    template <class T>
    const T& pick(const std::vector<T>& v) {
        return v[size_t(range(0, int(v.size()) - 1))];
    }

private:
    std::mt19937_64 engine_;
};

/// A box: corners o + i*a*du + j*b*dv + k*c*dw for i, j, k in {0, 1}; (du x dv) . dw > 0.
struct Box {
    G o{};
    std::array<G, 3> dir{};  // du, dv, dw
    std::array<int, 3> ext{};
    G corner(int i, int j, int k) const {
        return o + (i * ext[0]) * dir[0] + (j * ext[1]) * dir[1] + (k * ext[2]) * dir[2];
    }
};

/// Orientation of (a, b, c) in 2D: > 0 counter-clockwise.
long long orient2(const std::array<int, 2>& a, const std::array<int, 2>& b,
                  const std::array<int, 2>& c) {
    return 1LL * (b[0] - a[0]) * (c[1] - a[1]) - 1LL * (b[1] - a[1]) * (c[0] - a[0]);
}
bool onSegment(const std::array<int, 2>& a, const std::array<int, 2>& b,
               const std::array<int, 2>& p) {
    return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
           std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1]);
}
/// Closed segments ab and cd meet.
bool segmentsMeet(const std::array<int, 2>& a, const std::array<int, 2>& b,
                  const std::array<int, 2>& c, const std::array<int, 2>& d) {
    const long long d1 = orient2(c, d, a), d2 = orient2(c, d, b), d3 = orient2(a, b, c),
                    d4 = orient2(a, b, d);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
        return true;
    return (d1 == 0 && onSegment(c, d, a)) || (d2 == 0 && onSegment(c, d, b)) ||
           (d3 == 0 && onSegment(a, b, c)) || (d4 == 0 && onSegment(a, b, d));
}

/// The lexicographically smallest rotation of a cycle in either direction (as the loader keys
/// repeated faces).
std::vector<int> cycleKey(const std::vector<int>& cycle) {
    const size_t n = cycle.size();
    std::vector<int> best = cycle, candidate(n);
    for (int reversed = 0; reversed < 2; ++reversed)
        for (size_t start = 0; start < n; ++start) {
            for (size_t k = 0; k < n; ++k)
                candidate[k] = reversed ? cycle[(start + n - k) % n] : cycle[(start + k) % n];
            best = std::min(best, candidate);
        }
    return best;
}

class Builder {
public:
    Builder(uint64_t seed, const RandomSceneOptions& options) : rng_(seed), options_(options) {
        scene_.path = "random-seed-" + std::to_string(seed) + ".obj";
    }

    Scene build() {
        scene_.materials.push_back(Material{"default", {0.5, 0.5, 0.5}, {0, 0, 0}});
        receiverMaterials_.push_back(0);
        const int extra = rng_.range(1, 3);
        for (int m = 0; m < extra; ++m) {
            Material mat;
            mat.name = "diffuse" + std::to_string(m + 1);
            for (int c = 0; c < 3; ++c) mat.kd[c] = reflectance();
            receiverMaterials_.push_back(int(scene_.materials.size()));
            scene_.materials.push_back(mat);
        }
        const int lightCount = rng_.range(1, 2);
        for (int m = 0; m < lightCount; ++m) {
            Material mat;
            mat.name = "light" + std::to_string(m + 1);
            for (int c = 0; c < 3; ++c) {
                mat.kd[c] = reflectance();
                mat.ke[c] = rng_.chance(0.2) ? 0.25 * rng_.range(1, 2) : rng_.range(1, 16);
            }
            lightMaterials_.push_back(int(scene_.materials.size()));
            scene_.materials.push_back(mat);
        }

        floor();
        const int span = options_.maxObjects - options_.minObjects + 1;
        const int objects = options_.minObjects +
                            std::min(span - 1, int(std::floor(span * std::pow(rng_.unit(), 3.0))));
        for (int i = 0; i < objects; ++i) {
            const double kind = rng_.unit();
            if (kind < 0.5)
                box();
            else if (kind < 0.75)
                triangle();
            else
                quad();
        }
        for (int l = 0; l < lightCount; ++l) light(lightMaterials_[size_t(l)]);
        return std::move(scene_);
    }

private:
    /// A reflectance in [0, 0.9): k/64 for the k whose shortest decimal text the MTL reader
    /// (tinyobj's parser, not correctly rounded) reads back exactly, so that a written scene
    /// loads back bit for bit (the round-trip test checks it).
    double reflectance() {
        static const std::vector<int> exact{0,  2,  3,  4,  6,  8,  9,  11, 12, 13, 15, 16, 17,
                                            18, 22, 25, 26, 29, 30, 32, 34, 36, 38, 44, 50, 52};
        return rng_.pick(exact) / 64.0;
    }

    static bool inRange(const G& p) {
        return std::all_of(p.begin(), p.end(), [](int c) { return c >= -kLimit && c <= kLimit; });
    }
    static G clampToRange(G p) {
        for (int& c : p) c = std::clamp(c, -kLimit, kLimit);
        return p;
    }

    int vertex(const G& p) {
        auto [it, isNew] = weld_.try_emplace(p, int(scene_.positions.size()));
        if (isNew) {
            scene_.positions.push_back({double(p[0]) / kGrid + 0.0, double(p[1]) / kGrid + 0.0,
                                        double(p[2]) / kGrid + 0.0});
            grid_.push_back(p);
        }
        return it->second;
    }

    /// Adds a face as the loader would keep it: consecutive repeats removed, faces with fewer
    /// than 3 distinct vertices and repeated vertex cycles dropped.
    void face(const std::vector<G>& pts, int material, const std::string& object,
              const std::string& group) {
        std::vector<int> vs;
        for (const G& p : pts) {
            int v = vertex(p);
            if (vs.empty() || vs.back() != v) vs.push_back(v);
        }
        while (vs.size() > 1 && vs.back() == vs.front()) vs.pop_back();
        if (std::set<int>(vs.begin(), vs.end()).size() < 3) return;
        if (!faceKeys_.insert(cycleKey(vs)).second) return;
        Face f;
        f.vertices = std::move(vs);
        f.material = material;
        f.object = object;
        f.group = group;
        f.where = {scene_.path, 0};
        scene_.faces.push_back(std::move(f));
    }

    int receiverMaterial() { return rng_.pick(receiverMaterials_); }
    std::string nextObject(const char* kind) { return kind + std::to_string(++objects_); }

    /// An axis-aligned rectangle [lo1, hi1] x [lo2, hi2] in the plane axis = coord, counter-
    /// clockwise seen from +axis (positive) or -axis. In-plane axes follow cyclically.
    static std::vector<G> rectangle(int axis, int coord, int lo1, int hi1, int lo2, int hi2,
                                    bool positive) {
        auto at = [&](int s, int t) {
            G p{};
            p[size_t(axis)] = coord;
            p[size_t((axis + 1) % 3)] = s;
            p[size_t((axis + 2) % 3)] = t;
            return p;
        };
        std::vector<G> r{at(lo1, lo2), at(hi1, lo2), at(hi1, hi2), at(lo1, hi2)};
        if (!positive) std::reverse(r.begin(), r.end());
        return r;
    }

    void floor() {
        const int x0 = -rng_.range(8, kLimit), x1 = rng_.range(8, kLimit);
        const int z0 = -rng_.range(8, kLimit), z1 = rng_.range(8, kLimit);
        // y is axis 1; its in-plane axes are z (s) then x (t).
        face(rectangle(1, 0, z0, z1, x0, x1, true), receiverMaterial(), "floor", "floor");
    }

    Box randomFrame() {
        Box b;
        b.dir = {G{1, 0, 0}, G{0, 1, 0}, G{0, 0, 1}};
        if (rng_.chance(0.4)) {
            // Rotated about y so that the corners stay on the grid: tan = q / p.
            static const std::vector<std::array<int, 2>> turns{
                {0, 1}, {1, 1}, {1, -1}, {2, 1}, {1, 2}, {-1, 2}, {2, -1}, {4, 3}, {3, 4}};
            const auto t = rng_.pick(turns);
            b.dir = {G{t[0], 0, t[1]}, G{0, 1, 0}, G{-t[1], 0, t[0]}};
            if (rng_.chance(0.25)) {  // tilted: rotated about x or z instead
                const int times = rng_.range(1, 2);
                for (G& d : b.dir) d = cycle(d, times);
            }
        }
        return b;
    }

    /// Extent along a direction: 1/8 to ~2 units along it, sometimes 0 (a flat box).
    int randomExtent(const G& dir) {
        if (rng_.chance(0.03)) return 0;
        const double len = std::sqrt(double(dot(dir, dir)));
        const int most = std::max(1, int(16 / len));
        return rng_.range(1, most);
    }

    /// Offset of a new box (extent e) along one axis of an existing box (extent be): aligned at
    /// the start or end, touching only along an edge, or overlapping.
    int sideOffset(int e, int be) {
        const double r = rng_.unit();
        if (r < 0.3) return 0;
        if (r < 0.45) return be - e;
        if (r < 0.55) return rng_.chance(0.5) ? be : -e;
        return rng_.range(-e, be);
    }

    void box() {
        for (int attempt = 0; attempt < 10; ++attempt) {
            Box b;
            if (!boxes_.empty() && rng_.chance(0.55)) {
                // Relative to an existing box, in its frame: contact face to face, stacked,
                // along an edge or a vertex, or penetrating it.
                const Box& other = rng_.pick(boxes_);
                b.dir = other.dir;
                for (int a = 0; a < 3; ++a) b.ext[size_t(a)] = randomExtent(b.dir[size_t(a)]);
                const int contact = rng_.range(0, 2);
                std::array<int, 3> t{};
                for (int a = 0; a < 3; ++a) {
                    const int e = b.ext[size_t(a)], be = other.ext[size_t(a)];
                    if (a != contact) {
                        t[size_t(a)] = sideOffset(e, be);
                    } else if (rng_.chance(0.2)) {  // penetrating
                        t[size_t(a)] = rng_.range(-e, be);
                    } else {
                        t[size_t(a)] = rng_.chance(0.5) ? be : -e;
                    }
                }
                b.o = other.o;
                for (int a = 0; a < 3; ++a) b.o = b.o + t[size_t(a)] * b.dir[size_t(a)];
            } else {
                b = randomFrame();
                for (int a = 0; a < 3; ++a) b.ext[size_t(a)] = randomExtent(b.dir[size_t(a)]);
                const double r = rng_.unit();
                const int y = r < 0.5 ? 0 : r < 0.65 ? -rng_.range(1, 8) : rng_.range(1, 16);
                b.o = {rng_.range(-24, 24), y, rng_.range(-24, 24)};
            }
            bool ok = true;
            for (int i = 0; i < 8 && ok; ++i) ok = inRange(b.corner(i & 1, (i >> 1) & 1, i >> 2));
            if (!ok) continue;
            emitBox(b, receiverMaterial(), nextObject("box"));
            boxes_.push_back(b);
            return;
        }
    }

    void emitBox(const Box& b, int material, const std::string& name) {
        // Corners (i, j, k) along (du, dv, dw); counter-clockwise seen from outside.
        static const int quads[6][4][3] = {
            {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}},  // -v
            {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},  // +v
            {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}},  // -w
            {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},  // +w
            {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}},  // -u
            {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}},  // +u
        };
        static const char* sides[6] = {"bottom", "top", "back", "front", "left", "right"};
        for (int q = 0; q < 6; ++q) {
            std::vector<G> pts;
            for (const auto& c : quads[q]) pts.push_back(b.corner(c[0], c[1], c[2]));
            face(pts, material, name, name + "_" + sides[q]);
        }
    }

    /// A point: an existing vertex, or near one, or anywhere.
    G randomPoint(double existing) {
        if (!grid_.empty() && rng_.chance(existing)) return rng_.pick(grid_);
        G base =
            grid_.empty() || rng_.chance(0.3)
                ? G{rng_.range(-kLimit, kLimit), rng_.range(-4, 24), rng_.range(-kLimit, kLimit)}
                : rng_.pick(grid_);
        return clampToRange(base +
                            G{rng_.range(-16, 16), rng_.range(-16, 16), rng_.range(-16, 16)});
    }

    void triangle() {
        const std::string name = nextObject("tri");
        const double r = rng_.unit();
        std::vector<G> pts;
        if (r < 0.06) {  // collinear, 3 distinct points: zero area, dropped by the mesher
            const G a = randomPoint(0.3);
            const G d{rng_.range(-3, 3), rng_.range(-3, 3), rng_.range(-3, 3)};
            pts = {a, clampToRange(a + d), clampToRange(a + 2 * d)};
        } else if (r < 0.25) {  // in the floor's plane or a box face's plane
            const int axis = 1;
            const int coord =
                boxes_.empty() || rng_.chance(0.5) ? 0 : rng_.pick(boxes_).corner(1, 1, 1)[1];
            for (int k = 0; k < 3; ++k) {
                G p = randomPoint(0.0);
                p[axis] = coord;
                pts.push_back(p);
            }
        } else {
            for (int k = 0; k < 3; ++k) pts.push_back(randomPoint(0.35));
        }
        face(pts, receiverMaterial(), name, name);
    }

    /// A simple planar quad in 2D (s, t) coordinates, or none (empty) after a few tries.
    std::vector<std::array<int, 2>> planarQuad() {
        for (int attempt = 0; attempt < 20; ++attempt) {
            std::vector<std::array<int, 2>> q;
            const double r = rng_.unit();
            if (r < 0.4) {  // rectangle
                const int s = rng_.range(1, 6), t = rng_.range(1, 6);
                q = {{0, 0}, {s, 0}, {s, t}, {0, t}};
            } else if (r < 0.6) {  // dart (concave) or a quad with a vertex on an edge
                const int s = rng_.range(2, 6), t = rng_.range(2, 6);
                q = {{0, 0}, {s, 0}, {rng_.range(0, s), rng_.range(0, t / 2)}, {0, t}};
            } else {
                for (int k = 0; k < 4; ++k) q.push_back({rng_.range(0, 6), rng_.range(0, 6)});
            }
            long long area2 = 0;
            for (int k = 0; k < 4; ++k) {
                const auto &a = q[size_t(k)], &b = q[size_t((k + 1) % 4)];
                area2 += 1LL * a[0] * b[1] - 1LL * b[0] * a[1];
            }
            if (area2 == 0) continue;
            if (segmentsMeet(q[0], q[1], q[2], q[3]) || segmentsMeet(q[1], q[2], q[3], q[0]))
                continue;
            std::set<std::array<int, 2>> distinct(q.begin(), q.end());
            if (distinct.size() < 4) continue;
            if (rng_.chance(0.5)) std::reverse(q.begin(), q.end());
            return q;
        }
        return {};
    }

    void quad() {
        const std::string name = nextObject("quad");
        const double r = rng_.unit();
        std::vector<G> pts;
        if (r < 0.45) {  // axis-aligned rectangle: on the floor, on a box face, a wall crossing
            const int axis = rng_.chance(0.4) ? 1 : rng_.chance(0.5) ? 0 : 2;
            int coord = rng_.range(-24, 24);
            if (axis == 1 && rng_.chance(0.4)) coord = 0;
            if (!boxes_.empty() && rng_.chance(0.3))
                coord = rng_.pick(boxes_).corner(rng_.range(0, 1), rng_.range(0, 1),
                                                 rng_.range(0, 1))[size_t(axis)];
            int lo1 = rng_.range(-24, 20), lo2 = rng_.range(-24, 20);
            int hi1 = lo1 + rng_.range(1, 16), hi2 = lo2 + rng_.range(1, 16);
            if (axis != 1 && rng_.chance(0.5)) {  // a wall whose y range crosses the floor
                int& ylo =
                    axis == 0 ? lo1 : lo2;  // y is axis (axis + 1) % 3 for x, (axis + 2) % 3 for z
                int& yhi = axis == 0 ? hi1 : hi2;
                ylo = -rng_.range(0, 8);
                yhi = rng_.range(1, 24);
            }
            pts = rectangle(axis, coord, lo1, std::min(hi1, kLimit), lo2, std::min(hi2, kLimit),
                            rng_.chance(0.5));
        } else if (r < 0.82) {  // planar quad in a general plane o + s e1 + t e2
            const auto q = planarQuad();
            if (q.empty()) return;
            for (int attempt = 0; attempt < 10 && pts.empty(); ++attempt) {
                const G o = randomPoint(0.3);
                const G e1{rng_.range(-3, 3), rng_.range(-3, 3), rng_.range(-3, 3)};
                const G e2{rng_.range(-3, 3), rng_.range(-3, 3), rng_.range(-3, 3)};
                if (isZero(cross(e1, e2))) continue;
                for (const auto& st : q) pts.push_back(o + st[0] * e1 + st[1] * e2);
                if (!std::all_of(pts.begin(), pts.end(), inRange)) pts.clear();
            }
        } else if (r < 0.95) {  // not planar: the mesher splits it into triangles
            for (int attempt = 0; attempt < 10 && pts.empty(); ++attempt) {
                const G a = randomPoint(0.3);
                for (int k = 0; k < 3; ++k)
                    pts.push_back(clampToRange(
                        a + G{rng_.range(-8, 8), rng_.range(-8, 8), rng_.range(-8, 8)}));
                pts.insert(pts.begin(), a);
                const auto n = cross(pts[1] - pts[0], pts[2] - pts[0]);
                const G d = pts[3] - pts[0];
                if (n[0] * d[0] + n[1] * d[1] + n[2] * d[2] == 0 || isZero(n)) pts.clear();
            }
        } else {  // 4 distinct collinear points: zero area
            const G a = randomPoint(0.3);
            G d{rng_.range(-2, 2), rng_.range(-2, 2), rng_.range(-2, 2)};
            if (d == G{0, 0, 0}) d = {1, 0, 0};
            pts = {a, a + d, a + 3 * d, a + 2 * d};
            if (!std::all_of(pts.begin(), pts.end(), inRange)) return;
        }
        if (!pts.empty()) face(pts, receiverMaterial(), name, name);
    }

    void light(int material) {
        const std::string name = nextObject("light");
        const double r = rng_.unit();
        std::vector<G> pts;
        if (r < 0.03) {  // zero area: the scene may be left without a usable light
            const G a{rng_.range(-8, 8), rng_.range(16, 24), rng_.range(-8, 8)};
            pts = {a, a + G{1, 0, 0}, a + G{2, 0, 0}};
        } else if (r < 0.4) {  // set into a ceiling quad (coplanar, both facing down)
            if (ceilingY_ < 0) {
                ceilingY_ = rng_.range(16, kLimit);
                const int a = rng_.range(8, kLimit), b = rng_.range(8, kLimit);
                face(rectangle(1, ceilingY_, -a, a, -b, b, false), receiverMaterial(), "ceiling",
                     "ceiling");
            }
            const int lo1 = rng_.range(-12, 8), lo2 = rng_.range(-12, 8);
            pts = rectangle(1, ceilingY_, lo1, lo1 + rng_.range(1, 12), lo2,
                            lo2 + rng_.range(1, 12), false);
        } else if (r < 0.6 && !boxes_.empty()) {  // on a box face, facing out of it
            const Box& b = rng_.pick(boxes_);
            const int side = rng_.range(0, 5), axis = side / 2;
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            // The light covers [s0, s1] x [t0, t1] of the face (in units of the box's extents).
            auto span = [&](int e, int& lo, int& hi) {
                lo = rng_.range(-1, std::max(0, e - 1));
                hi = rng_.range(lo + 1, e + 1);
            };
            int s0, s1, t0, t1;
            span(b.ext[size_t(a1)], s0, s1);
            span(b.ext[size_t(a2)], t0, t1);
            const int off = (side % 2) * b.ext[size_t(axis)];
            auto at = [&](int s, int t) {
                return b.o + off * b.dir[size_t(axis)] + s * b.dir[size_t(a1)] +
                       t * b.dir[size_t(a2)];
            };
            pts = {at(s0, t0), at(s1, t0), at(s1, t1), at(s0, t1)};
            // (d_a1 x d_a2) is along +d_axis for the cyclic order of a right-handed frame.
            if (side % 2 == 0) std::reverse(pts.begin(), pts.end());
            if (!std::all_of(pts.begin(), pts.end(), inRange)) pts.clear();
        } else if (r < 0.75) {  // on a wall, facing sideways
            const int axis = rng_.chance(0.5) ? 0 : 2;
            const int coord = rng_.range(-kLimit, kLimit);
            const int lo = rng_.range(-12, 8), ylo = rng_.range(0, 16);
            const int yhi = ylo + rng_.range(1, 8), hi = lo + rng_.range(1, 8);
            pts = axis == 0 ? rectangle(0, coord, ylo, yhi, lo, hi, coord < 0)
                            : rectangle(2, coord, lo, hi, ylo, yhi, coord < 0);
        } else if (r < 0.85) {  // a triangle facing down
            const int y = rng_.range(8, kLimit);
            const G a{rng_.range(-12, 12), y, rng_.range(-12, 12)};
            const G b = a + G{rng_.range(1, 8), 0, 0}, c = a + G{0, 0, rng_.range(1, 8)};
            pts = {a, b, c};  // (b - a) x (c - a) = -y
        }
        if (pts.empty()) {  // a free rectangle facing down
            const int y = rng_.range(8, kLimit);
            const int lo1 = rng_.range(-12, 8), lo2 = rng_.range(-12, 8);
            pts =
                rectangle(1, y, lo1, lo1 + rng_.range(1, 12), lo2, lo2 + rng_.range(1, 12), false);
        }
        face(pts, material, name, name);
    }

    Rng rng_;
    RandomSceneOptions options_;
    Scene scene_;
    std::map<G, int> weld_;
    std::vector<G> grid_;
    std::set<std::vector<int>> faceKeys_;
    std::vector<Box> boxes_;
    std::vector<int> receiverMaterials_, lightMaterials_;
    int ceilingY_ = -1;
    int objects_ = 0;
};

std::string number(double x) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", x);
    return buffer;
}

}  // namespace

Scene randomScene(uint64_t seed, const RandomSceneOptions& options) {
    return Builder(seed, options).build();
}

void writeSceneObj(const Scene& scene, const std::string& objPath, const std::string& comment) {
    namespace fs = std::filesystem;
    const fs::path obj(objPath);
    fs::path mtl = obj;
    mtl.replace_extension(".mtl");

    std::ostringstream m;
    m << "# materials of " << obj.filename().string() << "\n";
    for (const Material& mat : scene.materials) {
        m << "newmtl " << mat.name << "\n";
        m << "Kd " << number(mat.kd[0]) << " " << number(mat.kd[1]) << " " << number(mat.kd[2])
          << "\n";
        if (mat.emits())
            m << "Ke " << number(mat.ke[0]) << " " << number(mat.ke[1]) << " " << number(mat.ke[2])
              << "\n";
    }

    std::ostringstream o;
    if (!comment.empty()) {
        std::istringstream lines(comment);
        for (std::string line; std::getline(lines, line);) o << "# " << line << "\n";
    }
    o << "# y is up; faces are counter-clockwise seen from their front.\n";
    o << "mtllib " << mtl.filename().string() << "\n";
    for (const Vec3d& p : scene.positions)
        o << "v " << number(p[0]) << " " << number(p[1]) << " " << number(p[2]) << "\n";
    std::string object = "\x01", group = "\x01";
    int material = -1;
    for (const Face& f : scene.faces) {
        if (f.object != object) {
            o << "o " << f.object << "\n";
            object = f.object;
            group.clear();  // `o` ends the group in the loader
        }
        if (f.group != group) {
            o << "g " << f.group << "\n";
            group = f.group;
        }
        if (f.material != material) {
            o << "usemtl " << scene.materials[size_t(f.material)].name << "\n";
            material = f.material;
        }
        o << "f";
        for (int v : f.vertices) o << " " << v + 1;
        o << "\n";
    }

    for (const auto& [path, text] : {std::pair{mtl, m.str()}, std::pair{obj, o.str()}}) {
        std::ofstream out(path, std::ios::binary);
        out << text;
        out.close();
        if (!out) throw OutputError(path.string() + ": cannot write");
    }
}

bool hasUsableLight(const Scene& scene) {
    for (const Face& f : scene.faces) {
        if (!scene.materials[size_t(f.material)].emits()) continue;
        double n[3] = {0, 0, 0};
        const size_t k = f.vertices.size();
        for (size_t i = 0; i < k; ++i) {
            const Vec3d& p = scene.positions[size_t(f.vertices[i])];
            const Vec3d& q = scene.positions[size_t(f.vertices[(i + 1) % k])];
            n[0] += (p[1] - q[1]) * (p[2] + q[2]);
            n[1] += (p[2] - q[2]) * (p[0] + q[0]);
            n[2] += (p[0] - q[0]) * (p[1] + q[1]);
        }
        if (n[0] != 0 || n[1] != 0 || n[2] != 0) return true;
    }
    return false;
}

std::string sceneDifference(const Scene& a, const Scene& b) {
    if (a.positions != b.positions)
        return "positions differ (" + std::to_string(a.positions.size()) + " against " +
               std::to_string(b.positions.size()) + ")";
    if (a.faces.size() != b.faces.size())
        return "face counts differ (" + std::to_string(a.faces.size()) + " against " +
               std::to_string(b.faces.size()) + ")";
    for (size_t f = 0; f < a.faces.size(); ++f) {
        const Face &fa = a.faces[f], &fb = b.faces[f];
        const Material &ma = a.materials[size_t(fa.material)],
                       &mb = b.materials[size_t(fb.material)];
        if (fa.vertices != fb.vertices) return "face " + std::to_string(f) + ": vertices differ";
        if (ma.kd != mb.kd || ma.ke != mb.ke)
            return "face " + std::to_string(f) + ": materials differ";
        if (fa.object != fb.object || fa.group != fb.group)
            return "face " + std::to_string(f) + ": names differ";
    }
    return "";
}

}  // namespace dmesh::property
