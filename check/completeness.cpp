#include "check/completeness.h"
#include "core/rng.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "check/structure.h"
#include "core/geometry.h"

// Recall. Segments are drawn on every receiver (end points uniform in its outline, the whole
// segment at least marginRel of its diameter inside), sampled evenly, and the structure of every
// light is computed at each sample. Each pair of consecutive samples with different structures
// is a change; it is found when a D0, EV, VE or EEE curve of the receiver crosses the segment
// within one sample spacing of it (between samples i-1 and i+2; for a change of EEE kind, an
// EEE edge within eeeSlackRel of the receiver's box diagonal of the change, the mesher's chordal
// tolerance, also explains it: EEE curves are chords of their conic). A found change takes the type
// of the curve that explains it (the one of the type its labels suggest if several cross there,
// else the nearest); a missed one the type of its kind. The kind is read from the corners that
// appear and disappear, in this order:
//   contact        D0   the segment between the two samples, lifted 1e-6 of the scene diagonal
//                       off the receiver, crosses another polygon (a contact or crossing curve);
//   light plane    EV   the point crossed the light's plane;
//   face plane     EV   the two samples lie on either side of the plane of an occluder face,
//                       and every changed corner has an edge of that face: the occluder's
//                       silhouette swapped edges of the face (the event of an occluder vertex
//                       and an edge of its own face; for two parallel edges, the degenerate EEE
//                       surface is that plane);
//   light vertex   EV   a light vertex (two light-side labels) appeared or disappeared;
//   occluder vertex VE  an occluder vertex (two edges with a common end) appeared or disappeared
//                       with a corner on a light edge, the horizon or a plane cut;
//   occluder vertex EV  ... otherwise (it crossed another occluder's edge);
//   edge crossing  EEE  a crossing of two occluder edges appeared or disappeared;
//   other          EV.
// When several lights change at once, the kind of the highest type (EV < VE < EEE) wins.
//
// Precision. Each EV, VE and EEE mesh edge (consecutive vertices of a curve) is tested at its
// midpoint: one point a small step h to each side in the receiver's plane; the edge is real when
// the two structures differ. EV and VE curves are exact (their vertices are rounded once), so h
// is sideStepRel of the scene diagonal. EEE curves are polylines whose vertices lie on the conic
// and whose chords (and the refinement points inserted on them) deviate from it by up to the
// mesher's chordal tolerance: their step grows by 4 at a time up to eeeSlackRel of the
// receiver's diagonal. Edges whose side points leave the receiver are skipped and counted.

namespace dmesh {

using namespace geo;

double CompletenessCounts::recall() const {
    return changes > 0 ? double(found) / double(changes) : std::numeric_limits<double>::quiet_NaN();
}

double CompletenessCounts::precision() const {
    return edges > 0 ? double(real) / double(edges) : std::numeric_limits<double>::quiet_NaN();
}

const char* const CompletenessReport::kindNames[kKinds] = {"contact",
                                                           "light_plane",
                                                           "face_plane",
                                                           "light_vertex",
                                                           "occluder_vertex_light_edge",
                                                           "occluder_vertex_occluder_edge",
                                                           "edge_crossing",
                                                           "other"};

int CompletenessReport::index(EdgeType t) {
    switch (t) {
        case EdgeType::D0:
            return kD0;
        case EdgeType::EV:
            return kEV;
        case EdgeType::VE:
            return kVE;
        case EdgeType::EEE:
            return kEEE;
        default:
            return -1;
    }
}

namespace {

using Vec2 = std::array<double, 2>;

inline Vec2 sub2(const Vec2& a, const Vec2& b) { return {a[0] - b[0], a[1] - b[1]}; }
inline double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }
inline double dot2(const Vec2& a, const Vec2& b) { return a[0] * b[0] + a[1] * b[1]; }

/// A receiver's orthonormal chart.
struct Chart {
    Vec3d origin{}, e1{}, e2{}, n{};
    std::vector<Vec2> outline;
    double diameter = 0;
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    Vec2 to2(const Vec3d& p) const {
        const Vec3d d = sub(p, origin);
        return {dot(d, e1), dot(d, e2)};
    }
    Vec3d to3(const Vec2& p) const { return madd(madd(origin, e1, p[0]), e2, p[1]); }
    bool inside(const Vec2& p) const {
        bool in = false;
        for (size_t i = 0, k = outline.size(); i < k; ++i) {
            const Vec2& a = outline[i];
            const Vec2& b = outline[(i + 1) % k];
            if ((a[1] > p[1]) != (b[1] > p[1]) &&
                p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
                in = !in;
        }
        return in;
    }
};

Chart makeChart(const MeshPolygon& poly) {
    Chart c;
    c.n = poly.normal;
    c.origin = poly.outline[0];
    int k = 0;  // the axis least aligned with the normal
    for (int i = 1; i < 3; ++i)
        if (std::abs(c.n[i]) < std::abs(c.n[k])) k = i;
    Vec3d axis{0, 0, 0};
    axis[k] = 1;
    c.e1 = normalize(cross(c.n, axis));
    c.e2 = cross(c.n, c.e1);
    for (const auto& p : poly.outline) {
        c.outline.push_back(c.to2(p));
        for (int i = 0; i < 2; ++i) {
            c.lo[i] = std::min(c.lo[i], c.outline.back()[i]);
            c.hi[i] = std::max(c.hi[i], c.outline.back()[i]);
        }
    }
    c.diameter = std::hypot(c.hi[0] - c.lo[0], c.hi[1] - c.lo[1]);
    return c;
}

double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
    const Vec2 d = sub2(b, a);
    const double l2 = dot2(d, d);
    const double t = l2 > 0 ? std::clamp(dot2(sub2(p, a), d) / l2, 0.0, 1.0) : 0.0;
    return std::hypot(p[0] - a[0] - t * d[0], p[1] - a[1] - t * d[1]);
}

double segmentDistance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
    const double d1 = cross2(sub2(b, a), sub2(c, a)), d2 = cross2(sub2(b, a), sub2(d, a));
    const double d3 = cross2(sub2(d, c), sub2(a, c)), d4 = cross2(sub2(d, c), sub2(b, c));
    if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0))) return 0;
    return std::min({pointSegmentDistance(a, c, d), pointSegmentDistance(b, c, d),
                     pointSegmentDistance(c, a, b), pointSegmentDistance(d, a, b)});
}

/// Parameter along a->b where it crosses c->d (both closed), or -1.
double crossing(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
    const Vec2 r = sub2(b, a), s = sub2(d, c), w = sub2(c, a);
    const double den = cross2(r, s);
    const double lr = std::sqrt(dot2(r, r)), ls = std::sqrt(dot2(s, s));
    if (!(std::abs(den) > 1e-14 * lr * ls)) return -1;  // parallel: a curve along the segment
    const double t = cross2(w, s) / den, u = cross2(w, r) / den;
    const double eps = 1e-12;
    if (t < -eps || t > 1 + eps || u < -eps || u > 1 + eps) return -1;
    return std::clamp(t, 0.0, 1.0);
}

struct Crossing {
    double t;
    int index;  ///< CompletenessReport index of its type
};

/// Does the segment p-q cross a polygon other than `receiver`?
bool crossesPolygon(const OccluderSet& occ, const Vec3d& p, const Vec3d& q, int receiver) {
    Box3 box;
    box.add(p);
    box.add(q);
    bool hit = false;
    occ.query(box, [&](int pi) {
        if (hit) return;
        const OccluderSet::Piece& piece = occ.pieces()[pi];
        if (piece.polygon == receiver) return;
        const Vec3d nn = newellNormal(piece.corners);
        const double dp = dot(nn, sub(p, piece.corners[0]));
        const double dq = dot(nn, sub(q, piece.corners[0]));
        if ((dp > 0) == (dq > 0) || dp == dq) return;
        const Vec3d x = madd(p, sub(q, p), dp / (dp - dq));
        for (size_t i = 0, k = piece.corners.size(); i < k; ++i)
            if (dot(cross(sub(piece.corners[(i + 1) % k], piece.corners[i]),
                          sub(x, piece.corners[i])),
                    nn) < 0)
                return;
        hit = true;
    });
    return hit;
}

bool sharesEnd(const StructureLabel& a, const StructureLabel& b) {
    return a.kind == StructureLabel::OccluderEdge && b.kind == StructureLabel::OccluderEdge &&
           a != b && (a.a == b.a || a.a == b.b || a.b == b.a || a.b == b.b);
}

using R = CompletenessReport;

/// The type a kind of change stands for.
int kindType(int kind) {
    switch (kind) {
        case R::kContact:
            return R::kD0;
        case R::kOccluderVertexLight:
            return R::kVE;
        case R::kEdgeCrossing:
            return R::kEEE;
        default:
            return R::kEV;
    }
}

int classifyLight(const StructureOracle& oracle, const LightStructure& a, const LightStructure& b,
                  const Vec3d& xa, const Vec3d& xb) {
    if (a.behind != b.behind) return R::kLightPlane;
    std::vector<StructureVertex> gone, come;
    std::set_difference(a.vertices.begin(), a.vertices.end(), b.vertices.begin(), b.vertices.end(),
                        std::back_inserter(gone));
    std::set_difference(b.vertices.begin(), b.vertices.end(), a.vertices.begin(), a.vertices.end(),
                        std::back_inserter(come));
    // A face plane: the point crossed the plane of an occluder face, and every corner that
    // changed has an edge of that face (the occluder's silhouette swapped edges of the face).
    if (!gone.empty() || !come.empty()) {
        std::vector<int> faces;
        for (const auto* list : {&gone, &come})
            for (const auto& v : *list)
                for (const auto& l : v)
                    for (int f : oracle.facesOf(l)) faces.push_back(f);
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        for (int f : faces) {
            const double da = oracle.planeDistance(f, xa), db = oracle.planeDistance(f, xb);
            if ((da > 0) == (db > 0) && da != 0 && db != 0) continue;
            bool all = true;
            for (const auto* list : {&gone, &come})
                for (const auto& v : *list) {
                    bool has = false;
                    for (const auto& l : v) {
                        const auto& fl = oracle.facesOf(l);
                        has |= std::find(fl.begin(), fl.end(), f) != fl.end();
                    }
                    all &= has;
                }
            if (all) return R::kFacePlane;
        }
    }
    bool lightVertex = false, occluderVertex = false, lightLabel = false, edgeCrossing = false;
    for (const auto* list : {&gone, &come})
        for (const auto& v : *list) {
            bool allLight = true;
            for (const auto& l : v) {
                allLight &= l.lightSide();
                lightLabel |= l.lightSide();
            }
            lightVertex |= allLight;
            for (size_t i = 0; i < v.size(); ++i)
                for (size_t j = i + 1; j < v.size(); ++j) {
                    if (v[i].kind != StructureLabel::OccluderEdge ||
                        v[j].kind != StructureLabel::OccluderEdge || v[i] == v[j])
                        continue;
                    if (sharesEnd(v[i], v[j]))
                        occluderVertex = true;
                    else
                        edgeCrossing = true;
                }
        }
    if (lightVertex) return R::kLightVertex;
    if (occluderVertex) return lightLabel ? R::kOccluderVertexLight : R::kOccluderVertex;
    if (edgeCrossing) return R::kEdgeCrossing;
    return R::kOther;
}

std::string describeChange(const StructureOracle& oracle, const PointStructure& a,
                           const PointStructure& b) {
    std::string out;
    auto vertexText = [&](const StructureVertex& v) {
        std::string s = "[";
        for (size_t i = 0; i < v.size(); ++i) s += (i ? " | " : "") + oracle.describe(v[i]);
        return s + "]";
    };
    for (size_t l = 0; l < a.size(); ++l) {
        if (a[l] == b[l]) continue;
        if (!out.empty()) out += "; ";
        out += "light " + std::to_string(l) + ":";
        if (a[l].behind != b[l].behind) {
            out += a[l].behind ? " comes in front of the light" : " goes behind the light";
            continue;
        }
        std::vector<StructureVertex> gone, come;
        std::set_difference(a[l].vertices.begin(), a[l].vertices.end(), b[l].vertices.begin(),
                            b[l].vertices.end(), std::back_inserter(gone));
        std::set_difference(b[l].vertices.begin(), b[l].vertices.end(), a[l].vertices.begin(),
                            a[l].vertices.end(), std::back_inserter(come));
        for (const auto& v : gone) out += " -" + vertexText(v);
        for (const auto& v : come) out += " +" + vertexText(v);
    }
    return out;
}

/// Runs body(i) for i in [0, n) on the arena's threads.
template <class F>
void parallelFor(tbb::task_arena& arena, int n, F&& body) {
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
            for (int i = r.begin(); i < r.end(); ++i) body(i);
        });
    });
}

struct SegmentJob {
    int polygon = -1;
    Vec2 a{}, b{};
};

struct SegmentResult {
    std::array<CompletenessCounts, 5> counts{};
    std::array<long, R::kKinds> changesByKind{}, foundByKind{};
    std::vector<CompletenessReport::Miss> misses;
};

}  // namespace

namespace {

/// A curve edge in its receiver's chart, with the index of its type.
struct CurveEdge {
    Vec2 p, q;
    int index;
};

/// The receivers (not lights, with an outline and an area), their charts, their curve edges of
/// the discontinuity types in the chart, and every polygon's bounding-box diagonal (the
/// mesher's reference length for the EEE tolerance).
struct Receivers {
    std::vector<int> receivers;
    std::vector<Chart> charts;
    std::vector<std::vector<CurveEdge>> curveEdges;
    std::vector<double> diagonal;
};

Receivers receiversOf(const DiscontinuityMesh& mesh) {
    Receivers rc;
    rc.charts.resize(mesh.polygons.size());
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        const MeshPolygon& poly = mesh.polygons[p];
        if (poly.light || poly.outline.size() < 3 || !(poly.area > 0)) continue;
        rc.charts[p] = makeChart(poly);
        if (rc.charts[p].diameter > 0) rc.receivers.push_back(int(p));
    }
    rc.curveEdges.resize(mesh.polygons.size());
    for (const auto& c : mesh.curves) {
        const int idx = R::index(c.type);
        if (idx < 0 || c.receiver < 0 || c.receiver >= int(mesh.polygons.size())) continue;
        const Chart& ch = rc.charts[c.receiver];
        if (ch.outline.empty()) continue;
        for (size_t i = 0; i + 1 < c.vertices.size(); ++i)
            rc.curveEdges[c.receiver].push_back({ch.to2(mesh.vertices[c.vertices[i]]),
                                                 ch.to2(mesh.vertices[c.vertices[i + 1]]), idx});
    }
    rc.diagonal.assign(mesh.polygons.size(), 0);
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        Box3 b;
        for (const auto& c : mesh.polygons[p].outline) b.add(c);
        if (!mesh.polygons[p].outline.empty()) rc.diagonal[p] = norm(sub(b.hi, b.lo));
    }
    return rc;
}

/// The random segments of the recall: the count per receiver by area (largest remainder), at
/// least one each, end points and the whole segment at least the margin inside the receiver.
std::vector<SegmentJob> segmentJobs(const DiscontinuityMesh& mesh, const Receivers& rc,
                                    const CompletenessOptions& options) {
    std::vector<SegmentJob> jobs;
    double total = 0;
    for (int r : rc.receivers) total += mesh.polygons[r].area;
    const int nr = int(rc.receivers.size());
    std::vector<int> count(nr, 0);
    int left = std::max(0, options.segments);
    if (left >= nr) {
        std::fill(count.begin(), count.end(), 1);
        left -= nr;
    }
    std::vector<std::pair<double, int>> rest;
    int given = 0;
    for (int i = 0; i < nr && total > 0; ++i) {
        const double share = left * mesh.polygons[rc.receivers[i]].area / total;
        count[i] += int(std::floor(share));
        given += int(std::floor(share));
        rest.push_back({-(share - std::floor(share)), i});
    }
    std::sort(rest.begin(), rest.end());
    for (int k = 0; k < left - given && k < int(rest.size()); ++k) ++count[rest[k].second];
    SplitMix64 rng{options.seed * 0x2545f4914f6cdd1dULL + 1};
    for (int i = 0; i < nr; ++i) {
        const Chart& ch = rc.charts[rc.receivers[i]];
        const double margin = options.marginRel * ch.diameter;
        auto farInside = [&](const Vec2& p) {
            if (!ch.inside(p)) return false;
            for (size_t k = 0, m = ch.outline.size(); k < m; ++k)
                if (pointSegmentDistance(p, ch.outline[k], ch.outline[(k + 1) % m]) < margin)
                    return false;
            return true;
        };
        auto randomPoint = [&](Vec2& p) {
            for (int attempt = 0; attempt < 1000; ++attempt) {
                p = {ch.lo[0] + rng.uniform() * (ch.hi[0] - ch.lo[0]),
                     ch.lo[1] + rng.uniform() * (ch.hi[1] - ch.lo[1])};
                if (farInside(p)) return true;
            }
            return false;
        };
        for (int s = 0; s < count[i]; ++s) {
            for (int attempt = 0; attempt < 100; ++attempt) {
                Vec2 a, b;
                if (!randomPoint(a) || !randomPoint(b)) break;
                bool ok = true;  // a non-convex receiver: the segment stays inside too
                for (size_t k = 0, m = ch.outline.size(); k < m && ok; ++k)
                    ok = segmentDistance(a, b, ch.outline[k], ch.outline[(k + 1) % m]) >= margin;
                if (!ok) continue;
                jobs.push_back({rc.receivers[i], a, b});
                break;
            }
        }
    }
    return jobs;
}

/// Recall on one segment: `samples` oracle structures along it; at every change between two
/// consecutive samples, a curve of the mesh must cross the segment within one sample spacing
/// (EEE: or lie within the chordal slack of the change). `lift` raises the contact test off the
/// receiver.
SegmentResult checkSegment(const DiscontinuityMesh& mesh, const StructureOracle& oracle,
                           const Receivers& rc, const SegmentJob& job,
                           const CompletenessOptions& options, int samples, double lift) {
    const Chart& ch = rc.charts[job.polygon];
    SegmentResult res;
    std::vector<Crossing> cross;
    for (const auto& e : rc.curveEdges[job.polygon]) {
        const double t = crossing(job.a, job.b, e.p, e.q);
        if (t >= 0) cross.push_back({t, e.index});
    }
    std::sort(cross.begin(), cross.end(),
              [](const Crossing& x, const Crossing& y) { return x.t < y.t; });
    std::vector<Vec3d> x(samples);
    std::vector<PointStructure> st(samples);
    for (int i = 0; i < samples; ++i) {
        const double t = double(i) / (samples - 1);
        x[i] = ch.to3({job.a[0] + t * (job.b[0] - job.a[0]), job.a[1] + t * (job.b[1] - job.a[1])});
        st[i] = oracle.at(x[i], ch.n, job.polygon);
    }
    for (int i = 0; i + 1 < samples; ++i) {
        if (st[i] == st[i + 1]) continue;
        int kind = R::kOther;
        if (crossesPolygon(oracle.occluders(), madd(x[i], ch.n, lift), madd(x[i + 1], ch.n, lift),
                           job.polygon)) {
            kind = R::kContact;
        } else {
            bool first = true;
            for (size_t l = 0; l < st[i].size(); ++l) {
                if (st[i][l] == st[i + 1][l]) continue;
                const int k = classifyLight(oracle, st[i][l], st[i + 1][l], x[i], x[i + 1]);
                if (first || kindType(k) > kindType(kind)) kind = k;
                first = false;
            }
        }
        const int byLabels = kindType(kind);
        // One sample spacing of slack on either side.
        const double lo = double(std::max(0, i - 1)) / (samples - 1) - 1e-12;
        const double hi = double(std::min(samples - 1, i + 2)) / (samples - 1) + 1e-12;
        const double mid = (i + 0.5) / (samples - 1);
        auto it = std::lower_bound(cross.begin(), cross.end(), lo,
                                   [](const Crossing& c, double t) { return c.t < t; });
        int type = -1;
        bool same = false;
        double best = 1e300;
        for (; it != cross.end() && it->t <= hi; ++it) {
            if (it->index == byLabels) same = true;
            if (std::abs(it->t - mid) < best) {
                best = std::abs(it->t - mid);
                type = it->index;
            }
        }
        if (same) type = byLabels;
        if (type < 0 && byLabels == R::kEEE) {
            // EEE curves are chords of their conic, within the mesher's chordal tolerance
            // of it: an EEE edge that close to the change explains it (by distance, not
            // along the segment, which may run nearly parallel to the curve).
            Box3 box;  // the mesher's reference length for the EEE tolerance
            for (const auto& c : mesh.polygons[job.polygon].outline) box.add(c);
            const double slack = options.eeeSlackRel * norm(sub(box.hi, box.lo));
            const Vec2 at{job.a[0] + mid * (job.b[0] - job.a[0]),
                          job.a[1] + mid * (job.b[1] - job.a[1])};
            for (const auto& e : rc.curveEdges[job.polygon])
                if (e.index == R::kEEE && pointSegmentDistance(at, e.p, e.q) <= slack) {
                    type = R::kEEE;
                    break;
                }
        }
        const bool found = type >= 0;
        if (!found) type = byLabels;
        for (int k : {type, int(R::kAll)}) {
            ++res.counts[k].changes;
            if (found) ++res.counts[k].found;
            if (found && same) ++res.counts[k].foundSameType;
        }
        ++res.changesByKind[kind];
        if (found) ++res.foundByKind[kind];
        if (!found) {
            R::Miss m;
            m.kind = R::Kind(kind);
            m.type = type == R::kD0    ? EdgeType::D0
                     : type == R::kVE  ? EdgeType::VE
                     : type == R::kEEE ? EdgeType::EEE
                                       : EdgeType::EV;
            m.polygon = job.polygon;
            m.from = x[i];
            m.to = x[i + 1];
            m.change = describeChange(oracle, st[i], st[i + 1]);
            res.misses.push_back(std::move(m));
        }
    }
    return res;
}

/// Adds one segment's counts to the report, and its misses while fewer than maxListed of their
/// type are listed.
void addSegmentResult(SegmentResult& res, int maxListed, std::array<int, 5>& listed,
                      CompletenessReport& report) {
    for (int k = 0; k < 5; ++k) {
        report.counts[k].changes += res.counts[k].changes;
        report.counts[k].found += res.counts[k].found;
        report.counts[k].foundSameType += res.counts[k].foundSameType;
    }
    for (int k = 0; k < R::kKinds; ++k) {
        report.changesByKind[k] += res.changesByKind[k];
        report.foundByKind[k] += res.foundByKind[k];
    }
    for (auto& m : res.misses) {
        const int k = R::index(m.type);
        if (listed[k] < maxListed) {
            ++listed[k];
            report.misses.push_back(std::move(m));
        }
    }
}

/// Recall over every segment, in batches (progress "check recall" between them).
void recall(const DiscontinuityMesh& mesh, const StructureOracle& oracle, const Receivers& rc,
            const CompletenessOptions& options, int samples, double lift, tbb::task_arena& arena,
            const ProgressFn& progress, CompletenessReport& report) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const std::vector<SegmentJob> jobs = segmentJobs(mesh, rc, options);
    std::vector<SegmentResult> results(jobs.size());
    const int batch = 16;
    std::array<int, 5> listed{};
    for (int first = 0; first < int(jobs.size()); first += batch) {
        if (progress) progress("check recall", double(first) / jobs.size());
        const int n = std::min(batch, int(jobs.size()) - first);
        parallelFor(arena, n, [&](int k) {
            results[first + k] =
                checkSegment(mesh, oracle, rc, jobs[first + k], options, samples, lift);
        });
        for (int j = first; j < first + n; ++j) {
            addSegmentResult(results[j], options.maxListed, listed, report);
            results[j] = SegmentResult{};
        }
    }
    if (progress) progress("check recall", 1.0);
    report.segments = long(jobs.size());
    report.samples = long(jobs.size()) * samples;
    report.secondsRecall = std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A curve edge to check for precision: the curve, and the index of its first vertex.
struct EdgeJob {
    int curve;
    int index;  ///< of the first vertex along the curve
};

enum Verdict : char { kReal, kRealLater, kSpurious, kSpuriousDark, kSkipped };

/// The verdict on one edge, and for a real one the side step (relative to the receiver's
/// diagonal) and the index of the step that found the change.
struct EdgeVerdict {
    char verdict = kSkipped;
    double step = 0;
    int stepIndex = 0;
};

/// The EV, VE and EEE edges of every curve to check; D0 edges are counted real at once (real by
/// definition).
std::vector<EdgeJob> edgeJobsOf(const DiscontinuityMesh& mesh, const Receivers& rc,
                                CompletenessReport& report) {
    std::vector<EdgeJob> edgeJobs;
    for (size_t c = 0; c < mesh.curves.size(); ++c) {
        const MeshCurve& curve = mesh.curves[c];
        const int idx = R::index(curve.type);
        if (idx < 0 || curve.receiver < 0 || curve.receiver >= int(mesh.polygons.size()) ||
            rc.charts[curve.receiver].outline.empty())
            continue;
        const long n = long(curve.vertices.size()) - 1;
        if (n <= 0) continue;
        if (idx == R::kD0) {  // real by definition
            report.counts[R::kD0].edges += n;
            report.counts[R::kD0].real += n;
            report.counts[R::kD0].realFirstStep += n;
            continue;
        }
        for (int i = 0; i < n; ++i) edgeJobs.push_back({int(c), i});
    }
    return edgeJobs;
}

/// Precision of one edge: the oracle structures on either side of its midpoint, at a side step
/// that grows (x4) up to the EEE slack for EEE edges; real when they differ. Skipped when a side
/// point falls off the receiver before anything is decided.
EdgeVerdict checkEdge(const DiscontinuityMesh& mesh, const StructureOracle& oracle,
                      const Receivers& rc, const EdgeJob& job, const CompletenessOptions& options,
                      double diag) {
    EdgeVerdict v;
    auto dark = [](const PointStructure& s) {
        for (const auto& l : s)
            if (!l.vertices.empty()) return false;
        return true;
    };
    const MeshCurve& curve = mesh.curves[job.curve];
    const Chart& ch = rc.charts[curve.receiver];
    const Vec3d& p = mesh.vertices[curve.vertices[job.index]];
    const Vec3d& q = mesh.vertices[curve.vertices[job.index + 1]];
    const Vec2 p2 = ch.to2(p), q2 = ch.to2(q);
    const Vec2 d = sub2(q2, p2);
    const double len = std::sqrt(dot2(d, d));
    if (!(len > 0)) return v;
    const double h0 = std::max(std::min(options.sideStepRel * diag, 0.1 * len), 1e-9 * diag);
    const double hMax = curve.type == EdgeType::EEE
                            ? std::max(h0, options.eeeSlackRel * rc.diagonal[curve.receiver])
                            : h0;
    const Vec2 m{0.5 * (p2[0] + q2[0]), 0.5 * (p2[1] + q2[1])};
    const Vec2 w{-d[1] / len, d[0] / len};
    int step = 0;
    for (double h = h0;; h = std::min(4 * h, hMax), ++step) {
        const Vec2 l{m[0] + h * w[0], m[1] + h * w[1]}, r{m[0] - h * w[0], m[1] - h * w[1]};
        if (!ch.inside(l) || !ch.inside(r)) return v;  // skipped, or spurious as far as tested
        const PointStructure sl = oracle.at(ch.to3(l), ch.n, curve.receiver);
        const PointStructure sr = oracle.at(ch.to3(r), ch.n, curve.receiver);
        if (sl != sr) {
            v.verdict = h == h0 ? kReal : kRealLater;
            v.step = h / rc.diagonal[curve.receiver];
            v.stepIndex = step;
            return v;
        }
        if (h == h0) v.verdict = dark(sl) && dark(sr) ? kSpuriousDark : kSpurious;
        if (h >= hMax) return v;
    }
}

}  // namespace

CompletenessReport checkCompleteness(const DiscontinuityMesh& mesh,
                                     const CompletenessOptions& options,
                                     const ProgressFn& progress) {
    using Clock = std::chrono::steady_clock;
    CompletenessReport report;
    const StructureOracle oracle(mesh);
    Box3 bounds;
    for (const auto& p : mesh.polygons)
        for (const auto& c : p.outline) bounds.add(c);
    const double diag = mesh.polygons.empty() ? 0 : norm(sub(bounds.hi, bounds.lo));
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    const int samples = std::max(2, options.samples);
    const Receivers rc = receiversOf(mesh);

    recall(mesh, oracle, rc, options, samples, 1e-6 * diag, arena, progress, report);

    // Precision.
    const auto t0 = Clock::now();
    const std::vector<EdgeJob> edgeJobs = edgeJobsOf(mesh, rc, report);
    std::vector<EdgeVerdict> verdicts(edgeJobs.size());
    const int edgeBatch = 1024;
    for (int first = 0; first < int(edgeJobs.size()); first += edgeBatch) {
        if (progress) progress("check precision", double(first) / edgeJobs.size());
        const int n = std::min(edgeBatch, int(edgeJobs.size()) - first);
        parallelFor(arena, n, [&](int k) {
            verdicts[first + k] = checkEdge(mesh, oracle, rc, edgeJobs[first + k], options, diag);
        });
    }
    if (progress) progress("check precision", 1.0);
    std::array<int, 5> listedSpurious{};
    for (size_t j = 0; j < edgeJobs.size(); ++j) {
        const MeshCurve& curve = mesh.curves[edgeJobs[j].curve];
        const int k = R::index(curve.type);
        if (verdicts[j].verdict == kSkipped) {
            ++report.skippedEdges;
            continue;
        }
        const bool real = verdicts[j].verdict == kReal || verdicts[j].verdict == kRealLater;
        if (verdicts[j].verdict == kRealLater)
            report.eeeLargestStepRel = std::max(report.eeeLargestStepRel, verdicts[j].step);
        if (real && curve.type == EdgeType::EEE) {
            if (int(report.eeeRealAtStep.size()) <= verdicts[j].stepIndex)
                report.eeeRealAtStep.resize(verdicts[j].stepIndex + 1, 0);
            ++report.eeeRealAtStep[verdicts[j].stepIndex];
        }
        for (int t : {k, int(R::kAll)}) {
            CompletenessCounts& c = report.counts[t];
            ++c.edges;
            if (real) ++c.real;
            if (verdicts[j].verdict == kReal) ++c.realFirstStep;
            if (verdicts[j].verdict == kSpuriousDark) ++c.spuriousDark;
        }
        if (!real && listedSpurious[k] < options.maxListed) {
            ++listedSpurious[k];
            R::Spurious s;
            s.type = curve.type;
            s.polygon = curve.receiver;
            s.gen = curve.gen;
            s.from = mesh.vertices[curve.vertices[edgeJobs[j].index]];
            s.to = mesh.vertices[curve.vertices[edgeJobs[j].index + 1]];
            s.dark = verdicts[j].verdict == kSpuriousDark;
            report.spurious.push_back(s);
        }
    }
    report.secondsPrecision = std::chrono::duration<double>(Clock::now() - t0).count();
    return report;
}

nlohmann::ordered_json completenessJson(const CompletenessReport& report) {
    // Ordered: the figures first, in the documented order of the types.
    using json = nlohmann::ordered_json;
    static const char* names[5] = {"d0", "ev", "ve", "eee", "all"};
    auto typeName = [](EdgeType t) {
        const int k = CompletenessReport::index(t);
        return k >= 0 ? names[k] : "other";
    };
    auto ratio = [](double v) { return std::isnan(v) ? json(nullptr) : json(v); };
    json j;
    json recall = json::object(), precision = json::object(), counts = json::object();
    for (int k = 0; k < 5; ++k) {
        const CompletenessCounts& c = report.counts[k];
        recall[names[k]] = ratio(c.recall());
        precision[names[k]] = ratio(c.precision());
        counts[names[k]] = {{"changes", c.changes},
                            {"found", c.found},
                            {"found_same_type", c.foundSameType},
                            {"edges", c.edges},
                            {"real", c.real},
                            {"real_first_step", c.realFirstStep},
                            {"spurious_dark", c.spuriousDark}};
    }
    json kinds = json::object();
    for (int k = 0; k < CompletenessReport::kKinds; ++k)
        kinds[CompletenessReport::kindNames[k]] = {{"changes", report.changesByKind[k]},
                                                   {"found", report.foundByKind[k]}};
    j["recall"] = recall;
    j["precision"] = precision;
    j["counts"] = counts;
    j["changes_by_kind"] = kinds;
    j["segments"] = report.segments;
    j["samples"] = report.samples;
    j["skipped_edges"] = report.skippedEdges;
    j["eee_largest_step_rel"] = report.eeeLargestStepRel;
    j["eee_real_at_step"] = report.eeeRealAtStep;
    auto vec = [](const Vec3d& v) { return json::array({v[0], v[1], v[2]}); };
    json misses = json::array();
    for (const auto& m : report.misses)
        misses.push_back({{"type", typeName(m.type)},
                          {"kind", CompletenessReport::kindNames[m.kind]},
                          {"polygon", m.polygon},
                          {"from", vec(m.from)},
                          {"to", vec(m.to)},
                          {"change", m.change}});
    j["misses"] = misses;
    json spurious = json::array();
    for (const auto& s : report.spurious)
        spurious.push_back({{"type", typeName(s.type)},
                            {"polygon", s.polygon},
                            {"from", vec(s.from)},
                            {"to", vec(s.to)},
                            {"dark", s.dark},
                            {"light", s.gen.light},
                            {"light_vertex", s.gen.lightVertex},
                            {"light_edge", s.gen.lightEdge},
                            {"occluder", s.gen.occluder},
                            {"occluder_vertex", s.gen.occluderVertex},
                            {"occluder_edge", s.gen.occluderEdge}});
    j["spurious"] = spurious;
    j["seconds"] = {{"recall", report.secondsRecall}, {"precision", report.secondsPrecision}};
    return j;
}

}  // namespace dmesh
