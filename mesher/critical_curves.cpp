// EV and VE critical curves (light and occluder-occluder wedges), face-plane curves, shaft
// culling of the occluders; see critical_curves.h.
#include <CGAL/FPU.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <set>

#include "critical_curves.h"
#include "curve_geometry.h"
#include "eee_curves.h"
#include "event_context.h"

namespace dmesh::exact {

bool addCone(std::vector<HalfSpace>& hs, const Point3& apex, const Vector3& n, Vector3 u1,
             Vector3 u2) {
    const bool swapped = CGAL::sign(CGAL::cross_product(u1, u2) * n) == CGAL::NEGATIVE;
    if (swapped) std::swap(u1, u2);
    hs.emplace_back(cross(n, u1), apex);
    hs.emplace_back(cross(u2, n), apex);
    return swapped;
}

SharedEnds::SharedEnds(const EventContext& context, int receiver)
    : cx_(context),
      receiver_(receiver),
      plane_(planeCoefficients(context.scene.polygons[receiver].plane)) {}

const SharedEnds::Lifted& SharedEnds::lifted(int v) {
    const auto it = lifted_.find(v);
    if (it != lifted_.end()) return it->second;
    const ExactScene& s = cx_.scene;
    const auto& d = s.pointsD[v];  // the input doubles, exact
    const FT r = plane_[0] * d[0] + plane_[1] * d[1] + plane_[2] * d[2] + plane_[3];
    return lifted_.emplace(v, Lifted{r, s.polygons[receiver_].proj.project(s.points[v])})
        .first->second;
}

Point2 SharedEnds::at(int i, int j) {
    if (j < i) std::swap(i, j);
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = points_.find({i, j});
    if (it != points_.end()) return it->second;
    const Polygon& rec = cx_.scene.polygons[receiver_];
    Point2 x;
    if (cx_.side(receiver_, i) == 0) {
        x = rec.proj.project(cx_.scene.points[i]);
    } else if (cx_.side(receiver_, j) == 0) {
        x = rec.proj.project(cx_.scene.points[j]);
    } else {
        // With ra, rb the values of the receiver's plane equation at a and b, the point is
        // (ra b - rb a) / (ra - rb).
        const Lifted& a = lifted(i);
        const Lifted& b = lifted(j);
        const FT den = a.r - b.r;
        x = Point2((a.r * b.p.x() - b.r * a.p.x()) / den, (a.r * b.p.y() - b.r * a.p.y()) / den);
    }
    return points_.emplace(std::make_pair(i, j), x).first->second;
}

void traceWedge(const Polygon& rec, const Polygon& lit, const Point3& apex, const Vector3& n,
                const std::vector<HalfSpace>& halfspaces, EdgeType type, const CurveGenerators& gen,
                EventCounters& counters, std::vector<Curve>& out, SharedEnds* shared,
                const std::vector<std::pair<int, int>>* endKeys) {
    // The wedge lies in plane(apex, n); its trace on the receiver plane is a line.
    if (CGAL::cross_product(n, rec.plane.orthogonal_vector()) == CGAL::NULL_VECTOR) return;
    auto inter = CGAL::intersection(Plane3(apex, n), rec.plane);
    if (!inter) return;
    const Line3* line = boost::get<Line3>(&*inter);
    if (!line) return;
    ++counters.wedges;
    // Through the apex when the apex lies on the receiver (an occluder standing on it): the
    // cone's planes then bound the line exactly at parameter 0, with no exact comparison.
    const Point3 p3 =
        rec.plane.oriented_side(apex) == CGAL::ON_ORIENTED_BOUNDARY ? apex : line->point(0);
    const Vector3 d3 = line->to_vector();
    Range r;
    for (size_t i = 0; i < halfspaces.size(); ++i) {
        const auto& [c, o] = halfspaces[i];
        r.require((p3 - o) * c, d3 * c, int(i));
    }
    const Vector3 nl = lit.plane.orthogonal_vector();
    r.require((p3 - lit.plane.point()) * nl, d3 * nl, int(halfspaces.size()));  // front of light
    if (r.empty) return;
    std::vector<std::pair<FT, int>> clip;
    auto pieces = intersect(
        clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3), &clip), r);
    if (pieces.empty()) return;
    // The chart lines of the wedge's plane and of the planes that bound its trace.
    PieceEnds ends;
    ends.line = planeLine(rec.proj, n, apex);
    std::vector<ChartLine> lines(halfspaces.size() + 1);
    for (int src : {r.loSource, r.hiSource}) {
        if (src < 0) continue;
        const size_t i = size_t(src);
        lines[i] = i < halfspaces.size()
                       ? planeLine(rec.proj, halfspaces[i].first, halfspaces[i].second)
                       : planeLine(rec.proj, lit.proj);
    }
    std::vector<std::optional<Point2>> points;
    if (shared && endKeys) {
        points.resize(halfspaces.size() + 1);
        for (int src : {r.loSource, r.hiSource}) {
            if (src < 0 || size_t(src) >= endKeys->size()) continue;
            const auto& [vi, vj] = (*endKeys)[size_t(src)];
            if (vi >= 0 && vj >= 0) points[size_t(src)] = shared->at(vi, vj);
        }
        ends.rangePoints = &points;
    }
    ends.range = &r;
    ends.rangeLines = &lines;
    ends.clip = &clip;
    emitPieces(rec, p3, d3, pieces, type, gen, out, ends);
}

HullD HullD::of(const std::vector<std::array<double, 3>>& pts, double scale, double minNormal) {
    HullD h;
    const size_t n = pts.size();
    auto sub = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
        return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    };
    h.margin = 1e-9 * scale;
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j)
            for (size_t k = j + 1; k < n; ++k) {
                const auto u = sub(pts[j], pts[i]), v = sub(pts[k], pts[i]);
                std::array<double, 3> nv{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                                         u[0] * v[1] - u[1] * v[0]};
                const double len = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
                if (!(len > minNormal * scale * scale)) continue;
                for (double& c : nv) c /= len;
                const double d = -(nv[0] * pts[i][0] + nv[1] * pts[i][1] + nv[2] * pts[i][2]);
                bool below = true, above = true;
                for (const auto& p : pts) {
                    const double f = nv[0] * p[0] + nv[1] * p[1] + nv[2] * p[2] + d;
                    below &= f <= h.margin;
                    above &= f >= -h.margin;
                }
                if (below) h.planes.push_back({nv[0], nv[1], nv[2], d});
                if (above && !below) h.planes.push_back({-nv[0], -nv[1], -nv[2], -d});
            }
    return h;
}

bool HullD::meets(const std::array<double, 3>& a, const std::array<double, 3>& b) const {
    double lo = 0, hi = 1;
    for (const auto& pl : planes) {
        const double fa = pl[0] * a[0] + pl[1] * a[1] + pl[2] * a[2] + pl[3] - 2 * margin;
        const double fb = pl[0] * b[0] + pl[1] * b[1] + pl[2] * b[2] + pl[3] - 2 * margin;
        if (fa > 0 && fb > 0) return false;
        if (fa > 0)
            lo = std::max(lo, fa / (fa - fb));
        else if (fb > 0)
            hi = std::min(hi, fa / (fa - fb));
        if (hi < lo) return false;
    }
    return true;
}

bool HullD::mayMeet(const std::vector<int>& ids,
                    const std::vector<std::array<double, 3>>& pts) const {
    for (const auto& pl : planes) {
        bool allBeyond = true;
        for (int i : ids) {
            const auto& a = pts[i];
            const double fa = pl[0] * a[0] + pl[1] * a[1] + pl[2] * a[2] + pl[3] - 2 * margin;
            if (!(fa > 0)) {
                allBeyond = false;
                break;
            }
        }
        if (allBeyond) return false;
    }
    return true;
}

std::vector<std::array<double, 3>> hullPoints(const ExactScene& s, const Polygon& poly) {
    std::vector<std::array<double, 3>> pts;
    if (poly.vertices.size() <= 12) {
        for (int v : poly.vertices) pts.push_back(s.pointsD[v]);
        return pts;
    }
    for (int c = 0; c < 8; ++c)
        pts.push_back({(c & 1 ? poly.box.hi : poly.box.lo)[0],
                       (c & 2 ? poly.box.hi : poly.box.lo)[1],
                       (c & 4 ? poly.box.hi : poly.box.lo)[2]});
    return pts;
}

bool isSilhouette(const ExactScene& s, const Edge& e, const std::vector<const Point3*>& from) {
    if (e.flat) return false;  // between two pieces of one plane: no fold, even seen edge-on
    if (e.polygons.size() != 2) return true;  // free edge, or non-manifold: conservative
    int common = 0;
    for (int pid : e.polygons)
        for (const Point3* p : from) {
            const int sd = side(s.polygons[pid], *p);
            if (sd == 0) return true;
            if (common == 0) common = sd;
            if (sd != common) return true;
        }
    return false;
}

Box3 shadowBox(const ExactScene& s, const Polygon& rec,
               const std::vector<std::array<double, 3>>& from,
               const std::vector<std::array<double, 3>>& through) {
    // The receiver plane in double; a relative margin covers its rounding.
    const auto pl = toDouble(rec.plane);
    const double n[3] = {pl[0], pl[1], pl[2]};
    const double d = pl[3];
    auto dist = [&](const std::array<double, 3>& p) {
        return n[0] * p[0] + n[1] * p[1] + n[2] * p[2] + d;
    };
    Box3 hull = rec.box;
    for (const auto& p : through) hull.add(p);
    Box3 box;
    for (const auto& p : through) box.add(p);
    for (const auto& q : from) {
        const double dq = dist(q);
        for (const auto& p : through) {
            const double dp = dist(p);
            // The ray from q through p reaches the plane beyond p only if it goes down to it
            // (with a margin for rounding); otherwise the volume is unbounded that way.
            if (!(dq - dp > 1e-9 * (std::abs(dq) + std::abs(dp)) && dp > -1e-9 * std::abs(dq)))
                return hull.padded();
            const double u = dq / (dq - dp);
            std::array<double, 3> x;
            for (int k = 0; k < 3; ++k) x[k] = q[k] + u * (p[k] - q[k]);
            box.add(x);
        }
    }
    // Grow by a relative margin: the traces are rounded.
    const double m = 1e-9 * std::max(1.0, box.diagonal());
    for (int k = 0; k < 3; ++k) {
        box.lo[k] = std::max(box.lo[k] - m, hull.lo[k]);
        box.hi[k] = std::min(box.hi[k] + m, hull.hi[k]);
    }
    return box.padded();
}

std::vector<Interval> clipLineToPolygon(const std::vector<Point2>& outline, const Point2& p,
                                        const Vector2& d,
                                        std::vector<std::pair<FT, int>>* sources) {
    std::vector<FT> us;
    const size_t n = outline.size();
    const Point2 q = p + d;
    const FT dd = d * d;
    for (size_t i = 0; i < n; ++i) {
        const Point2& a = outline[i];
        const Point2& b = outline[(i + 1) % n];
        const CGAL::Orientation oa = orientation(p, q, a);
        const CGAL::Orientation ob = orientation(p, q, b);
        if (oa == CGAL::COLLINEAR) {
            us.push_back(((a - p) * d) / dd);
            if (sources) sources->emplace_back(us.back(), -int(i) - 1);
        }
        if (oa != CGAL::COLLINEAR && ob != CGAL::COLLINEAR && oa != ob) {
            // Proper crossing: solve p + u d = a + t (b - a) for u.
            const Vector2 e = b - a;
            const Vector2 ap = a - p;
            const FT den = d.x() * e.y() - d.y() * e.x();
            us.push_back((ap.x() * e.y() - ap.y() * e.x()) / den);
            if (sources) sources->emplace_back(us.back(), int(i));
        }
    }
    std::sort(us.begin(), us.end());
    us.erase(std::unique(us.begin(), us.end()), us.end());
    std::vector<Interval> out;
    for (size_t i = 0; i + 1 < us.size(); ++i) {
        const Point2 mid = p + ((us[i] + us[i + 1]) / 2) * d;
        if (CGAL::bounded_side_2(outline.begin(), outline.end(), mid, MeshTraits()) ==
            CGAL::ON_UNBOUNDED_SIDE)
            continue;
        if (!out.empty() && out.back().second == us[i])
            out.back().second = us[i + 1];
        else
            out.emplace_back(us[i], us[i + 1]);
    }
    return out;
}

std::vector<Curve> criticalCurves(const ExactScene& s, int receiver, int light,
                                  EventCounters& counters, const EventOptions& options) {
    const EventContext cx(s);
    return criticalCurves(cx, receiver, light, counters, options);
}

namespace {

/// One receiver and one light: the candidates of the event computation, shared by its phases
/// (each a member function below, run in order by criticalCurves), and the curves found.
struct EventPass {
    EventPass(const EventContext& context, int receiverId, int lightId, EventCounters& c,
              const EventOptions& o)
        : cx(context),
          s(context.scene),
          receiver(receiverId),
          light(lightId),
          rec(s.polygons[receiverId]),
          lit(s.polygons[lightId]),
          counters(c),
          options(o),
          poller(o.poll),
          sharedEnds(context, receiverId) {}

    const EventContext& cx;
    const ExactScene& s;
    const int receiver, light;
    const Polygon& rec;
    const Polygon& lit;
    EventCounters& counters;
    const EventOptions& options;
    Poller poller;
    std::vector<Curve> out;
    std::vector<int> occluders;                        ///< polygons left by shaft culling
    std::vector<std::pair<int, int>> edges, vertices;  ///< candidates: (welded id, polygon)
    std::vector<std::array<double, 3>> lightD;         ///< the light's vertices (input doubles)
    std::vector<std::pair<int, int>> silEdges;         ///< edges silhouette from the light
    std::vector<int> silVertices;                      ///< vertices silhouette from the light
    /// The hull of light and receiver, in double with a margin: every critical line of the
    /// pair runs inside it, from a light point to a receiver point, so an occluder, edge or
    /// vertex outside it generates nothing here.
    HullD shaft;
    SharedEnds sharedEnds;  ///< curve ends at the same place, one object each

    /// The receiver sees some of the light's front and the light some of the receiver's.
    bool faceEachOther() const {
        // Sides of input vertices come from filtered orientation predicates on the input
        // doubles (cx.side): exact, and far cheaper than Epeck's plane tests.
        return cx.anyStrictlyInFront(lit, receiver) && cx.anyStrictlyInFront(rec, light);
    }
    void lightPlaneCut();
    bool cullOccluders();
    void collectCandidates();
    void evCurves();
    void veCurves();
    void collectSilhouettes();
    void occluderOccluderCurves();
    void facePlaneCurves();

    void addWedge(const Point3& apex, const Vector3& n, const std::vector<HalfSpace>& halfspaces,
                  EdgeType type, const CurveGenerators& gen) {
        traceWedge(rec, lit, apex, n, halfspaces, type, gen, counters, out);
    }
    /// The same into a chunk's own curves and counters (see forEachInOrder), with the input
    /// vertices of each half-space's boundary line in the wedge's plane (see traceWedge).
    void addWedge(const Point3& apex, const Vector3& n, const std::vector<HalfSpace>& halfspaces,
                  EdgeType type, const CurveGenerators& gen, std::vector<Curve>& into,
                  EventCounters& tally, const std::vector<std::pair<int, int>>& endKeys) {
        traceWedge(rec, lit, apex, n, halfspaces, type, gen, tally, into, &sharedEnds, &endKeys);
    }
};

void EventPass::lightPlaneCut() {
    // Where the light's own plane cuts the receiver, the light turns its back on the receiver's
    // points beyond: the cosine at the light falls to zero there with a jump in the derivative
    // of the irradiance (D1), with or without occluders. Typed EV, with no vertex or occluder.
    {
        bool behind = false, front = false;
        for (int v : rec.vertices) {
            const int sd = cx.side(light, v);
            behind |= sd < 0;
            front |= sd > 0;
        }
        if (behind && front) {
            auto inter = CGAL::intersection(lit.plane, rec.plane);
            const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
            if (line) {
                const Point3 p3 = line->point(0);
                const Vector3 d3 = line->to_vector();
                const Range unbounded;
                std::vector<std::pair<FT, int>> clip;
                auto pieces = intersect(clipLineToPolygon(rec.outline, rec.proj.project(p3),
                                                          rec.proj.project(d3), &clip),
                                        unbounded);
                CurveGenerators gen;
                gen.light = light;
                PieceEnds ends;
                ends.line = planeLine(rec.proj, lit.proj);
                ends.clip = &clip;
                emitPieces(rec, p3, d3, pieces, EdgeType::EV, gen, out, ends);
            }
        }
    }
}

bool EventPass::cullOccluders() {
    // Shaft culling: occluders must meet the box of light and receiver and lie partly strictly
    // in front of both planes (every blocking point is between a receiver point and the light).
    // The box query comes first; the hull of both then drops the polygons of the box that no
    // segment from the light to the receiver can reach (most of them, when light and receiver
    // are far apart and not aligned with the axes).
    Box3 box = rec.box;
    box.add(lit.box);
    std::vector<std::array<double, 3>> shaftPoints = hullPoints(s, rec);
    for (const auto& p : hullPoints(s, lit)) shaftPoints.push_back(p);
    shaft = HullD::of(shaftPoints, s.bounds.diagonal(), 1e-6);
    for (int oid : s.tree.query(box.padded())) {
        if (oid == receiver || oid == light) continue;
        const Polygon& occ = s.polygons[oid];
        if (!shaft.mayMeet(occ.vertices, s.pointsD)) continue;
        if (!cx.anyStrictlyInFront(occ, receiver) || !cx.anyStrictlyInFront(occ, light)) continue;
        occluders.push_back(oid);
    }
    counters.occluders += long(occluders.size());
    return !occluders.empty();
}

void EventPass::collectCandidates() {
    // Candidate occluder edges and vertices (welded ids, each once), with one owning polygon.
    {
        std::set<int> seenE, seenV;
        for (int oid : occluders)
            for (size_t i = 0; i < s.polygons[oid].edges.size(); ++i) {
                const int eid = s.polygons[oid].edges[i];
                const Edge& e = s.edges[eid];
                // Edges in the receiver plane are contacts (D0); edges that are not strictly in
                // front of both the light and the receiver somewhere cannot block.
                const int ra = cx.side(receiver, e.a), rb = cx.side(receiver, e.b);
                const int la = cx.side(light, e.a), lb = cx.side(light, e.b);
                if (ra == 0 && rb == 0) continue;
                if (la <= 0 && lb <= 0) continue;
                if (ra <= 0 && rb <= 0) continue;
                // Outside the shaft: no critical line of this pair meets it. Each edge and
                // vertex is still marked seen where it is first met, so that those kept come
                // in the same order with the same owning polygon.
                const auto& pa = s.pointsD[e.a];
                const auto& pb = s.pointsD[e.b];
                if (seenE.insert(eid).second && shaft.meets(pa, pb)) edges.emplace_back(eid, oid);
                if (s.corner[e.a] && la > 0 && ra > 0 && seenV.insert(e.a).second &&
                    shaft.meets(pa, pa))
                    vertices.emplace_back(e.a, oid);
                if (s.corner[e.b] && lb > 0 && rb > 0 && seenV.insert(e.b).second &&
                    shaft.meets(pb, pb))
                    vertices.emplace_back(e.b, oid);
            }
    }
    // Edges and vertices that one polygon hides from the whole light generate no visible
    // event (every critical line through them is blocked before them): left out for every
    // receiver.
    if (!options.cullShadowed) return;
    auto hidden = [&](const std::pair<int, int>& c, bool edge) {
        const int a = edge ? s.edges[c.first].a : c.first, b = edge ? s.edges[c.first].b : c.first;
        return cx.shadowedFromLight(light, a, b);
    };
    edges.erase(
        std::remove_if(edges.begin(), edges.end(), [&](const auto& c) { return hidden(c, true); }),
        edges.end());
    vertices.erase(std::remove_if(vertices.begin(), vertices.end(),
                                  [&](const auto& c) { return hidden(c, false); }),
                   vertices.end());
}

void EventPass::evCurves() {
    // EV: light vertex v, occluder edge ab. Wedge {v + t (p - v) : p in ab, t >= 1}.
    for (size_t i = 0; i < lit.vertices.size(); ++i) {
        const int vid = lit.vertices[i];
        const Point3& v = s.points[vid];
        if (cx.side(receiver, vid) <= 0 || !ringCorner(s, lit, i)) continue;  // no corner: no event
        forEachInOrder(
            edges.size(), 64, out, counters, poller,
            [&](size_t k, std::vector<Curve>& into, EventCounters& tally, Poller& ticker) {
                const auto& [eid, oid] = edges[k];
                const Edge& e = s.edges[eid];
                ticker.tick();
                if (!cx.silhouette(e, {vid})) return;
                // The wedge lies in plane(v, a, b): nothing when the receiver is
                // strictly on one side of it (decided exactly on the input points,
                // before any construction).
                if (cx.planeMisses(vid, e.a, e.b, rec)) return;
                const Point3& a = s.points[e.a];
                const Point3& b = s.points[e.b];
                const Vector3 n = cross(a - v, b - v);
                if (n == CGAL::NULL_VECTOR) return;
                CurveGenerators gen;
                gen.light = light;
                gen.lightVertex = vid;
                gen.occluder = oid;
                gen.occluderEdge = eid;
                addWedge(v, n, {{cross(n, a - v), v}, {cross(b - v, n), v}, {cross(b - a, n), a}},
                         EdgeType::EV, gen, into, tally, {{vid, e.a}, {vid, e.b}, {e.a, e.b}});
            });
    }
}

void EventPass::veCurves() {
    // VE: light edge q1q2, occluder vertex w. Wedge w + cone(w - q1, w - q2).
    for (size_t i = 0; i < lit.edges.size(); ++i) {
        const int leid = lit.edges[i];
        const Edge& le = s.edges[leid];
        const Point3& q1 = s.points[le.a];
        const Point3& q2 = s.points[le.b];
        if (cx.side(receiver, le.a) <= 0 && cx.side(receiver, le.b) <= 0) continue;
        forEachInOrder(
            vertices.size(), 64, out, counters, poller,
            [&](size_t k, std::vector<Curve>& into, EventCounters& tally, Poller& ticker) {
                const auto& [w_id, oid] = vertices[k];
                ticker.tick();
                // The wedge lies in plane(q1, q2, w).
                if (cx.planeMisses(le.a, le.b, w_id, rec)) return;
                bool generates = false;
                for (int eid : s.vertexEdges[w_id])
                    if (cx.silhouette(s.edges[eid], {le.a, le.b})) {
                        generates = true;
                        break;
                    }
                if (!generates) return;
                const Point3& w = s.points[w_id];
                const Vector3 d1 = w - q1, d2 = w - q2;
                const Vector3 n = cross(d1, d2);
                if (n == CGAL::NULL_VECTOR) return;
                CurveGenerators gen;
                gen.light = light;
                gen.lightEdge = leid;
                gen.occluder = oid;
                gen.occluderVertex = w_id;
                addWedge(w, n, {{cross(d2, n), w}, {cross(n, d1), w}}, EdgeType::VE, gen, into,
                         tally, {{le.b, w_id}, {le.a, w_id}});
            });
    }
}

void EventPass::collectSilhouettes() {
    // Generators of occluder-occluder events: edges and vertices that are silhouettes from some
    // point of the light (its vertices span it, and sides are linear, so the test is exact).
    for (int v : lit.vertices) lightD.push_back(s.pointsD[v]);
    for (const auto& [eid, oid] : edges)
        if (cx.silhouette(s.edges[eid], lit.vertices)) silEdges.emplace_back(eid, oid);
    for (const auto& [wid, oid] : vertices)
        for (int eid : s.vertexEdges[wid])
            if (cx.silhouette(s.edges[eid], lit.vertices)) {
                silVertices.push_back(wid);
                break;
            }
}

void EventPass::occluderOccluderCurves() {
    // Occluder-occluder EV: occluder vertex w and edge ab of another occluder. The critical
    // lines pass through w and ab and meet the light in the segment [l1, l2] where the plane
    // (w, a, b) cuts it. Either ab is nearer the light (the lines from the light through ab
    // graze w: the trace is the cone at w opposite to ab's part in front of the light), or w is
    // (the lines from the light through w graze ab: the trace lies beyond ab, in the cone at w
    // spanned by ab). Pruned in double first: w must lie in ab's shadow box, or ab meet w's.
    {
        // Both generators lie on a line from the light to the receiver: in the hull of both.
        std::vector<std::array<double, 3>> shaftPoints = hullPoints(s, rec);
        shaftPoints.insert(shaftPoints.end(), lightD.begin(), lightD.end());
        const HullD hull = HullD::of(shaftPoints, s.bounds.diagonal());
        std::vector<int> inShaft;
        for (int wid : silVertices)
            if (hull.meets(s.pointsD[wid], s.pointsD[wid])) inShaft.push_back(wid);
        silVertices = std::move(inShaft);
        std::vector<Box3> vertexShadow, vertexPoint;
        for (int wid : silVertices) {
            vertexShadow.push_back(shadowBox(s, rec, lightD, {s.pointsD[wid]}));
            Box3 p;
            p.add(s.pointsD[wid]);
            vertexPoint.push_back(p);
        }
        // The vertices near each edge come from two box trees rather than a scan of all of
        // them; merged in increasing index, they are visited in the order of the scan.
        const BoxTree pointTree(std::move(vertexPoint)), shadowTree(vertexShadow);
        forEachInOrder(
            silEdges.size(), 16, out, counters, poller,
            [&](size_t item, std::vector<Curve>& into, EventCounters& tally, Poller& ticker) {
                const auto& [eid, oid] = silEdges[item];
                const Edge& e = s.edges[eid];
                if (!hull.meets(s.pointsD[e.a], s.pointsD[e.b])) return;
                std::vector<int> near;
                const Point3& a = s.points[e.a];
                const Point3& b = s.points[e.b];
                const Box3 edgeShadow = shadowBox(s, rec, lightD, {s.pointsD[e.a], s.pointsD[e.b]});
                Box3 edgeBox;
                edgeBox.add(s.pointsD[e.a]);
                edgeBox.add(s.pointsD[e.b]);
                {
                    const std::vector<int> byEdge = pointTree.query(edgeShadow);
                    const std::vector<int> byVertex = shadowTree.query(edgeBox.padded());
                    near.clear();
                    std::set_union(byEdge.begin(), byEdge.end(), byVertex.begin(), byVertex.end(),
                                   std::back_inserter(near));
                }
                for (const int k : near) {
                    const int wid = silVertices[k];
                    if (wid == e.a || wid == e.b) continue;
                    ticker.tick();
                    // Another occluder: w on a face of ab would make the plane that face's own.
                    bool sameFace = false;
                    for (int pid : e.polygons) sameFace |= hasVertex(s.polygons[pid], wid);
                    if (sameFace) continue;
                    // The curve lies in plane(w, a, b): nothing when the receiver misses it.
                    if (cx.planeMisses(wid, e.a, e.b, rec)) continue;
                    const Point3& w = s.points[wid];
                    if (!cx.silhouette(e, {wid})) continue;
                    bool vertexSil = false;
                    for (int we : s.vertexEdges[wid])
                        if (cx.silhouette(s.edges[we], {e.a, e.b})) {
                            vertexSil = true;
                            break;
                        }
                    if (!vertexSil) continue;
                    ++tally.occluderPairs;
                    const Vector3 n = cross(a - w, b - w);
                    if (n == CGAL::NULL_VECTOR) continue;
                    int above = 0, below = 0;
                    for (int q : lit.vertices) {
                        // sign((q - w) . ((a - w) x (b - w))), on the input points
                        const int sg = cx.orientation(wid, e.a, e.b, q);
                        above += sg > 0;
                        below += sg < 0;
                    }
                    if (above == int(lit.vertices.size()) || below == int(lit.vertices.size()))
                        continue;
                    auto inter = CGAL::intersection(Plane3(w, n), lit.plane);
                    const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
                    if (!line) continue;
                    const Point3 lp = line->point(0);
                    const Vector3 ld = line->to_vector();
                    CurveGenerators gen;
                    gen.light = light;
                    gen.occluder = oid;
                    gen.occluderVertex = wid;
                    gen.occluderEdge = eid;
                    const std::pair<int, int> none(-1, -1);
                    for (const auto& [u0, u1] : clipLineToPolygon(lit.outline, lit.proj.project(lp),
                                                                  lit.proj.project(ld))) {
                        const Point3 l1 = lp + u0 * ld, l2 = lp + u1 * ld;
                        // ab nearer the light: its part strictly in front of the light's plane.
                        const FT da = lit.plane.a() * a.x() + lit.plane.b() * a.y() +
                                      lit.plane.c() * a.z() + lit.plane.d();
                        const FT db = lit.plane.a() * b.x() + lit.plane.b() * b.y() +
                                      lit.plane.c() * b.z() + lit.plane.d();
                        if (CGAL::sign(da) > 0 || CGAL::sign(db) > 0) {
                            const Point3 cut = a + (da / (da - db)) * (b - a);
                            const Point3 a1 = CGAL::sign(da) > 0 ? a : cut;
                            const Point3 b1 = CGAL::sign(db) > 0 ? b : cut;
                            if (a1 != b1) {
                                std::vector<HalfSpace> hs;
                                // The lines from w through a and b, where a1, b1 are those.
                                const std::pair<int, int> ka =
                                    CGAL::sign(da) > 0 ? std::pair(wid, e.a) : none;
                                const std::pair<int, int> kb =
                                    CGAL::sign(db) > 0 ? std::pair(wid, e.b) : none;
                                const bool swapped = addCone(hs, w, n, w - a1, w - b1);
                                addCone(hs, w, n, w - l1, w - l2);
                                addWedge(w, n, hs, EdgeType::EV, gen, into, tally,
                                         {swapped ? kb : ka, swapped ? ka : kb, none, none});
                            }
                        }
                        // w nearer the light: beyond ab.
                        std::vector<HalfSpace> hs;
                        const bool swapped = addCone(hs, w, n, a - w, b - w);
                        addCone(hs, w, n, w - l1, w - l2);
                        hs.emplace_back(cross(b - a, n), a);
                        const std::pair<int, int> ka(wid, e.a), kb(wid, e.b);
                        addWedge(w, n, hs, EdgeType::EV, gen, into, tally,
                                 {swapped ? kb : ka, swapped ? ka : kb, none, none, {e.a, e.b}});
                    }
                }
            });
    }
}

void EventPass::facePlaneCurves() {
    // Face plane: where the receiver crosses the plane P of an occluder face f that cuts the
    // light, f is seen edge-on and the occluder's silhouette swaps f's near and far edges; the
    // solid angle f hides grows with |distance to P|, so the irradiance has a kink (D1). In P
    // this is 2D visibility: x on the line P ∩ plane(receiver) is on the event where some
    // segment from x to the light's chord P ∩ light passes through f. That changes only where x
    // crosses the line through a vertex of f and a chord end, or enters f (a contact, D0): test
    // the midpoint of each piece between those parameters. Typed EV; see CurveGenerators.
    forEachInOrder(
        occluders.size(), 16, out, counters, poller,
        [&](size_t item, std::vector<Curve>& into, EventCounters& tally, Poller&) {
            const int fid = occluders[item];
            const Polygon& f = s.polygons[fid];
            // The curve lies in f's plane: nothing when the receiver is strictly on one side.
            if (cx.planeMisses(fid, rec)) return;
            if (CGAL::cross_product(f.plane.orthogonal_vector(), rec.plane.orthogonal_vector()) ==
                CGAL::NULL_VECTOR)
                return;
            // Cheap before exact: some light vertex strictly on each side of P, and the face's
            // shadow volume reaching the receiver (the event's points are on lines from the light
            // through f, beyond it).
            bool pos = false, neg = false;
            for (int v : lit.vertices) {
                const int sd = cx.side(fid, v);
                pos |= sd > 0;
                neg |= sd < 0;
            }
            if (!pos || !neg) return;
            if (!shadowBox(s, rec, lightD, hullPoints(s, f)).overlaps(rec.box.padded())) return;
            const auto chords = facePlaneChords(s, rec, lit, f);
            if (chords.empty()) return;
            auto inter = CGAL::intersection(f.plane, rec.plane);
            const Line3* line = inter ? boost::get<Line3>(&*inter) : nullptr;
            if (!line) return;
            const Point3 p3 = line->point(0);
            const Vector3 d3 = line->to_vector();
            Range r;
            const Vector3 nl = lit.plane.orthogonal_vector();
            r.require((p3 - lit.plane.point()) * nl, d3 * nl, 0);  // in front of the light
            std::vector<std::pair<FT, int>> clip;
            const auto allowed = intersect(
                clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3), &clip),
                r);
            if (allowed.empty()) return;
            ++tally.facePlanes;
            std::vector<FT> us;
            for (const auto& [u0, u1] : allowed) {
                us.push_back(u0);
                us.push_back(u1);
            }
            for (const auto& [u0, u1] :
                 clipLineToPolygon(f.outline, f.proj.project(p3), f.proj.project(d3))) {
                us.push_back(u0);
                us.push_back(u1);
            }
            // x = p3 + u d3 on the line through vertex w and chord end l: (w - l) x (x - l) . nf =
            // 0.
            const Vector3 nf = f.plane.orthogonal_vector();
            for (const auto& chord : chords)
                for (const Point3* l : {&chord.first, &chord.second})
                    for (int wid : f.vertices) {
                        const Vector3 wl = s.points[wid] - *l;
                        const FT b = CGAL::cross_product(wl, d3) * nf;
                        if (CGAL::sign(b) == CGAL::ZERO) continue;
                        us.push_back(-(CGAL::cross_product(wl, p3 - *l) * nf) / b);
                    }
            std::sort(us.begin(), us.end());
            us.erase(std::unique(us.begin(), us.end()), us.end());
            std::vector<Interval> pieces;
            for (size_t i = 0; i + 1 < us.size(); ++i) {
                const FT mid = (us[i] + us[i + 1]) / 2;
                bool in = false;
                for (const auto& [u0, u1] : allowed) in |= u0 <= mid && mid <= u1;
                if (!in || !facePlanePoint(f, p3 + mid * d3, chords)) continue;
                if (!pieces.empty() && pieces.back().second == us[i])
                    pieces.back().second = us[i + 1];
                else
                    pieces.emplace_back(us[i], us[i + 1]);
            }
            CurveGenerators gen;
            gen.light = light;
            gen.occluder = fid;
            gen.occluderEdge = f.edges[0];
            PieceEnds ends;
            ends.line = planeLine(rec.proj, f.proj);
            const std::vector<ChartLine> lightLine{planeLine(rec.proj, lit.proj)};
            ends.range = &r;
            ends.rangeLines = &lightLine;
            ends.clip = &clip;
            emitPieces(rec, p3, d3, pieces, EdgeType::EV, gen, into, ends);
        });
}

}  // namespace

std::vector<Curve> criticalCurves(const EventContext& cx, int receiver, int light,
                                  EventCounters& counters, const EventOptions& options) {
    EventPass pass(cx, receiver, light, counters, options);
    if (!pass.faceEachOther()) return {};
    pass.lightPlaneCut();
    if (!pass.cullOccluders()) return std::move(pass.out);
    pass.collectCandidates();
    pass.evCurves();
    pass.veCurves();
    pass.collectSilhouettes();
    pass.occluderOccluderCurves();
    pass.facePlaneCurves();
    eeeCurves(cx, receiver, light, pass.silEdges, options, counters, pass.out);
    eeeOccluderCurves(cx, receiver, light, pass.silEdges, options, counters, pass.out);
    return std::move(pass.out);
}

}  // namespace dmesh::exact
