// The properties of a meshed and solved scene: see property_checks.h.
#include "property_checks.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <typeinfo>

#include "mesher/mesher.h"
#include "random_scene.h"
#include "solver/radiosity.h"

namespace dmesh::property {

namespace {

/// Collects failures of one kind: the count and the first few examples.
class FailureList {
public:
    FailureList(std::vector<std::string>& out, std::string what)
        : out_(out), what_(std::move(what)) {}
    ~FailureList() {
        if (count_ == 0) return;
        std::string s = std::to_string(count_) + " " + what_ + ":";
        for (const auto& e : examples_) s += " " + e + ";";
        if (count_ > long(examples_.size())) s += " ...";
        out_.push_back(s);
    }
    void add(const std::string& example) {
        if (++count_ <= 3) examples_.push_back(example);
    }

private:
    std::vector<std::string>& out_;
    std::string what_;
    long count_ = 0;
    std::vector<std::string> examples_;
};

std::string vec(const Vec3d& v) {
    std::ostringstream s;
    s.precision(17);
    s << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
    return s.str();
}

bool finiteNonNegative(const Vec3d& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x >= 0; });
}

/// The plain mesh as the solver and the exports need it.
void checkPlainMesh(const DiscontinuityMesh& mesh, std::vector<std::string>& failures) {
    const int nv = int(mesh.vertices.size()), nn = int(mesh.nodes.size()),
              nt = int(mesh.triangles.size()), np = int(mesh.polygons.size());
    if (np == 0) failures.push_back("the mesh has no polygons");
    {
        FailureList badNodes(failures, "nodes with an invalid vertex or polygon index");
        for (int n = 0; n < nn; ++n) {
            const MeshNode& node = mesh.nodes[size_t(n)];
            if (node.vertex < 0 || node.vertex >= nv || node.polygon < 0 || node.polygon >= np)
                badNodes.add("node " + std::to_string(n));
        }
    }
    {
        FailureList ranges(failures, "polygons whose triangle range is invalid");
        FailureList normals(failures, "polygons whose normal is not a unit vector");
        for (int p = 0; p < np; ++p) {
            const MeshPolygon& poly = mesh.polygons[size_t(p)];
            if (poly.firstTriangle < 0 || poly.triangleCount < 0 ||
                poly.firstTriangle + poly.triangleCount > nt)
                ranges.add("polygon " + std::to_string(p));
            const double len =
                std::sqrt(poly.normal[0] * poly.normal[0] + poly.normal[1] * poly.normal[1] +
                          poly.normal[2] * poly.normal[2]);
            if (!(std::abs(len - 1) < 1e-12)) normals.add(poly.name + " " + vec(poly.normal));
        }
    }
    std::vector<char> used(size_t(nn), 0);
    std::vector<double> areaSum(size_t(np), 0.0);
    {
        FailureList badIndex(failures, "triangles with an invalid node or polygon index");
        FailureList wrongPolygon(failures,
                                 "triangles outside their polygon's triangle range, or "
                                 "with a node of another polygon");
        FailureList clockwise(failures,
                              "triangles not counter-clockwise from their polygon's "
                              "front (normal . cross <= 0)");
        for (int t = 0; t < nt; ++t) {
            const MeshTriangle& tri = mesh.triangles[size_t(t)];
            bool valid = tri.polygon >= 0 && tri.polygon < np;
            for (int k = 0; k < 3; ++k) valid = valid && tri.node[k] >= 0 && tri.node[k] < nn;
            if (!valid) {
                badIndex.add("triangle " + std::to_string(t));
                continue;
            }
            const MeshPolygon& poly = mesh.polygons[size_t(tri.polygon)];
            bool own = t >= poly.firstTriangle && t < poly.firstTriangle + poly.triangleCount;
            Vec3d p[3];
            for (int k = 0; k < 3; ++k) {
                const MeshNode& node = mesh.nodes[size_t(tri.node[k])];
                used[size_t(tri.node[k])] = 1;
                own = own && node.polygon == tri.polygon;
                if (node.vertex < 0 || node.vertex >= nv) {
                    valid = false;
                    break;
                }
                p[k] = mesh.vertices[size_t(node.vertex)];
            }
            if (!own) wrongPolygon.add("triangle " + std::to_string(t) + " of " + poly.name);
            if (!valid) continue;  // reported with the nodes
            const Vec3d u{p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
            const Vec3d v{p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
            const Vec3d c{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                          u[0] * v[1] - u[1] * v[0]};
            const double d = c[0] * poly.normal[0] + c[1] * poly.normal[1] + c[2] * poly.normal[2];
            if (!(d > 0))
                clockwise.add("triangle " + std::to_string(t) + " of " + poly.name + " " +
                              vec(p[0]) + " " + vec(p[1]) + " " + vec(p[2]));
            areaSum[size_t(tri.polygon)] +=
                0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        }
    }
    {
        FailureList unused(failures, "nodes used by no triangle");
        for (int n = 0; n < nn; ++n)
            if (!used[size_t(n)]) {
                const MeshNode& node = mesh.nodes[size_t(n)];
                const bool valid =
                    node.vertex >= 0 && node.vertex < nv && node.polygon >= 0 && node.polygon < np;
                unused.add("node " + std::to_string(n) +
                           (valid ? " of " + mesh.polygons[size_t(node.polygon)].name + " at " +
                                        vec(mesh.vertices[size_t(node.vertex)])
                                  : ""));
            }
    }
    {
        FailureList area(failures,
                         "polygons whose triangle areas (in double) do not sum to "
                         "the polygon's area within 1e-9");
        for (int p = 0; p < np; ++p) {
            const double a = mesh.polygons[size_t(p)].area, s = areaSum[size_t(p)];
            if (!(std::abs(s - a) <= 1e-9 * a)) {
                std::ostringstream e;
                e.precision(17);
                e << mesh.polygons[size_t(p)].name << " area " << a << " sum " << s;
                area.add(e.str());
            }
        }
    }
    {
        FailureList curves(failures, "curves with an invalid receiver or vertex index");
        for (size_t c = 0; c < mesh.curves.size(); ++c) {
            const MeshCurve& curve = mesh.curves[c];
            bool valid = curve.receiver >= 0 && curve.receiver < np && curve.vertices.size() >= 2;
            for (int v : curve.vertices) valid = valid && v >= 0 && v < nv;
            if (!valid) curves.add("curve " + std::to_string(c));
        }
    }
}

void checkSolution(const DiscontinuityMesh& mesh, const Solution& sol,
                   std::vector<std::string>& failures) {
    const size_t nn = mesh.nodes.size();
    if (sol.radiosity.size() != nn || sol.irradiance.size() != nn || sol.evalPoint.size() != nn) {
        failures.push_back("solution has " + std::to_string(sol.radiosity.size()) +
                           " radiosity and " + std::to_string(sol.irradiance.size()) +
                           " irradiance values and " + std::to_string(sol.evalPoint.size()) +
                           " evaluation points for " + std::to_string(nn) + " nodes");
        return;
    }
    {
        FailureList bad(failures, "nodes with a non-finite or negative radiosity or irradiance");
        for (size_t n = 0; n < nn; ++n)
            if (!finiteNonNegative(sol.radiosity[n]) || !finiteNonNegative(sol.irradiance[n]))
                bad.add("node " + std::to_string(n) + " at " +
                        vec(mesh.vertices[size_t(mesh.nodes[n].vertex)]) + " B " +
                        vec(sol.radiosity[n]) + " E " + vec(sol.irradiance[n]));
    }
    {
        FailureList bad(failures, "nodes with a non-finite evaluation point");
        for (size_t n = 0; n < nn; ++n)
            if (!std::all_of(sol.evalPoint[n].begin(), sol.evalPoint[n].end(),
                             [](double x) { return std::isfinite(x); }))
                bad.add("node " + std::to_string(n) + " at " +
                        vec(mesh.vertices[size_t(mesh.nodes[n].vertex)]));
    }
    double rhoMax = 0;
    for (const Material& m : mesh.materials)
        for (double k : m.kd) rhoMax = std::max(rhoMax, k);
    const SolveStats& st = sol.stats;
    for (int c = 0; c < 3; ++c) {
        const double e = st.emittedPower[size_t(c)], b = st.radiosityPower[size_t(c)];
        const double bound = e / (1 - rhoMax);
        if (!(std::isfinite(e) && e > 0 && std::isfinite(b) && b >= 0 && b <= bound * (1 + 1e-9))) {
            std::ostringstream s;
            s.precision(17);
            s << "energy balance, channel " << c << ": radiosity power " << b << " against emitted "
              << e << " / (1 - max rho " << rhoMax << ") = " << bound;
            failures.push_back(s.str());
        }
    }
}

}  // namespace

Outcome checkScene(const Scene& scene, const CheckOptions& options) {
    Outcome out;
    Diagnostics diag;
    MeshOptions mo;
    mo.maxEdgeRelative = 0.2;
    MeshInvariants inv;
    const bool usable = hasUsableLight(scene);
    DiscontinuityMesh mesh;
    auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&t0] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    try {
        mesh = meshScene(scene, mo, diag, &inv);
    } catch (const SceneError& e) {
        out.meshSeconds = seconds();
        if (usable)
            out.failures.push_back(std::string("meshScene threw SceneError on a scene with a "
                                               "light of non-zero area: ") +
                                   e.what());
        out.rejected = true;
        out.rejection = std::string("SceneError: ") + e.what();
        return out;
    } catch (const LimitError& e) {
        out.meshSeconds = seconds();
        if (usable)
            out.failures.push_back(std::string("meshScene threw LimitError (default limits): ") +
                                   e.what());
        out.rejected = true;
        out.rejection = std::string("LimitError: ") + e.what();
        return out;
    } catch (const std::exception& e) {
        out.meshSeconds = seconds();
        out.failures.push_back(std::string("meshScene threw ") + typeid(e).name() + ": " +
                               e.what());
        return out;
    }
    out.meshSeconds = seconds();
    for (const std::string& w : diag.warnings) {
        out.warnedZeroArea = out.warnedZeroArea || w.find("zero area") != std::string::npos;
        out.warnedNonPlanar = out.warnedNonPlanar || w.find("not planar") != std::string::npos;
    }
    out.triangles = int(mesh.triangles.size());
    out.nodes = int(mesh.nodes.size());
    out.curvesD0 = mesh.stats.curvesD0;
    out.hiddenTriangles = mesh.stats.hiddenTriangles;
    if (!usable) {
        out.failures.push_back(
            "the scene has no light of non-zero area, but meshScene did not "
            "throw SceneError");
        return out;
    }
    if (!inv.ok()) {
        std::ostringstream s;
        s << "exact invariants (MeshInvariants::ok) failed: areaMismatches " << inv.areaMismatches
          << ", curvesNotOnEdges " << inv.curvesNotOnEdges << ", degenerateTriangles "
          << inv.degenerateTriangles << ", tJunctions " << inv.tJunctions;
        out.failures.push_back(s.str());
    }
    checkPlainMesh(mesh, out.failures);
    if (!options.solve) return out;

    SolveOptions so;
    so.maxBounces = 3;
    so.gatherRays = 1;
    so.patchSizeRel = 0.3;
    t0 = std::chrono::steady_clock::now();
    try {
        Solution sol = solveRadiosity(mesh, so, diag);
        out.solveSeconds = seconds();
        checkSolution(mesh, sol, out.failures);
    } catch (const std::exception& e) {
        out.solveSeconds = seconds();
        out.failures.push_back(std::string("solveRadiosity threw ") + typeid(e).name() + ": " +
                               e.what());
    }
    return out;
}

namespace {

/// Outcome as lines "KEY VALUE" (values without newlines), for the pipe from the child.
std::string serialise(const Outcome& o) {
    std::ostringstream s;
    s.precision(17);
    for (std::string f : o.failures) {
        std::replace(f.begin(), f.end(), '\n', ' ');
        s << "failure " << f << "\n";
    }
    s << "rejected " << o.rejected << "\n";
    if (o.rejected) s << "rejection " << o.rejection << "\n";
    s << "meshSeconds " << o.meshSeconds << "\nsolveSeconds " << o.solveSeconds << "\n";
    s << "triangles " << o.triangles << "\nnodes " << o.nodes << "\ncurvesD0 " << o.curvesD0
      << "\nhiddenTriangles " << o.hiddenTriangles << "\nwarnedZeroArea " << o.warnedZeroArea
      << "\nwarnedNonPlanar " << o.warnedNonPlanar << "\nend 1\n";
    return s.str();
}

/// The Outcome of serialise(); false if the text is incomplete (the child died writing it).
bool deserialise(const std::string& text, Outcome& o) {
    std::istringstream in(text);
    bool complete = false;
    for (std::string line; std::getline(in, line);) {
        const size_t space = line.find(' ');
        const std::string key = line.substr(0, space),
                          value = space == std::string::npos ? "" : line.substr(space + 1);
        if (key == "failure")
            o.failures.push_back(value);
        else if (key == "rejected")
            o.rejected = value == "1";
        else if (key == "rejection")
            o.rejection = value;
        else if (key == "meshSeconds")
            o.meshSeconds = std::atof(value.c_str());
        else if (key == "solveSeconds")
            o.solveSeconds = std::atof(value.c_str());
        else if (key == "triangles")
            o.triangles = std::atoi(value.c_str());
        else if (key == "nodes")
            o.nodes = std::atoi(value.c_str());
        else if (key == "curvesD0")
            o.curvesD0 = std::atoi(value.c_str());
        else if (key == "hiddenTriangles")
            o.hiddenTriangles = std::atoi(value.c_str());
        else if (key == "warnedZeroArea")
            o.warnedZeroArea = value == "1";
        else if (key == "warnedNonPlanar")
            o.warnedNonPlanar = value == "1";
        else if (key == "end")
            complete = true;
    }
    return complete;
}

/// The last `count` non-empty lines of a file, each cut to its last 400 characters, joined by
/// " | ".
std::string lastLines(const std::string& path, size_t count) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);)
        if (!l.empty()) lines.push_back(l.size() > 400 ? "..." + l.substr(l.size() - 400) : l);
    std::string s;
    for (size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i)
        s += (s.empty() ? "" : " | ") + lines[i];
    return s;
}

}  // namespace

Outcome checkSceneIsolated(const Scene& scene, const CheckOptions& options,
                           unsigned timeoutSeconds) {
    Outcome out;
    const std::string errPath = (std::filesystem::temp_directory_path() /
                                 ("dmesh-property-stderr-" + std::to_string(getpid()) + ".txt"))
                                    .string();
    int fd[2];
    if (pipe(fd) != 0) throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
    std::fflush(stdout);
    std::fflush(stderr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork: " + std::string(std::strerror(errno)));
    if (pid == 0) {
        // The child: default signal actions (not the test framework's handlers), stderr to a
        // file, a time limit; the outcome goes up the pipe.
        for (int sig : {SIGSEGV, SIGABRT, SIGFPE, SIGBUS, SIGILL, SIGALRM})
            std::signal(sig, SIG_DFL);
        close(fd[0]);
        const int err = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (err >= 0) dup2(err, 2);
        if (timeoutSeconds > 0) alarm(timeoutSeconds);
        std::string text;
        try {
            text = serialise(checkScene(scene, options));
        } catch (const std::exception& e) {
            text = "failure checkScene threw " + std::string(e.what()) + "\nend 1\n";
        }
        for (size_t done = 0; done < text.size();) {
            const ssize_t n = write(fd[1], text.data() + done, text.size() - done);
            if (n <= 0) break;
            done += size_t(n);
        }
        _exit(0);
    }
    close(fd[1]);
    std::string text;
    char buffer[4096];
    for (ssize_t n; (n = read(fd[0], buffer, sizeof buffer)) > 0;) text.append(buffer, size_t(n));
    close(fd[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool complete = deserialise(text, out);
    if (WIFSIGNALED(status) || !complete) {
        const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
        const std::string err = lastLines(errPath, 2);
        out = Outcome{};
        out.meshSeconds = seconds;
        if (sig == SIGALRM)
            out.failures.push_back("timeout: the check took longer than " +
                                   std::to_string(timeoutSeconds) + " s");
        else
            out.failures.push_back(
                "crash: the check died" +
                (sig ? " of signal " + std::to_string(sig) + " (" + strsignal(sig) + ")"
                     : " with exit status " + std::to_string(WEXITSTATUS(status))) +
                (err.empty() ? "" : "; its last stderr: " + err));
    }
    std::remove(errPath.c_str());
    return out;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines) s += "\n  - " + l;
    return s;
}

}  // namespace dmesh::property
