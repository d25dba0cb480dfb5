#include "check/structure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/geometry.h"

// How the structure is found. Every occluder piece between the point x and the light's plane is
// clipped (in 3D, so that nothing is projected from near infinity) to the pyramid from x over a
// frame around the light, projected centrally onto the light's plane, and every edge of the
// projection keeps the label of the generator it came from. The boundary of the visible part
// V = (light ∩ front of x) \ ∪ projections lies on those labelled segments, the light's edges
// and the horizon line, so its corners are among the pairwise intersections of the segments.
// At each such candidate point the segments through it are sorted by angle into rays, and V is
// tested at one point inside each angular gap: a ray with V on one side only is a boundary edge,
// and the candidate is a corner unless its boundary is one straight label passing through. This
// local test needs no polygon Boolean operation, so the internal edges of any decomposition
// (shared edges of adjacent faces, diagonals of non-convex polygons) cancel by construction.
//
// Tolerances, all relative to the light's size s (the diagonal of its bounding box in its
// plane): points closer than 1e-9 s are one point (a segment passes through a candidate, two
// candidates merge); rays closer than 1e-9 radians in angle are one ray; a gap is tested at half
// the distance to the nearest segment not through the candidate (at most 1e-3 s); projections
// smaller than 1e-15 s^2 in area (faces seen edge-on) are dropped; the frame lies s/4 outside
// the light's bounding box, so frame edges are never on the boundary. As in backprojection.cpp,
// occluder points within 1e-9 of x's height over the light's plane cannot hide it. Occluders
// are also clipped to the front of x's tangent plane, with a tolerance of 1e-9 (hx + s) (hx: the
// height of x over the light's plane): a piece within it of the plane or behind is dropped.

namespace dmesh {

using namespace geo;

namespace {

using Vec2 = std::array<double, 2>;

inline Vec2 sub2(const Vec2& a, const Vec2& b) { return {a[0] - b[0], a[1] - b[1]}; }
inline double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }
inline double dot2(const Vec2& a, const Vec2& b) { return a[0] * b[0] + a[1] * b[1]; }
inline double norm2(const Vec2& a) { return std::sqrt(dot2(a, a)); }

constexpr double kPi = 3.14159265358979323846;

/// A corner of a labelled polygon; `out` labels the edge from this corner to the next.
struct LVert3 {
    Vec3d p;
    StructureLabel out;
};
struct LVert2 {
    Vec2 p;
    StructureLabel out;
};

/// Clips a convex labelled polygon to dot(s, q - o) > 0; the new edge gets label `cut`.
void clipLabelled(std::vector<LVert3>& poly, const Vec3d& o, const Vec3d& s, StructureLabel cut,
                  std::vector<LVert3>& tmp) {
    tmp.clear();
    const size_t k = poly.size();
    if (k == 0) return;
    double dq = dot(s, sub(poly[0].p, o));
    for (size_t i = 0; i < k; ++i) {
        const LVert3& p = poly[i];
        const LVert3& q = poly[(i + 1) % k];
        const double dp = dq;
        dq = dot(s, sub(q.p, o));
        auto at = [&] {
            const double t = dp / (dp - dq);
            return Vec3d{p.p[0] + t * (q.p[0] - p.p[0]), p.p[1] + t * (q.p[1] - p.p[1]),
                         p.p[2] + t * (q.p[2] - p.p[2])};
        };
        if (dp > 0) {
            tmp.push_back(p);
            if (!(dq > 0)) tmp.push_back({at(), cut});
        } else if (dq > 0) {
            tmp.push_back({at(), p.out});
        }
    }
    poly.swap(tmp);
    if (poly.size() < 3) poly.clear();
}

struct Box2 {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    void add(const Vec2& p) {
        x0 = std::min(x0, p[0]);
        y0 = std::min(y0, p[1]);
        x1 = std::max(x1, p[0]);
        y1 = std::max(y1, p[1]);
    }
    bool contains(const Vec2& p) const {
        return p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1;
    }
    bool overlaps(const Box2& b, double tol) const {
        return !(b.x0 > x1 + tol || b.x1 < x0 - tol || b.y0 > y1 + tol || b.y1 < y0 - tol);
    }
};

/// A projected occluder: convex, counter-clockwise.
struct Proj {
    std::vector<LVert2> v;
    Box2 box;
    bool contains(const Vec2& p) const {
        if (!box.contains(p)) return false;
        for (size_t i = 0, k = v.size(); i < k; ++i)
            if (cross2(sub2(v[(i + 1) % k].p, v[i].p), sub2(p, v[i].p)) <= 0) return false;
        return true;
    }
};

struct Segment {
    Vec2 a, b;
    StructureLabel label;
    Box2 box;
};

struct Ray {
    double angle;
    std::vector<StructureLabel> labels;
};

}  // namespace

StructureOracle::StructureOracle(const DiscontinuityMesh& mesh)
    : occluders_(mesh), lights_(meshLights(mesh)) {
    std::map<Vec3d, int> ids;
    auto idOf = [&](const Vec3d& p) {
        auto it = ids.find(p);
        if (it != ids.end()) return it->second;
        const int id = int(vertices_.size());
        vertices_.push_back(p);
        ids.emplace(p, id);
        return id;
    };
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        const auto& outline = mesh.polygons[p].outline;
        polygonNames_.push_back(mesh.polygons[p].name);
        planes_.push_back(
            {normalize(newellNormal(outline)), outline.empty() ? Vec3d{0, 0, 0} : outline[0]});
        for (const auto& c : outline) idOf(c);
        for (size_t i = 0, k = outline.size(); i < k; ++i) {
            const int a = idOf(outline[i]), b = idOf(outline[(i + 1) % k]);
            edgePolygons_[{std::min(a, b), std::max(a, b)}].push_back(int(p));
        }
    }
    for (const auto& piece : occluders_.pieces()) {
        std::vector<int> c;
        for (const auto& p : piece.corners) c.push_back(idOf(p));
        pieceCorners_.push_back(std::move(c));
    }
    for (const auto& l : lights_) lightOutlines_.push_back(mesh.polygons[l.polygon].outline);
}

std::string StructureOracle::describe(const StructureLabel& l) const {
    char buf[200];
    switch (l.kind) {
        case StructureLabel::LightEdge:
            std::snprintf(buf, sizeof buf, "light %d edge %d", l.a, l.b);
            break;
        case StructureLabel::Horizon:
            std::snprintf(buf, sizeof buf, "light %d horizon", l.a);
            break;
        case StructureLabel::LightPlaneCut:
            std::snprintf(buf, sizeof buf, "%s cut by the light plane",
                          l.a >= 0 && l.a < int(polygonNames_.size()) ? polygonNames_[l.a].c_str()
                                                                      : "polygon");
            break;
        case StructureLabel::OccluderEdge: {
            const Vec3d& p = vertices_[l.a];
            const Vec3d& q = vertices_[l.b];
            std::snprintf(buf, sizeof buf, "edge (%.6g %.6g %.6g)-(%.6g %.6g %.6g)", p[0], p[1],
                          p[2], q[0], q[1], q[2]);
            break;
        }
        default:
            std::snprintf(buf, sizeof buf, "frame");
    }
    return buf;
}

const std::vector<int>& StructureOracle::facesOf(const StructureLabel& l) const {
    static const std::vector<int> none;
    if (l.kind != StructureLabel::OccluderEdge) return none;
    const auto it = edgePolygons_.find({l.a, l.b});
    return it == edgePolygons_.end() ? none : it->second;
}

double StructureOracle::planeDistance(int polygon, const Vec3d& p) const {
    return dot(planes_[polygon].first, sub(p, planes_[polygon].second));
}

PointStructure StructureOracle::at(const Vec3d& x, const Vec3d& n, int receiverPolygon) const {
    PointStructure s;
    s.reserve(lights_.size());
    for (size_t l = 0; l < lights_.size(); ++l)
        s.push_back(lightStructure(x, n, receiverPolygon, int(l)));
    return s;
}

namespace {

/// The chart of one light for one point x (that of backproject(): counter-clockwise from the
/// light's front) and the tolerances relative to the light's size s (see the top of the file).
struct Chart {
    Vec3d origin, u, v;
    std::vector<Vec2> lightPts;
    Box2 lightBox, frame;
    double s = 0, tol = 0, angTol = 1e-9, minArea = 0;
    // Front of x on the light's plane: f(p) = c0 + g . p > 0.
    double c0 = 0, gl = 0;
    Vec2 g{0, 0};
    bool hasHorizon = false;

    Vec2 to2(const Vec3d& p) const {
        const Vec3d d = sub(p, origin);
        return Vec2{dot(d, u), dot(d, v)};
    }
    Vec3d to3(const Vec2& p) const {
        return Vec3d{origin[0] + p[0] * u[0] + p[1] * v[0], origin[1] + p[0] * u[1] + p[1] * v[1],
                     origin[2] + p[0] * u[2] + p[1] * v[2]};
    }
    bool front(const Vec2& p) const { return c0 + g[0] * p[0] + g[1] * p[1] > 0; }
    bool inLight(const Vec2& p) const {
        bool in = false;  // crossing number: the light need not be convex
        for (size_t i = 0, k = lightPts.size(); i < k; ++i) {
            const Vec2& a = lightPts[i];
            const Vec2& b = lightPts[(i + 1) % k];
            if ((a[1] > p[1]) != (b[1] > p[1]) &&
                p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
                in = !in;
        }
        return in;
    }
};

/// The chart of `light` (outline `outline`) seen from x with normal n. Returns false when
/// nothing of the light can be visible: a degenerate light, or a light wholly behind x's
/// tangent plane (the horizon).
bool makeChart(const LightSource& light, const std::vector<Vec3d>& outline, const Vec3d& x,
               const Vec3d& n, Chart& ch) {
    const Vec3d& nl = light.normal;
    ch.origin = light.origin;
    ch.u = normalize(sub(outline[1], outline[0]));
    ch.v = cross(nl, ch.u);
    for (const auto& p : outline) {
        ch.lightPts.push_back(ch.to2(p));
        ch.lightBox.add(ch.lightPts.back());
    }
    ch.s = std::hypot(ch.lightBox.x1 - ch.lightBox.x0, ch.lightBox.y1 - ch.lightBox.y0);
    if (!(ch.s > 0)) return false;
    ch.tol = 1e-9 * ch.s;
    ch.minArea = 1e-15 * ch.s * ch.s;
    const double margin = 0.25 * ch.s;
    ch.frame = ch.lightBox;
    ch.frame.x0 -= margin;
    ch.frame.y0 -= margin;
    ch.frame.x1 += margin;
    ch.frame.y1 += margin;
    ch.c0 = dot(n, sub(light.origin, x));
    ch.g = Vec2{dot(n, ch.u), dot(n, ch.v)};
    ch.gl = norm2(ch.g);
    ch.hasHorizon = ch.gl > 1e-12;
    if (!ch.hasHorizon && !(ch.c0 > 0)) return false;  // the light lies wholly behind x's plane
    // Nothing visible when the whole light is behind the horizon.
    bool any = false;
    for (const auto& p : ch.lightPts)
        any |= ch.c0 + ch.g[0] * p[0] + ch.g[1] * p[1] > -ch.tol * ch.gl;
    return any;
}

/// Every occluder piece between x and the light's plane (not the receiver, not the light),
/// clipped in 3D to the front of the light's plane, the front of x's tangent plane and the
/// pyramid from x over the chart's frame, then projected centrally from x onto the light's
/// plane with its edge labels; counter-clockwise, pieces seen edge-on dropped. `hx` is the
/// height of x over the light's plane, `li` the light's index.
std::vector<Proj> projectOccluders(const Chart& ch, const LightSource& light, int li,
                                   const Vec3d& x, const Vec3d& n, double hx, int receiverPolygon,
                                   const OccluderSet& occluders,
                                   const std::vector<std::vector<int>>& pieceCorners) {
    const Vec3d& nl = light.normal;
    const double s = ch.s;
    std::vector<Proj> projs;
    const Vec2 fc[4] = {{ch.frame.x0, ch.frame.y0},
                        {ch.frame.x1, ch.frame.y0},
                        {ch.frame.x1, ch.frame.y1},
                        {ch.frame.x0, ch.frame.y1}};
    Vec3d f3[4];
    for (int k = 0; k < 4; ++k) f3[k] = ch.to3(fc[k]);
    const Vec3d centre =
        ch.to3({0.5 * (ch.frame.x0 + ch.frame.x1), 0.5 * (ch.frame.y0 + ch.frame.y1)});
    std::vector<Vec3d> sides;
    for (int k = 0; k < 4; ++k) {
        Vec3d sn = cross(sub(f3[k], x), sub(f3[(k + 1) % 4], x));
        if (dot(sn, sub(centre, x)) < 0) sn = mul(sn, -1);
        sides.push_back(sn);
    }
    const double planeTol = 1e-9 * hx;
    const Vec3d basePoint = madd(light.origin, nl, planeTol);
    const double frontTol = 1e-9 * (hx + s);
    Box3 shaft;
    shaft.add(x);
    for (int k = 0; k < 4; ++k) shaft.add(f3[k]);
    std::vector<LVert3> poly, tmp;
    occluders.query(shaft, [&](int pi) {
        const OccluderSet::Piece& occ = occluders.pieces()[pi];
        if (occ.polygon == receiverPolygon || occ.polygon == light.polygon) return;
        const std::vector<int>& ids = pieceCorners[pi];
        const size_t k = occ.corners.size();
        // A piece on or behind x's tangent plane cannot hide the front (an adjacent face of
        // the receiver's box would only add an edge along the horizon, rounded either way).
        double ahead = -1e300;
        for (const auto& c : occ.corners) ahead = std::max(ahead, dot(n, sub(c, x)));
        if (!(ahead > frontTol)) return;
        poly.clear();
        for (size_t i = 0; i < k; ++i) {
            StructureLabel l;
            l.kind = StructureLabel::OccluderEdge;
            l.a = std::min(ids[i], ids[(i + 1) % k]);
            l.b = std::max(ids[i], ids[(i + 1) % k]);
            poly.push_back({occ.corners[i], l});
        }
        StructureLabel cut;
        cut.kind = StructureLabel::LightPlaneCut;
        cut.a = occ.polygon;
        clipLabelled(poly, basePoint, nl, cut, tmp);
        // Behind the tangent plane it cannot hide anything either; corners on the plane
        // (within the tolerance) keep their edges' labels, a cut across it is the horizon.
        StructureLabel horizon;
        horizon.kind = StructureLabel::Horizon;
        horizon.a = li;
        if (!poly.empty()) clipLabelled(poly, madd(x, n, -frontTol), n, horizon, tmp);
        StructureLabel frameLabel;
        frameLabel.kind = StructureLabel::Frame;
        for (const auto& sn : sides) {
            if (poly.empty()) break;
            clipLabelled(poly, x, sn, frameLabel, tmp);
        }
        if (poly.empty()) return;
        Proj pr;
        for (const auto& q : poly) {
            const double denom = hx - dot(nl, sub(q.p, light.origin));
            if (!(denom > 1e-300)) return;
            const Vec2 p2 = ch.to2(madd(x, sub(q.p, x), hx / denom));
            // A corner on top of the previous one ends a zero-length edge: the corner keeps
            // the label of the edge that leaves it.
            if (!pr.v.empty() && std::abs(p2[0] - pr.v.back().p[0]) <= ch.tol &&
                std::abs(p2[1] - pr.v.back().p[1]) <= ch.tol) {
                pr.v.back().out = q.out;
                continue;
            }
            pr.v.push_back({p2, q.out});
        }
        while (pr.v.size() > 1 && std::abs(pr.v.back().p[0] - pr.v[0].p[0]) <= ch.tol &&
               std::abs(pr.v.back().p[1] - pr.v[0].p[1]) <= ch.tol)
            pr.v.pop_back();
        if (pr.v.size() < 3) return;
        double a = 0;
        for (size_t i = 0, m = pr.v.size(); i < m; ++i) a += cross2(pr.v[i].p, pr.v[(i + 1) % m].p);
        a *= 0.5;
        if (std::abs(a) <= ch.minArea) return;
        if (a < 0) {
            // Reversed, the edge from corner i+1 to corner i keeps the label of edge i.
            const size_t m = pr.v.size();
            std::vector<LVert2> r(m);
            for (size_t j = 0; j < m; ++j)
                r[j] = {pr.v[m - 1 - j].p, pr.v[(2 * m - 2 - j) % m].out};
            pr.v.swap(r);
        }
        for (const auto& c : pr.v) pr.box.add(c.p);
        projs.push_back(std::move(pr));
    });
    return projs;
}

/// The labelled segments V's boundary lies on: light edges, the horizon, occluder edges (frame
/// edges never bound V), each once (two faces sharing an edge give it twice).
std::vector<Segment> labelledSegments(const Chart& ch, const std::vector<Proj>& projs, int li) {
    // Labelled segments: light edges, the horizon, occluder edges (ch.frame edges never bound V).
    std::vector<Segment> segs;
    auto addSegment = [&](const Vec2& a, const Vec2& b, const StructureLabel& l) {
        if (norm2(sub2(b, a)) <= ch.tol) return;
        Segment sg{a, b, l, {}};
        sg.box.add(a);
        sg.box.add(b);
        if (!sg.box.overlaps(ch.lightBox, ch.tol)) return;
        segs.push_back(sg);
    };
    for (size_t i = 0, k = ch.lightPts.size(); i < k; ++i) {
        StructureLabel l;
        l.kind = StructureLabel::LightEdge;
        l.a = li;
        l.b = int(i);
        addSegment(ch.lightPts[i], ch.lightPts[(i + 1) % k], l);
    }
    if (ch.hasHorizon) {
        // The line ch.c0 + g.p = 0, clipped to the ch.frame.
        const Vec2 p0{-ch.c0 * ch.g[0] / (ch.gl * ch.gl), -ch.c0 * ch.g[1] / (ch.gl * ch.gl)};
        const Vec2 d{-ch.g[1] / ch.gl, ch.g[0] / ch.gl};
        double t0 = -1e300, t1 = 1e300;
        const double lo[2] = {ch.frame.x0, ch.frame.y0}, hi[2] = {ch.frame.x1, ch.frame.y1};
        for (int k = 0; k < 2; ++k) {
            if (std::abs(d[k]) < 1e-300) {
                if (p0[k] < lo[k] || p0[k] > hi[k]) t0 = 1, t1 = 0;
                continue;
            }
            double a = (lo[k] - p0[k]) / d[k], b = (hi[k] - p0[k]) / d[k];
            if (a > b) std::swap(a, b);
            t0 = std::max(t0, a);
            t1 = std::min(t1, b);
        }
        if (t0 < t1) {
            StructureLabel l;
            l.kind = StructureLabel::Horizon;
            l.a = li;
            addSegment({p0[0] + t0 * d[0], p0[1] + t0 * d[1]},
                       {p0[0] + t1 * d[0], p0[1] + t1 * d[1]}, l);
        }
    }
    for (const auto& pr : projs)
        for (size_t i = 0, k = pr.v.size(); i < k; ++i)
            if (pr.v[i].out.kind != StructureLabel::Frame)
                addSegment(pr.v[i].p, pr.v[(i + 1) % k].p, pr.v[i].out);
    // Two faces sharing an edge give the same labelled segment twice.
    std::sort(segs.begin(), segs.end(), [](const Segment& a, const Segment& b) {
        if (a.label != b.label) return a.label < b.label;
        return a.a < b.a;
    });
    {
        auto near = [&](const Vec2& p, const Vec2& q) {
            return std::abs(p[0] - q[0]) <= ch.tol && std::abs(p[1] - q[1]) <= ch.tol;
        };
        std::vector<Segment> kept;
        for (const auto& sg : segs) {
            bool dup = false;
            for (size_t j = kept.size(); j-- > 0 && kept[j].label == sg.label;)
                if ((near(kept[j].a, sg.a) && near(kept[j].b, sg.b)) ||
                    (near(kept[j].a, sg.b) && near(kept[j].b, sg.a)))
                    dup = true;
            if (!dup) kept.push_back(sg);
        }
        segs.swap(kept);
    }

    return segs;
}

/// Candidate corners: pairwise intersections of the segments (end points included) inside the
/// light's box, sorted, points within the tolerance merged.
std::vector<Vec2> candidateCorners(const Chart& ch, const std::vector<Segment>& segs) {
    // Candidate corners: pairwise intersections (end points included) inside the light's box.
    std::vector<Vec2> cand;
    auto addCandidate = [&](const Vec2& c) {
        if (c[0] < ch.lightBox.x0 - ch.tol || c[0] > ch.lightBox.x1 + ch.tol ||
            c[1] < ch.lightBox.y0 - ch.tol || c[1] > ch.lightBox.y1 + ch.tol)
            return;
        cand.push_back(c);
    };
    for (size_t i = 0; i < segs.size(); ++i) {
        const Segment& s1 = segs[i];
        const Vec2 d1 = sub2(s1.b, s1.a);
        const double l1 = norm2(d1);
        for (size_t j = i + 1; j < segs.size(); ++j) {
            const Segment& s2 = segs[j];
            if (!s1.box.overlaps(s2.box, ch.tol)) continue;
            const Vec2 d2 = sub2(s2.b, s2.a);
            const double l2 = norm2(d2);
            const Vec2 w = sub2(s2.a, s1.a);
            const double den = cross2(d1, d2);
            if (std::abs(den) > 1e-12 * l1 * l2) {
                const double t = cross2(w, d2) / den, r = cross2(w, d1) / den;
                if (t >= -ch.tol / l1 && t <= 1 + ch.tol / l1 && r >= -ch.tol / l2 &&
                    r <= 1 + ch.tol / l2)
                    addCandidate({s1.a[0] + t * d1[0], s1.a[1] + t * d1[1]});
            } else if (std::abs(cross2(d1, w)) / l1 <= ch.tol) {
                // Collinear: the end points of each that lie on the other.
                auto on = [&](const Vec2& p, const Segment& sg, const Vec2& d, double l) {
                    const double t = dot2(sub2(p, sg.a), d) / (l * l);
                    return t >= -ch.tol / l && t <= 1 + ch.tol / l;
                };
                if (on(s2.a, s1, d1, l1)) addCandidate(s2.a);
                if (on(s2.b, s1, d1, l1)) addCandidate(s2.b);
                if (on(s1.a, s2, d2, l2)) addCandidate(s1.a);
                if (on(s1.b, s2, d2, l2)) addCandidate(s1.b);
            }
        }
    }
    std::sort(cand.begin(), cand.end());
    {
        std::vector<Vec2> kept;
        for (const auto& c : cand) {
            bool dup = false;
            for (size_t j = kept.size(); j-- > 0 && c[0] - kept[j][0] <= ch.tol;)
                if (std::abs(c[1] - kept[j][1]) <= ch.tol) dup = true;
            if (!dup) kept.push_back(c);
        }
        cand.swap(kept);
    }

    return cand;
}

/// The local picture at candidate c: the segments through it as rays sorted by angle (within
/// the angular tolerance merged), V tested inside each gap. Returns false when c is not a
/// corner of V (no boundary ray, or one straight label passing through), else its labels in
/// `vert`, sorted. `rays` and `merged` are scratch space.
template <class InVisible>
bool cornerAt(const Chart& ch, const Vec2& c, const std::vector<Segment>& segs,
              const InVisible& inVisible, std::vector<Ray>& rays, std::vector<Ray>& merged,
              StructureVertex& vert) {
    const double s = ch.s;
    rays.clear();
    double nearest = 1e-3 * s * 2;
    for (const auto& sg : segs) {
        const Vec2 d = sub2(sg.b, sg.a);
        const double l2 = dot2(d, d);
        const double t = std::clamp(dot2(sub2(c, sg.a), d) / l2, 0.0, 1.0);
        const Vec2 foot{sg.a[0] + t * d[0], sg.a[1] + t * d[1]};
        const double dist = norm2(sub2(c, foot));
        if (dist > ch.tol) {
            nearest = std::min(nearest, dist);
            continue;
        }
        const bool atA = norm2(sub2(c, sg.a)) <= ch.tol, atB = norm2(sub2(c, sg.b)) <= ch.tol;
        if (!atA) rays.push_back({std::atan2(sg.a[1] - c[1], sg.a[0] - c[0]), {sg.label}});
        if (!atB) rays.push_back({std::atan2(sg.b[1] - c[1], sg.b[0] - c[0]), {sg.label}});
    }
    if (rays.size() < 2) return false;
    std::sort(rays.begin(), rays.end(),
              [](const Ray& a, const Ray& b) { return a.angle < b.angle; });
    merged.clear();
    for (auto& r : rays) {
        if (!merged.empty() && r.angle - merged.back().angle <= ch.angTol) {
            merged.back().labels.push_back(r.labels[0]);
            continue;
        }
        merged.push_back(std::move(r));
    }
    if (merged.size() > 1 && merged[0].angle + 2 * kPi - merged.back().angle <= ch.angTol) {
        for (const auto& l : merged.back().labels) merged[0].labels.push_back(l);
        merged.pop_back();
    }
    if (merged.size() < 2) return false;
    for (auto& r : merged) {
        std::sort(r.labels.begin(), r.labels.end());
        r.labels.erase(std::unique(r.labels.begin(), r.labels.end()), r.labels.end());
    }
    // inside[i]: V in the gap from ray i to ray i + 1 (counter-clockwise).
    const size_t m = merged.size();
    const double radius = 0.5 * nearest;
    std::vector<char> inside(m);
    for (size_t i = 0; i < m; ++i) {
        double a0 = merged[i].angle, a1 = merged[(i + 1) % m].angle;
        if (a1 <= a0) a1 += 2 * kPi;
        const double mid = 0.5 * (a0 + a1);
        inside[i] = inVisible({c[0] + radius * std::cos(mid), c[1] + radius * std::sin(mid)});
    }
    std::vector<size_t> boundary;
    for (size_t i = 0; i < m; ++i)
        if (inside[i] != inside[(i + m - 1) % m]) boundary.push_back(i);
    if (boundary.empty()) return false;
    if (boundary.size() == 2) {
        const Ray& r0 = merged[boundary[0]];
        const Ray& r1 = merged[boundary[1]];
        const double turn = std::abs(std::remainder(r1.angle - r0.angle, 2 * kPi));
        if (std::abs(turn - kPi) <= ch.angTol && r0.labels == r1.labels) return false;  // straight
    }
    for (size_t i : boundary)
        for (const auto& l : merged[i].labels) vert.push_back(l);
    std::sort(vert.begin(), vert.end());
    return true;
}

}  // namespace

LightStructure StructureOracle::lightStructure(const Vec3d& x, const Vec3d& n, int receiverPolygon,
                                               int li) const {
    LightStructure result;
    const LightSource& light = lights_[li];
    const double hx = dot(light.normal, sub(x, light.origin));
    if (!(hx > 0)) {
        result.behind = true;
        return result;
    }
    Chart ch;
    if (!makeChart(light, lightOutlines_[li], x, n, ch)) return result;
    const std::vector<Proj> projs =
        projectOccluders(ch, light, li, x, n, hx, receiverPolygon, occluders_, pieceCorners_);
    auto inVisible = [&](const Vec2& p) {
        if (!ch.front(p) || !ch.inLight(p)) return false;
        for (const auto& pr : projs)
            if (pr.contains(p)) return false;
        return true;
    };
    const std::vector<Segment> segs = labelledSegments(ch, projs, li);
    std::vector<Ray> rays, merged;
    for (const Vec2& c : candidateCorners(ch, segs)) {
        StructureVertex vert;
        if (cornerAt(ch, c, segs, inVisible, rays, merged, vert))
            result.vertices.push_back(std::move(vert));
    }
    std::sort(result.vertices.begin(), result.vertices.end());
    return result;
}

}  // namespace dmesh
