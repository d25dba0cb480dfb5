// The solver's output files: the PLY round trip is lossless to float, the colour OBJ and the
// JSON report hold what they promise, and failures leave nothing behind.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_support.h"
#include "io/solution_ply.h"

using namespace dmesh;
namespace fs = std::filesystem;

namespace {

/// A fresh directory under the system's temp directory, removed with everything in it at the end.
using dmesh::test::TempDir;

/// Two polygons: a receiver "floor tile" (two triangles, the second hidden) and a light "lamp"
/// (one triangle). Seven nodes on six vertices: nodes 3 and 6 share vertex 5 (a crack).
DiscontinuityMesh syntheticMesh() {
    DiscontinuityMesh m;
    m.materials = {Material{"white", {0.7, 0.7, 0.7}, {0, 0, 0}},
                   Material{"light", {0, 0, 0}, {10, 9, 8}}};
    m.vertices = {{0.1, 0.2, 1.0 / 3.0},          {1.7, -0.3, 2.0 / 7.0},
                  {1e-7, 3.14159265358979, -2.5}, {-1e5 / 3.0, 0.001, 42.0},
                  {0.333333333333, 0.5, 0.6},     {-0.0, 1e-30, 7.77777777}};
    const int nodeVertex[7] = {0, 1, 2, 5, 3, 4, 5};
    const int nodePolygon[7] = {0, 0, 0, 0, 1, 1, 1};
    for (int i = 0; i < 7; ++i) m.nodes.push_back({nodeVertex[i], nodePolygon[i]});
    MeshTriangle t0, t1, t2;
    t0.node = {0, 1, 2};
    t0.polygon = 0;
    t1.node = {0, 2, 3};
    t1.polygon = 0;
    t1.hidden = true;
    t2.node = {4, 5, 6};
    t2.polygon = 1;
    m.triangles = {t0, t1, t2};
    MeshPolygon floor, lamp;
    floor.name = "floor tile";
    floor.material = 0;
    floor.firstTriangle = 0;
    floor.triangleCount = 2;
    lamp.name = "lamp";
    lamp.material = 1;
    lamp.light = true;
    lamp.firstTriangle = 2;
    lamp.triangleCount = 1;
    m.polygons = {floor, lamp};
    return m;
}

/// Distinctive values that floats cannot hold exactly. Node 1 is the brightest visible receiver
/// node (largest channel green); node 3 (hidden) and the lamp's nodes are brighter still and
/// must not set the exposure.
Solution syntheticSolution() {
    Solution s;
    s.radiosity = {{0.1, 0.2, 0.3},    {0.5, 2.0, 1.0},     {1.0 / 3.0, 0.0, 1e-9},
                   {50.0, 60.0, 70.0}, {100.1, 90.2, 80.3}, {100.4, 90.5, 80.6},
                   {100.7, 90.8, 80.9}};
    s.irradiance = {{0.11, 0.22, 0.33},
                    {0.7, 2.5, 1.4},
                    {0.4, 1e-12, 2e-9},
                    {0, 0, 0},
                    {1.0 / 7.0, 2.0 / 7.0, 3.0 / 7.0},
                    {5e10, -1.0 / 3.0, 0.0},
                    {9, 8, 7}};
    s.evalPoint.assign(7, Vec3d{0, 0, 0});
    SolveStats& st = s.stats;
    st.nodes = 7;
    st.triangles = 3;
    st.polygons = 2;
    st.lights = 1;
    st.patches = 5;
    st.pairs = 31;
    st.directRays = 1000;
    st.gatherRays = 5000;
    st.occluderTests = 12;
    st.iterations = 3;
    st.converged = true;
    st.residuals = {0.5, 0.01, 5e-5};
    st.emittedPower = {10, 9, 8};
    st.radiosityPower = {12, 11, 10};
    st.reflectedPower = {2, 2, 2};
    st.directPower = {1.5, 1.4, 1.3};
    st.secondsSetup = 0.1;
    st.secondsDirect = 0.2;
    st.secondsFormFactors = 2.0;
    st.secondsIterations = 0.05;
    st.secondsTotal = 2.4;
    return s;
}

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

void writeText(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

double srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

/// The what() of the SolutionFileError thrown by readSolutionPly(path), or "" if none is thrown.
std::string readError(const std::string& path) {
    try {
        readSolutionPly(path);
    } catch (const SolutionFileError& e) {
        return e.what();
    }
    return "";
}

const char* kGoodHeader =
    "ply\n"
    "format binary_little_endian 1.0\n"
    "element vertex 1\n"
    "property float x\nproperty float y\nproperty float z\n"
    "property float radiosity_r\nproperty float radiosity_g\nproperty float radiosity_b\n"
    "property float irradiance_r\nproperty float irradiance_g\nproperty float irradiance_b\n"
    "element face 1\n"
    "property list uchar int vertex_indices\n"
    "property int polygon\n"
    "property uchar hidden\n"
    "end_header\n";

}  // namespace

TEST_CASE("solution PLY round trip is exact to float", "[solver]") {
    TempDir dir;
    const DiscontinuityMesh mesh = syntheticMesh();
    const Solution sol = syntheticSolution();
    const std::string ply = dir.file("solution.ply");
    writeSolution(mesh, sol, SolveOptions{}, ply, "synthetic");

    const SolutionFile f = readSolutionPly(ply);
    REQUIRE(f.position.size() == 7);
    REQUIRE(f.radiosity.size() == 7);
    REQUIRE(f.irradiance.size() == 7);
    for (size_t i = 0; i < 7; ++i) {
        const Vec3d& p = mesh.vertices[mesh.nodes[i].vertex];
        for (int c = 0; c < 3; ++c) {
            CHECK(f.position[i][c] == double(float(p[c])));
            CHECK(f.radiosity[i][c] == double(float(sol.radiosity[i][c])));
            CHECK(f.irradiance[i][c] == double(float(sol.irradiance[i][c])));
        }
    }
    REQUIRE(f.triangles.size() == 3);
    REQUIRE(f.polygon.size() == 3);
    REQUIRE(f.hidden.size() == 3);
    for (size_t t = 0; t < 3; ++t) {
        CHECK(f.triangles[t] == mesh.triangles[t].node);
        CHECK(f.polygon[t] == mesh.triangles[t].polygon);
        CHECK(f.hidden[t] == (mesh.triangles[t].hidden ? 1 : 0));
    }
    const std::string text = readText(ply);
    CHECK(text.find("comment dmesh solution 1\n") != std::string::npos);
    CHECK(text.find("comment mesh synthetic\n") != std::string::npos);
    // Header, 7 vertices of 36 bytes, 3 faces of 18 bytes.
    const size_t headerEnd = text.find("end_header\n") + 11;
    CHECK(text.size() == headerEnd + 7 * 36 + 3 * 18);
}

TEST_CASE("solution OBJ has one coloured vertex per node, exposed to the visible receivers",
          "[solver]") {
    TempDir dir;
    const DiscontinuityMesh mesh = syntheticMesh();
    const Solution sol = syntheticSolution();
    writeSolution(mesh, sol, SolveOptions{}, dir.file("solution.ply"), "synthetic");

    std::ifstream in(dir.file("solution.obj"));
    REQUIRE(in);
    std::vector<std::array<double, 6>> v;
    std::vector<std::string> groups;
    std::vector<std::array<int, 3>> faces;
    double exposure = -1;
    for (std::string line; std::getline(in, line);) {
        std::istringstream is(line);
        std::string key;
        is >> key;
        if (key == "v") {
            std::array<double, 6> x{};
            int n = 0;
            for (double d; n < 7 && is >> d;) {
                if (n < 6) x[n] = d;
                ++n;
            }
            CHECK(n == 6);
            v.push_back(x);
        } else if (key == "g") {
            std::string name;
            is >> name;
            groups.push_back(name);
        } else if (key == "f") {
            std::array<int, 3> x{};
            is >> x[0] >> x[1] >> x[2];
            faces.push_back(x);
        } else if (line.rfind("# exposure ", 0) == 0) {
            exposure = std::stod(line.substr(11));
        }
    }
    REQUIRE(v.size() == mesh.nodes.size());
    for (size_t i = 0; i < v.size(); ++i) {
        const Vec3d& p = mesh.vertices[mesh.nodes[i].vertex];
        for (int c = 0; c < 3; ++c) CHECK(v[i][c] == Approx(p[c]).epsilon(1e-8).margin(1e-30));
        for (int c = 3; c < 6; ++c) {
            CHECK(v[i][c] >= 0.0);
            CHECK(v[i][c] <= 1.0);
        }
    }
    // The brightest visible receiver node's largest channel maps to 1, not the hidden node's
    // or the lamp's: exposure = pi / 2.
    const double pi = 3.14159265358979323846;
    CHECK(exposure == Approx(pi / 2.0).epsilon(1e-8));
    CHECK(v[1][3] == Approx(srgb(0.5 / 2.0)).margin(6e-5));
    CHECK(v[1][4] == 1.0);
    CHECK(v[1][5] == Approx(srgb(1.0 / 2.0)).margin(6e-5));
    CHECK(v[0][3] == Approx(srgb(0.1 / 2.0)).margin(6e-5));
    CHECK(v[2][5] == Approx(srgb(1e-9 / 2.0)).margin(6e-5));
    for (int c = 3; c < 6; ++c) {
        CHECK(v[3][c] == 1.0);  // hidden, brighter than the exposure: clamped
        CHECK(v[4][c] == 1.0);  // the lamp
    }
    CHECK(groups == std::vector<std::string>{"floor_tile", "lamp"});
    REQUIRE(faces.size() == 3);
    for (size_t t = 0; t < 3; ++t)
        for (int c = 0; c < 3; ++c) CHECK(faces[t][c] == mesh.triangles[t].node[c] + 1);
}

TEST_CASE("solution JSON report holds counts, rays, options and the extra members", "[solver]") {
    TempDir dir;
    const DiscontinuityMesh mesh = syntheticMesh();
    const Solution sol = syntheticSolution();
    SolveOptions opt;
    opt.direct = DirectMethod::Sampled;
    opt.directRays = 64;
    opt.seed = 1234567890123ull;
    writeSolution(mesh, sol, opt, dir.file("solution.ply"), "cornell box",
                  nlohmann::ordered_json{{"scene", "scenes/x.obj"}, {"mesh_seconds", 1.5}});

    const auto j = nlohmann::json::parse(readText(dir.file("solution.json")));
    CHECK(j["format"] == "dmesh-solution-1");
    CHECK(j["mesh"] == "cornell box");
    CHECK(j["counts"]["nodes"] == 7);
    CHECK(j["counts"]["triangles"] == 3);
    CHECK(j["counts"]["polygons"] == 2);
    CHECK(j["counts"]["lights"] == 1);
    CHECK(j["counts"]["patches"] == 5);
    CHECK(j["counts"]["pairs"] == 31);
    CHECK(j["rays"]["direct"] == 1000);
    CHECK(j["rays"]["gather"] == 5000);
    CHECK(j["rays"]["total"] == 6000);
    CHECK(j["rays"]["gather_rays_per_second"].get<double>() == 2500.0);
    CHECK(j["occluder_tests"] == 12);
    CHECK(j["iterations"] == 3);
    CHECK(j["converged"] == true);
    REQUIRE(j["residuals"].size() == 3);
    CHECK(j["residuals"][2].get<double>() == 5e-5);
    for (const char* k : {"emitted_w", "radiosity_w", "reflected_w", "direct_w"})
        CHECK(j["energy"][k].size() == 3);
    CHECK(j["energy"]["emitted_w"][1].get<double>() == 9.0);
    CHECK(j["options"]["direct"] == "sampled");
    CHECK(j["options"]["direct_rays"] == 64);
    CHECK(j["options"]["seed"].get<uint64_t>() == 1234567890123ull);
    for (const char* k :
         {"gather_rays", "patch_size_rel", "patch_size", "max_bounces", "tolerance", "threads"})
        CHECK(j["options"].contains(k));
    CHECK(j["seconds"]["form_factors"].get<double>() == 2.0);
    CHECK(j["seconds"]["total"].get<double>() == 2.4);
    CHECK(j["scene"] == "scenes/x.obj");
    CHECK(j["mesh_seconds"].get<double>() == 1.5);

    // No time spent on form factors: 0 rays per second, not a division by zero. Extra JSON
    // that is not an object is ignored.
    Solution quick = sol;
    quick.stats.secondsFormFactors = 0;
    writeSolution(mesh, quick, opt, dir.file("quick.ply"), "m",
                  nlohmann::ordered_json::array({1, 2}));
    const auto q = nlohmann::json::parse(readText(dir.file("quick.json")));
    CHECK(q["rays"]["gather_rays_per_second"].get<double>() == 0.0);
    CHECK(q.size() == j.size() - 2);
}

TEST_CASE("solution write failures throw OutputError and leave no file", "[solver]") {
    TempDir dir;
    const DiscontinuityMesh mesh = syntheticMesh();
    const Solution sol = syntheticSolution();

    const std::string missing = dir.file("missing/solution.ply");
    try {
        writeSolution(mesh, sol, SolveOptions{}, missing, "m");
        FAIL("no OutputError");
    } catch (const OutputError& e) {
        CHECK(std::string(e.what()).find(missing) != std::string::npos);
    }
    CHECK(dir.entries().empty());

    // The OBJ's name is taken by a directory: the PLY must not appear either.
    fs::create_directory(dir.file("taken.obj"));
    CHECK_THROWS_AS(writeSolution(mesh, sol, SolveOptions{}, dir.file("taken.ply"), "m"),
                    OutputError);
    CHECK(dir.entries() == std::vector<std::string>{"taken.obj"});
    CHECK(fs::is_empty(dir.file("taken.obj")));
}

TEST_CASE("reading a truncated or malformed solution PLY throws SolutionFileError naming it",
          "[solver]") {
    TempDir dir;
    const std::string good = dir.file("solution.ply");
    writeSolution(syntheticMesh(), syntheticSolution(), SolveOptions{}, good, "m");
    const std::string bytes = readText(good);

    // Cut in the faces, and in the vertices.
    for (size_t cut : {size_t(1), size_t(18 * 3 + 10)}) {
        const std::string path = dir.file("cut") + std::to_string(cut) + ".ply";
        writeText(path, bytes.substr(0, bytes.size() - cut));
        const std::string what = readError(path);
        CHECK(what.rfind(path + ": truncated", 0) == 0);
    }
    // Cut in the header.
    const std::string cutHeader = dir.file("cut-header.ply");
    writeText(cutHeader, bytes.substr(0, bytes.find("end_header")));
    CHECK(readError(cutHeader).rfind(cutHeader + ": truncated", 0) == 0);

    // Bad headers, each naming its line.
    const std::string header(kGoodHeader);
    const auto replaced = [&](const std::string& from, const std::string& to) {
        std::string h = header;
        h.replace(h.find(from), from.size(), to);
        return h;
    };
    const std::string body(36 + 18, '\0');
    struct Case {
        std::string text;
        int line;
    };
    const std::vector<Case> cases = {
        {replaced("ply\n", "plx\n"), 1},
        {replaced("binary_little_endian", "ascii"), 2},
        {replaced("binary_little_endian", "binary_big_endian"), 2},
        {replaced("property float radiosity_g\n", ""), 8},
        {replaced("property float radiosity_g\n", "property double radiosity_g\n"), 8},
        {replaced("property int polygon\n", ""), 15},
        {replaced("element face 1\n", "element face x\n"), 13},
        {replaced("property uchar hidden\n", "bogus line\n"), 16},
        {replaced("element face 1\nproperty list uchar int vertex_indices\nproperty int "
                  "polygon\nproperty uchar hidden\n",
                  ""),
         13},
    };
    for (size_t i = 0; i < cases.size(); ++i) {
        const std::string path = dir.file("bad") + std::to_string(i) + ".ply";
        writeText(path, cases[i].text + body);
        const std::string what = readError(path);
        INFO(what);
        CHECK(what.rfind(path + ":" + std::to_string(cases[i].line) + ": ", 0) == 0);
    }

    // The hand-written header is right: a good body reads, a bad face does not.
    const auto face = [&](unsigned char count, int v0) {
        std::string b(36, '\0');
        b += char(count);
        for (int v : {v0, 0, 0, 7}) b += std::string{char(v), 0, 0, 0};
        b += '\0';
        return b;
    };
    const std::string ok = dir.file("ok.ply");
    writeText(ok, header + face(3, 0));
    CHECK(readError(ok).empty());
    CHECK(readSolutionPly(ok).polygon == std::vector<int>{7});
    const std::string quad = dir.file("quad.ply");
    writeText(quad, header + face(4, 0));
    CHECK(readError(quad).find(quad + ": face 0 has 4 vertices") == 0);
    const std::string outOfRange = dir.file("range.ply");
    writeText(outOfRange, header + face(3, 1));
    CHECK(readError(outOfRange).find(outOfRange + ": face 0: vertex index 1 out of range") == 0);

    const std::string none = dir.file("none.ply");
    CHECK(readError(none).rfind(none + ": cannot open", 0) == 0);
}
