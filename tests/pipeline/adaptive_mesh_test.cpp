// The a posteriori refinement to a target error (pipeline/adaptive_mesh.h).
#include <catch2/catch.hpp>

#include <optional>
#include <string>

#include "io/scene_obj.h"
#include "pipeline/adaptive_mesh.h"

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
