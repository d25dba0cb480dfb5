// Leak comparison at an equal node budget: the discontinuity mesh against a uniform mesh on the
// scenes where uniform meshes leak (Heckbert 1992), direct light only and with interreflection.
#include <catch2/catch.hpp>

#include <string>

#include "core/scene.h"
#include "io/scene_obj.h"
#include "study/leak_compare.h"

using namespace dmesh;

namespace {

CompareResult compare(const std::string& name, int bounces) {
    Diagnostics diag;
    const Scene scene =
        loadScene(std::string(DMESH_SCENES_DIR) + "/" + name + "/" + name + ".obj", diag);
    CompareOptions opt;
    opt.run.solve.maxBounces = bounces;
    opt.run.adaptive = 4;  // discontinuity mesh refined a posteriori to 4x its nodes
    opt.budgets = {1, 4};
    return compareScene(scene, opt, diag);
}

/// At most `factor` times the uniform mesh's figure, or below `floor` where that is tiny.
bool atMost(double dm, double uniform, double factor, double floor) {
    return dm <= factor * uniform || (uniform < floor && dm < floor);
}

}  // namespace

TEST_CASE("discontinuity meshes do not leak where uniform meshes do", "[leak]") {
    const std::string scenes[] = {"cube-on-floor", "wall-light-leak", "panel-shadow-leak",
                                  "cornell-box"};
    for (const std::string& name : scenes) {
        for (int bounces : {0, 100}) {
            const CompareResult r = compare(name, bounces);
            const auto& d = r.discontinuityEntry;
            const auto& u = r.uniformEntries.at(0);
            const auto& u4 = r.uniformEntries.at(1);
            INFO(name << (bounces ? ", with interreflection" : ", direct light only")
                      << ": nodes DM " << d.nodes << ", uniform " << u.nodes << ", uniform x4 "
                      << u4.nodes << "; L1 " << d.metrics.all.l1 << " / " << u.metrics.all.l1
                      << " / " << u4.metrics.all.l1 << "; light leak " << d.metrics.all.lightLeak
                      << " / " << u.metrics.all.lightLeak << "; shadow leak "
                      << d.metrics.all.shadowLeak << " / " << u.metrics.all.shadowLeak
                      << "; lit undershoot " << d.metrics.all.litUndershoot << " / "
                      << u.metrics.all.litUndershoot << "; shadow band " << r.reference.shadowBand
                      << "; samples " << r.reference.samples.size());
            WARN("figures: " << name << " bounces " << bounces << " shadow leak DM "
                             << d.metrics.all.shadowLeak << " uniform " << u.metrics.all.shadowLeak
                             << " lit undershoot DM " << d.metrics.all.litUndershoot << " uniform "
                             << u.metrics.all.litUndershoot << " h " << r.reference.shadowBand);
            // An equal budget: the uniform mesh's node count is within 5% of the DM's.
            CHECK(std::abs(double(u.nodes) - d.nodes) <= 0.05 * d.nodes);
            CHECK(r.reference.samples.size() >= 1000000);
            CHECK(atMost(d.metrics.all.lightLeak, u.metrics.all.lightLeak, 1.0 / 20, 1e-4));
            // Shadow leak: too dark where every light is fully visible, within one uniform
            // element of a point where one is not, the band where a mesh that does not follow the
            // shadow boundaries spreads the shadow. The lit undershoot (the same, anywhere fully
            // lit) is reported, not asserted: in smooth lit regions it is the undershoot of
            // linear interpolation, which falls as h^2 and which no mesh removes at an equal
            // budget (the DM spends its nodes on its curves, so its smooth regions are coarser).
            // Measured: 24x (cube-on-floor) to 280x (panel-shadow-leak) lower; on the Cornell box,
            // whose shadows are soft, 5x and 10x, both below the 1e-4 floor.
            CHECK(atMost(d.metrics.all.shadowLeak, u.metrics.all.shadowLeak, 1.0 / 20, 1e-4));
            // Around the contacts, in the D0 band, the discontinuity mesh's leak is at most 1/20
            // of the uniform one's, counting leaks both ways: a uniform grid line that straddles
            // a D0 curve leaks light or shadow depending on which side of it the grid's nodes
            // fall, so either figure alone depends on the grid's alignment.
            CHECK(atMost(d.metrics.d0Band.shadowLeak + d.metrics.d0Band.lightLeak,
                         u.metrics.d0Band.shadowLeak + u.metrics.d0Band.lightLeak, 1.0 / 20, 1e-4));
            CHECK(d.metrics.all.l1 <= u.metrics.all.l1 / 5);
            CHECK(d.metrics.all.l1 < u4.metrics.all.l1);
        }
    }
}
