// MeshCdt::insertPolyline against CGAL's own polyline insertion.
#include <catch2/catch.hpp>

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
