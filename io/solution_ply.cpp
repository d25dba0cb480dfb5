// Files of a solved mesh: binary PLY, colour OBJ and JSON report; and the PLY reader.
#include "io/solution_ply.h"

#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/srgb.h"
#include "io/report.h"

namespace dmesh {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Bytes of one vertex (9 floats) and of one face (uchar 3, 3 ints, int, uchar) in the PLY.
constexpr size_t kVertexBytes = 9 * 4;
constexpr size_t kFaceBytes = 1 + 3 * 4 + 4 + 1;

std::string stripExtension(const std::string& path) {
    const auto slash = path.find_last_of('/');
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path;
    return path.substr(0, dot);
}

/// OBJ group names and PLY comments end at white space: replace it.
std::string singleWord(const std::string& s) {
    std::string r = s.empty() ? "unnamed" : s;
    for (char& c : r)
        if (std::isspace(static_cast<unsigned char>(c))) c = '_';
    return r;
}

/// Collects output in a buffer and hands it to the stream in large blocks: one write call per
/// megabyte instead of one per value keeps 400k-node files well under a second.
class BlockWriter {
public:
    explicit BlockWriter(std::ostream& os) : os_(os) { buf_.reserve(kBlock + 256); }
    ~BlockWriter() { flush(); }

    void bytes(const void* p, size_t n) {
        const char* c = static_cast<const char*>(p);
        buf_.insert(buf_.end(), c, c + n);
        maybeFlush();
    }
    void u8(uint8_t v) {
        buf_.push_back(static_cast<char>(v));
        maybeFlush();
    }
    /// Little-endian whatever the host's byte order.
    void u32(uint32_t v) {
        const char b[4] = {char(v & 0xff), char((v >> 8) & 0xff), char((v >> 16) & 0xff),
                           char((v >> 24) & 0xff)};
        bytes(b, 4);
    }
    void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
    void f32(float v) {
        uint32_t u;
        std::memcpy(&u, &v, 4);
        u32(u);
    }
    void text(const char* s) { bytes(s, std::strlen(s)); }
    void text(const std::string& s) { bytes(s.data(), s.size()); }
    void ch(char c) {
        buf_.push_back(c);
        maybeFlush();
    }
    void integer(long long v) {
        char b[24];
        const auto r = std::to_chars(b, b + sizeof b, v);
        bytes(b, size_t(r.ptr - b));
    }
    /// printf "%.<precision>g" (general) or "%.<precision>f" (fixed), without "-0".
    void real(double v, std::chars_format fmt, int precision) {
        char b[64];
        const auto r = std::to_chars(b, b + sizeof b, v + 0.0, fmt, precision);
        if (r.ec != std::errc()) {  // cannot happen for finite doubles at these precisions
            const int n = std::snprintf(b, sizeof b, "%g", v);
            bytes(b, size_t(std::max(n, 0)));
            return;
        }
        bytes(b, size_t(r.ptr - b));
    }

    void flush() {
        if (!buf_.empty()) os_.write(buf_.data(), std::streamsize(buf_.size()));
        buf_.clear();
    }

private:
    static constexpr size_t kBlock = size_t(1) << 20;
    void maybeFlush() {
        if (buf_.size() >= kBlock) flush();
    }
    std::ostream& os_;
    std::vector<char> buf_;
};

/// Exposure k for the display colours: the 99th percentile (nearest rank) of the largest
/// channel of radiance L = B/pi over the nodes of visible receiver triangles maps to 1. Lights
/// are left out because they would set the exposure and leave the lit scene dark; hidden
/// triangles because they are black. k = 1 when there is nothing lit to expose for.
double displayExposure(const DiscontinuityMesh& mesh, const Solution& solution) {
    std::vector<uint8_t> used(mesh.nodes.size(), 0);
    for (const MeshTriangle& t : mesh.triangles) {
        if (t.hidden || mesh.polygons[t.polygon].light) continue;
        for (int n : t.node) used[n] = 1;
    }
    std::vector<double> values;
    for (size_t i = 0; i < used.size(); ++i) {
        if (!used[i]) continue;
        const Vec3d& b = solution.radiosity[i];
        const double l = std::max({b[0], b[1], b[2]}) / kPi;
        if (std::isfinite(l)) values.push_back(l);
    }
    if (values.empty()) return 1.0;
    const size_t rank = size_t(std::ceil(0.99 * double(values.size())));
    const size_t k = std::min(values.size() - 1, rank == 0 ? 0 : rank - 1);
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    const double p99 = values[k];
    return p99 > 0 ? 1.0 / p99 : 1.0;
}

/// Display colour channel of radiosity `b` at exposure `k`, in [0, 1].
double displayChannel(double b, double k) {
    double c = b / kPi * k;
    if (!(c > 0)) c = 0;  // also NaN
    if (c > 1) c = 1;
    return std::min(1.0, std::max(0.0, srgbEncode(c)));
}

/// The mesh and the solution must agree: a mismatch is a bug of the caller, not bad input.
void checkConsistent(const DiscontinuityMesh& mesh, const Solution& solution) {
    const size_t n = mesh.nodes.size();
    if (solution.radiosity.size() != n || solution.irradiance.size() != n)
        throw std::logic_error("writeSolution: the solution has " +
                               std::to_string(solution.radiosity.size()) + " radiosities and " +
                               std::to_string(solution.irradiance.size()) + " irradiances for " +
                               std::to_string(n) + " nodes");
    if (n > size_t(std::numeric_limits<int32_t>::max()))
        throw std::logic_error("writeSolution: too many nodes for a PLY int index");
    for (const MeshNode& node : mesh.nodes)
        if (node.vertex < 0 || size_t(node.vertex) >= mesh.vertices.size())
            throw std::logic_error("writeSolution: a node's vertex index is out of range");
    for (const MeshTriangle& t : mesh.triangles) {
        if (t.polygon < 0 || size_t(t.polygon) >= mesh.polygons.size())
            throw std::logic_error("writeSolution: a triangle's polygon index is out of range");
        for (int c : t.node)
            if (c < 0 || size_t(c) >= n)
                throw std::logic_error("writeSolution: a triangle's node index is out of range");
    }
}

void writePly(std::ostream& os, const DiscontinuityMesh& mesh, const Solution& solution,
              const std::string& meshName) {
    std::ostringstream h;
    h << "ply\n"
      << "format binary_little_endian 1.0\n"
      << "comment dmesh solution 1\n"
      << "comment mesh " << singleWord(meshName) << "\n"
      << "element vertex " << mesh.nodes.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float radiosity_r\nproperty float radiosity_g\nproperty float radiosity_b\n"
      << "property float irradiance_r\nproperty float irradiance_g\n"
      << "property float irradiance_b\n"
      << "element face " << mesh.triangles.size() << "\n"
      << "property list uchar int vertex_indices\n"
      << "property int polygon\n"
      << "property uchar hidden\n"
      << "end_header\n";
    BlockWriter w(os);
    w.text(h.str());
    for (size_t i = 0; i < mesh.nodes.size(); ++i) {
        const Vec3d& p = mesh.vertices[mesh.nodes[i].vertex];
        const Vec3d& b = solution.radiosity[i];
        const Vec3d& e = solution.irradiance[i];
        for (int c = 0; c < 3; ++c) w.f32(float(p[c]));
        for (int c = 0; c < 3; ++c) w.f32(float(b[c]));
        for (int c = 0; c < 3; ++c) w.f32(float(e[c]));
    }
    for (const MeshTriangle& t : mesh.triangles) {
        w.u8(3);
        for (int c = 0; c < 3; ++c) w.i32(t.node[c]);
        w.i32(t.polygon);
        w.u8(t.hidden ? 1 : 0);
    }
}

void writeColourObj(std::ostream& os, const DiscontinuityMesh& mesh, const Solution& solution,
                    const std::string& meshName) {
    const double k = displayExposure(mesh, solution);
    BlockWriter w(os);
    w.text("# dmesh solution " + singleWord(meshName) + ": " + std::to_string(mesh.nodes.size()) +
           " nodes, " + std::to_string(mesh.triangles.size()) + " triangles\n");
    w.text(
        "# vertex colours: sRGB(clamp(k * B / pi, 0, 1)), the 99th percentile of visible "
        "receiver radiance at 1\n");
    w.text("# exposure ");
    w.real(k, std::chars_format::general, 9);
    w.ch('\n');
    for (size_t i = 0; i < mesh.nodes.size(); ++i) {
        const Vec3d& p = mesh.vertices[mesh.nodes[i].vertex];
        const Vec3d& b = solution.radiosity[i];
        w.ch('v');
        for (int c = 0; c < 3; ++c) {
            w.ch(' ');
            w.real(p[c], std::chars_format::general, 9);
        }
        for (int c = 0; c < 3; ++c) {
            w.ch(' ');
            w.real(displayChannel(b[c], k), std::chars_format::fixed, 4);
        }
        w.ch('\n');
    }
    // Triangles grouped by the polygon they belong to (a counting sort keeps the mesh's order
    // inside each polygon, whatever firstTriangle says).
    std::vector<size_t> start(mesh.polygons.size() + 1, 0);
    for (const MeshTriangle& t : mesh.triangles) ++start[size_t(t.polygon) + 1];
    for (size_t p = 0; p < mesh.polygons.size(); ++p) start[p + 1] += start[p];
    std::vector<int> order(mesh.triangles.size());
    {
        std::vector<size_t> next(start.begin(), start.end() - 1);
        for (size_t t = 0; t < mesh.triangles.size(); ++t)
            order[next[size_t(mesh.triangles[t].polygon)]++] = int(t);
    }
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        w.text("g ");
        w.text(singleWord(mesh.polygons[p].name));
        w.ch('\n');
        for (size_t i = start[p]; i < start[p + 1]; ++i) {
            const MeshTriangle& t = mesh.triangles[size_t(order[i])];
            w.ch('f');
            for (int c = 0; c < 3; ++c) {
                w.ch(' ');
                w.integer(t.node[c] + 1);
            }
            w.ch('\n');
        }
    }
}

nlohmann::ordered_json rgb(const Vec3d& v) {
    return nlohmann::ordered_json::array({v[0], v[1], v[2]});
}

void writeSolutionReport(std::ostream& os, const DiscontinuityMesh& mesh, const Solution& solution,
                         const SolveOptions& options, const std::string& meshName,
                         const nlohmann::ordered_json& extra, double secondsWrite) {
    const SolveStats& st = solution.stats;
    const int lights = int(std::count_if(mesh.polygons.begin(), mesh.polygons.end(),
                                         [](const MeshPolygon& p) { return p.light; }));
    nlohmann::ordered_json j;
    j["format"] = "dmesh-solution-1";
    j["mesh"] = meshName;
    j["counts"] = {{"nodes", mesh.nodes.size()},
                   {"triangles", mesh.triangles.size()},
                   {"polygons", mesh.polygons.size()},
                   {"lights", lights},
                   {"patches", st.patches},
                   {"pairs", st.pairs}};
    const double raysPerSecond =
        st.secondsFormFactors > 0 ? double(st.gatherRays) / st.secondsFormFactors : 0.0;
    j["rays"] = {{"direct", st.directRays},
                 {"gather", st.gatherRays},
                 {"total", st.directRays + st.gatherRays},
                 {"gather_rays_per_second", raysPerSecond}};
    j["occluder_tests"] = st.occluderTests;
    j["iterations"] = st.iterations;
    j["converged"] = st.converged;
    j["residuals"] = st.residuals;
    j["energy"] = {{"emitted_w", rgb(st.emittedPower)},
                   {"radiosity_w", rgb(st.radiosityPower)},
                   {"reflected_w", rgb(st.reflectedPower)},
                   {"direct_w", rgb(st.directPower)}};
    j["options"] = {{"direct", options.direct == DirectMethod::Exact ? "exact" : "sampled"},
                    {"direct_rays", options.directRays},
                    {"gather_rays", options.gatherRays},
                    {"patch_size_rel", options.patchSizeRel},
                    {"patch_size", options.patchSize},
                    {"near_field", options.nearField},
                    {"near_depth", options.nearDepth},
                    {"near_rays", options.nearRays},
                    {"max_bounces", options.maxBounces},
                    {"tolerance", options.tolerance},
                    {"threads", options.threads},
                    {"seed", options.seed}};
    j["seconds"] = {{"read", st.secondsRead},
                    {"setup", st.secondsSetup},
                    {"direct", st.secondsDirect},
                    {"form_factors", st.secondsFormFactors},
                    {"iterations", st.secondsIterations},
                    {"total", st.secondsTotal},
                    {"write", secondsWrite}};
    if (st.secondsCommand > 0) j["seconds"]["command"] = st.secondsCommand + secondsWrite;
    if (extra.is_object())
        for (auto& [key, value] : extra.items()) j[key] = value;
    writeReport(os, j);
}

/// rename() cannot replace a directory, and AtomicFiles::commit renames one file after the
/// other: refuse before anything is written rather than leave the first files in place.
void refuseDirectory(const std::string& path) {
    struct stat s;
    if (::stat(path.c_str(), &s) == 0 && S_ISDIR(s.st_mode))
        throw OutputError("cannot write " + path + ": is a directory");
}

// --- reading ---------------------------------------------------------------------------------

std::vector<std::string> words(const std::string& line) {
    std::vector<std::string> r;
    std::istringstream is(line);
    for (std::string w; is >> w;) r.push_back(w);
    return r;
}

struct HeaderProperty {
    std::string text;  ///< the declaration as written, words joined by one space
    int line = 0;
};

struct HeaderElement {
    std::string name;
    uint64_t count = 0;
    int line = 0;
    std::vector<HeaderProperty> properties;
};

uint32_t le32(const unsigned char* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
float leFloat(const unsigned char* p) {
    const uint32_t u = le32(p);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}
int32_t leInt(const unsigned char* p) { return static_cast<int32_t>(le32(p)); }

/// Checks that `e` declares exactly the properties `expected`, in order.
void checkProperties(const std::string& path, const HeaderElement& e,
                     const std::vector<std::string>& expected, int nextLine) {
    for (size_t i = 0; i < expected.size(); ++i) {
        if (i >= e.properties.size())
            throw SolutionFileError({path, nextLine},
                                    "element " + e.name + ": missing '" + expected[i] + "'");
        if (e.properties[i].text != expected[i])
            throw SolutionFileError({path, e.properties[i].line},
                                    "element " + e.name + ": expected '" + expected[i] +
                                        "', found '" + e.properties[i].text + "'");
    }
    if (e.properties.size() > expected.size())
        throw SolutionFileError(
            {path, e.properties[expected.size()].line},
            "element " + e.name + ": unexpected '" + e.properties[expected.size()].text + "'");
}

}  // namespace

void writeSolution(const DiscontinuityMesh& mesh, const Solution& solution,
                   const SolveOptions& options, const std::string& plyPath,
                   const std::string& meshName, const nlohmann::ordered_json& extra) {
    checkConsistent(mesh, solution);
    const std::string stem = stripExtension(plyPath);
    const std::string objPath = stem + ".obj";
    const std::string jsonPath = stem + ".json";
    if (objPath == plyPath || jsonPath == plyPath)
        throw OutputError("cannot write " + plyPath +
                          ": the solution's OBJ and JSON would overwrite it (use a .ply name)");
    for (const std::string* p : {&plyPath, &objPath, &jsonPath}) refuseDirectory(*p);

    const auto t0 = std::chrono::steady_clock::now();
    AtomicFiles files;
    writePly(files.open(plyPath), mesh, solution, meshName);
    writeColourObj(files.open(objPath), mesh, solution, meshName);
    // The PLY and the OBJ are the write stage; the report and the renames take a few ms.
    const double secondsWrite =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeSolutionReport(files.open(jsonPath), mesh, solution, options, meshName, extra,
                        secondsWrite);
    files.commit();
}

namespace {

/// The header of a solution PLY: its elements as declared, the mesh it names, the line of
/// end_header.
struct PlyHeader {
    std::vector<HeaderElement> elements;
    std::string meshName;
    int endLine = 0;
};

/// Reads the ASCII header lines up to "end_header" (leaving `in` at the binary body); checks
/// the magic, the format and the syntax of every line. Throws SolutionFileError.
PlyHeader readPlyHeader(std::istream& in, const std::string& path) {
    PlyHeader h;
    std::vector<HeaderElement>& elements = h.elements;
    int lineNo = 0;
    bool ended = false;
    for (std::string line; std::getline(in, line);) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::vector<std::string> w = words(line);
        if (lineNo == 1) {
            if (w.size() != 1 || w[0] != "ply")
                throw SolutionFileError({path, 1}, "not a PLY file");
            continue;
        }
        if (lineNo == 2) {
            if (w.size() != 3 || w[0] != "format")
                throw SolutionFileError({path, 2}, "expected 'format binary_little_endian 1.0'");
            if (w[1] != "binary_little_endian" || w[2] != "1.0")
                throw SolutionFileError(
                    {path, 2},
                    "format " + w[1] + " " + w[2] + " is not supported (binary_little_endian 1.0)");
            continue;
        }
        if (w.empty()) throw SolutionFileError({path, lineNo}, "empty header line");
        if (w[0] == "comment" || w[0] == "obj_info") {
            if (w[0] == "comment" && w.size() == 3 && w[1] == "mesh") h.meshName = w[2];
            continue;
        }
        if (w[0] == "end_header") {
            if (w.size() != 1) throw SolutionFileError({path, lineNo}, "malformed end_header");
            ended = true;
            break;
        }
        if (w[0] == "element") {
            if (w.size() != 3)
                throw SolutionFileError({path, lineNo}, "expected 'element NAME COUNT'");
            HeaderElement e;
            e.name = w[1];
            e.line = lineNo;
            const char* b = w[2].data();
            const auto r = std::from_chars(b, b + w[2].size(), e.count);
            if (r.ec != std::errc() || r.ptr != b + w[2].size())
                throw SolutionFileError({path, lineNo}, "bad element count '" + w[2] + "'");
            elements.push_back(std::move(e));
            continue;
        }
        if (w[0] == "property") {
            if (elements.empty())
                throw SolutionFileError({path, lineNo}, "property before any element");
            std::string text = w[0];
            for (size_t i = 1; i < w.size(); ++i) text += " " + w[i];
            elements.back().properties.push_back({text, lineNo});
            continue;
        }
        throw SolutionFileError({path, lineNo}, "unexpected header line '" + line + "'");
    }
    if (lineNo < 2) throw SolutionFileError({path, 0}, "truncated: no PLY header");
    if (!ended) throw SolutionFileError({path, 0}, "truncated header: no end_header");
    h.endLine = lineNo;
    return h;
}

/// Checks that the header declares the layout writeSolution writes, exactly: element vertex
/// (position, radiosity, irradiance as floats), then element face (3 indices, polygon, hidden),
/// with counts that fit an int. Throws SolutionFileError.
void checkPlyLayout(const std::string& path, const PlyHeader& h) {
    const std::vector<HeaderElement>& elements = h.elements;
    const int endLine = h.endLine;
    if (elements.empty() || elements[0].name != "vertex")
        throw SolutionFileError({path, elements.empty() ? endLine : elements[0].line},
                                "missing element vertex (the first element)");
    if (elements.size() < 2 || elements[1].name != "face")
        throw SolutionFileError({path, elements.size() < 2 ? endLine : elements[1].line},
                                "missing element face (after element vertex)");
    if (elements.size() > 2)
        throw SolutionFileError({path, elements[2].line}, "unexpected element " + elements[2].name);
    const HeaderElement& ve = elements[0];
    const HeaderElement& fe = elements[1];
    checkProperties(
        path, ve,
        {"property float x", "property float y", "property float z", "property float radiosity_r",
         "property float radiosity_g", "property float radiosity_b", "property float irradiance_r",
         "property float irradiance_g", "property float irradiance_b"},
        fe.line);
    checkProperties(
        path, fe,
        {"property list uchar int vertex_indices", "property int polygon", "property uchar hidden"},
        endLine);
    if (ve.count > uint64_t(std::numeric_limits<int32_t>::max()) ||
        fe.count > uint64_t(std::numeric_limits<int32_t>::max()))
        throw SolutionFileError(
            {path, ve.count > uint64_t(std::numeric_limits<int32_t>::max()) ? ve.line : fe.line},
            "element count too large");
}

/// Reads the binary body of `vertices` vertices and `faces` faces. Every face has 3 corners,
/// so the body's size is known before reading it; the check comes first so that a corrupt
/// count cannot make us allocate gigabytes. Throws SolutionFileError.
std::vector<unsigned char> readPlyBody(std::istream& in, const std::string& path,
                                       const HeaderElement& ve, const HeaderElement& fe) {
    const std::streampos bodyStart = in.tellg();
    in.seekg(0, std::ios::end);
    const std::streampos fileEnd = in.tellg();
    in.seekg(bodyStart);
    if (bodyStart < 0 || fileEnd < bodyStart)
        throw SolutionFileError({path, 0}, "cannot read the binary body");
    const uint64_t available = uint64_t(fileEnd - bodyStart);
    const uint64_t expected = ve.count * kVertexBytes + fe.count * kFaceBytes;
    if (available < expected)
        throw SolutionFileError(
            {path, 0}, "truncated: " + std::to_string(ve.count) + " vertices and " +
                           std::to_string(fe.count) + " faces need " + std::to_string(expected) +
                           " bytes after the header, " + std::to_string(available) + " found");
    if (available > expected)
        throw SolutionFileError({path, 0}, std::to_string(available - expected) +
                                               " unexpected bytes after the last face");
    std::vector<unsigned char> body(expected);
    if (expected > 0 && !in.read(reinterpret_cast<char*>(body.data()), std::streamsize(expected)))
        throw SolutionFileError({path, 0}, "truncated: the binary body could not be read");

    return body;
}

/// Decodes the faces from `p` into s.triangles, s.polygon and s.hidden, checking the corner
/// count, the vertex indices (below `vertices`), the polygon and the hidden flag of each.
void decodePlyFaces(const unsigned char* p, size_t nf, uint64_t vertices, const std::string& path,
                    SolutionFile& s) {
    s.triangles.resize(nf);
    s.polygon.resize(nf);
    s.hidden.resize(nf);
    for (size_t i = 0; i < nf; ++i, p += kFaceBytes) {
        if (p[0] != 3)
            throw SolutionFileError({path, 0}, "face " + std::to_string(i) + " has " +
                                                   std::to_string(int(p[0])) +
                                                   " vertices, expected 3");
        for (int c = 0; c < 3; ++c) {
            const int32_t v = leInt(p + 1 + 4 * c);
            if (v < 0 || uint64_t(v) >= vertices)
                throw SolutionFileError({path, 0}, "face " + std::to_string(i) + ": vertex index " +
                                                       std::to_string(v) + " out of range [0, " +
                                                       std::to_string(vertices) + ")");
            s.triangles[i][c] = v;
        }
        s.polygon[i] = leInt(p + 13);
        if (s.polygon[i] < 0)
            throw SolutionFileError({path, 0}, "face " + std::to_string(i) + ": negative polygon " +
                                                   std::to_string(s.polygon[i]));
        s.hidden[i] = p[17];
        if (s.hidden[i] > 1)
            throw SolutionFileError({path, 0}, "face " + std::to_string(i) + ": hidden is " +
                                                   std::to_string(int(s.hidden[i])) +
                                                   ", not 0 or 1");
    }
}

}  // namespace

SolutionFile readSolutionPly(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw SolutionFileError({path, 0}, std::string("cannot open: ") + std::strerror(errno));
    const PlyHeader header = readPlyHeader(in, path);
    checkPlyLayout(path, header);
    const HeaderElement& ve = header.elements[0];
    const HeaderElement& fe = header.elements[1];
    const std::vector<unsigned char> body = readPlyBody(in, path, ve, fe);

    SolutionFile s;
    s.mesh = header.meshName;
    const size_t nv = size_t(ve.count), nf = size_t(fe.count);
    s.position.resize(nv);
    s.radiosity.resize(nv);
    s.irradiance.resize(nv);
    const unsigned char* p = body.data();
    for (size_t i = 0; i < nv; ++i, p += kVertexBytes) {
        for (int c = 0; c < 3; ++c) {
            s.position[i][c] = leFloat(p + 4 * c);
            s.radiosity[i][c] = leFloat(p + 12 + 4 * c);
            s.irradiance[i][c] = leFloat(p + 24 + 4 * c);
        }
    }
    decodePlyFaces(p, nf, ve.count, path, s);
    return s;
}

void writeSolution(const DiscontinuityMesh& mesh, const Solution& solution,
                   const SolveOptions& options, const std::string& plyPath,
                   const std::string& meshName) {
    writeSolution(mesh, solution, options, plyPath, meshName, nlohmann::ordered_json::object());
}

}  // namespace dmesh
