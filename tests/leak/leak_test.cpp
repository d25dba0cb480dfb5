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
    opt.solve.maxBounces = bounces;
    opt.adaptiveFactor = 4;  // discontinuity mesh refined a posteriori to 4x its nodes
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
                      << "; samples " << r.reference.samples.size());
            // An equal budget: the uniform mesh's node count is within 5% of the DM's.
            CHECK(std::abs(double(u.nodes) - d.nodes) <= 0.05 * d.nodes);
            CHECK(r.reference.samples.size() >= 1000000);
            CHECK(atMost(d.metrics.all.lightLeak, u.metrics.all.lightLeak, 1.0 / 20, 1e-4));
            // Shadow leak as defined (too dark where every light is fully visible) is, on these
            // scenes, mostly the undershoot of linear interpolation in smooth, concave lit
            // regions, not leaking shadow: on the Cornell box (direct light) the uniform mesh's
            // figure falls 4.5x and 4.0x for each 4x nodes (4.3e-4, 9.5e-5, 2.4e-5), as h^2
            // does, where a leak band would fall 2x. The discontinuity mesh spends nodes on its
            // curves, so at an equal budget its smooth regions are coarser: its overall shadow
            // leak is between about 1/20 and 1.7 times the uniform one's (above it on the Cornell
            // box with interreflection), so it is reported, not asserted. Around the contacts, in
            // the D0 band, the discontinuity mesh's leak is at most 1/20 of the uniform
            // one's, counting leaks both ways: a uniform grid line that straddles a D0 curve
            // leaks light or shadow depending on which side of it the grid's nodes fall, so
            // either figure alone depends on the grid's alignment (cube-on-floor, direct light:
            // the uniform band's shadow leak is 0.162 at 3,259 nodes and 0.0055 at 3,047, where
            // its light leak is 0.017 and 0.195; the DM's is 5.2e-4 and 1e-4 at both budgets).
            CHECK(atMost(d.metrics.d0Band.shadowLeak + d.metrics.d0Band.lightLeak,
                         u.metrics.d0Band.shadowLeak + u.metrics.d0Band.lightLeak, 1.0 / 20, 1e-4));
            CHECK(d.metrics.all.l1 <= u.metrics.all.l1 / 5);
            CHECK(d.metrics.all.l1 < u4.metrics.all.l1);
        }
    }
}
