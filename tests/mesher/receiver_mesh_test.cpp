// MeshCdt::insertPolyline against CGAL's own polyline insertion.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mesher/receiver_mesh.h"

using namespace dmesh::exact;

namespace {

/// Polylines on a coarse grid (many points on earlier segments, many collinear triples), from a
/// fixed linear congruential sequence: the same on every run.
std::vector<std::vector<Point2>> gridPolylines(int count) {
    unsigned state = 12345u;
    auto next = [&](int n) {
        state = state * 1103515245u + 12345u;
        return int((state >> 16) % unsigned(n));
    };
    std::vector<std::vector<Point2>> out;
    for (int c = 0; c < count; ++c) {
        std::vector<Point2> line;
        const int points = 2 + next(3);
        for (int k = 0; k < points; ++k) line.emplace_back(FT(next(9)) / 2, FT(next(9)) / 2);
        out.push_back(std::move(line));
    }
    return out;
}

}  // namespace

TEST_CASE("polylines located from a hint give the triangulation of CGAL's insertion",
          "[mesher][triangulation]") {
    const auto lines = gridPolylines(60);
    MeshCdt plain, hinted;
    std::vector<CdtPlus::Constraint_id> plainIds, hintedIds;
    CdtPlus::Vertex_handle near;
    for (const auto& line : lines) {
        plainIds.push_back(plain.insert_constraint(line.begin(), line.end()));
        hintedIds.push_back(hinted.insertPolyline(line, near));
    }
    REQUIRE(plain.number_of_vertices() == hinted.number_of_vertices());
    REQUIRE(plain.number_of_faces() == hinted.number_of_faces());
    CHECK(plain.number_of_vertices() > 40);
    // The same faces in the same order, with the same corners and constraint marks.
    auto f = plain.finite_faces_begin();
    auto g = hinted.finite_faces_begin();
    int sameFaces = 0;
    for (; f != plain.finite_faces_end() && g != hinted.finite_faces_end(); ++f, ++g) {
        bool same = true;
        for (int k = 0; k < 3; ++k)
            same = same && f->vertex(k)->point() == g->vertex(k)->point() &&
                   f->is_constrained(k) == g->is_constrained(k);
        sameFaces += same;
    }
    CHECK(sameFaces == int(plain.number_of_faces()));
    // Each constraint passes through the same vertices.
    int sameConstraints = 0;
    for (size_t i = 0; i < lines.size(); ++i) {
        REQUIRE((plainIds[i].vl_ptr() == nullptr) == (hintedIds[i].vl_ptr() == nullptr));
        if (plainIds[i].vl_ptr() == nullptr) {
            ++sameConstraints;
            continue;
        }
        std::vector<Point2> a, b;
        for (auto it = plain.vertices_in_constraint_begin(plainIds[i]);
             it != plain.vertices_in_constraint_end(plainIds[i]); ++it)
            a.push_back((*it)->point());
        for (auto it = hinted.vertices_in_constraint_begin(hintedIds[i]);
             it != hinted.vertices_in_constraint_end(hintedIds[i]); ++it)
            b.push_back((*it)->point());
        sameConstraints += a == b;
    }
    CHECK(sameConstraints == int(lines.size()));
}

TEST_CASE("insideOnIntervals gives bounded_side_2's answer wherever it decides",
          "[mesher][triangulation]") {
    unsigned state = 777u;
    auto uniform = [&]() {
        state = state * 1103515245u + 12345u;
        return double((state >> 8) & 0xffff) / 65536.0;
    };
    int decided = 0, undecided = 0, inside = 0, boundary = 0;
    for (int k = 0; k < 60; ++k) {
        // A star-shaped polygon (non-convex) around (0, 0), in either orientation, with
        // rational corners of unrelated denominators.
        const int n = 3 + k % 9;
        std::vector<Point2> poly;
        for (int i = 0; i < n; ++i) {
            const double a = 6.283185307179586 * (i + 0.8 * uniform()) / n;
            const FT r = FT(int(1 + 64 * uniform())) / (k % 2 ? 7 : 3);
            poly.emplace_back(r * FT(std::cos(a)), r * FT(std::sin(a)));
        }
        if (k % 3 == 0) std::reverse(poly.begin(), poly.end());
        std::vector<Point2> points;
        for (int i = 0; i < 40; ++i)
            points.emplace_back(FT(uniform() * 20 - 10) / 3, FT(uniform() * 20 - 10) / 3);
        for (int i = 0; i < n; ++i) {
            const Point2& a = poly[size_t(i)];
            const Point2& b = poly[size_t((i + 1) % n)];
            const Point2 mid = CGAL::midpoint(a, b);
            points.push_back(mid);  // on the boundary
            points.push_back(a);    // a corner
            // Beside the edge by 1e-15 of its length, on either side.
            const auto d = b - a;
            points.emplace_back(mid.x() - d.y() / FT(1e15), mid.y() + d.x() / FT(1e15));
            points.emplace_back(mid.x() + d.y() / FT(1e15), mid.y() - d.x() / FT(1e15));
        }
        for (const Point2& p : points) {
            const CGAL::Bounded_side exact =
                CGAL::bounded_side_2(poly.begin(), poly.end(), p, MeshTraits());
            int got;
            {
                CGAL::Protect_FPU_rounding<true> guard;
                got = insideOnIntervals(poly, IvPoint2(p.approx().x(), p.approx().y()));
            }
            if (exact == CGAL::ON_BOUNDARY) {
                ++boundary;
                CHECK(got == -1);
            }
            if (got < 0) {
                ++undecided;
                continue;
            }
            ++decided;
            CHECK(got == (exact == CGAL::ON_BOUNDED_SIDE ? 1 : 0));
            inside += got;
        }
    }
    CHECK(decided > 2000);
    CHECK(inside > 300);
    CHECK(boundary >= 600);
    CHECK(undecided >= boundary);
}
