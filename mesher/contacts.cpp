// D0 contact curves: where polygons touch or cross a receiver; see critical_curves.h.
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

namespace {

/// D0 pieces on one line that overlap without being equal (the edge of a merged face against
/// the same edge split where a third polygon meets it) are cut at each other's end points and
/// every part is kept once, with the generators and direction of the first piece covering it:
/// the union of the pieces, as the unmerged faces gave it. Pieces that overlap no other stay
/// as they are, where they are.
/// The pieces on each line, each list in increasing index, the lists by their first index: the
/// pieces j >= i on the line of piece i, for the first i of every line (a scan of all pairs
/// with exact collinearity tests gives the same lists). Lines are keyed by their exact equation
/// a x + b y + c = 0 scaled to a leading 1, in a map: O(n log n) instead of O(n^2) tests.
std::vector<std::vector<size_t>> piecesByLine(const std::vector<Curve>& pieces) {
    std::vector<std::vector<size_t>> lines;
    for (const Curve& c : pieces)
        if (c.points.front() == c.points.back()) {
            // A piece of one point is collinear with every line: group as the scan of all
            // pairs does (never seen: contact pieces have positive length).
            std::vector<char> done(pieces.size(), 0);
            for (size_t i = 0; i < pieces.size(); ++i) {
                if (done[i]) continue;
                const Point2& p = pieces[i].points.front();
                const Point2& q = pieces[i].points.back();
                std::vector<size_t> line;
                for (size_t j = i; j < pieces.size(); ++j)
                    if (!done[j] && CGAL::collinear(p, q, pieces[j].points.front()) &&
                        CGAL::collinear(p, q, pieces[j].points.back())) {
                        line.push_back(j);
                        done[j] = 1;
                    }
                lines.push_back(std::move(line));
            }
            return lines;
        }
    struct Key {
        FT b, c;
        bool vertical;  ///< x = -c (a = 1, b = 0 form with no y term): keyed apart
    };
    auto less = [](const Key& x, const Key& y) {
        if (x.vertical != y.vertical) return x.vertical < y.vertical;
        const CGAL::Comparison_result cb = CGAL::compare(x.b, y.b);
        if (cb != CGAL::EQUAL) return cb == CGAL::SMALLER;
        return CGAL::compare(x.c, y.c) == CGAL::SMALLER;
    };
    std::map<Key, size_t, decltype(less)> lineOf(less);
    for (size_t i = 0; i < pieces.size(); ++i) {
        const Point2& p = pieces[i].points.front();
        const Point2& q = pieces[i].points.back();
        // The line through p and q: (py - qy) x + (qx - px) y + (px qy - qx py) = 0.
        const FT a = p.y() - q.y(), b = q.x() - p.x();
        const FT c = p.x() * q.y() - q.x() * p.y();
        Key key;
        if (CGAL::sign(b) != CGAL::ZERO) {
            key = {a / b, c / b, false};  // y + (a/b) x + c/b = 0
        } else {
            key = {FT(0), c / a, true};  // x + c/a = 0
        }
        const auto [it, fresh] = lineOf.emplace(std::move(key), lines.size());
        if (fresh) lines.emplace_back();
        lines[it->second].push_back(i);
    }
    return lines;
}

std::vector<Curve> uniteCollinear(std::vector<Curve> pieces) {
    std::vector<std::vector<Curve>> slots(pieces.size());  // what replaces each piece
    for (const std::vector<size_t>& line : piecesByLine(pieces)) {
        const size_t i = line.front();
        const Point2 p = pieces[i].points.front(), q = pieces[i].points.back();
        const Vector2 d = q - p;
        auto at = [&](const Point2& x) { return (x - p) * d; };  // increasing along the line
        std::vector<std::pair<FT, FT>> spans;
        for (size_t j : line) {
            const FT a = at(pieces[j].points.front()), b = at(pieces[j].points.back());
            spans.emplace_back(CGAL::min(a, b), CGAL::max(a, b));
        }
        std::sort(spans.begin(), spans.end());
        bool overlap = false;
        for (size_t k = 1; k < spans.size() && !overlap; ++k)
            overlap = spans[k].first < spans[k - 1].second;
        if (!overlap) {
            for (size_t j : line) slots[j].push_back(std::move(pieces[j]));
            continue;
        }
        std::vector<std::pair<FT, Point2>> ends;
        for (size_t j : line)
            for (const Point2* x : {&pieces[j].points.front(), &pieces[j].points.back()})
                ends.emplace_back(at(*x), *x);
        std::sort(ends.begin(), ends.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        ends.erase(std::unique(ends.begin(), ends.end(),
                               [](const auto& a, const auto& b) { return a.first == b.first; }),
                   ends.end());
        for (size_t k = 0; k + 1 < ends.size(); ++k) {
            const FT mid = (ends[k].first + ends[k + 1].first) / 2;
            for (size_t j : line) {
                const FT a = at(pieces[j].points.front()), b = at(pieces[j].points.back());
                if (mid < CGAL::min(a, b) || CGAL::max(a, b) < mid) continue;
                Curve c;
                c.type = pieces[j].type;
                c.gen = pieces[j].gen;
                c.points = {ends[k].second, ends[k + 1].second};
                if (b < a) std::swap(c.points[0], c.points[1]);
                slots[i].push_back(std::move(c));
                break;
            }
        }
    }
    std::vector<Curve> out;
    for (auto& slot : slots)
        for (auto& c : slot) out.push_back(std::move(c));
    return out;
}

}  // namespace

namespace {

/// The polygons covering a receiver, in the order found (joined in chunk order).
struct Covers {
    std::vector<int> ids;
    Covers& operator+=(const Covers& o) {
        ids.insert(ids.end(), o.ids.begin(), o.ids.end());
        return *this;
    }
};

}  // namespace

Contacts contactCurves(const ExactScene& s, int receiver) {
    const Polygon& rec = s.polygons[receiver];
    Contacts result;
    std::vector<Curve> raw;
    // The polygons near the receiver in parallel chunks (a floor has thousands), each into its
    // own pieces, joined in polygon order.
    const std::vector<int> near = s.tree.query(rec.box.padded());
    Covers covers;
    Poller poller(nullptr);
    forEachInOrder(
        near.size(), 32, raw, covers, poller,
        [&](size_t item, std::vector<Curve>& into, Covers& coveredBy, Poller&) {
            const int oid = near[item];
            if (oid == receiver) return;
            const Polygon& occ = s.polygons[oid];
            CurveGenerators gen;
            gen.occluder = oid;
            if (allOnPlane(s, occ, rec.plane)) {
                // Coplanar overlap: the other polygon's edges, clipped to the receiver, bound it.
                const bool opposite =
                    CGAL::sign(rec.plane.orthogonal_vector() * occ.plane.orthogonal_vector()) < 0;
                const bool onTop = opposite || (occ.light && !rec.light) ||
                                   (occ.light == rec.light && oid < receiver);
                if (onTop) coveredBy.ids.push_back(oid);
                for (size_t i = 0; i < occ.vertices.size(); ++i) {
                    const Point3& a = s.points[occ.vertices[i]];
                    const Point3& b = s.points[occ.vertices[(i + 1) % occ.vertices.size()]];
                    const Point2 a2 = rec.proj.project(a);
                    const Vector2 d2 = rec.proj.project(b - a);
                    auto pieces = intersect(clipLineToPolygon(rec.outline, a2, d2),
                                            std::vector<Interval>{{FT(0), FT(1)}});
                    emitPieces(rec, a, b - a, pieces, EdgeType::D0, gen, into);
                }
                return;
            }
            if (!anyStrictlyInFront(s, occ, rec)) return;
            auto inter = CGAL::intersection(rec.plane, occ.plane);
            if (!inter) return;
            const Line3* line = boost::get<Line3>(&*inter);
            if (!line) return;
            const Point3 p3 = line->point(0);
            const Vector3 d3 = line->to_vector();
            auto inRec = clipLineToPolygon(rec.outline, rec.proj.project(p3), rec.proj.project(d3));
            if (inRec.empty()) return;
            auto inOcc = clipLineToPolygon(occ.outline, occ.proj.project(p3), occ.proj.project(d3));
            emitPieces(rec, p3, d3, intersect(inRec, inOcc), EdgeType::D0, gen, into);
        });
    result.coveredBy = std::move(covers.ids);
    // Drop pieces along the receiver's boundary (tested in parallel), and exact duplicates (a
    // cube's bottom face and its side faces give the same footprint segments).
    std::vector<char> along(raw.size(), 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, raw.size(), 64),
                      [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t i = range.begin(); i != range.end(); ++i) {
                              const Curve& c = raw[i];
                              along[i] = onBoundary(
                                  rec.outline, CGAL::midpoint(c.points.front(), c.points.back()));
                          }
                      });
    std::set<std::pair<Point2, Point2>> seen;
    for (size_t i = 0; i < raw.size(); ++i) {
        Curve& c = raw[i];
        if (along[i]) continue;
        auto key = std::minmax(c.points.front(), c.points.back());
        if (!seen.insert({key.first, key.second}).second) continue;
        result.curves.push_back(std::move(c));
    }
    result.curves = uniteCollinear(std::move(result.curves));
    return result;
}

}  // namespace dmesh::exact
