// The a posteriori refinement to a target error (pipeline/adaptive_mesh.h).
#include <catch2/catch.hpp>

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
