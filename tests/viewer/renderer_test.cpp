// The renderer: radiance of an unoccluded floor point against the analytic form factor, thread
// independence, the wire overlay on a D0 edge, cameras, the error of the shaded image, and the
// pipeline's view stage.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <fstream>

#include "core/scene.h"
#include "io/scene_obj.h"
#include "mesher/mesher.h"
#include "pipeline/pipeline.h"
#include "solver/backprojection.h"
#include "solver/form_factor.h"
#include "solver/radiosity.h"
#include "viewer/camera.h"
#include "viewer/image.h"
#include "viewer/renderer.h"

using namespace dmesh;

namespace {

struct Solved {
    DiscontinuityMesh mesh;
    Solution solution;
};

const Solved& cubeDirect() {
    static const Solved s = [] {
        Diagnostics diag;
        const Scene scene =
            loadScene(std::string(DMESH_SCENES_DIR) + "/cube-on-floor/cube-on-floor.obj", diag);
        pipeline::Options po;
        // Fine enough that linear interpolation at the peak under the light is within 0.5%
        // (at the default 5% of the diagonal it undershoots by 1.3%).
        po.mesh.maxEdgeRelative = 0.025;
        po.targetError = 0;  // the mesh as meshed: no a posteriori refinement
        po.solve.maxBounces = 0;
        pipeline::RunResult run = pipeline::run(scene, po, diag);
        REQUIRE(run.invariants.ok());
        Solved r;
        r.mesh = std::move(run.mesh);
        r.solution = std::move(run.solution);
        return r;
    }();
    return s;
}

Camera sceneCamera() {
    return readCameraJson(std::string(DMESH_SCENES_DIR) + "/cube-on-floor/camera.json");
}

}  // namespace

TEST_CASE("a floor point under the light has radiance rho * E / pi", "[viewer]") {
    const Solved& s = cubeDirect();
    const SceneView view(s.mesh, s.solution.radiosity, s.solution.irradiance);
    // Looking straight down at (1.5, 0, 0.5), under the light's centre, from below the light.
    Camera cam;
    cam.eye = {1.5, 2, 0.5};
    cam.target = {1.5, 0, 0.5};
    cam.up = {0, 0, 1};
    cam.fovDegrees = 5;
    cam.width = cam.height = 33;
    const std::vector<Vec3d> light{{1, 3, 0}, {2, 3, 0}, {2, 3, 1}, {1, 3, 1}};
    const double f = pointPolygonFormFactor({1.5, 0, 0.5}, {0, 1, 0}, light);
    const double expected = 0.5 * M_PI * 10 * f / M_PI;  // rho * E / pi, E = pi * Le * F
    for (RenderMode mode : {RenderMode::Shaded, RenderMode::Reference}) {
        RenderOptions opt;
        opt.mode = mode;
        const Image img = view.render(cam, opt);
        INFO(renderModeName(mode));
        for (int c = 0; c < 3; ++c) CHECK(img.at(16, 16)[c] == Approx(expected).epsilon(0.01));
    }
}

TEST_CASE("multi-jittered pixel samples fill every cell and every fine row and column once",
          "[viewer]") {
    // What this buys at an edge: the fraction of a pixel below a horizontal edge at height c is
    // counted to within one sample in kk^2, where kk x kk jittered samples can be off by kk.
    for (int kk : {1, 2, 3, 8}) {
        const int n = kk * kk;
        std::vector<double> sx, sy;
        for (uint64_t seed = 0; seed < 50; ++seed) {
            SplitMix64 rng = SplitMix64::stream(7, seed);
            multiJittered(kk, rng, sx, sy);
            REQUIRE(sx.size() == size_t(n));
            std::vector<int> cell(size_t(n), 0), col(size_t(n), 0), row(size_t(n), 0);
            for (int i = 0; i < n; ++i) {
                REQUIRE(sx[size_t(i)] >= 0);
                REQUIRE(sx[size_t(i)] <= 1);
                REQUIRE(sy[size_t(i)] >= 0);
                REQUIRE(sy[size_t(i)] <= 1);
                const int fx = std::min(n - 1, int(sx[size_t(i)] * n));
                const int fy = std::min(n - 1, int(sy[size_t(i)] * n));
                ++cell[size_t((fy / kk) * kk + fx / kk)];
                ++col[size_t(fx)];
                ++row[size_t(fy)];
            }
            for (int i = 0; i < n; ++i) {
                CHECK(cell[size_t(i)] == 1);
                CHECK(col[size_t(i)] == 1);
                CHECK(row[size_t(i)] == 1);
            }
            for (double c = 0.013; c < 1; c += 0.047) {
                int below = 0;
                for (double y : sy) below += y < c;
                CHECK(std::abs(below - c * n) <= 1.0);
            }
        }
    }
}

TEST_CASE("images do not depend on the number of threads", "[viewer]") {
    const Solved& s = cubeDirect();
    const SceneView view(s.mesh, s.solution.radiosity, s.solution.irradiance);
    Camera cam = sceneCamera();
    cam.width = 96;
    cam.height = 64;
    for (RenderMode mode : {RenderMode::Shaded, RenderMode::Reference, RenderMode::Wire}) {
        RenderOptions one, two;
        one.mode = two.mode = mode;
        one.threads = 1;
        two.threads = 2;
        const Image a = view.render(cam, one), b = view.render(cam, two);
        INFO(renderModeName(mode));
        CHECK(a.pixels == b.pixels);
    }
}

TEST_CASE("the wire overlay colours a D0 edge of the cube's footprint", "[viewer]") {
    const Solved& s = cubeDirect();
    const SceneView view(s.mesh, s.solution.radiosity, s.solution.irradiance);
    const Camera cam = sceneCamera();
    RenderOptions opt;
    opt.mode = RenderMode::Wire;
    const Image img = view.render(cam, opt);
    const CameraFrame frame(cam);
    // Points of the footprint's edges that face the camera (z = 1/2 and x = 1/2, on the floor).
    int checked = 0;
    for (const Vec3d& p :
         std::vector<Vec3d>{{-0.2, 0, 0.5}, {0.1, 0, 0.5}, {0.5, 0, 0.2}, {0.5, 0, -0.3}}) {
        const auto q = frame.project(p);
        REQUIRE(q);
        const int x = int((*q)[0]), y = int((*q)[1]);
        INFO("pixel " << x << " " << y);
        const Rgb c = img.at(x, y);
        const Rgb d0 = overlayColour(EdgeType::D0);
        CHECK(c == d0);
        ++checked;
    }
    CHECK(checked == 4);
    // The footprint's edges on the floor are D0 in the overlay, on the floor's side.
    int d0Edges = 0;
    for (size_t t = 0; t < s.mesh.triangles.size(); ++t)
        for (int e = 0; e < 3; ++e) d0Edges += view.overlayType(int(t), e) == EdgeType::D0;
    CHECK(d0Edges > 0);
}

TEST_CASE("cameras: problems are named, files are checked", "[viewer]") {
    Camera c;
    CHECK_FALSE(cameraProblem(c).has_value());
    c.fovDegrees = 0;
    REQUIRE(cameraProblem(c).has_value());
    CHECK_THAT(*cameraProblem(c), Catch::Contains("field of view"));
    c = Camera{};
    c.target = c.eye;
    CHECK_THAT(*cameraProblem(c), Catch::Contains("same point"));
    c = Camera{};
    c.up = {0, 0, 1};  // parallel to eye -> target
    CHECK_THAT(*cameraProblem(c), Catch::Contains("parallel"));
    char dir[] = "/tmp/dmesh-camera-XXXXXX";
    REQUIRE(mkdtemp(dir));
    const std::string bad = std::string(dir) + "/camera.json";
    std::ofstream(bad) << "{\"eye\": [0, 0, 1], \"target\": [0, 0, 1]}";
    CHECK_THROWS_WITH(readCameraJson(bad),
                      Catch::Contains("camera.json") && Catch::Contains("same point"));
    std::ofstream(bad) << "{\"eye\": [0, 0], \"target\": [0, 0, 1]}";
    CHECK_THROWS_WITH(readCameraJson(bad), Catch::Contains("\"eye\" must be [x, y, z]"));
    std::ofstream(bad) << "{\"eye\": [0, 0, ";
    CHECK_THROWS_WITH(readCameraJson(bad), Catch::Contains("malformed camera JSON"));
    const Camera sc = sceneCamera();
    CHECK(sc.eye == Vec3d{6, 5, 9});
    CHECK(sc.fovDegrees == 40);
    // Framing a box: every corner projects inside the image.
    const Camera fr = frameBox({-1, 0, -2}, {3, 1, 2}, 200, 100);
    const CameraFrame f(fr);
    for (int i = 0; i < 8; ++i) {
        const Vec3d p{i & 1 ? 3.0 : -1.0, i & 2 ? 1.0 : 0.0, i & 4 ? 2.0 : -2.0};
        const auto q = f.project(p);
        REQUIRE(q);
        CHECK((*q)[0] >= 0);
        CHECK((*q)[0] <= 200);
        CHECK((*q)[1] >= 0);
        CHECK((*q)[1] <= 100);
    }
    ::unlink(bad.c_str());
    ::rmdir(dir);
}

TEST_CASE("shaded against reference on the discontinuity mesh: small error", "[viewer]") {
    const Solved& s = cubeDirect();
    const SceneView view(s.mesh, s.solution.radiosity, s.solution.irradiance);
    Camera cam = sceneCamera();
    cam.width = cam.height = 128;
    RenderOptions opt;
    opt.mode = RenderMode::Shaded;
    const Image shaded = view.render(cam, opt);
    opt.mode = RenderMode::Reference;
    RenderStats st;
    const Image ref = view.render(cam, opt, &st);
    CHECK(st.backprojections > 0);
    double diff = 0, sum = 0;
    for (size_t i = 0; i < ref.pixels.size(); ++i) {
        diff += std::abs(shaded.pixels[i][1] - ref.pixels[i][1]);
        sum += ref.pixels[i][1];
    }
    REQUIRE(sum > 0);
    // Relative L1 difference over the image (direct light only, default mesh).
    INFO("relative L1 " << diff / sum);
    CHECK(diff / sum < 0.02);
    // Flat shading is worse than linear.
    opt.mode = RenderMode::Flat;
    const Image flat = view.render(cam, opt);
    double diffFlat = 0;
    for (size_t i = 0; i < ref.pixels.size(); ++i)
        diffFlat += std::abs(flat.pixels[i][1] - ref.pixels[i][1]);
    CHECK(diffFlat > diff);
}

TEST_CASE("the pipeline runs mesh, solve and view once, as the stages chained by hand",
          "[viewer]") {
    Diagnostics diag;
    const Scene scene =
        loadScene(std::string(DMESH_SCENES_DIR) + "/cube-on-floor/cube-on-floor.obj", diag);
    pipeline::Options po;
    po.targetError = 0;  // compared with the mesh as meshed below
    po.solve.maxBounces = 0;
    po.camera = [](const DiscontinuityMesh&) {
        Camera cam = sceneCamera();
        cam.width = 48;
        cam.height = 32;
        return cam;
    };
    po.view.render.samples = 1;
    std::vector<std::string> order;
    pipeline::Hooks hooks;
    hooks.meshed = [&](pipeline::RunResult&) { order.push_back("meshed"); };
    hooks.solved = [&](pipeline::RunResult&) { order.push_back("solved"); };
    const pipeline::RunResult r = pipeline::run(scene, po, diag, {}, hooks);
    CHECK(order == std::vector<std::string>{"meshed", "solved"});
    CHECK(r.invariants.ok());
    const DiscontinuityMesh byHand = meshScene(scene, MeshOptions{}, diag);
    CHECK(r.mesh.nodes.size() == byHand.nodes.size());
    CHECK(r.mesh.triangles.size() == byHand.triangles.size());
    const Solution sol = solveRadiosity(byHand, po.solve, diag);
    CHECK(r.solution.radiosity == sol.radiosity);
    for (const Image* img :
         {&r.images.shaded, &r.images.wire, &r.images.reference, &r.images.error}) {
        CHECK(img->width == 48);
        CHECK(img->height == 32);
    }
    CHECK(r.images.errorStats.backprojections > 0);
    CHECK(r.images.exposure == r.images.shadedStats.exposure);
}
