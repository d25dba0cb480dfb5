// The solver on meshed scenes: Howell's area-to-area factors through the mesh, energy balance in
// a closed box, one-sided values at the D0 curves of a box on a floor, exact against sampled
// direct light on the Cornell box, and independence of the thread count.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>

#include "common/test_support.h"
#include "core/geometry.h"
#include "core/scene.h"
#include "io/scene_obj.h"
#include "mesher/mesher.h"
#include "solver/backprojection.h"
#include "solver/radiosity.h"

using namespace dmesh;
using namespace dmesh::geo;

namespace {

using dmesh::test::scenePath;

/// Writes an OBJ + MTL scene into a fresh temporary folder and returns the OBJ's path.
std::string writeScene(const std::string& obj, const std::string& mtl) {
    char dir[] = "/tmp/dmesh-solver-XXXXXX";
    REQUIRE(mkdtemp(dir) != nullptr);
    const std::string path = std::string(dir) + "/scene.obj";
    std::ofstream(path) << "mtllib scene.mtl\n" << obj;
    std::ofstream(std::string(dir) + "/scene.mtl") << mtl;
    return path;
}

DiscontinuityMesh meshFile(const std::string& path, double maxEdgeRel = 0.05) {
    Diagnostics diag;
    const Scene scene = loadScene(path, diag);
    MeshOptions opt;
    opt.maxEdgeRelative = maxEdgeRel;
    return meshScene(scene, opt, diag);
}

/// Integral over the visible triangles of `polygon` of the linearly reconstructed node values.
Vec3d integrate(const DiscontinuityMesh& m, const std::vector<Vec3d>& values, int polygon = -1) {
    Vec3d sum{0, 0, 0};
    for (const auto& t : m.triangles) {
        if (t.hidden || (polygon >= 0 && t.polygon != polygon)) continue;
        const Vec3d& a = m.vertices[m.nodes[t.node[0]].vertex];
        const Vec3d& b = m.vertices[m.nodes[t.node[1]].vertex];
        const Vec3d& c = m.vertices[m.nodes[t.node[2]].vertex];
        const double area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
        for (int k = 0; k < 3; ++k) sum = madd(sum, values[t.node[k]], area / 3);
    }
    return sum;
}

int polygonNamed(const DiscontinuityMesh& m, const std::string& name) {
    for (size_t p = 0; p < m.polygons.size(); ++p)
        if (m.polygons[p].name == name) return int(p);
    FAIL("no polygon " << name);
    return -1;
}

const char* kLightMtl = "newmtl grey\nKd 0.5 0.5 0.5\n\nnewmtl light\nKd 0 0 0\nKe 1 1 1\n";

}  // namespace

TEST_CASE("node-to-light factors integrated over the mesh give Howell's area factors", "[solver]") {
    SolveOptions opt;
    opt.maxBounces = 0;
    Diagnostics diag;
    SECTION("parallel opposed unit squares at distance 1 (C-11): 0.199825") {
        const auto m = meshFile(writeScene("g receiver\nusemtl grey\n"
                                           "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
                                           "g light\nusemtl light\n"
                                           "v 0 0 1\nv 0 1 1\nv 1 1 1\nv 1 0 1\nf 5 6 7 8\n",
                                           kLightMtl),
                                0.02);
        const Solution s = solveRadiosity(m, opt, diag);
        const int r = polygonNamed(m, "receiver");
        const double f = integrate(m, s.irradiance, r)[0] / (M_PI * m.polygons[r].area);
        CHECK(f == Approx(0.199825).epsilon(0.005));
    }
    SECTION("perpendicular unit squares sharing an edge (C-14): 0.200044") {
        const auto m = meshFile(writeScene("g receiver\nusemtl grey\n"
                                           "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
                                           "g light\nusemtl light\n"
                                           "v 0 0 0\nv 0 1 0\nv 0 1 1\nv 0 0 1\nf 5 6 7 8\n",
                                           kLightMtl),
                                0.02);
        // The light in the plane x = 0 must face +x, towards the receiver.
        REQUIRE(m.polygons[polygonNamed(m, "light")].normal[0] == Approx(1.0));
        const Solution s = solveRadiosity(m, opt, diag);
        const int r = polygonNamed(m, "receiver");
        const double f = integrate(m, s.irradiance, r)[0] / (M_PI * m.polygons[r].area);
        CHECK(f == Approx(0.200044).epsilon(0.005));
    }
}

TEST_CASE("closed box of reflectance 0.5 with one emitting face: power = emitted / (1 - rho)",
          "[solver]") {
    // The unit cube seen from inside: every face's front points into the box.
    const std::string obj =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "g floor\nusemtl grey\nf 1 2 3 4\n"
        "g ceiling\nusemtl light\nf 5 8 7 6\n"
        "g wall_y0\nusemtl grey\nf 1 5 6 2\n"
        "g wall_y1\nusemtl grey\nf 4 3 7 8\n"
        "g wall_x0\nusemtl grey\nf 1 4 8 5\n"
        "g wall_x1\nusemtl grey\nf 2 6 7 3\n";
    const auto m = meshFile(writeScene(obj,
                                       "newmtl grey\nKd 0.5 0.5 0.5\n\n"
                                       "newmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n"));
    Diagnostics diag;
    SolveOptions opt;
    const Solution s = solveRadiosity(m, opt, diag);
    const SolveStats& st = s.stats;
    CHECK(st.converged);
    // Seen from inside a closed box, the patches cover the whole hemisphere of every node,
    // also at the edges and corners (shadow rays must not hit the walls they start or end on).
    CHECK(st.formFactorSumMin == Approx(1).epsilon(2e-3));
    CHECK(st.formFactorSumMax == Approx(1).epsilon(2e-3));
    CHECK(st.emittedPower[0] == Approx(M_PI).epsilon(1e-12));
    // Every emitted watt lands inside the box: the exact direct light integrates to it.
    CHECK(st.directPower[0] == Approx(M_PI).epsilon(0.01));
    CHECK(st.radiosityPower[0] == Approx(st.emittedPower[0] / (1 - 0.5)).epsilon(0.01));
    // Residuals fall geometrically, by about rho per iteration.
    REQUIRE(st.residuals.size() >= 3);
    CHECK(st.residuals[2] < st.residuals[0]);
    CHECK(st.residuals.back() < opt.tolerance);
}

TEST_CASE("closed box of reflectance 1: gathering stops at --bounces with a warning", "[solver]") {
    // Kd 1 is accepted from real models; in a closed box no light is ever absorbed, each bounce
    // adds about what the first did, and the iteration cannot converge. It must stop at the
    // bound, finite, and say why.
    const std::string obj =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "g floor\nusemtl white\nf 1 2 3 4\n"
        "g ceiling\nusemtl light\nf 5 8 7 6\n"
        "g wall_y0\nusemtl white\nf 1 5 6 2\n"
        "g wall_y1\nusemtl white\nf 4 3 7 8\n"
        "g wall_x0\nusemtl white\nf 1 4 8 5\n"
        "g wall_x1\nusemtl white\nf 2 6 7 3\n";
    const auto m = meshFile(writeScene(obj,
                                       "newmtl white\nKd 1 1 1\n\n"
                                       "newmtl light\nKd 1 1 1\nKe 1 1 1\n"),
                            0.1);
    Diagnostics diag;
    SolveOptions opt;
    opt.maxBounces = 20;
    const Solution s = solveRadiosity(m, opt, diag);
    const SolveStats& st = s.stats;
    CHECK_FALSE(st.converged);
    CHECK(st.iterations == 20);
    REQUIRE(st.residuals.size() == 20);
    CHECK(st.residuals.back() > 0.02);  // about 1/21: the 21st bounce is 1/21 of the sum
    for (const Vec3d& b : s.radiosity)
        for (double c : b) CHECK(std::isfinite(c));
    // Direct light and 20 bounces each carry about the emitted power: 21 pi reflected.
    CHECK(st.reflectedPower[0] == Approx(21 * M_PI).epsilon(0.05));
    REQUIRE(diag.warnings.size() == 1);
    CHECK(diag.warnings[0].find("gathering stopped after 20 iterations") != std::string::npos);
    CHECK(diag.warnings[0].find("some receivers have Kd 1 and reflect all the light they "
                                "receive, so in a closed scene interreflection does not "
                                "converge: the result holds 20 bounces") != std::string::npos);
}

TEST_CASE("cube on floor: one-sided values at the footprint's D0 curve", "[solver]") {
    const auto m = meshFile(scenePath("cube-on-floor"));
    Diagnostics diag;
    SolveOptions opt;
    opt.maxBounces = 0;
    const Solution s = solveRadiosity(m, opt, diag);
    for (size_t i = 0; i < m.nodes.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            REQUIRE(std::isfinite(s.radiosity[i][c]));
            REQUIRE(s.radiosity[i][c] >= 0);
        }
    }
    const int floor = polygonNamed(m, "floor");
    // Vertices of the floor's D0 curves (the cube's footprint, |x|, |z| <= 1/2 at y = 0).
    std::set<int> d0Vertices;
    for (const auto& c : m.curves)
        if (c.type == EdgeType::D0 && c.receiver == floor)
            d0Vertices.insert(c.vertices.begin(), c.vertices.end());
    REQUIRE(d0Vertices.size() >= 8);
    std::vector<char> hiddenOnly(m.nodes.size(), 1);
    for (const auto& t : m.triangles)
        for (int k : t.node)
            if (!t.hidden) hiddenOnly[k] = 0;
    const OccluderSet occ(m);
    const auto lights = meshLights(m);
    REQUIRE(lights.size() == 1);
    int inner = 0, outer = 0, lit = 0;
    for (size_t i = 0; i < m.nodes.size(); ++i) {
        if (m.nodes[i].polygon != floor || !d0Vertices.count(m.nodes[i].vertex)) continue;
        const Vec3d p = m.vertices[m.nodes[i].vertex];
        if (hiddenOnly[i]) {
            ++inner;  // the corner under the cube: no light at all
            CHECK(s.radiosity[i][0] == 0.0);
            CHECK(s.irradiance[i][0] == 0.0);
            continue;
        }
        ++outer;
        // The limit from outside, extrapolated from two points just outside the footprint.
        const Vec3d out = normalize(sub(s.evalPoint[i], p));
        REQUIRE(std::abs(std::max(std::abs(p[0]), std::abs(p[2])) - 0.5) < 1e-12);
        const Vec3d up{0, 1, 0};
        const double delta = 1e-4;
        const double f1 = visibleFormFactor(madd(p, out, delta), up, floor, lights[0], occ);
        const double f2 = visibleFormFactor(madd(p, out, 2 * delta), up, floor, lights[0], occ);
        const double limit = M_PI * lights[0].radiance[0] * (2 * f1 - f2);
        INFO("node " << i << " at " << p[0] << " " << p[1] << " " << p[2]);
        // Nodes in the umbra behind the cube have zero light on both sides.
        CHECK(s.irradiance[i][0] == Approx(limit).epsilon(1e-5).margin(1e-9));
        if (limit > 1e-6) ++lit;
    }
    CHECK(inner > 0);
    CHECK(outer > 0);
    CHECK(lit > outer / 4);  // the side towards the light is lit
}

TEST_CASE("exact and sampled direct light agree on the Cornell box", "[solver]") {
    const auto m = meshFile(scenePath("cornell-box"));
    Diagnostics diag;
    SolveOptions exact;
    exact.maxBounces = 0;
    SolveOptions sampled = exact;
    sampled.direct = DirectMethod::Sampled;
    sampled.directRays = 256;
    const Solution a = solveRadiosity(m, exact, diag);
    const Solution b = solveRadiosity(m, sampled, diag);
    REQUIRE(b.stats.directRays > 0);
    const auto lights = meshLights(m);
    double sumDiff = 0, sumE = 0, maxE = 0;
    int outliers = 0, compared = 0;
    for (const auto& e : a.irradiance) maxE = std::max(maxE, e[0]);
    for (size_t i = 0; i < m.nodes.size(); ++i) {
        const double ea = a.irradiance[i][0], eb = b.irradiance[i][0];
        double unocc = 0;
        for (const auto& l : lights)
            unocc += M_PI * l.radiance[0] *
                     unoccludedFormFactor(a.evalPoint[i], m.polygons[m.nodes[i].polygon].normal, l);
        // 256 stratified rays: a visibility fraction off by more than 1/8 would be a bug. Points
        // level with the light (the top of the walls) get ~1e-7 either way.
        if (std::abs(ea - eb) > 0.125 * unocc + 1e-6 * maxE) {
            ++outliers;
            UNSCOPED_INFO("node " << i << " " << m.polygons[m.nodes[i].polygon].name << " exact "
                                  << ea << " sampled " << eb << " unoccluded " << unocc);
        }
        sumDiff += std::abs(ea - eb);
        sumE += ea;
        ++compared;
    }
    CHECK(outliers == 0);
    // Mean absolute difference relative to the mean value: the sampling error, well under 1%.
    CHECK(sumDiff / sumE < 0.01);
    CHECK(compared == int(m.nodes.size()));
}

TEST_CASE("the solution does not depend on the number of threads", "[solver]") {
    const auto m = meshFile(scenePath("cube-on-floor"));
    Diagnostics diag;
    SolveOptions one;
    one.threads = 1;
    SolveOptions two = one;
    two.threads = 2;
    const Solution a = solveRadiosity(m, one, diag);
    const Solution b = solveRadiosity(m, two, diag);
    CHECK(a.stats.iterations == b.stats.iterations);
    CHECK(a.radiosity == b.radiosity);
    CHECK(a.stats.gatherRays == b.stats.gatherRays);
}

TEST_CASE("degenerate configurations solve to finite, non-negative values", "[solver]") {
    for (const char* name :
         {"penetrate", "facetoface", "boxinbox", "lighttouch", "collinear", "vertexinlight",
          "coplanaroverlap", "planethroughlight", "vertexonly", "bigcoords"}) {
        INFO(name);
        const auto m = meshFile(std::string(DMESH_FIXTURES_DIR) + "/degenerate/" + name + ".obj");
        Diagnostics diag;
        SolveOptions opt;
        opt.maxBounces = 5;
        const Solution s = solveRadiosity(m, opt, diag);
        int bad = 0;
        for (const auto& b : s.radiosity)
            for (double v : b) bad += !(std::isfinite(v) && v >= 0);
        CHECK(bad == 0);
        CHECK(s.stats.radiosityPower[0] > 0);
        // Nothing reflects more than it receives: radiosity power <= emitted / (1 - rho), rho <=
        // 0.5.
        CHECK(s.stats.radiosityPower[0] <= 2 * s.stats.emittedPower[0] * 1.01);
    }
}

TEST_CASE("a probe at a node gathers the node's interreflection", "[solver]") {
    // The cube on the floor: nodes at the contact and on open floor, walls and cube faces.
    const auto m = meshFile(scenePath("cube-on-floor"));
    Diagnostics diag;
    SolveOptions opt;
    opt.tolerance = 1e-6;
    opt.nearRays = 8;  // 64 per near-field piece: the probe's jitter is not the node's
    const Solution s = solveRadiosity(m, opt, diag);
    // Every 5th visible node off the lights and off the creases and the contact (where the
    // solver starts a node's rays inside its widest corner, and a probe's from the point),
    // probed where the solver evaluated it. The unit cube stands on the floor y = 0.
    std::vector<SurfacePoint> probes;
    std::vector<int> node;
    std::vector<uint8_t> visible(m.nodes.size(), 0);
    for (const auto& t : m.triangles)
        if (!t.hidden)
            for (int k = 0; k < 3; ++k) visible[t.node[k]] = 1;
    for (size_t i = 0; i < m.nodes.size(); i += 5) {
        const int polygon = m.nodes[i].polygon;
        if (!visible[i] || m.polygons[polygon].light) continue;
        const Vec3d& v = m.vertices[m.nodes[i].vertex];
        const bool onCube =
            std::abs(v[0]) <= 0.5 + 1e-3 && std::abs(v[2]) <= 0.5 + 1e-3 && v[1] <= 1 + 1e-3;
        const bool onEdge = (std::abs(std::abs(v[0]) - 0.5) < 1e-3) +
                                (std::abs(std::abs(v[2]) - 0.5) < 1e-3) +
                                (std::abs(v[1]) < 1e-3 || std::abs(v[1] - 1) < 1e-3) >=
                            2;
        if (onCube && onEdge) continue;
        probes.push_back({polygon, s.evalPoint[i]});
        node.push_back(int(i));
    }
    REQUIRE(probes.size() > 50);
    const std::vector<Vec3d> g = gatherAtPoints(m, s, opt, probes);
    REQUIRE(g.size() == probes.size());
    // The node's own gather: B = rho (E + G), so G = B / rho - E (the scene emits nowhere else).
    double worst = 0, sumAbs = 0, sumRef = 0;
    int compared = 0;
    for (size_t q = 0; q < probes.size(); ++q) {
        const int i = node[q];
        const Vec3d& rho = m.materials[m.polygons[m.nodes[i].polygon].material].kd;
        const double gNode = s.radiosity[i][1] / rho[1] - s.irradiance[i][1];
        if (!(gNode > 0)) continue;
        const double rel = std::abs(g[q][1] - gNode) / gNode;
        worst = std::max(worst, rel);
        sumAbs += std::abs(g[q][1] - gNode);
        sumRef += gNode;
        ++compared;
    }
    INFO(compared << " probes: worst relative difference " << worst << ", overall "
                  << sumAbs / sumRef);
    REQUIRE(compared > 50);
    // The same patches and samples; only the near field's jitter and the shadow rays' origin
    // differ (measured: worst 0.26%, overall 0.04%).
    CHECK(sumAbs / sumRef < 2e-3);
    CHECK(worst < 0.01);
    SECTION("without interreflection, or of another mesh") {
        SolveOptions direct = opt;
        direct.maxBounces = 0;
        for (const Vec3d& v : gatherAtPoints(m, s, direct, probes)) CHECK(maxComponent(v) == 0);
        Solution wrong = s;
        wrong.radiosity.pop_back();
        CHECK_THROWS_AS(gatherAtPoints(m, wrong, opt, probes), SceneError);
    }
}
