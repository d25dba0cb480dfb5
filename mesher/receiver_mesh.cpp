#include "receiver_mesh.h"

#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace dmesh::exact {

ReceiverMesh::ReceiverMesh(const ExactScene& scene, int polygon, std::vector<Curve> curves,
                           std::vector<int> coveredBy)
    : scene_(scene), polygon_(polygon), cdt_(std::make_unique<CdtPlus>()),
      curves_(std::move(curves)) {
    const Polygon& poly = scene.polygons[polygon];
    boundaryId_ = cdt_->insert_constraint(poly.outline.begin(), poly.outline.end(), true);
    constraintType_[boundaryId_.vl_ptr()] = EdgeType::Boundary;
    for (size_t i = 0; i < poly.outline.size(); ++i)
        shared_.emplace_back(poly.outline[i], poly.outline[(i + 1) % poly.outline.size()]);
    for (const auto& c : curves_) {
        auto id = cdt_->insert_constraint(c.points.begin(), c.points.end());
        curveIds_.push_back(id);
        if (id.vl_ptr() == nullptr) continue;
        auto& t = constraintType_[id.vl_ptr()];
        t = std::max(t, c.type);
        if (c.type == EdgeType::D0) {
            for (size_t i = 0; i + 1 < c.points.size(); ++i)
                shared_.emplace_back(c.points[i], c.points[i + 1]);
            d0Endpoints_.push_back(c.points.front());
            d0Endpoints_.push_back(c.points.back());
        }
    }
    std::sort(d0Endpoints_.begin(), d0Endpoints_.end());
    d0Endpoints_.erase(std::unique(d0Endpoints_.begin(), d0Endpoints_.end()), d0Endpoints_.end());
    for (int cid : coveredBy) {
        std::vector<Point2> outline;
        for (int v : scene.polygons[cid].vertices) outline.push_back(poly.proj.project(scene.points[v]));
        if (CGAL::orientation_2(outline.begin(), outline.end(), K()) == CGAL::CLOCKWISE)
            std::reverse(outline.begin(), outline.end());
        covers_.push_back(std::move(outline));
    }
    markFaces();
}

int ReceiverMesh::insertInterior(const std::vector<Point2>& points) {
    int inserted = 0;
    for (const Point2& p : points) {
        CdtPlus::Locate_type lt;
        int li;
        const FaceH f = cdt_->locate(p, lt, li);
        if (lt != CdtPlus::FACE || cdt_->is_infinite(f)) continue;
        if (!f->info().inReceiver || f->info().hidden) continue;
        const Vertex v = cdt_->insert(p, f);
        ++inserted;
        auto fc = cdt_->incident_faces(v), done = fc;
        do {
            if (cdt_->is_infinite(fc)) continue;
            fc->info() = FaceInfo{};
            fc->info().inReceiver = true;
            fc->set_in_domain(true);
        } while (++fc != done);
    }
    return inserted;
}

void ReceiverMesh::markFaces() {
    const Polygon& poly = scene_.polygons[polygon_];
    for (auto f = cdt_->all_faces_begin(); f != cdt_->all_faces_end(); ++f) {
        FaceInfo& info = f->info();
        info = FaceInfo{};
        if (cdt_->is_infinite(f)) {
            f->set_in_domain(false);
            continue;
        }
        const Point2 c = CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(),
                                        f->vertex(2)->point());
        info.inReceiver = CGAL::bounded_side_2(poly.outline.begin(), poly.outline.end(), c, K()) ==
                          CGAL::ON_BOUNDED_SIDE;
        if (info.inReceiver)
            for (const auto& cover : covers_)
                if (CGAL::bounded_side_2(cover.begin(), cover.end(), c, K()) == CGAL::ON_BOUNDED_SIDE) {
                    info.hidden = true;
                    break;
                }
        f->set_in_domain(info.inReceiver && !info.hidden);
    }
}

bool ReceiverMesh::refine(const RefineCriteria& criteria) {
    const double deg = std::min(criteria.minAngleDegrees, 20.7);
    const double s = std::sin(deg * M_PI / 180.0);
    const double b = std::min(0.125, s * s);
    using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CdtPlus>;
    Criteria crit(b, criteria.maxEdge);
    CGAL::Delaunay_mesher_2<CdtPlus, Criteria> mesher(*cdt_, crit);
    mesher.init(true);
    // Each step inserts at most one point; Ruppert-Shewchuk refinement needs a number of points
    // proportional to the output, so a generous multiple of the current size only stops it
    // where it cannot make progress.
    const long budget = 20L * long(cdt_->number_of_vertices()) + 20000;
    long steps = 0;
    RefinementChart chart;
    chart.outline = &scene_.polygons[polygon_].outline;
    chart.box = CGAL::bbox_2(chart.outline->begin(), chart.outline->end());
    struct ChartScope {
        explicit ChartScope(const RefinementChart* c) { refinementChart = c; }
        ~ChartScope() { refinementChart = nullptr; }
    } scope(&chart);
    while (!mesher.is_refinement_done() && steps < budget) {
        mesher.step_by_step_refine_mesh();
        ++steps;
        if (criteria.onSteps && steps % 256 == 0) criteria.onSteps(double(steps) / double(budget));
    }
    markFaces();
    return mesher.is_refinement_done();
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
    std::vector<Point2> out;
    for (const auto& p : points) {
        bool on = false;
        for (const auto& s : shared_)
            if (s.has_on(p)) {
                on = true;
                break;
            }
        if (!on) continue;
        CdtPlus::Locate_type lt;
        int li;
        cdt_->locate(p, lt, li);
        if (lt != CdtPlus::VERTEX) out.push_back(p);
    }
    return out;
}

int ReceiverMesh::insertOnShared(const std::vector<Point2>& points) {
    int inserted = 0;
    for (const auto& p : missingOnShared(points)) {
        const auto before = cdt_->number_of_vertices();
        cdt_->insert(p);  // a point given twice is inserted once
        if (cdt_->number_of_vertices() == before) continue;
        received_.push_back(p);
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
        const double len = std::sqrt(CGAL::to_double(CGAL::squared_distance(a, b)));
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
        if (lt != CdtPlus::OUTSIDE_AFFINE_HULL)
            for (int k = 0; k < 3 && !near; ++k)
                near = !cdt_->is_infinite(f->vertex(k)) &&
                       CGAL::to_double(CGAL::squared_distance(f->vertex(k)->point(), p)) <
                           minDistance2;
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
