// Property tests on random scenes: every seed's scene must mesh with the exact invariants, give a
// valid plain mesh, and solve to finite, non-negative values within the energy bound. A failing
// seed is written as OBJ+MTL (DMESH_PROPERTY_DUMP, default the system temp folder) so that it
// can become a regression scene (tests/property/README.md).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "io/scene_obj.h"
#include "property_checks.h"
#include "random_scene.h"

namespace fs = std::filesystem;
using namespace dmesh;
using dmesh::property::joined;
using dmesh::property::Outcome;

namespace {

/// Default seeds: about 60 s on the development machine (2 shared cores, Release build).
constexpr uint64_t kDefaultFirstSeed = 1;
constexpr uint64_t kDefaultSeedCount = 60;

struct SeedRange {
    uint64_t first = kDefaultFirstSeed;
    uint64_t count = kDefaultSeedCount;
};

/// DMESH_PROPERTY_SEEDS="first:count" (both decimal), else the default range.
SeedRange seedRange() {
    SeedRange r;
    const char* env = std::getenv("DMESH_PROPERTY_SEEDS");
    if (!env || !*env) return r;
    const std::string s(env);
    const size_t colon = s.find(':');
    char* end = nullptr;
    bool ok = colon != std::string::npos && colon > 0 && colon + 1 < s.size();
    if (ok) {
        r.first = std::strtoull(s.c_str(), &end, 10);
        ok = end == s.c_str() + colon;
    }
    if (ok) {
        r.count = std::strtoull(s.c_str() + colon + 1, &end, 10);
        ok = *end == '\0';
    }
    if (!ok)
        throw std::invalid_argument("DMESH_PROPERTY_SEEDS='" + s +
                                    "': expected FIRST:COUNT, e.g. 1:60");
    return r;
}

fs::path dumpDir() {
    const char* env = std::getenv("DMESH_PROPERTY_DUMP");
    fs::path dir = env && *env ? fs::path(env) : fs::temp_directory_path();
    fs::create_directories(dir);
    return dir;
}

/// Seconds one scene's check may take before it is killed and counts as failed (0: no limit).
unsigned seedTimeout() {
    const char* env = std::getenv("DMESH_PROPERTY_SEED_TIMEOUT");
    return env && *env ? unsigned(std::strtoul(env, nullptr, 10)) : 300u;
}

fs::path fixturesDir() { return fs::path(DMESH_PROPERTY_FIXTURES_DIR); }

/// The regression scenes of tests/fixtures/property/regressions.txt: `NAME.obj fixed` must pass,
/// `NAME.obj open` is a known bug (run, reported, allowed to fail). `#` starts a comment.
std::vector<std::string> regressionScenes(const std::string& status) {
    std::ifstream in(fixturesDir() / "regressions.txt");
    REQUIRE(in.good());
    std::vector<std::string> names;
    for (std::string line; std::getline(in, line);) {
        line = line.substr(0, line.find('#'));
        std::istringstream words(line);
        std::string name, st;
        if (!(words >> name)) continue;
        words >> st;
        INFO("regressions.txt: '" << line << "'");
        REQUIRE((st == "fixed" || st == "open"));
        if (st == status) names.push_back(name);
    }
    return names;
}

void checkRegressionScene(const std::string& name, bool open) {
    INFO("regression scene " << (fixturesDir() / name).string());
    Diagnostics diag;
    LoadOptions lo;
    lo.requireLight = false;  // a light-less regression scene must be rejected by the mesher
    const Scene scene = loadScene((fixturesDir() / name).string(), diag, lo);
    const Outcome out = property::checkSceneIsolated(scene, {}, seedTimeout());
    INFO("failures:" << joined(out.failures));
    if (open && out.ok()) WARN(name << " passes now: mark it fixed in regressions.txt");
    CHECK(out.ok());
}

}  // namespace

TEST_CASE("random scenes mesh with the exact invariants and solve to sane values", "[property]") {
    const SeedRange range = seedRange();
    const fs::path dump = dumpDir();
    double total = 0, slowest = 0;
    uint64_t slowestSeed = 0, failed = 0, rejected = 0;
    int zeroArea = 0, nonPlanar = 0, withD0 = 0, withHidden = 0;
    long long triangles = 0;
    for (uint64_t seed = range.first; seed < range.first + range.count; ++seed) {
        const Scene scene = property::randomScene(seed);
        const fs::path path = dump / ("seed-" + std::to_string(seed) + ".obj");
        const Outcome out = property::checkSceneIsolated(scene, {}, seedTimeout());
        const double s = out.meshSeconds + out.solveSeconds;
        total += s;
        if (s > slowest) slowest = s, slowestSeed = seed;
        triangles += out.triangles;
        zeroArea += out.warnedZeroArea;
        nonPlanar += out.warnedNonPlanar;
        withD0 += out.curvesD0 > 0;
        withHidden += out.hiddenTriangles > 0;
        rejected += out.rejected;
        if (out.ok()) continue;
        ++failed;
        std::string where;
        try {
            property::writeSceneObj(
                scene, path.string(),
                "seed " + std::to_string(seed) + " of property_test:" + joined(out.failures));
            Diagnostics diag;
            LoadOptions lo;
            lo.requireLight = false;
            const std::string diff =
                property::sceneDifference(scene, loadScene(path.string(), diag, lo));
            where =
                path.string() + (diff.empty() ? "" : " (does NOT load back equal: " + diff + ")");
        } catch (const std::exception& e) {
            where = std::string("(could not write it: ") + e.what() + ")";
        }
        std::cerr << "property_test: seed " << seed << " FAILED; scene written to " << where
                  << joined(out.failures) << "\n";
        INFO("seed " << seed << " (" << scene.faces.size() << " faces); scene written to " << where
                     << joined(out.failures));
        CHECK(out.ok());
    }
    std::printf(
        "property_test: seeds %llu:%llu, %llu failed, %llu rejected (no usable light); "
        "%.3f s per seed (mesh + solve), slowest seed %llu %.2f s; %.0f triangles per "
        "seed; seeds with zero-area faces %d, non-planar faces %d, D0 curves %d, hidden "
        "triangles %d\n",
        static_cast<unsigned long long>(range.first), static_cast<unsigned long long>(range.count),
        static_cast<unsigned long long>(failed), static_cast<unsigned long long>(rejected),
        range.count ? total / double(range.count) : 0.0,
        static_cast<unsigned long long>(slowestSeed), slowest,
        range.count ? double(triangles) / double(range.count) : 0.0, zeroArea, nonPlanar, withD0,
        withHidden);
    std::fflush(stdout);
    // The generator must exercise the paths it is there for.
    if (range.count >= 50) {
        CHECK(zeroArea > 0);
        CHECK(nonPlanar > 0);
        CHECK(uint64_t(withD0) > range.count / 2);
        CHECK(withHidden > 0);
    }
}

TEST_CASE("random scenes are deterministic and load back equal from their OBJ", "[property]") {
    const SeedRange range = seedRange();
    const fs::path dir =
        fs::temp_directory_path() / ("dmesh-property-roundtrip-" + std::to_string(getpid()));
    fs::create_directories(dir);
    for (uint64_t seed = range.first; seed < range.first + range.count; ++seed) {
        INFO("seed " << seed);
        const Scene scene = property::randomScene(seed);
        CHECK(property::sceneDifference(scene, property::randomScene(seed)).empty());
        REQUIRE(!scene.faces.empty());
        const fs::path path = dir / ("seed-" + std::to_string(seed) + ".obj");
        property::writeSceneObj(scene, path.string());
        Diagnostics diag;
        LoadOptions lo;
        lo.requireLight = false;
        const Scene back = loadScene(path.string(), diag, lo);
        INFO("loader warnings: " << joined(diag.warnings));
        CHECK(property::sceneDifference(scene, back) == "");
        CHECK(diag.warnings.empty());
    }
    if (range.count >= 2)
        CHECK(!property::sceneDifference(property::randomScene(range.first),
                                         property::randomScene(range.first + 1))
                   .empty());
    std::error_code ec;
    fs::remove_all(dir, ec);
}

TEST_CASE("regression scenes of fixed bugs mesh and solve", "[property]") {
    for (const std::string& name : regressionScenes("fixed")) checkRegressionScene(name, false);
}

TEST_CASE("regression scenes of open bugs (known failures, reported)", "[property][!mayfail]") {
    for (const std::string& name : regressionScenes("open")) checkRegressionScene(name, true);
}
