#include "critical_curves.h"

#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <optional>
#include <set>

namespace dmesh::exact {

namespace {

using Interval = std::pair<FT, FT>;

/// A parameter range on a line, possibly unbounded on either side.
struct Range {
    std::optional<FT> lo, hi;  // nullopt: unbounded
    bool empty = false;

    /// Restricts to {u : f0 + u f1 >= 0}.
    void require(const FT& f0, const FT& f1) {
        if (empty) return;
        const CGAL::Sign s1 = CGAL::sign(f1);
        if (s1 == CGAL::ZERO) {
            if (CGAL::sign(f0) == CGAL::NEGATIVE) empty = true;
            return;
        }
        const FT u = -f0 / f1;
        if (s1 == CGAL::POSITIVE) {
            if (!lo || *lo < u) lo = u;
        } else {
            if (!hi || u < *hi) hi = u;
        }
        if (lo && hi && *hi < *lo) empty = true;
    }
};

std::vector<Interval> intersect(const std::vector<Interval>& a, const Range& r) {
    std::vector<Interval> out;
    if (r.empty) return out;
    for (const auto& [u0, u1] : a) {
        FT lo = (r.lo && u0 < *r.lo) ? *r.lo : u0;
        FT hi = (r.hi && *r.hi < u1) ? *r.hi : u1;
        if (lo < hi) out.emplace_back(lo, hi);
    }
    return out;
}

std::vector<Interval> intersect(const std::vector<Interval>& a, const std::vector<Interval>& b) {
    std::vector<Interval> out;
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        FT lo = CGAL::max(a[i].first, b[j].first);
        FT hi = CGAL::min(a[i].second, b[j].second);
        if (lo < hi) out.emplace_back(lo, hi);
        if (a[i].second < b[j].second)
            ++i;
        else
            ++j;
    }
    return out;
}

bool onBoundary(const std::vector<Point2>& outline, const Point2& p) {
    return CGAL::bounded_side_2(outline.begin(), outline.end(), p, K()) == CGAL::ON_BOUNDARY;
}

/// Adds the pieces [u0,u1] of the line p3 + u d3 as curves in the receiver's chart.
void emitPieces(const Polygon& rec, const Point3& p3, const Vector3& d3,
                const std::vector<Interval>& pieces, EdgeType type, const CurveGenerators& gen,
                std::vector<Curve>& out) {
    const Point2 p = rec.proj.project(p3);
    const Vector2 d = rec.proj.project(d3);
    for (const auto& [u0, u1] : pieces) {
        Curve c;
        c.type = type;
        c.gen = gen;
        c.points = {p + u0 * d, p + u1 * d};
        out.push_back(std::move(c));
    }
}

bool allOnPlane(const ExactScene& s, const Polygon& poly, const Plane3& pl) {
    for (int v : poly.vertices)
        if (!pl.has_on(s.points[v])) return false;
    return true;
}

bool anyStrictlyInFront(const ExactScene& s, const Polygon& poly, const Polygon& of) {
    for (int v : poly.vertices)
        if (side(of, s.points[v]) > 0) return true;
    return false;
}

/// Silhouette test of an edge as seen from the light point(s) `from` (one point: a vertex; two:
/// an edge, decided conservatively: not a silhouette only if every face of the edge keeps one
/// strict side for both end points and all faces agree).
bool isSilhouette(const ExactScene& s, const Edge& e, std::initializer_list<const Point3*> from) {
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

}  // namespace

std::vector<Interval> clipLineToPolygon(const std::vector<Point2>& outline, const Point2& p,
                                        const Vector2& d) {
    std::vector<FT> us;
    const size_t n = outline.size();
    const Point2 q = p + d;
    const FT dd = d * d;
    for (size_t i = 0; i < n; ++i) {
        const Point2& a = outline[i];
        const Point2& b = outline[(i + 1) % n];
        const CGAL::Orientation oa = CGAL::orientation(p, q, a);
        const CGAL::Orientation ob = CGAL::orientation(p, q, b);
        if (oa == CGAL::COLLINEAR) us.push_back(((a - p) * d) / dd);
        if (oa != CGAL::COLLINEAR && ob != CGAL::COLLINEAR && oa != ob) {
            // Proper crossing: solve p + u d = a + t (b - a) for u.
            const Vector2 e = b - a;
            const Vector2 ap = a - p;
            const FT den = d.x() * e.y() - d.y() * e.x();
            us.push_back((ap.x() * e.y() - ap.y() * e.x()) / den);
        }
    }
    std::sort(us.begin(), us.end());
    us.erase(std::unique(us.begin(), us.end()), us.end());
    std::vector<Interval> out;
    for (size_t i = 0; i + 1 < us.size(); ++i) {
        const Point2 mid = p + ((us[i] + us[i + 1]) / 2) * d;
        if (CGAL::bounded_side_2(outline.begin(), outline.end(), mid, K()) == CGAL::ON_UNBOUNDED_SIDE)
            continue;
        if (!out.empty() && out.back().second == us[i])
            out.back().second = us[i + 1];
        else
            out.emplace_back(us[i], us[i + 1]);
    }
    return out;
}

Contacts contactCurves(const ExactScene& s, int receiver) {
    const Polygon& rec = s.polygons[receiver];
    Contacts result;
    std::vector<Curve> raw;
    for (int oid : s.tree.query(rec.box.padded())) {
        if (oid == receiver) continue;
        const Polygon& occ = s.polygons[oid];
        CurveGenerators gen;
        gen.occluder = oid;
        if (allOnPlane(s, occ, rec.plane)) {
            // Coplanar overlap: the other polygon's edges, clipped to the receiver, bound it.
            const bool opposite = CGAL::sign(rec.plane.orthogonal_vector() *
                                             occ.plane.orthogonal_vector()) < 0;
            const bool onTop = opposite || (occ.light && !rec.light) ||
                               (occ.light == rec.light && oid < receiver);
            if (onTop) result.coveredBy.push_back(oid);
            for (size_t i = 0; i < occ.vertices.size(); ++i) {
                const Point3& a = s.points[occ.vertices[i]];
                const Point3& b = s.points[occ.vertices[(i + 1) % occ.vertices.size()]];
                const Point2 a2 = rec.proj.project(a);
                const Vector2 d2 = rec.proj.project(b - a);
                auto pieces = intersect(clipLineToPolygon(rec.outline, a2, d2),
                                        std::vector<Interval>{{FT(0), FT(1)}});
                emitPieces(rec, a, b - a, pieces, EdgeType::D0, gen, raw);
            }
            continue;
        }
        if (!anyStrictlyInFront(s, occ, rec)) continue;
        auto inter = CGAL::intersection(rec.plane, occ.plane);
        if (!inter) continue;
        const Line3* line = boost::get<Line3>(&*inter);
        if (!line) continue;
        const Point3 p3 = line->point(0);
        const Vector3 d3 = line->to_vector();
        auto inRec = clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3));
        if (inRec.empty()) continue;
        auto inOcc = clipLineToPolygon(occ.outline, occ.proj.project(p3), occ.proj.project(d3));
        emitPieces(rec, p3, d3, intersect(inRec, inOcc), EdgeType::D0, gen, raw);
    }
    // Drop pieces along the receiver's boundary, and exact duplicates (a cube's bottom face and
    // its side faces give the same footprint segments).
    std::set<std::pair<Point2, Point2>> seen;
    for (auto& c : raw) {
        const Point2 mid = CGAL::midpoint(c.points.front(), c.points.back());
        if (onBoundary(rec.outline, mid)) continue;
        auto key = std::minmax(c.points.front(), c.points.back());
        if (!seen.insert({key.first, key.second}).second) continue;
        result.curves.push_back(std::move(c));
    }
    return result;
}

std::vector<Curve> criticalCurves(const ExactScene& s, int receiver, int light,
                                  EventCounters& counters) {
    std::vector<Curve> out;
    const Polygon& rec = s.polygons[receiver];
    const Polygon& lit = s.polygons[light];
    // The receiver must see some of the light's front.
    bool lightInFront = false;
    for (int v : lit.vertices) lightInFront |= side(rec, s.points[v]) > 0;
    bool recInFront = false;
    for (int v : rec.vertices) recInFront |= side(lit, s.points[v]) > 0;
    if (!lightInFront || !recInFront) return out;

    // Where the light's own plane cuts the receiver, the light turns its back on the receiver's
    // points beyond: the cosine at the light falls to zero there with a jump in the derivative
    // of the irradiance (D1), with or without occluders. Typed EV, with no vertex or occluder.
    {
        bool behind = false, front = false;
        for (int v : rec.vertices) {
            const int sd = side(lit, s.points[v]);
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
                auto pieces = intersect(
                    clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3)), unbounded);
                CurveGenerators gen;
                gen.light = light;
                emitPieces(rec, p3, d3, pieces, EdgeType::EV, gen, out);
            }
        }
    }

    // Shaft culling: occluders must meet the box of light and receiver and lie partly strictly
    // in front of both planes (every blocking point is between a receiver point and the light).
    Box3 shaft = rec.box;
    shaft.add(lit.box);
    std::vector<int> occluders;
    for (int oid : s.tree.query(shaft.padded())) {
        if (oid == receiver || oid == light) continue;
        const Polygon& occ = s.polygons[oid];
        if (!anyStrictlyInFront(s, occ, rec) || !anyStrictlyInFront(s, occ, lit)) continue;
        occluders.push_back(oid);
    }
    counters.occluders += long(occluders.size());
    if (occluders.empty()) return out;

    // Candidate occluder edges and vertices (welded ids, each once), with one owning polygon.
    std::vector<std::pair<int, int>> edges, vertices;  // (id, polygon)
    {
        std::set<int> seenE, seenV;
        for (int oid : occluders)
            for (size_t i = 0; i < s.polygons[oid].edges.size(); ++i) {
                const int eid = s.polygons[oid].edges[i];
                const Edge& e = s.edges[eid];
                const Point3& a = s.points[e.a];
                const Point3& b = s.points[e.b];
                // Edges in the receiver plane are contacts (D0); edges that are not strictly in
                // front of both the light and the receiver somewhere cannot block.
                if (rec.plane.has_on(a) && rec.plane.has_on(b)) continue;
                if (side(lit, a) <= 0 && side(lit, b) <= 0) continue;
                if (side(rec, a) <= 0 && side(rec, b) <= 0) continue;
                if (seenE.insert(eid).second) edges.emplace_back(eid, oid);
                for (int w : {e.a, e.b})
                    if (side(lit, s.points[w]) > 0 && side(rec, s.points[w]) > 0 &&
                        seenV.insert(w).second)
                        vertices.emplace_back(w, oid);
            }
    }

    const Vector3 nl = lit.plane.orthogonal_vector();
    const Point3 l0 = lit.plane.point();
    auto addWedge = [&](const Point3& apex, const Vector3& n, const std::vector<std::pair<Vector3, Point3>>& halfspaces,
                        EdgeType type, const CurveGenerators& gen) {
        // The wedge lies in plane(apex, n); its trace on the receiver plane is a line.
        const Plane3 wedgePlane(apex, n);
        if (CGAL::cross_product(n, rec.plane.orthogonal_vector()) == CGAL::NULL_VECTOR) return;
        auto inter = CGAL::intersection(wedgePlane, rec.plane);
        if (!inter) return;
        const Line3* line = boost::get<Line3>(&*inter);
        if (!line) return;
        ++counters.wedges;
        const Point3 p3 = line->point(0);
        const Vector3 d3 = line->to_vector();
        Range r;
        for (const auto& [c, o] : halfspaces) r.require((p3 - o) * c, d3 * c);
        r.require((p3 - l0) * nl, d3 * nl);  // in front of the light
        if (r.empty) return;
        auto pieces =
            intersect(clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3)), r);
        emitPieces(rec, p3, d3, pieces, type, gen, out);
    };

    // EV: light vertex v, occluder edge ab. Wedge {v + t (p - v) : p in ab, t >= 1}.
    for (size_t i = 0; i < lit.vertices.size(); ++i) {
        const int vid = lit.vertices[i];
        const Point3& v = s.points[vid];
        if (side(rec, v) <= 0) continue;
        for (const auto& [eid, oid] : edges) {
            const Edge& e = s.edges[eid];
            if (!isSilhouette(s, e, {&v})) continue;
            const Point3& a = s.points[e.a];
            const Point3& b = s.points[e.b];
            const Vector3 n = CGAL::cross_product(a - v, b - v);
            if (n == CGAL::NULL_VECTOR) continue;
            CurveGenerators gen;
            gen.light = light;
            gen.lightVertex = vid;
            gen.occluder = oid;
            gen.occluderEdge = eid;
            addWedge(v, n,
                     {{CGAL::cross_product(n, a - v), v},
                      {CGAL::cross_product(b - v, n), v},
                      {CGAL::cross_product(b - a, n), a}},
                     EdgeType::EV, gen);
        }
    }
    // VE: light edge q1q2, occluder vertex w. Wedge w + cone(w - q1, w - q2).
    for (size_t i = 0; i < lit.edges.size(); ++i) {
        const int leid = lit.edges[i];
        const Edge& le = s.edges[leid];
        const Point3& q1 = s.points[le.a];
        const Point3& q2 = s.points[le.b];
        if (side(rec, q1) <= 0 && side(rec, q2) <= 0) continue;
        for (const auto& [w_id, oid] : vertices) {
            bool generates = false;
            for (int eid : s.vertexEdges[w_id])
                if (isSilhouette(s, s.edges[eid], {&q1, &q2})) {
                    generates = true;
                    break;
                }
            if (!generates) continue;
            const Point3& w = s.points[w_id];
            const Vector3 d1 = w - q1, d2 = w - q2;
            const Vector3 n = CGAL::cross_product(d1, d2);
            if (n == CGAL::NULL_VECTOR) continue;
            CurveGenerators gen;
            gen.light = light;
            gen.lightEdge = leid;
            gen.occluder = oid;
            gen.occluderVertex = w_id;
            addWedge(w, n, {{CGAL::cross_product(d2, n), w}, {CGAL::cross_product(n, d1), w}},
                     EdgeType::VE, gen);
        }
    }
    return out;
}

namespace {

/// True when the open segment (a, b) passes through the interior of polygon `poly`.
bool crossesPolygon(const Polygon& poly, const Point3& a, const Point3& b) {
    const CGAL::Oriented_side sa = poly.plane.oriented_side(a), sb = poly.plane.oriented_side(b);
    if (sa == CGAL::ON_ORIENTED_BOUNDARY || sb == CGAL::ON_ORIENTED_BOUNDARY || sa == sb) return false;
    auto inter = CGAL::intersection(poly.plane, Segment3(a, b));
    if (!inter) return false;
    const Point3* p = boost::get<Point3>(&*inter);
    if (!p) return false;
    return CGAL::bounded_side_2(poly.outline.begin(), poly.outline.end(), poly.proj.project(*p), K()) ==
           CGAL::ON_BOUNDED_SIDE;
}

bool blocked(const ExactScene& s, const Point3& a, const Point3& b, int receiver, int light,
             const std::vector<int>& generators) {
    Box3 box;
    box.add(std::array<double, 3>{CGAL::to_double(a.x()), CGAL::to_double(a.y()), CGAL::to_double(a.z())});
    box.add(std::array<double, 3>{CGAL::to_double(b.x()), CGAL::to_double(b.y()), CGAL::to_double(b.z())});
    for (int c : s.tree.query(box.padded())) {
        if (c == receiver || c == light) continue;
        if (std::find(generators.begin(), generators.end(), c) != generators.end()) continue;
        if (crossesPolygon(s.polygons[c], a, b)) return true;
    }
    return false;
}

double length3(const Point3& a, const Point3& b) {
    return std::sqrt(CGAL::to_double(CGAL::squared_distance(a, b)));
}

}  // namespace

std::vector<Curve> clipHiddenCurves(const ExactScene& s, int receiver, std::vector<Curve> curves,
                                    double& removedLength, double& totalLength) {
    const Polygon& rec = s.polygons[receiver];
    struct Seg {
        Segment2 seg;
        CGAL::Bbox_2 box;
    };
    std::vector<Seg> all;
    for (const auto& c : curves)
        for (size_t i = 0; i + 1 < c.points.size(); ++i) {
            Segment2 sg(c.points[i], c.points[i + 1]);
            all.push_back({sg, sg.bbox()});
        }
    std::vector<Curve> out;
    for (auto& c : curves) {
        const bool ev = c.type == EdgeType::EV && c.gen.lightVertex >= 0;
        const bool ve = c.type == EdgeType::VE && c.gen.lightEdge >= 0 && c.gen.occluderVertex >= 0;
        if (!ev && !ve) {
            out.push_back(std::move(c));
            continue;
        }
        // Polygons allowed on the critical line: those holding the occluder edge or vertex.
        std::vector<int> generators;
        if (ev) {
            generators = s.edges[c.gen.occluderEdge].polygons;
        } else {
            for (int eid : s.vertexEdges[c.gen.occluderVertex])
                for (int p : s.edges[eid].polygons) generators.push_back(p);
        }
        Curve current;
        current.type = c.type;
        current.gen = c.gen;
        auto flush = [&] {
            if (current.points.size() >= 2) out.push_back(current);
            current.points.clear();
        };
        for (size_t i = 0; i + 1 < c.points.size(); ++i) {
            const Point2& p = c.points[i];
            const Point2& q = c.points[i + 1];
            const Segment2 sg(p, q);
            const CGAL::Bbox_2 bb = sg.bbox();
            // Cut points: crossings with every other curve segment.
            std::vector<Point2> cuts{p, q};
            for (const auto& o : all) {
                if (!CGAL::do_overlap(bb, o.box)) continue;
                if (o.seg == sg || o.seg == sg.opposite()) continue;
                auto inter = CGAL::intersection(sg, o.seg);
                if (!inter) continue;
                if (const Point2* x = boost::get<Point2>(&*inter)) cuts.push_back(*x);
            }
            std::sort(cuts.begin(), cuts.end(), [&](const Point2& a, const Point2& b) {
                return CGAL::compare_distance_to_point(p, a, b) == CGAL::SMALLER;
            });
            cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
            for (size_t k = 0; k + 1 < cuts.size(); ++k) {
                const Point2 mid = CGAL::midpoint(cuts[k], cuts[k + 1]);
                const Point3 m = rec.proj.lift(mid);
                bool hidden = false;
                if (ev) {
                    hidden = blocked(s, m, s.points[c.gen.lightVertex], receiver, c.gen.light, generators);
                } else {
                    const Edge& le = s.edges[c.gen.lightEdge];
                    const Point3& w = s.points[c.gen.occluderVertex];
                    auto inter = CGAL::intersection(Line3(m, w), Line3(s.points[le.a], s.points[le.b]));
                    const Point3* lq = inter ? boost::get<Point3>(&*inter) : nullptr;
                    hidden = lq && blocked(s, m, *lq, receiver, c.gen.light, generators);
                }
                const double len = length3(rec.proj.lift(cuts[k]), rec.proj.lift(cuts[k + 1]));
                totalLength += len;
                if (hidden) {
                    removedLength += len;
                    flush();
                    continue;
                }
                if (current.points.empty()) current.points.push_back(cuts[k]);
                current.points.push_back(cuts[k + 1]);
            }
        }
        flush();
    }
    return out;
}

}  // namespace dmesh::exact
