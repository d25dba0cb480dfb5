// Reads the mesher's OBJ/MTL export back: a strict line reader (every error names file:line)
// that parses numbers with std::from_chars straight from the file buffer, because an export of
// a few hundred thousand triangles must load in a fraction of a second.
#include "io/mesh_obj_reader.h"

#include "core/text_file.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string_view>
#include <unordered_map>

namespace dmesh {

namespace {

namespace fs = std::filesystem;

using text::joinArguments;
using text::kSpace;
using text::parseDouble;
using text::parseInt;
using text::readWholeFile;

/// Cuts a text into lines (without "\n" or "\r\n"; a UTF-8 BOM is skipped), one at a time.
class Lines {
public:
    explicit Lines(std::string_view text) : rest_(text) {
        if (rest_.substr(0, 3) == "\xEF\xBB\xBF") rest_.remove_prefix(3);
    }
    /// The next line and its 1-based number; false at the end of the text.
    bool next(std::string_view& line, int& number) {
        if (done_) return false;
        const size_t end = rest_.find('\n');
        line = rest_.substr(0, end);
        if (end == std::string_view::npos)
            done_ = true;
        else
            rest_.remove_prefix(end + 1);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        number = ++line_;
        if (done_ && line.empty()) return false;  // the text ended with "\n"
        return true;
    }

private:
    std::string_view rest_;
    int line_ = 0;
    bool done_ = false;
};

/// Splits a line at white space into `tokens` (reused, so no allocation per line). A `#` starts
/// a comment, except for the "#@" structure lines, which are returned as tokens.
void tokenize(std::string_view line, std::vector<std::string_view>& tokens) {
    tokens.clear();
    const size_t i = line.find_first_not_of(kSpace);
    if (i == std::string_view::npos) return;
    if (line[i] == '#' && (i + 1 >= line.size() || line[i + 1] != '@')) return;
    if (line[i] != '#') line = line.substr(0, line.find('#'));
    text::splitTokens(line, tokens);
}

std::string str(std::string_view s) { return std::string(s); }

/// Hash of a position by its bits (-0 is turned into 0 on reading, and NaN is rejected, so equal
/// doubles have equal bits).
struct PositionHash {
    size_t operator()(const Vec3d& p) const {
        uint64_t h = 0x9E3779B97F4A7C15ull;
        for (double c : p) {
            uint64_t bits;
            std::memcpy(&bits, &c, sizeof bits);
            h ^= bits + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
        }
        return size_t(h ^ (h >> 29));
    }
};

class MeshObjReader {
public:
    MeshObjReader(const std::string& path, Diagnostics& diag,
                  const std::function<void(double)>& progress)
        : path_(path), diag_(diag), progress_(progress) {}

    DiscontinuityMesh read() {
        std::string text, error;
        if (!readWholeFile(path_, text, error)) throw MeshFileError({path_, 0}, error);
        const size_t nul = text.find('\0');
        if (nul != std::string::npos)
            throw MeshFileError(
                {path_, int(std::count(text.begin(), text.begin() + nul, '\n')) + 1},
                "binary data, not a dmesh mesh export");
        nodePos_.reserve(text.size() / 64);
        nodeLine_.reserve(text.size() / 64);
        Lines lines(text);
        std::string_view line;
        while (lines.next(line, line_)) {
            tokenize(line, tok_);
            if (!tok_.empty()) statement();
            if (progress_ && (line_ & 0xffff) == 0)
                progress_(double(line.data() - text.data()) / double(text.size()));
        }
        line_ = 0;
        finish();
        return std::move(mesh_);
    }

private:
    [[noreturn]] void fail(const std::string& message) const {
        throw MeshFileError({path_, line_}, message);
    }

    double number(std::string_view token, const std::string& what) const {
        double v;
        if (!parseDouble(token, v)) fail("malformed number '" + str(token) + "' in " + what);
        if (!std::isfinite(v)) fail("non-finite number '" + str(token) + "' in " + what);
        return v + 0.0;  // + 0.0 turns -0 into 0
    }

    int integer(std::string_view token, const std::string& what) const {
        int v;
        if (!parseInt(token, v)) fail("malformed integer '" + str(token) + "' in " + what);
        return v;
    }

    /// A 1-based node index of an `f` or `l` token ("n" or "n/..."), returned 0-based.
    int nodeIndex(std::string_view token) const {
        const std::string_view first = token.substr(0, token.find('/'));
        int index;
        if (!parseInt(first, index)) fail("malformed node index '" + str(token) + "'");
        const int count = int(nodePos_.size());
        const std::string defined = " (" + std::to_string(count) + " nodes defined so far)";
        if (index == 0) fail("node index 0 is invalid: indices start at 1" + defined);
        if (index < 0)
            fail("relative (negative) node index " + std::to_string(index) +
                 " is not supported in a mesh export");
        if (index > count)
            fail("node index " + std::to_string(index) + " is out of range" + defined);
        return index - 1;
    }

    void statement() {
        const std::string_view key = tok_[0];
        if (pendingCurve_ && key != "l")
            throw MeshFileError({path_, pendingCurveLine_},
                                "#@curve line is not followed by its `l` line");
        const bool afterHidden = groupAllowed_;
        groupAllowed_ = false;
        if (key == "v") {
            vertex();
        } else if (key == "f") {
            face();
        } else if (key == "l") {
            polyline();
        } else if (key == "#@polygon") {
            polygon();
        } else if (key == "#@outline") {
            outline();
        } else if (key == "#@faces") {
            faces();
        } else if (key == "#@hidden") {
            hidden();
        } else if (key == "g") {
            group(afterHidden);
        } else if (key == "usemtl") {
            useMaterial();
        } else if (key == "#@curve") {
            curve();
        } else if (key == "mtllib") {
            if (tok_.size() < 2) fail("mtllib without a file name");
            for (size_t i = 1; i < tok_.size(); ++i) readMtl(str(tok_[i]));
        } else if (warned_.insert(str(key)).second) {
            diag_.warn({path_, line_}, "unknown statement '" + str(key) + "' ignored");
        }
    }

    void vertex() {
        if (tok_.size() != 4)
            fail("malformed vertex: expected 3 numbers, found " + std::to_string(tok_.size() - 1));
        Vec3d p;
        for (int k = 0; k < 3; ++k) p[k] = number(tok_[k + 1], "vertex");
        nodePos_.push_back(p);
        nodeLine_.push_back(line_);
        nodePolygon_.push_back(-1);
    }

    /// Before a polygon's first group, material or face, its outline must have been given.
    void requireOutline() const {
        if (!hasOutline_)
            throw MeshFileError({path_, polygonLine_},
                                "polygon " + std::to_string(current_) +
                                    " has no #@outline line after its #@polygon line");
    }

    /// Ends the open polygon block (at the next #@polygon, the curves, or the end of the file).
    void closePolygon() {
        if (current_ < 0) return;
        requireOutline();
        current_ = -1;
    }

    void polygon() {
        closePolygon();
        if (tok_.size() != 6 || tok_[2] != "face" || tok_[4] != "light")
            fail("malformed #@polygon line: expected '#@polygon INDEX face FACE light 0|1'");
        const int index = integer(tok_[1], "#@polygon");
        if (index != int(mesh_.polygons.size()))
            fail("polygon index " + std::to_string(index) + " out of order: expected " +
                 std::to_string(mesh_.polygons.size()));
        MeshPolygon p;
        p.face = integer(tok_[3], "#@polygon");
        if (p.face < 0) fail("negative face index " + std::to_string(p.face));
        const int light = integer(tok_[5], "#@polygon");
        if (light != 0 && light != 1) fail("light must be 0 or 1, not " + str(tok_[5]));
        p.light = light == 1;
        p.faces = {p.face};  // a merged polygon lists all its faces in a #@faces line
        p.firstTriangle = int(mesh_.triangles.size());
        mesh_.polygons.push_back(std::move(p));
        current_ = index;
        polygonLine_ = line_;
        outlineLines_.push_back(0);
        hasOutline_ = false;
        hasFaces_ = false;
        hidden_ = false;
        materialLine_ = 0;
        inCurves_ = false;
    }

    void outline() {
        if (current_ < 0) fail("#@outline outside a polygon block (no #@polygon line before it)");
        if (tok_.size() < 3)
            fail("malformed #@outline line: expected '#@outline INDEX N x y z ...'");
        const int index = integer(tok_[1], "#@outline");
        if (index != current_)
            fail("#@outline of polygon " + std::to_string(index) + " in the block of polygon " +
                 std::to_string(current_));
        if (hasOutline_) fail("second #@outline line for polygon " + std::to_string(current_));
        const int n = integer(tok_[2], "#@outline");
        if (n < 3)
            fail("outline of polygon " + std::to_string(current_) + " has " + std::to_string(n) +
                 " corners; a polygon needs at least 3");
        if (tok_.size() - 3 != 3 * size_t(n))
            fail("#@outline of " + std::to_string(n) + " corners needs " +
                 std::to_string(3 * size_t(n)) + " numbers, found " +
                 std::to_string(tok_.size() - 3));
        auto& out = mesh_.polygons[current_].outline;
        out.resize(size_t(n));
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) out[i][k] = number(tok_[3 + 3 * i + k], "#@outline");
        hasOutline_ = true;
        outlineLines_[current_] = line_;
    }

    /// `#@faces INDEX N f1 ... fN`: the input faces a merged polygon is made of, ascending,
    /// the first one being the `face` of its #@polygon line.
    void faces() {
        if (current_ < 0) fail("#@faces outside a polygon block (no #@polygon line before it)");
        if (tok_.size() < 3) fail("malformed #@faces line: expected '#@faces INDEX N f1 ... fN'");
        const int index = integer(tok_[1], "#@faces");
        if (index != current_)
            fail("#@faces of polygon " + std::to_string(index) + " in the block of polygon " +
                 std::to_string(current_));
        if (hasFaces_) fail("second #@faces line for polygon " + std::to_string(current_));
        const int n = integer(tok_[2], "#@faces");
        if (n < 1 || tok_.size() - 3 != size_t(n))
            fail("#@faces line announces " + str(tok_[2]) + " faces and lists " +
                 std::to_string(tok_.size() - 3));
        std::vector<int> list;
        for (int i = 0; i < n; ++i) {
            list.push_back(integer(tok_[3 + i], "#@faces"));
            if (list.back() < 0 || (i > 0 && list[i] <= list[i - 1]))
                fail("#@faces must list non-negative face indices in increasing order");
        }
        MeshPolygon& p = mesh_.polygons[current_];
        if (list.front() != p.face)
            fail("#@faces of polygon " + std::to_string(current_) + " starts with face " +
                 std::to_string(list.front()) + ", not its face " + std::to_string(p.face));
        p.faces = std::move(list);
        hasFaces_ = true;
    }

    void hidden() {
        if (current_ < 0) fail("#@hidden outside a polygon block (no #@polygon line before it)");
        requireOutline();
        if (tok_.size() != 2 || (tok_[1] != "0" && tok_[1] != "1"))
            fail("malformed #@hidden line: expected '#@hidden 0' or '#@hidden 1'");
        hidden_ = tok_[1] == "1";
        groupAllowed_ = true;
    }

    void group(bool polygonGroup) {
        if (tok_.size() < 2) fail("group without a name");
        std::string name = joinArguments(tok_);
        if (polygonGroup) {
            requireOutline();
            const std::string suffix = "_hidden";
            if (hidden_ && name.size() > suffix.size() &&
                name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
                name.resize(name.size() - suffix.size());
            MeshPolygon& p = mesh_.polygons[current_];
            if (p.name.empty()) p.name = std::move(name);
            return;
        }
        static const std::map<std::string, EdgeType, std::less<>> kCurveGroups = {
            {"d0", EdgeType::D0},
            {"ev", EdgeType::EV},
            {"ve", EdgeType::VE},
            {"eee", EdgeType::EEE}};
        auto it = kCurveGroups.find(name);
        if (it == kCurveGroups.end() && mesh_.polygons.empty())
            fail("not a dmesh mesh export: group '" + name +
                 "' before any #@polygon line; mesh the scene with `dmesh mesh` first");
        if (it == kCurveGroups.end())
            fail("group '" + name +
                 "' is neither a polygon group (after a #@hidden line) nor a curve group (d0, ev, "
                 "ve, eee)");
        closePolygon();
        inCurves_ = true;
        curveType_ = it->second;
    }

    void useMaterial() {
        if (current_ < 0 && mesh_.polygons.empty())
            fail(
                "not a dmesh mesh export: usemtl before any #@polygon line; mesh the scene "
                "with `dmesh mesh` first");
        if (current_ < 0) fail("usemtl outside a polygon block (no #@polygon line before it)");
        requireOutline();
        if (tok_.size() < 2) fail("usemtl without a material name");
        const std::string name = joinArguments(tok_);
        auto it = materialByName_.find(name);
        if (it == materialByName_.end())
            fail("usemtl '" + name + "': " +
                 (mtlFiles_.empty() ? std::string("no mtllib line came before it")
                                    : "no material of that name in " + mtlFiles_.back()));
        MeshPolygon& p = mesh_.polygons[current_];
        if (materialLine_ > 0 && p.material != it->second)
            fail("usemtl '" + name + "' differs from the material of polygon " +
                 std::to_string(current_) + " given at line " + std::to_string(materialLine_));
        p.material = it->second;
        materialLine_ = line_;
    }

    void face() {
        if (current_ < 0) {
            if (mesh_.polygons.empty())
                fail(
                    "not a dmesh mesh export: faces must follow a #@polygon line; mesh the "
                    "scene with `dmesh mesh` first");
            fail("face outside a polygon block: a polygon's faces must follow its #@polygon line");
        }
        requireOutline();
        if (tok_.size() != 4)
            fail("face with " + std::to_string(tok_.size() - 1) +
                 " corners: a dmesh mesh export has triangles only");
        MeshTriangle t;
        for (int k = 0; k < 3; ++k) {
            const int n = nodeIndex(tok_[k + 1]);
            int& owner = nodePolygon_[n];
            if (owner >= 0 && owner != current_)
                fail("node " + std::to_string(n + 1) + " is used by polygon " +
                     std::to_string(owner) + " and polygon " + std::to_string(current_) +
                     "; a node belongs to one polygon");
            owner = current_;
            t.node[k] = n;
        }
        for (int k = 0; k < 3; ++k)
            if (nodePos_[t.node[k]] == nodePos_[t.node[(k + 1) % 3]])
                fail("degenerate triangle: nodes " + std::to_string(t.node[k] + 1) + " and " +
                     std::to_string(t.node[(k + 1) % 3] + 1) + " are at the same position");
        t.polygon = current_;
        t.hidden = hidden_;
        mesh_.triangles.push_back(t);
        ++mesh_.polygons[current_].triangleCount;
    }

    void curve() {
        if (!inCurves_) fail("#@curve outside a curve group (g d0, g ev, g ve or g eee)");
        static const char* kKeys[7] = {"polygon",  "light",           "light_vertex", "light_edge",
                                       "occluder", "occluder_vertex", "occluder_edge"};
        // EEE curves add "occluder_edge2 G" (their second occluder edge).
        // Three-occluder EEE curves add "occluder_edge3 H" after it.
        bool ok =
            tok_.size() == 15 || (tok_.size() == 17 && tok_[15] == "occluder_edge2") ||
            (tok_.size() == 19 && tok_[15] == "occluder_edge2" && tok_[17] == "occluder_edge3");
        for (int k = 0; ok && k < 7; ++k) ok = tok_[1 + 2 * k] == kKeys[k];
        if (!ok)
            fail(
                "malformed #@curve line: expected '#@curve polygon P light L light_vertex V "
                "light_edge E occluder O occluder_vertex W occluder_edge F [occluder_edge2 G "
                "[occluder_edge3 H]]'");
        int v[7];
        for (int k = 0; k < 7; ++k) {
            v[k] = integer(tok_[2 + 2 * k], "#@curve");
            if (v[k] < -1)
                fail(std::string("#@curve ") + kKeys[k] + " " + str(tok_[2 + 2 * k]) +
                     " is invalid (-1 or an index)");
        }
        const int count = int(mesh_.polygons.size());
        const std::string polygons = " (" + std::to_string(count) + " polygons)";
        if (v[0] < 0 || v[0] >= count)
            fail("curve on polygon " + std::to_string(v[0]) + ", which does not exist" + polygons);
        if (v[1] >= count || (v[1] >= 0 && !mesh_.polygons[v[1]].light))
            fail("curve's light " + std::to_string(v[1]) + " is not a light polygon" + polygons);
        if (v[4] >= count)
            fail("curve's occluder " + std::to_string(v[4]) + " does not exist" + polygons);
        MeshCurve c;
        c.type = curveType_;
        c.receiver = v[0];
        c.gen = {v[1], v[2], v[3], v[4], v[5], v[6]};
        if (tok_.size() >= 17) {
            c.gen.occluderEdge2 = integer(tok_[16], "#@curve");
            if (c.gen.occluderEdge2 < -1)
                fail("#@curve occluder_edge2 " + str(tok_[16]) + " is invalid (-1 or an index)");
        }
        if (tok_.size() == 19) {
            c.gen.occluderEdge3 = integer(tok_[18], "#@curve");
            if (c.gen.occluderEdge3 < -1)
                fail("#@curve occluder_edge3 " + str(tok_[18]) + " is invalid (-1 or an index)");
        }
        mesh_.curves.push_back(std::move(c));
        pendingCurve_ = true;
        pendingCurveLine_ = line_;
    }

    void polyline() {
        if (!pendingCurve_) fail("`l` line without a #@curve line before it");
        pendingCurve_ = false;
        if (tok_.size() < 2) fail("`l` line without node indices");
        MeshCurve& c = mesh_.curves.back();
        c.vertices.reserve(tok_.size() - 1);
        for (size_t k = 1; k < tok_.size(); ++k) {
            const int n = nodeIndex(tok_[k]);
            if (nodePolygon_[n] >= 0 && nodePolygon_[n] != c.receiver)
                fail("curve node " + std::to_string(n + 1) + " belongs to polygon " +
                     std::to_string(nodePolygon_[n]) + ", not to the curve's polygon " +
                     std::to_string(c.receiver));
            c.vertices.push_back(n);  // a node for now; its vertex in finish()
        }
    }

    void readMtl(const std::string& name) {
        const std::string path = (fs::path(path_).parent_path() / name).string();
        if (std::find(mtlFiles_.begin(), mtlFiles_.end(), path) != mtlFiles_.end()) return;
        std::string text, error;
        if (!readWholeFile(path, text, error)) fail("MTL file '" + path + "': " + error);
        mtlFiles_.push_back(path);
        Lines lines(text);
        std::string_view line;
        int number = 0;
        std::vector<std::string_view> tokens;
        std::map<std::string, int> definedAt;
        int current = -1;
        std::set<std::string> warned;
        auto fail = [&](const std::string& message) {
            throw MeshFileError({path, number}, message);
        };
        while (lines.next(line, number)) {
            tokenize(line, tokens);
            if (tokens.empty()) continue;
            if (tokens[0] == "newmtl") {
                if (tokens.size() < 2) fail("newmtl without a name");
                const std::string mname = joinArguments(tokens);
                current = int(mesh_.materials.size());
                mesh_.materials.push_back(Material{mname, {0.5, 0.5, 0.5}, {0, 0, 0}});
                auto [it, fresh] = materialByName_.try_emplace(mname, current);
                if (!fresh)
                    diag_.warn({path, number},
                               "material '" + mname + "' defined again; usemtl names the first");
            } else if (tokens[0] == "Kd" || tokens[0] == "Ke") {
                const bool kd = tokens[0] == "Kd";
                if (current < 0) fail(str(tokens[0]) + " before any newmtl line");
                Material& m = mesh_.materials[current];
                const std::string what = "material '" + m.name + "': " + str(tokens[0]);
                if (tokens.size() != 2 && tokens.size() != 4) fail(what + " needs 1 or 3 numbers");
                Vec3d value;
                for (int c = 0; c < 3; ++c) {
                    const std::string_view t = tokens[tokens.size() == 2 ? 1 : 1 + c];
                    if (!parseDouble(t, value[c]))
                        fail(what + ": malformed number '" + str(t) + "'");
                    if (!std::isfinite(value[c])) fail(what + " " + str(t) + " is not finite");
                    if (kd && !(value[c] >= 0 && value[c] <= 1))
                        fail(what + " " + str(t) + " is outside [0, 1]");
                    if (!kd && value[c] < 0) fail(what + " " + str(t) + " is negative");
                    value[c] += 0.0;
                }
                (kd ? m.kd : m.ke) = value;
            } else if (warned.insert(str(tokens[0])).second) {
                diag_.warn({path, number},
                           "unknown MTL statement '" + str(tokens[0]) + "' ignored");
            }
        }
    }

    void finish() {
        if (pendingCurve_)
            throw MeshFileError({path_, pendingCurveLine_},
                                "#@curve line is not followed by its `l` line");
        closePolygon();
        if (mesh_.polygons.empty())
            throw MeshFileError({path_, 0},
                                "not a dmesh mesh export: no #@polygon line; mesh the scene with "
                                "`dmesh mesh` first");
        if (mesh_.materials.empty()) mesh_.materials.push_back(Material{"default", {}, {}});

        // Vertices: one per distinct position, in order of first use.
        std::unordered_map<Vec3d, int, PositionHash> ids;
        ids.reserve(nodePos_.size());
        mesh_.nodes.resize(nodePos_.size());
        int unused = 0, firstUnused = -1;
        for (size_t i = 0; i < nodePos_.size(); ++i) {
            auto [it, fresh] = ids.try_emplace(nodePos_[i], int(mesh_.vertices.size()));
            if (fresh) mesh_.vertices.push_back(nodePos_[i]);
            mesh_.nodes[i] = {it->second, nodePolygon_[i]};
            if (nodePolygon_[i] < 0 && unused++ == 0) firstUnused = int(i);
        }
        if (unused > 0)
            diag_.warn({path_, nodeLine_[firstUnused]},
                       std::to_string(unused) +
                           " node(s) not used by any triangle (the first is "
                           "node " +
                           std::to_string(firstUnused + 1) + ")");
        for (MeshCurve& c : mesh_.curves)
            for (int& v : c.vertices) v = mesh_.nodes[v].vertex;

        edgeTypes();

        for (size_t p = 0; p < mesh_.polygons.size(); ++p) {
            MeshPolygon& poly = mesh_.polygons[p];
            // Newell's method, relative to the first corner to keep the rounding small.
            const Vec3d& o = poly.outline[0];
            double n[3] = {0, 0, 0};
            for (size_t i = 0; i < poly.outline.size(); ++i) {
                const Vec3d& a = poly.outline[i];
                const Vec3d& b = poly.outline[(i + 1) % poly.outline.size()];
                const double ay = a[1] - o[1], az = a[2] - o[2], ax = a[0] - o[0];
                const double by = b[1] - o[1], bz = b[2] - o[2], bx = b[0] - o[0];
                n[0] += (ay - by) * (az + bz);
                n[1] += (az - bz) * (ax + bx);
                n[2] += (ax - bx) * (ay + by);
            }
            const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            if (!std::isfinite(len))  // corners beyond ~1e76: inf area, NaN normal
                throw MeshFileError({path_, outlineLines_[p]},
                                    "outline of polygon " + std::to_string(p) +
                                        " is too large: its normal and area overflow a double");
            if (!(len > 0))
                throw MeshFileError({path_, outlineLines_[p]},
                                    "outline of polygon " + std::to_string(p) + " has zero area");
            poly.normal = {n[0] / len, n[1] / len, n[2] / len};
            poly.area = 0.5 * len;
        }

        MeshStats& st = mesh_.stats;
        st.polygons = int(mesh_.polygons.size());
        st.lights = int(std::count_if(mesh_.polygons.begin(), mesh_.polygons.end(),
                                      [](const MeshPolygon& p) { return p.light; }));
        st.receivers = st.polygons - st.lights;
        st.vertices = int(mesh_.vertices.size());
        st.nodes = int(mesh_.nodes.size());
        st.triangles = int(mesh_.triangles.size());
        st.hiddenTriangles = int(std::count_if(mesh_.triangles.begin(), mesh_.triangles.end(),
                                               [](const MeshTriangle& t) { return t.hidden; }));
        for (const MeshCurve& c : mesh_.curves) {
            switch (c.type) {
                case EdgeType::D0:
                    ++st.curvesD0;
                    break;
                case EdgeType::EV:
                    ++st.curvesEV;
                    break;
                case EdgeType::VE:
                    ++st.curvesVE;
                    break;
                case EdgeType::EEE:
                    ++st.curvesEEE;
                    break;
                default:
                    break;
            }
        }
    }

    /// Edge k of a triangle is Boundary if no other triangle of its polygon has the same two
    /// vertices (positions: the two sides of a D0 crack have different nodes), else the largest
    /// type of the polygon's curves through it, else Refinement.
    void edgeTypes() {
        auto key = [](int a, int b) {
            if (a > b) std::swap(a, b);
            return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
        };
        // Curve edges, bucketed by polygon (counting sort), then sorted by key in each bucket.
        const size_t np = mesh_.polygons.size();
        std::vector<size_t> start(np + 1, 0);
        for (const MeshCurve& c : mesh_.curves)
            start[size_t(c.receiver) + 1] += c.vertices.size() > 1 ? c.vertices.size() - 1 : 0;
        for (size_t p = 0; p < np; ++p) start[p + 1] += start[p];
        std::vector<std::pair<uint64_t, EdgeType>> curveEdges(start[np]);
        {
            std::vector<size_t> fill(start.begin(), start.end() - 1);
            for (const MeshCurve& c : mesh_.curves)
                for (size_t i = 0; i + 1 < c.vertices.size(); ++i)
                    curveEdges[fill[c.receiver]++] = {key(c.vertices[i], c.vertices[i + 1]),
                                                      c.type};
        }
        std::vector<std::pair<uint64_t, uint32_t>> edges;  // (key, 3 * triangle + k)
        for (size_t p = 0; p < np; ++p) {
            const MeshPolygon& poly = mesh_.polygons[p];
            auto cBegin = curveEdges.begin() + start[p], cEnd = curveEdges.begin() + start[p + 1];
            std::sort(cBegin, cEnd);
            edges.clear();
            for (int t = poly.firstTriangle; t < poly.firstTriangle + poly.triangleCount; ++t) {
                const MeshTriangle& tri = mesh_.triangles[t];
                for (int k = 0; k < 3; ++k)
                    edges.emplace_back(key(mesh_.nodes[tri.node[k]].vertex,
                                           mesh_.nodes[tri.node[(k + 1) % 3]].vertex),
                                       uint32_t(3 * t + k));
            }
            std::sort(edges.begin(), edges.end());
            auto c = cBegin;
            for (size_t i = 0; i < edges.size();) {
                size_t j = i + 1;
                while (j < edges.size() && edges[j].first == edges[i].first) ++j;
                EdgeType type = EdgeType::Refinement;
                if (j - i == 1) {
                    type = EdgeType::Boundary;
                } else {
                    while (c != cEnd && c->first < edges[i].first) ++c;
                    for (; c != cEnd && c->first == edges[i].first; ++c)
                        type = std::max(type, c->second);
                }
                for (size_t e = i; e < j; ++e)
                    mesh_.triangles[edges[e].second / 3].edge[edges[e].second % 3] = type;
                i = j;
            }
        }
    }

    std::string path_;
    Diagnostics& diag_;
    int line_ = 0;
    std::vector<std::string_view> tok_;
    DiscontinuityMesh mesh_;
    std::vector<Vec3d> nodePos_;                 ///< position of each `v`
    std::vector<int> nodeLine_;                  ///< its line
    std::vector<int> nodePolygon_;               ///< polygon of the triangles using it, -1 so far
    std::map<std::string, int> materialByName_;  ///< first definition of each name
    std::vector<std::string> mtlFiles_;
    std::set<std::string> warned_;
    std::vector<int> outlineLines_;                ///< per polygon
    int current_ = -1;                             ///< polygon of the open block, -1 outside one
    const std::function<void(double)>& progress_;  ///< fraction of the text read
    int polygonLine_ = 0;                          ///< its #@polygon line
    bool hasOutline_ = false;
    bool hasFaces_ = false;  ///< the open block had its #@faces line
    bool hidden_ = false;
    bool groupAllowed_ = false;  ///< the previous statement was #@hidden
    int materialLine_ = 0;       ///< the open polygon's usemtl line, 0 before it
    bool inCurves_ = false;
    EdgeType curveType_ = EdgeType::D0;
    bool pendingCurve_ = false;  ///< a #@curve line waits for its `l` line
    int pendingCurveLine_ = 0;
};

}  // namespace

DiscontinuityMesh readMeshObj(const std::string& path, Diagnostics& diag,
                              const std::function<void(double)>& progress) {
    return MeshObjReader(path, diag, progress).read();
}

}  // namespace dmesh
