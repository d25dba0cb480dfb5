// The a posteriori refinement to a target error (pipeline/adaptive_mesh.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/scene_obj.h"
#include "pipeline/adaptive_mesh.h"
#include "solver/backprojection.h"

using namespace dmesh;

namespace {

Scene cube() {
    Diagnostics diag;
    return loadScene(std::string(DMESH_SCENES_DIR) + "/cube-on-floor/cube-on-floor.obj", diag);
}

}  // namespace

TEST_CASE("refinement to a target error stops at the target or at the budget", "[adaptive]") {
    const Scene scene = cube();
    Diagnostics diag;
    SECTION("a generous budget: the estimate reaches the target") {
        RefinableMesh rm(scene, MeshOptions{}, diag);
        const long before = long(rm.plain().nodes.size());
        AdaptiveOptions ao;
        ao.targetError = 0.02;
        ao.targetNodes = 20 * before;
        AdaptiveStats st;
        const DiscontinuityMesh mesh = refineByError(rm, ao, diag, &st);
        INFO("nodes " << before << " -> " << mesh.nodes.size() << ", rounds " << st.rounds);
        REQUIRE(st.largestRelativeError.size() >= 2);
        CHECK(st.reachedTarget);
        CHECK_FALSE(st.reachedBudget);
        // The last estimate is that of the returned mesh, and it is at most the target.
        CHECK(st.largestRelativeError.back() <= ao.targetError);
        CHECK(st.largestRelativeError.front() > ao.targetError);
        CHECK(long(mesh.nodes.size()) > before);
        CHECK(long(mesh.nodes.size()) < ao.targetNodes);
        CHECK(st.inserted > 0);
    }
    SECTION("a tight budget: it stops there, above the target") {
        RefinableMesh rm(scene, MeshOptions{}, diag);
        const long before = long(rm.plain().nodes.size());
        AdaptiveOptions ao;
        ao.targetError = 0.001;
        ao.targetNodes = before + before / 10;
        AdaptiveStats st;
        const DiscontinuityMesh mesh = refineByError(rm, ao, diag, &st);
        CHECK(st.reachedBudget);
        CHECK_FALSE(st.reachedTarget);
        CHECK(long(mesh.nodes.size()) == ao.targetNodes);
        CHECK(st.largestRelativeError.back() > ao.targetError);
    }
}

TEST_CASE("refinement with interreflection: indirect rounds follow the direct ones", "[adaptive]") {
    const Scene scene = cube();
    Diagnostics diag;
    auto refine = [&](int indirectRounds, int bounces, AdaptiveStats& st,
                      std::optional<Solution>& solution) {
        RefinableMesh rm(scene, MeshOptions{}, diag);
        AdaptiveOptions ao;
        ao.targetError = 0.02;
        ao.targetNodes = 20 * long(rm.plain().nodes.size());
        ao.solve = SolveOptions{};
        ao.solve.maxBounces = bounces;
        ao.indirectRounds = indirectRounds;
        return refineByError(rm, ao, diag, &st, {}, &solution);
    };
    AdaptiveStats direct, both;
    std::optional<Solution> directSolution, bothSolution;
    const DiscontinuityMesh d = refine(0, 100, direct, directSolution);
    const DiscontinuityMesh b = refine(2, 100, both, bothSolution);
    INFO("direct only: " << d.nodes.size() << " nodes; with indirect rounds: " << b.nodes.size()
                         << " nodes, " << both.indirectRounds << " indirect rounds");
    // The direct rounds are the same; then the interreflection at the cube's contact with the
    // floor, rising fast away from it, is above the target and gets points.
    CHECK(both.largestRelativeError == direct.largestRelativeError);
    CHECK(direct.largestIndirectError.empty());
    CHECK(direct.indirectRounds == 0);
    REQUIRE(both.largestIndirectError.size() == 2);
    CHECK(both.largestIndirectError.front() > 0.02);
    CHECK(both.indirectRounds == 2);
    CHECK(b.nodes.size() > d.nodes.size());
    // Points were inserted after the last estimate, whose solve had fewer rays: no solution of
    // the returned mesh; without refinement by interreflection none either (the final solve
    // has interreflection, the estimates had not).
    CHECK_FALSE(bothSolution.has_value());
    CHECK_FALSE(directSolution.has_value());
    SECTION("direct light only: the last estimate's solve is the final solve") {
        AdaptiveStats st;
        std::optional<Solution> solution;
        const DiscontinuityMesh m = refine(2, 0, st, solution);
        CHECK(st.largestIndirectError.empty());
        REQUIRE(solution.has_value());
        SolveOptions so;
        so.maxBounces = 0;
        const Solution again = solveRadiosity(m, so, diag);
        CHECK(solution->radiosity == again.radiosity);
        CHECK(solution->irradiance == again.irradiance);
    }
}

TEST_CASE("refinement splits a polygon's edge where the light along it is not linear",
          "[adaptive]") {
    // The table's back right leg: its face toward +z (z = -0.325) is lit by the far end of the
    // right light past the tabletop's edge, and the light along the face's outer edge x = 0.575
    // falls from 0.043 at y = 0.525 to 0 at y = 0.64, concave. Triangles along that edge are
    // slivers below the size floor; only splitting the edge itself (a boundary edge, shared with
    // the leg's +x face) puts nodes on it. Before, the edge ran from y = 0.525 to 0.6375 without
    // a node and the interpolated light there was 35% low.
    Diagnostics diag;
    const Scene scene = loadScene(std::string(DMESH_SCENES_DIR) + "/table/table.obj", diag);
    RefinableMesh rm(scene, MeshOptions{}, diag);
    AdaptiveOptions ao;
    ao.targetError = 0.01;
    ao.targetNodes = 20 * long(rm.plain().nodes.size());
    AdaptiveStats st;
    std::optional<Solution> solution;
    const DiscontinuityMesh mesh = refineByError(rm, ao, diag, &st, {}, &solution);
    REQUIRE(solution.has_value());
    CHECK(st.reachedTarget);
    // The nodes on the edge, of the face's own triangles, by height.
    const double x = 0.575, z = -0.325;
    int face = -1;
    std::vector<std::pair<double, double>> edge;  // (y, irradiance)
    for (const MeshTriangle& t : mesh.triangles) {
        const MeshPolygon& poly = mesh.polygons[t.polygon];
        if (t.hidden || poly.name != "leg2" || !(poly.normal[2] > 0.99)) continue;
        face = t.polygon;
        for (int k : t.node) {
            const Vec3d& p = mesh.vertices[mesh.nodes[k].vertex];
            if (std::abs(p[0] - x) < 1e-9 && std::abs(p[2] - z) < 1e-9)
                edge.push_back({p[1], solution->irradiance[k][0]});
        }
    }
    REQUIRE(face >= 0);
    std::sort(edge.begin(), edge.end());
    edge.erase(std::unique(edge.begin(), edge.end()), edge.end());
    int between = 0;
    for (const auto& [y, e] : edge) between += y > 0.53 && y < 0.63;
    INFO("nodes on the edge between y = 0.53 and 0.63: " << between);
    CHECK(between >= 4);
    // Linear interpolation along the edge against the exact light (just inside the face: on
    // the edge itself the leg's other face grazes the point), relative to the light at the
    // edge's lit end.
    const OccluderSet occ(mesh);
    const std::vector<LightSource> lights = meshLights(mesh);
    double worst = 0, top = 0;
    for (double y = 0.53; y <= 0.63 + 1e-9; y += 0.005) {
        double exact = 0;
        for (const auto& l : lights)
            exact += l.radiance[0] * M_PI *
                     visibleFormFactor({x - 1e-7, y, z}, mesh.polygons[face].normal, face, l, occ);
        top = std::max(top, exact);
        const auto hi = std::upper_bound(edge.begin(), edge.end(), std::make_pair(y, 1e300));
        REQUIRE(hi != edge.begin());
        REQUIRE(hi != edge.end());
        const auto lo = std::prev(hi);
        const double f = (y - lo->first) / (hi->first - lo->first);
        const double interp = lo->second + f * (hi->second - lo->second);
        worst = std::max(worst, std::abs(interp - exact));
    }
    INFO("largest error along the edge " << worst << " of " << top);
    CHECK(top > 0.04);
    CHECK(worst < 0.02 * top);
}
