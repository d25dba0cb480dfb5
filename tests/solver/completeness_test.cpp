// The completeness oracle (`dmesh check`) on the shipped scenes: recall (every change of the
// backprojection's structure along random segments is crossed by a discontinuity curve) and
// precision (every EV, VE and EEE edge separates two structures), per curve type.
//
// The thresholds, recall >= 0.99 and precision >= 0.95 for every type that occurs, are
// asserted on cube-on-floor, cornell-box, eee-bars, overlapping-shadows and table.
#include "check/completeness.h"
#include "io/scene_obj.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "common/test_support.h"
#include "core/scene.h"
#include "mesher/mesher.h"

using namespace dmesh;
using R = CompletenessReport;

namespace {

using dmesh::test::scenePath;

struct Checked {
    MeshInvariants invariants;
    CompletenessReport report;
};

Checked check(const std::string& name, int segments, int threads = 0) {
    Diagnostics diag;
    const Scene scene = loadScene(scenePath(name), diag);
    Checked c;
    const DiscontinuityMesh mesh = meshScene(scene, MeshOptions{}, diag, &c.invariants);
    CompletenessOptions opt;
    opt.segments = segments;
    opt.threads = threads;
    c.report = checkCompleteness(mesh, opt);
    return c;
}

const char* const kTypeNames[5] = {"d0", "ev", "ve", "eee", "all"};

/// A line of figures for INFO.
std::string summary(const R& r) {
    std::string s;
    for (int k = 0; k < 5; ++k) {
        const CompletenessCounts& c = r.counts[k];
        s += std::string(kTypeNames[k]) + ": found " + std::to_string(c.found) + "/" +
             std::to_string(c.changes) + ", real " + std::to_string(c.real) + "/" +
             std::to_string(c.edges) + " (dark " + std::to_string(c.spuriousDark) + "); ";
    }
    return s + "face-plane changes found " + std::to_string(r.foundByKind[R::kFacePlane]) + "/" +
           std::to_string(r.changesByKind[R::kFacePlane]);
}

}  // namespace

TEST_CASE("completeness oracle: recall and precision on the shipped scenes", "[solver][check]") {
    for (const char* name :
         {"cube-on-floor", "cornell-box", "eee-bars", "overlapping-shadows", "table"}) {
        const Checked c = check(name, 200);
        const R& r = c.report;
        INFO(name << ": " << summary(r));
        CHECK(c.invariants.ok());
        CHECK(r.segments == 200);
        CHECK(r.counts[R::kAll].changes > 150);  // the oracle sees the penumbrae
        for (int k : {R::kD0, R::kEV, R::kVE, R::kEEE}) {
            const CompletenessCounts& t = r.counts[k];
            INFO(kTypeNames[k]);
            if (t.changes > 0) CHECK(t.recall() >= 0.99);
            if (t.edges > 0) CHECK(t.precision() >= 0.95);
        }
        if (r.counts[R::kD0].edges > 0)
            CHECK(r.counts[R::kD0].precision() == 1.0);  // real by definition
    }
    // Every kind of event occurs in some scene: D0 (cube, Cornell, table), EEE (eee-bars,
    // overlapping-shadows, table), occluder-occluder EV (overlapping-shadows).
}

TEST_CASE("completeness oracle does not depend on the number of threads", "[solver][check]") {
    const Checked a = check("cube-on-floor", 24, 1);
    const Checked b = check("cube-on-floor", 24, 2);
    for (int k = 0; k < 5; ++k) {
        CHECK(a.report.counts[k].changes == b.report.counts[k].changes);
        CHECK(a.report.counts[k].found == b.report.counts[k].found);
        CHECK(a.report.counts[k].real == b.report.counts[k].real);
    }
    REQUIRE(a.report.misses.size() == b.report.misses.size());
    for (size_t i = 0; i < a.report.misses.size(); ++i) {
        CHECK(a.report.misses[i].from == b.report.misses[i].from);
        CHECK(a.report.misses[i].change == b.report.misses[i].change);
    }
}
