#include "receiver_mesh.h"

#include <CGAL/Polygon_2_algorithms.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <set>

#include "core/geometry.h"

namespace dmesh::exact {

namespace {

/// A conservative double box of the chart points a and b (z = 0), from their intervals.
Box3 chartBox(const Point2& a, const Point2& b) {
    Box3 box = intervalBox(a);
    box.add(intervalBox(b));
    return box;
}

}  // namespace

int insideOnIntervals(const std::vector<Point2>& poly, const IvPoint2& c) {
    int winding = 0;
    const size_t n = poly.size();
    for (size_t i = 0; i < n; ++i) {
        const auto& a = poly[i].approx();
        const auto& b = poly[(i + 1) % n].approx();
        // Above (1), below (0) c's horizontal line, or unknown.
        auto above = [&](const CGAL::Interval_nt<false>& y) {
            return y.inf() > c.y().sup() ? 1 : y.sup() < c.y().inf() ? 0 : -1;
        };
        const int ua = above(a.y()), ub = above(b.y());
        if (ua < 0 || ub < 0) return -1;
        if (ua == ub) continue;
        const CGAL::Interval_nt<false> o =
            (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
        if (!(o.inf() > 0) && !(o.sup() < 0)) return -1;
        // An upward edge with c on its left, or a downward one with c on its right, winds
        // around c.
        if (ub == 1 && o.inf() > 0) ++winding;
        if (ua == 1 && o.sup() < 0) --winding;
    }
    return winding != 0 ? 1 : 0;
}

CGAL::Orientation exactOrientation(const Point2& p, const Point2& q, const Point2& r) {
    const auto& a = CGAL::exact(p);
    const auto& b = CGAL::exact(q);
    const auto& c = CGAL::exact(r);
    mpz_class X[3], Y[3], W[3];
    int i = 0;
    for (const auto* e : {&a, &b, &c}) {
        const auto& x = e->x();
        const auto& y = e->y();
        X[i] = x.get_num() * y.get_den();
        Y[i] = y.get_num() * x.get_den();
        W[i] = x.get_den() * y.get_den();
        ++i;
    }
    const mpz_class det = X[0] * (Y[1] * W[2] - Y[2] * W[1]) - Y[0] * (X[1] * W[2] - X[2] * W[1]) +
                          W[0] * (X[1] * Y[2] - X[2] * Y[1]);
    return CGAL::Orientation(sgn(det));
}

MeshCdt::Constraint_id MeshCdt::insertPolyline(const std::vector<Point2>& points,
                                               Vertex_handle& near) {
    // The steps of CGAL's insert_constraint_seq_impl (all points first, then the pieces).
    Face_handle hint;
    std::vector<Vertex_handle> vertices;
    for (size_t i = 0; i < points.size(); ++i) {
        Vertex_handle vh;
        // A vertex already at this point object: the one a location would find (inserting a
        // point where a vertex is changes nothing).
        if (const auto it = byPoint_.find(points[i].id()); it != byPoint_.end()) {
            vh = it->second.second;
        } else if (i == 0 && near != Vertex_handle()) {
            Locate_type lt;
            int li;
            Face_handle loc = locate(points[0], lt, li, near->face());
            if (lt != FACE && lt != VERTEX) loc = locate(points[0], lt, li);
            vh = insert(points[0], lt, loc, li);
        } else {
            vh = insert(points[i], hint);
        }
        hint = vh->face();
        remember(vh);
        byPoint_.emplace(points[i].id(), std::make_pair(points[i], vh));
        if (vertices.empty() || vertices.back() != vh) vertices.push_back(vh);
    }
    if (!vertices.empty()) near = vertices.back();
    if (vertices.size() < 2) return Constraint_id(nullptr);
    const Constraint_id ca = hierarchy.insert_constraint(vertices[0], vertices[1]);
    insert_subconstraint(vertices[0], vertices[1]);
    for (size_t j = 1; j + 1 < vertices.size(); ++j) {
        hierarchy.append_constraint(ca, vertices[j], vertices[j + 1]);
        insert_subconstraint(vertices[j], vertices[j + 1]);
    }
    return ca;
}

void MeshCdt::remember(Vertex_handle v) {
    byPoint_.emplace(v->point().id(), std::make_pair(v->point(), v));
}

ReceiverMesh::ReceiverMesh(const ExactScene& scene, int polygon, std::vector<Curve> curves,
                           std::vector<int> coveredBy)
    : ReceiverMesh(scene, polygon, std::move(coveredBy)) {
    curves_.reserve(curves.size());
    for (Curve& c : curves) addCurve(std::move(c));
    finish();
}

ReceiverMesh::ReceiverMesh(const ExactScene& scene, int polygon, std::vector<int> coveredBy)
    : scene_(scene), polygon_(polygon), cdt_(std::make_unique<MeshCdt>()) {
    const Polygon& poly = scene.polygons[polygon];
    boundaryId_ = cdt_->insert_constraint(poly.outline.begin(), poly.outline.end(), true);
    for (auto it = cdt_->vertices_in_constraint_begin(boundaryId_);
         it != cdt_->vertices_in_constraint_end(boundaryId_); ++it)
        cdt_->remember(*it);
    constraintType_[boundaryId_.vl_ptr()] = EdgeType::Boundary;
    for (size_t i = 0; i < poly.outline.size(); ++i)
        shared_.emplace_back(poly.outline[i], poly.outline[(i + 1) % poly.outline.size()]);
    coveredBy_ = std::move(coveredBy);
}

void ReceiverMesh::addCurve(Curve curve) {
    curves_.push_back(std::move(curve));
    const Curve& c = curves_.back();
    // Each curve's first point is looked for from the last point inserted: curves come per
    // occluder, so the next one usually starts nearby.
    auto id = cdt_->insertPolyline(c.points, near_);
    curveIds_.push_back(id);
    if (id.vl_ptr() == nullptr) return;
    auto& t = constraintType_[id.vl_ptr()];
    t = std::max(t, c.type);
    if (c.type == EdgeType::D0) {
        for (size_t i = 0; i + 1 < c.points.size(); ++i)
            shared_.emplace_back(c.points[i], c.points[i + 1]);
        d0Endpoints_.push_back(c.points.front());
        d0Endpoints_.push_back(c.points.back());
    }
}

void ReceiverMesh::finish() {
    const Polygon& poly = scene_.polygons[polygon_];
    near_ = Vertex();
    cdt_->forgetPoints();
    {
        std::vector<Box3> boxes;
        for (const auto& seg : shared_) boxes.push_back(chartBox(seg.source(), seg.target()));
        sharedTree_ = BoxTree(std::move(boxes));
    }
    std::sort(d0Endpoints_.begin(), d0Endpoints_.end());
    d0Endpoints_.erase(std::unique(d0Endpoints_.begin(), d0Endpoints_.end()), d0Endpoints_.end());
    for (int cid : coveredBy_) {
        std::vector<Point2> outline;
        for (int v : scene_.polygons[cid].vertices)
            outline.push_back(poly.proj.project(scene_.points[v]));
        if (CGAL::orientation_2(outline.begin(), outline.end(), K()) == CGAL::CLOCKWISE)
            std::reverse(outline.begin(), outline.end());
        covers_.push_back(std::move(outline));
    }
    coveredBy_.clear();
    {
        std::vector<Box3> boxes;
        for (const auto& cover : covers_) {
            Box3 box;
            for (const Point2& q : cover) box.add(intervalBox(q));
            boxes.push_back(box);
        }
        coverTree_ = BoxTree(std::move(boxes));
    }
    markFaces();
}

int ReceiverMesh::insertInterior(const std::vector<Point2>& points,
                                 std::vector<Point2>* sharedSplits) {
    int inserted = 0;
    for (const Point2& p : points) {
        CdtPlus::Locate_type lt;
        int li;
        const FaceH f = cdt_->locate(p, lt, li);
        if (lt != CdtPlus::FACE || cdt_->is_infinite(f)) continue;
        if (!f->info().inReceiver || f->info().hidden) continue;
        // A point in the diametral circle of the face's longest edge, when that edge is a
        // critical curve (D1/D2) with visible faces on both sides, splits the curve at its
        // midpoint instead (Ruppert's rule for encroached segments). Otherwise the refinement
        // only ever adds points beside a long curve segment, along which linear interpolation
        // is as wrong as before: its triangles turn into slivers and the error stays.
        // With `sharedSplits`, a boundary edge or a D0 curve is split the same way (the light
        // along a polygon's edge is interpolated along that edge alone): another polygon may
        // share its vertices, so the midpoint goes into `sharedSplits` for the caller to insert
        // there too.
        int longest = 0;
        double longest2 = -1;
        for (int i = 0; i < 3; ++i) {
            const Point2& a = f->vertex(CdtPlus::ccw(i))->point();
            const Point2& b = f->vertex(CdtPlus::cw(i))->point();
            const auto da = toDouble(a), db = toDouble(b);
            const double dx = da[0] - db[0], dy = da[1] - db[1];
            if (dx * dx + dy * dy > longest2) {
                longest2 = dx * dx + dy * dy;
                longest = i;
            }
        }
        const EdgeType lt2 = edgeType(f, longest);
        const FaceH across = f->neighbor(longest);
        const Point2& ea = f->vertex(CdtPlus::ccw(longest))->point();
        const Point2& eb = f->vertex(CdtPlus::cw(longest))->point();
        const bool curve = (lt2 == EdgeType::EV || lt2 == EdgeType::VE || lt2 == EdgeType::EEE) &&
                           !cdt_->is_infinite(across) && across->info().inReceiver &&
                           !across->info().hidden;
        const bool shared = sharedSplits && (lt2 == EdgeType::D0 || lt2 == EdgeType::Boundary);
        const bool split = (curve || shared) && CGAL::angle(ea, p, eb) != CGAL::ACUTE;
        const Point2 at = split ? CGAL::midpoint(ea, eb) : p;
        const Vertex v = cdt_->insert(at, f);
        ++inserted;
        if (split && shared) sharedSplits->push_back(at);
        auto fc = cdt_->incident_faces(v), done = fc;
        do {
            if (split && shared) {
                // The faces beyond a boundary edge or a D0 curve are outside (the infinite
                // face too) or hidden.
                markFace(fc);
                continue;
            }
            if (cdt_->is_infinite(fc)) continue;
            fc->info() = FaceInfo{};
            fc->info().inReceiver = true;
            fc->set_in_domain(true);
        } while (++fc != done);
    }
    return inserted;
}

void ReceiverMesh::markFaces() {
    // Each face on its own (in parallel: a floor has a hundred thousand): only its own marks
    // are written.
    std::vector<FaceH> faces;
    faces.reserve(cdt_->number_of_faces() + 8);
    for (auto f = cdt_->all_faces_begin(); f != cdt_->all_faces_end(); ++f) faces.push_back(f);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, faces.size(), 256),
                      [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t i = range.begin(); i != range.end(); ++i) markFace(faces[i]);
                      });
}

void ReceiverMesh::markFace(FaceH f) {
    const Polygon& poly = scene_.polygons[polygon_];
    FaceInfo& info = f->info();
    info = FaceInfo{};
    if (cdt_->is_infinite(f)) {
        f->set_in_domain(false);
        return;
    }
    // The centroid on intervals first: it decides nearly every face with no exact point.
    {
        const auto& a = f->vertex(0)->point().approx();
        const auto& b = f->vertex(1)->point().approx();
        const auto& d = f->vertex(2)->point().approx();
        CGAL::Protect_FPU_rounding<true> guard;
        const IvPoint2 c((a.x() + b.x() + d.x()) / 3, (a.y() + b.y() + d.y()) / 3);
        int in = insideOnIntervals(poly.outline, c);
        bool hidden = false;
        if (in == 1) {
            Box3 box;
            box.lo = {c.x().inf(), c.y().inf(), 0};
            box.hi = {c.x().sup(), c.y().sup(), 0};
            for (int k : coverTree_.query(box)) {
                const int inCover = insideOnIntervals(covers_[k], c);
                if (inCover < 0) {
                    in = -1;
                    break;
                }
                if (inCover == 1) {
                    hidden = true;
                    break;
                }
            }
        }
        if (in >= 0) {
            info.inReceiver = in == 1;
            info.hidden = hidden;
            f->set_in_domain(info.inReceiver && !info.hidden);
            return;
        }
    }
    const Point2 c =
        CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
    info.inReceiver = CGAL::bounded_side_2(poly.outline.begin(), poly.outline.end(), c,
                                           MeshTraits()) == CGAL::ON_BOUNDED_SIDE;
    // Only the covers whose boxes hold c can hide it: a floor under many objects has as many
    // covers, and testing each for every face made marking quadratic in their number.
    if (info.inReceiver)
        for (int k : coverTree_.query(chartBox(c, c)))
            if (CGAL::bounded_side_2(covers_[k].begin(), covers_[k].end(), c, MeshTraits()) ==
                CGAL::ON_BOUNDED_SIDE) {
                info.hidden = true;
                break;
            }
    f->set_in_domain(info.inReceiver && !info.hidden);
}

namespace {

/// Double image of an exact chart point (the refinement's measures need no more), the same
/// whatever was evaluated before (toDouble).
struct P2 {
    double x, y;
};
P2 approx(const Point2& p) {
    const auto d = toDouble(p);
    return {d[0], d[1]};
}
double dist2(P2 a, P2 b) { return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y); }

/// Shape and size of a triangle, in double.
struct TriangleMeasure {
    double shortest2 = 0, longest2 = 0;  ///< squared edge lengths
    double sinMin2 = 0;                  ///< squared sine of the smallest angle
};

TriangleMeasure measure(const Point2& pa, const Point2& pb, const Point2& pc) {
    const P2 a = approx(pa), b = approx(pb), c = approx(pc);
    double e[3] = {dist2(b, c), dist2(c, a), dist2(a, b)};
    std::sort(e, e + 3);
    const double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    TriangleMeasure m;
    m.shortest2 = e[0];
    m.longest2 = e[2];
    // The smallest angle is opposite the shortest edge: sin = 2 area / (product of the others).
    m.sinMin2 = e[1] > 0 && e[2] > 0 ? cross * cross / (e[1] * e[2]) : 0;
    return m;
}

}  // namespace

bool roundedCircumcentre(const Point2& pa, const Point2& pb, const Point2& pc, Point2& out) {
    const P2 a = approx(pa), b = approx(pb), c = approx(pc);
    const double bx = b.x - a.x, by = b.y - a.y, cx = c.x - a.x, cy = c.y - a.y;
    const double d = 2 * (bx * cy - by * cx);
    const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
    double x, y;
    if (std::abs(d) > 1e-9 * std::sqrt(b2 * c2)) {
        x = a.x + (cy * b2 - by * c2) / d;
        y = a.y + (bx * c2 - cx * b2) / d;
    } else {
        const auto e = toDouble(CGAL::circumcenter(pa, pb, pc));
        x = e[0];
        y = e[1];
    }
    if (!std::isfinite(x) || !std::isfinite(y)) return false;
    out = Point2(x, y);
    return true;
}

/// Delaunay refinement with a size floor ("terminator", after Shewchuk 2002, "Delaunay
/// refinement algorithms for triangular mesh generation"): a triangle is split for its angle
/// only while its shortest edge is longer than the floor, and a constrained segment is split
/// only where a Steiner point would encroach it, never to make the constraints conforming
/// (Gabriel) up front. CGAL's Delaunay_mesher_2 splits every encroached segment, so two curves
/// a short distance apart are split along their whole length at that distance: tens of
/// thousands of triangles around a few curves that nearly coincide. Here the work around such
/// features is bounded by the floor, and the size bound is kept everywhere.
class Refiner {
public:
    Refiner(CdtPlus& cdt, const RefineCriteria& c, long budget)
        : cdt_(cdt), criteria_(c), budget_(budget) {
        const double deg = std::clamp(c.minAngleDegrees, 0.0, 30.0);
        sinBound2_ = std::pow(std::sin(deg * M_PI / 180.0), 2);
        maxEdge2_ = c.maxEdge > 0 ? c.maxEdge * c.maxEdge : HUGE_VAL;
        floor2_ = c.minFeature * c.minFeature;
    }

    /// Runs to completion or to the step budget; returns true when no bad triangle is left.
    bool run() {
        for (auto f = cdt_.finite_faces_begin(); f != cdt_.finite_faces_end(); ++f) push(f);
        while (!queue_.empty()) {
            if (steps_ >= budget_) return false;
            const Item item = queue_.top();
            queue_.pop();
            FaceH f;
            if (!cdt_.is_face(item.v[0], item.v[1], item.v[2], f)) continue;  // already split
            ++steps_;
            if (criteria_.onSteps && steps_ % 256 == 0)
                criteria_.onSteps(double(steps_) / double(budget_));
            refineFace(f, item.sizeBad);
        }
        return true;
    }

    long steps() const { return steps_; }

private:
    using Vertex = CdtPlus::Vertex_handle;
    using FaceH = CdtPlus::Face_handle;
    struct Item {
        bool sizeBad;
        double key;  ///< longest squared edge: large triangles first
        long seq;    ///< insertion order breaks ties, so the result is deterministic
        std::array<Vertex, 3> v;
        bool operator<(const Item& o) const {
            if (sizeBad != o.sizeBad) return !sizeBad;
            if (key != o.key) return key < o.key;
            return seq > o.seq;
        }
    };

    bool inDomain(FaceH f) const { return !cdt_.is_infinite(f) && f->is_in_domain(); }

    void push(FaceH f) {
        if (!inDomain(f)) return;
        const TriangleMeasure m =
            measure(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
        const bool sizeBad = m.longest2 > maxEdge2_;
        const bool angleBad = m.sinMin2 < sinBound2_ * (1 - 1e-9) && m.shortest2 > floor2_;
        if (!sizeBad && !angleBad) return;
        queue_.push({sizeBad, m.longest2, seq_++, {f->vertex(0), f->vertex(1), f->vertex(2)}});
    }

    void pushStar(Vertex v) {
        auto fc = cdt_.incident_faces(v), done = fc;
        do push(fc);
        while (++fc != done);
    }

    bool circumcentre(FaceH f, Point2& out) const {
        return roundedCircumcentre(f->vertex(0)->point(), f->vertex(1)->point(),
                                   f->vertex(2)->point(), out);
    }

    /// Faces whose circumcircle contains p, reached from f without crossing a constraint, and
    /// the constrained edges bounding them.
    void conflictZone(FaceH f, const Point2& p, std::vector<FaceH>& faces,
                      std::vector<std::pair<FaceH, int>>& constrained) const {
        faces.assign(1, f);
        constrained.clear();
        std::set<FaceH> seen{f};
        for (size_t k = 0; k < faces.size(); ++k) {
            const FaceH g = faces[k];
            for (int i = 0; i < 3; ++i) {
                if (g->is_constrained(i)) {
                    constrained.emplace_back(g, i);
                    continue;
                }
                const FaceH n = g->neighbor(i);
                if (seen.count(n) || cdt_.is_infinite(n)) continue;
                if (cdt_.side_of_oriented_circle(n, p, true) != CGAL::ON_POSITIVE_SIDE) continue;
                seen.insert(n);
                faces.push_back(n);
            }
        }
    }

    /// Splits the constrained edge (g, i) at its midpoint; the new faces take the marks of the
    /// old face on their side.
    void splitSegment(FaceH g, int i) {
        // Face g lies left of a -> b (its vertices i+1, i+2 run counter-clockwise).
        const Vertex a = g->vertex(CdtPlus::ccw(i)), b = g->vertex(CdtPlus::cw(i));
        const FaceH h = g->neighbor(i);
        const FaceInfo left = g->info(), right = h->info();
        const bool leftIn = g->is_in_domain(), rightIn = !cdt_.is_infinite(h) && h->is_in_domain();
        const Point2 m = CGAL::midpoint(a->point(), b->point());
        const Vertex v = cdt_.insert(m, g);
        auto fc = cdt_.incident_faces(v), done = fc;
        do {
            if (cdt_.is_infinite(fc)) continue;
            // Each new face lies on one side of the split segment's line: its centroid says which.
            const Point2 g0 = CGAL::centroid(fc->vertex(0)->point(), fc->vertex(1)->point(),
                                             fc->vertex(2)->point());
            const bool isLeft = orientation(a->point(), b->point(), g0) == CGAL::LEFT_TURN;
            fc->info() = isLeft ? left : right;
            fc->set_in_domain(isLeft ? leftIn : rightIn);
        } while (++fc != done);
        pushStar(v);
    }

    void insertInterior(const Point2& p, FaceH hint) {
        const Vertex v = cdt_.insert(p, hint);
        auto fc = cdt_.incident_faces(v), done = fc;
        do {
            if (cdt_.is_infinite(fc)) continue;
            fc->info() = FaceInfo{};
            fc->info().inReceiver = true;
            fc->set_in_domain(true);
        } while (++fc != done);
        pushStar(v);
    }

    void refineFace(FaceH f, bool sizeBad) {
        Point2 c;
        std::vector<FaceH> zone;
        std::vector<std::pair<FaceH, int>> constrained;
        bool inside = false;
        FaceH where;
        if (circumcentre(f, c)) {
            conflictZone(f, c, zone, constrained);
            for (const FaceH g : zone) {
                const auto& p0 = g->vertex(0)->point();
                const auto& p1 = g->vertex(1)->point();
                const auto& p2 = g->vertex(2)->point();
                if (orientation(p0, p1, c) != CGAL::RIGHT_TURN &&
                    orientation(p1, p2, c) != CGAL::RIGHT_TURN &&
                    orientation(p2, p0, c) != CGAL::RIGHT_TURN) {
                    inside = true;
                    where = g;
                    break;
                }
            }
            // Constrained edges that c encroaches (inside their diametral circle, or on the
            // far side of one from the zone when c is not in it): split the long ones instead.
            std::pair<FaceH, int> best{FaceH(), -1};
            double bestLength2 = 0;
            for (const auto& [g, i] : constrained) {
                const Point2& a = g->vertex(CdtPlus::ccw(i))->point();  // g on the left
                const Point2& b = g->vertex(CdtPlus::cw(i))->point();
                const bool encroached = CGAL::angle(a, c, b) != CGAL::ACUTE ||
                                        (!inside && orientation(a, b, c) != CGAL::LEFT_TURN);
                if (!encroached) continue;
                const double l2 = dist2(approx(a), approx(b));
                if (l2 > floor2_ && l2 > bestLength2) {
                    best = {g, i};
                    bestLength2 = l2;
                }
            }
            if (best.second >= 0) {
                splitSegment(best.first, best.second);
                push(f);  // f may survive the split; it is looked at again
                return;
            }
            if (inside) {
                // On a vertex already: nothing to add here.
                if (c == where->vertex(0)->point() || c == where->vertex(1)->point() ||
                    c == where->vertex(2)->point())
                    return;
                insertInterior(c, where);
                return;
            }
        }
        // c lies beyond a short constraint (or was not computable): a triangle that is only
        // badly shaped is left (it is below the size floor there); one that is too large is
        // halved along its longest edge.
        if (!sizeBad) return;
        int longest = 0;
        double best = -1;
        for (int i = 0; i < 3; ++i) {
            const double l2 = dist2(approx(f->vertex(CdtPlus::cw(i))->point()),
                                    approx(f->vertex(CdtPlus::ccw(i))->point()));
            if (l2 > best) best = l2, longest = i;
        }
        if (f->is_constrained(longest)) {
            splitSegment(f, longest);
        } else {
            const Point2 m = CGAL::midpoint(f->vertex(CdtPlus::cw(longest))->point(),
                                            f->vertex(CdtPlus::ccw(longest))->point());
            insertInterior(m, f);
        }
    }

    CdtPlus& cdt_;
    const RefineCriteria& criteria_;
    long budget_;
    long steps_ = 0;
    long seq_ = 0;
    double sinBound2_, maxEdge2_, floor2_;
    std::priority_queue<Item> queue_;
};

bool ReceiverMesh::refine(const RefineCriteria& criteria) {
    // Each step inserts at most one point, and the floor bounds how many points fit; the
    // budget only guards against a configuration that makes no progress.
    const long budget = 20L * long(cdt_->number_of_vertices()) + 20000;
    Refiner refiner(*cdt_, criteria, budget);
    const bool done = refiner.run();
    markFaces();
    return done;
}

EdgeType ReceiverMesh::edgeType(FaceH f, int i) const {
    if (!f->is_constrained(i)) return EdgeType::Refinement;
    Vertex va = f->vertex(CdtPlus::cw(i));
    Vertex vb = f->vertex(CdtPlus::ccw(i));
    EdgeType t = EdgeType::Refinement;
    for (auto ctx : cdt_->contexts(va, vb)) {
        auto it = constraintType_.find(ctx.id().vl_ptr());
        if (it != constraintType_.end()) t = std::max(t, it->second);
    }
    return t;
}

std::unordered_map<ReceiverMesh::VertexPair, EdgeType, ReceiverMesh::VertexPairHash>
ReceiverMesh::edgeTypes() const {
    std::unordered_map<VertexPair, EdgeType, VertexPairHash> out;
    auto add = [&](CdtPlus::Constraint_id cid) {
        if (cid.vl_ptr() == nullptr) return;
        auto it = constraintType_.find(cid.vl_ptr());
        if (it == constraintType_.end()) return;
        const EdgeType t = it->second;
        auto v = cdt_->vertices_in_constraint_begin(cid);
        const auto end = cdt_->vertices_in_constraint_end(cid);
        if (v == end) return;
        for (auto w = std::next(v); w != end; v = w, ++w) {
            auto [slot, inserted] = out.emplace(edgeKey(*v, *w), t);
            if (!inserted) slot->second = std::max(slot->second, t);
        }
    };
    add(boundaryId_);
    for (const auto& id : curveIds_) add(id);
    return out;
}

std::vector<ReceiverMesh::Vertex> ReceiverMesh::sharedVertices() const {
    // The vertices of the boundary and D0 constraints, each once, in constraint order.
    std::vector<Vertex> out;
    std::set<Vertex> seen;
    auto collect = [&](CdtPlus::Constraint_id cid) {
        if (cid.vl_ptr() == nullptr) return;
        for (auto it = cdt_->vertices_in_constraint_begin(cid);
             it != cdt_->vertices_in_constraint_end(cid); ++it)
            if (seen.insert(*it).second) out.push_back(*it);
    };
    collect(boundaryId_);
    for (size_t k = 0; k < curves_.size(); ++k)
        if (curves_[k].type == EdgeType::D0) collect(curveIds_[k]);
    return out;
}

std::vector<Point2> ReceiverMesh::missingOnShared(const std::vector<Point2>& points) const {
    // Chunks of points in parallel (a floor receives thousands), joined in order.
    constexpr size_t grain = 256;
    const size_t chunks = (points.size() + grain - 1) / grain;
    std::vector<std::vector<Point2>> outs(chunks);
    // A point on a shared segment (a boundary or D0 constraint) that is a vertex of the
    // triangulation is a vertex of that constraint (a constrained edge holds no vertex inside),
    // so it is looked up among the constraints' vertices, by box and then exact equality,
    // instead of located by a walk through the triangulation (whose exact orientation tests
    // compute the exact points of every vertex on the way).
    std::vector<Vertex> vertices;
    BoxTree vertexTree;
    if (!points.empty()) {
        vertices = sharedVertices();
        std::vector<Box3> boxes;
        boxes.reserve(vertices.size());
        for (const Vertex& v : vertices) boxes.push_back(intervalBox(v->point()));
        vertexTree = BoxTree(std::move(boxes));
    }
    auto chunk = [&](size_t c) {
        for (size_t i = c * grain; i < std::min(points.size(), (c + 1) * grain); ++i) {
            const Point2& p = points[i];
            // Only the segments whose boxes hold p can hold it: testing every segment made the
            // exchange quadratic (minutes on a floor with a few thousand shared vertices).
            bool on = false;
            for (int k : sharedTree_.query(chartBox(p, p)))
                if (shared_[k].has_on(p)) {
                    on = true;
                    break;
                }
            if (!on) continue;
            bool vertex = false;
            for (int k : vertexTree.query(intervalBox(p)))
                if (sameChartPoint(vertices[size_t(k)]->point(), p)) {
                    vertex = true;
                    break;
                }
            if (!vertex) outs[c].push_back(p);
        }
    };
    if (chunks > 1)
        tbb::parallel_for(size_t(0), chunks, chunk);
    else if (chunks == 1)
        chunk(0);
    std::vector<Point2> out;
    for (auto& o : outs)
        for (auto& p : o) out.push_back(std::move(p));
    return out;
}

int ReceiverMesh::insertOnShared(const std::vector<Point2>& points,
                                 std::vector<Point2>* insertedPoints) {
    int inserted = 0;
    for (const auto& p : missingOnShared(points)) {
        const auto before = cdt_->number_of_vertices();
        cdt_->insert(p);  // a point given twice is inserted once
        if (cdt_->number_of_vertices() == before) continue;
        received_.push_back(p);
        if (insertedPoints) insertedPoints->push_back(p);
        ++inserted;
    }
    if (inserted) {
        std::sort(received_.begin(), received_.end());
        markFaces();
    }
    return inserted;
}

void ReceiverMesh::presplitShared(double maxEdge) {
    if (maxEdge <= 0) return;
    const Polygon& poly = scene_.polygons[polygon_];
    std::vector<Point2> points;
    for (const auto& seg : shared_) {
        const Point3 a = poly.proj.lift(seg.source());
        const Point3 b = poly.proj.lift(seg.target());
        const double len = geo::norm(geo::sub(toDouble(a), toDouble(b)));
        const long k = long(std::ceil(len / maxEdge));
        if (k < 2 || k > 100000) continue;
        // Fractions i/k taken from the lexicographically smaller end, so both orientations of a
        // segment give the same points.
        const bool swap = CGAL::compare_xyz(b, a) == CGAL::SMALLER;
        const Point2& p = swap ? seg.target() : seg.source();
        const Point2& q = swap ? seg.source() : seg.target();
        for (long i = 1; i < k; ++i) points.push_back(p + (FT(i) / FT(k)) * (q - p));
    }
    // A point that lands next to an existing vertex (a curve that ends on the segment a few ulps
    // from a fraction i/k: double(-0.2) against the rational -1/5) would leave two vertices
    // closer than double precision, which refinement then splits around until its step budget.
    // Such points are left out; the exchange of shared vertices after refinement still makes
    // both sides of the segment agree.
    const double minDistance2 = std::pow(1e-6 * maxEdge, 2);
    for (const auto& p : points) {
        CdtPlus::Locate_type lt;
        int li;
        const FaceH f = cdt_->locate(p, lt, li);
        if (lt == CdtPlus::VERTEX) continue;
        bool near = false;
        const P2 pd = approx(p);
        if (lt != CdtPlus::OUTSIDE_AFFINE_HULL)
            for (int k = 0; k < 3 && !near; ++k)
                near = !cdt_->is_infinite(f->vertex(k)) &&
                       dist2(approx(f->vertex(k)->point()), pd) < minDistance2;
        if (!near) cdt_->insert(p, f);
    }
    markFaces();
}

bool ReceiverMesh::isReceived(const Point2& p) const {
    return std::binary_search(received_.begin(), received_.end(), p);
}

bool ReceiverMesh::isD0Endpoint(const Point2& p) const {
    return std::binary_search(d0Endpoints_.begin(), d0Endpoints_.end(), p);
}

}  // namespace dmesh::exact
