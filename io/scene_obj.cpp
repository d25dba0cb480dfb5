// OBJ/MTL loading into a Scene: strict parsing, welding, duplicate and degenerate faces.
#include "io/scene_obj.h"

#include "core/text_file.h"
#include "face_cycle.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

namespace dmesh {

std::string Scene::faceName(size_t f) const {
    const Face& face = faces.at(f);
    if (!face.group.empty()) return face.group;
    if (!face.object.empty()) return face.object;
    return "face" + std::to_string(f);
}

namespace {

namespace fs = std::filesystem;

using facecycle::cycleKey;
using text::joinArguments;
using text::kSpace;
using text::parseDouble;
using text::parseInt;
using text::readWholeFile;

/// True for NUL and control bytes that never occur in a text file (UTF-8 bytes are fine).
bool isBinaryLine(std::string_view line) {
    return std::any_of(line.begin(), line.end(), [](char ch) {
        auto c = static_cast<unsigned char>(ch);
        return (c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f;
    });
}

/// The part of a line before its comment: `#` starts a comment at the start of the line or
/// after white space, so that names such as "usemtl wood#2" (Blender allows them) stay whole.
std::string_view withoutComment(std::string_view line) {
    for (size_t i = 0; i < line.size(); ++i)
        if (line[i] == '#' && (i == 0 || std::strchr(kSpace, line[i - 1])))
            return line.substr(0, i);
    return line;
}

/// A logical line of an OBJ or MTL file: physical lines ending in `\` are joined with the next
/// one (the OBJ continuation rule), and the statement keeps the number of its first line.
struct TextLine {
    std::string_view text;
    int line = 0;
};

/// The logical lines of a text, without their "\n" or "\r\n" ends and without a UTF-8 BOM.
/// Throws SceneError for binary data or UTF-16 text (which is mostly NUL bytes to a byte
/// reader), naming the first offending line. `joined` keeps the storage of continued lines.
std::vector<TextLine> splitLines(const std::string& file, std::string_view text, const char* what,
                                 std::vector<std::string>& joined) {
    if (text.substr(0, 2) == "\xFE\xFF" || text.substr(0, 2) == "\xFF\xFE")
        throw SceneError({file, 1}, std::string("UTF-16 text; dmesh reads ASCII or UTF-8 ") + what +
                                        " files: save it as UTF-8");
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    std::vector<std::string_view> physical;
    while (!text.empty()) {
        size_t end = text.find('\n');
        std::string_view line = text.substr(0, end);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        physical.push_back(line);
        if (end == std::string_view::npos) break;
        text.remove_prefix(end + 1);
    }
    for (size_t i = 0; i < physical.size(); ++i)
        if (isBinaryLine(physical[i]))
            throw SceneError({file, int(i + 1)},
                             std::string("binary data, not an ") + what + " file");
    // A line continues when its last character before white space and comment is `\`.
    auto continues = [](std::string_view line, std::string_view& body) {
        body = withoutComment(line);
        const size_t last = body.find_last_not_of(kSpace);
        if (last == std::string_view::npos || body[last] != '\\') return false;
        body = body.substr(0, last);
        return true;
    };
    joined.reserve(physical.size());  // string_views into `joined` must not move
    std::vector<TextLine> lines;
    lines.reserve(physical.size());
    for (size_t i = 0; i < physical.size(); ++i) {
        const int first = int(i + 1);
        std::string_view body;
        if (!continues(physical[i], body)) {
            lines.push_back({physical[i], first});
            continue;
        }
        std::string merged(body);
        merged += ' ';
        while (++i < physical.size()) {  // a `\` on the very last line continues nothing
            if (!continues(physical[i], body)) {
                merged += physical[i];
                break;
            }
            (merged += body) += ' ';
        }
        joined.push_back(std::move(merged));
        lines.push_back({joined.back(), first});
    }
    return lines;
}

/// Whitespace-separated tokens of a line, a trailing `#` comment removed.
std::vector<std::string_view> tokenize(std::string_view line) {
    std::vector<std::string_view> tokens;
    text::splitTokens(withoutComment(line), tokens);
    return tokens;
}

/// MTL statements that dmesh reads: `newmtl`, `Kd` (diffuse reflectance) and `Ke` (emitted
/// radiance). Every other statement (Ka, Ks, Ns, Ni, d, Tr, illum, map_*, bump, PBR
/// extensions, ...) describes appearance that a diffuse radiosity solution has no use for and
/// is skipped without a word: real exporters write a dozen of them per material.
class MtlReader {
public:
    MtlReader(Diagnostics& diag, std::map<std::string, int>& byName,
              std::vector<Material>& materials)
        : diag_(diag), byName_(byName), materials_(materials) {}

    /// Reads one MTL file; materials already defined (by an earlier file too) keep their
    /// first definition.
    void read(const std::string& path, std::string_view text) {
        std::vector<std::string> joined;
        Material* current = nullptr;
        std::string currentName;
        bool sawNewmtl = false;
        for (const TextLine& l : splitLines(path, text, "MTL", joined)) {
            const SourceLocation where{path, l.line};
            const std::vector<std::string_view> tokens = tokenize(l.text);
            if (tokens.empty()) continue;
            if (tokens[0] == "newmtl") {
                currentName = joinArguments(tokens);
                sawNewmtl = true;
                auto [it, isNew] = byName_.try_emplace(currentName, int(materials_.size()));
                current = nullptr;
                if (!isNew) continue;  // the first definition wins
                materials_.push_back(Material{currentName, {0.5, 0.5, 0.5}, {0, 0, 0}});
                current = &materials_.back();
            } else if (tokens[0] == "Kd" || tokens[0] == "Ke") {
                const bool kd = tokens[0] == "Kd";
                const std::string what =
                    (sawNewmtl ? "material '" + currentName + "': " : "before any newmtl: ") +
                    std::string(tokens[0]);
                if (tokens.size() >= 2 && (tokens[1] == "spectral" || tokens[1] == "xyz")) {
                    diag_.warn(where, what + " " + std::string(tokens[1]) +
                                          " is not supported; the statement is ignored");
                    continue;
                }
                if (tokens.size() != 2 && tokens.size() != 4)
                    throw SceneError(where, what + " needs 1 or 3 numbers");
                Vec3d value;
                bool clamped = false;
                for (size_t k = 1; k < tokens.size(); ++k) {
                    double& v = value[k - 1];
                    if (!parseDouble(tokens[k], v))
                        throw SceneError(
                            where, what + ": '" + std::string(tokens[k]) + "' is not a number");
                    if (!std::isfinite(v))
                        throw SceneError(where,
                                         what + " " + std::string(tokens[k]) + " is not finite");
                    if (v < 0)
                        throw SceneError(where,
                                         what + " " + std::string(tokens[k]) + " is negative");
                    v += 0.0;  // no -0
                    // Exporters write Kd 1.2 for "very bright"; a surface cannot reflect more
                    // than it receives, and the interreflection would not converge.
                    if (kd && v > 1) clamped = true, v = 1;
                }
                if (clamped) {
                    std::string numbers;
                    for (size_t k = 1; k < tokens.size(); ++k) (numbers += ' ') += tokens[k];
                    diag_.warn(where, what + numbers + " is above 1: clamped to 1");
                }
                if (tokens.size() == 2) value[1] = value[2] = value[0];  // one number: grey
                if (current) (kd ? current->kd : current->ke) = value;
            }
        }
    }

private:
    Diagnostics& diag_;
    std::map<std::string, int>& byName_;
    std::vector<Material>& materials_;
};

/// OBJ geometry is read by this line-based reader (rather than tinyobj::LoadObj) because every
/// error and warning must name `file:line`, and tinyobj reports no line for most problems
/// (it reads "v 1 abc 2" as a vertex and skips bad indices).
class ObjReader {
public:
    ObjReader(const std::string& path, Diagnostics& diagnostics, const LoadOptions& loadOptions)
        : diag(diagnostics), options(loadOptions) {
        scene.path = path;
        scene.materials.push_back(Material{"default", {0.5, 0.5, 0.5}, {0, 0, 0}});
    }

    Scene read() {
        std::string text, error;
        if (!readWholeFile(scene.path, text, error)) throw SceneError({scene.path, 0}, error);
        std::vector<std::string> joined;
        const std::vector<TextLine> lines = splitLines(scene.path, text, "OBJ", joined);
        for (size_t i = 0; i < lines.size(); ++i) {
            const std::vector<std::string_view> tokens = tokenize(lines[i].text);
            if (!tokens.empty()) readStatement(tokens, lines[i].text, {scene.path, lines[i].line});
            if (options.progress && (i & 0xffff) == 0xffff)
                options.progress(double(i + 1) / double(lines.size()));
        }
        if (scene.faces.empty())
            throw SceneError({scene.path, 0},
                             droppedFaces > 0 ? "no faces left (" + std::to_string(droppedFaces) +
                                                    " dropped: see the warnings)"
                             : sawLinesOrPoints ? "no faces (its `l` lines and `p` points have no "
                                                  "area to mesh)"
                                                : "no faces");
        resolveMaterials();
        return std::move(scene);
    }

private:
    void readStatement(const std::vector<std::string_view>& tokens, std::string_view line,
                       const SourceLocation& where) {
        static const std::set<std::string_view> kIgnored = {
            // Texture coordinates, normals, parameter-space vertices, smoothing and merging
            // groups, and rendering attributes: nothing a diffuse solution uses.
            "vt",    "vn",       "vp",       "s",          "mg",        "usemap", "maplib", "lod",
            "bevel", "c_interp", "d_interp", "shadow_obj", "trace_obj", "ctech",  "stech"};
        const std::string_view keyword = tokens[0];
        if (keyword == "v") {
            readVertex(tokens, where);
        } else if (keyword == "f" || keyword == "fo") {  // `fo`: the old name of `f`
            readFace(tokens, where);
        } else if (keyword == "o") {
            object = joinArguments(tokens);
            group.clear();  // a group belongs to its object
        } else if (keyword == "g") {
            group = joinArguments(tokens);
        } else if (keyword == "usemtl") {
            const std::string name = joinArguments(tokens);
            auto [it, isNew] = materialNames.try_emplace(name, int(usedMaterials.size()));
            if (isNew) usedMaterials.push_back({name, where});
            material = it->second;
        } else if (keyword == "mtllib") {
            readMtllib(tokens, line, where);
        } else if (keyword == "l" || keyword == "p") {
            sawLinesOrPoints = true;  // lines and points have no area: nothing to mesh
        } else if (kIgnored.count(keyword)) {
        } else if (warnedKeywords.insert(std::string(keyword)).second) {
            diag.warn(where, "unknown keyword '" + std::string(keyword) + "' ignored");
        }
    }

    void readVertex(const std::vector<std::string_view>& tokens, const SourceLocation& where) {
        // x y z, optionally w (rational curves) or a colour r g b (MeshLab, ZBrush, assimp).
        const size_t numbers = tokens.size() - 1;
        if (numbers != 3 && numbers != 4 && numbers != 6 && numbers != 7)
            throw SceneError(where, "malformed vertex: expected x y z [w] [r g b], found " +
                                        std::to_string(numbers) + " numbers");
        Vec3d p;
        for (size_t k = 1; k < tokens.size(); ++k) {
            double value;
            if (!parseDouble(tokens[k], value))
                throw SceneError(
                    where, "malformed vertex: '" + std::string(tokens[k]) + "' is not a number");
            if (!std::isfinite(value))
                throw SceneError(where,
                                 "non-finite vertex coordinate '" + std::string(tokens[k]) + "'");
            if (k <= 3) p[k - 1] = value + 0.0;  // + 0.0 turns -0.0 into 0.0
        }
        auto [it, isNew] = weld.try_emplace(p, static_cast<int>(scene.positions.size()));
        if (isNew) scene.positions.push_back(p);
        objToWelded.push_back(it->second);
    }

    /// The welded index of one `f` token: "v", "v/vt", "v//vn" or "v/vt/vn" (vt and vn are
    /// checked for form only; they are not used).
    int faceVertex(std::string_view token, const SourceLocation& where) const {
        size_t slash1 = token.find('/');
        std::string_view parts[3] = {token.substr(0, slash1), {}, {}};
        bool wellFormed = true;
        if (slash1 != std::string_view::npos) {
            std::string_view rest = token.substr(slash1 + 1);
            size_t slash2 = rest.find('/');
            parts[1] = rest.substr(0, slash2);
            int unused;
            wellFormed =
                parts[1].empty() ? slash2 != std::string_view::npos : parseInt(parts[1], unused);
            if (slash2 != std::string_view::npos)
                wellFormed = wellFormed && parseInt(rest.substr(slash2 + 1), unused);
        }
        int index;
        if (!wellFormed || !parseInt(parts[0], index))
            throw SceneError(where, "malformed face vertex '" + std::string(token) + "'");
        const int count = static_cast<int>(objToWelded.size());
        const std::string defined = " (" + std::to_string(count) + " vertices defined so far)";
        if (index == 0)
            throw SceneError(where, "vertex index 0 is invalid: indices start at 1" + defined);
        if (index > count || index < -count)
            throw SceneError(
                where, "vertex index " + std::to_string(index) + " is out of range" + defined);
        return objToWelded[index > 0 ? index - 1 : count + index];
    }

    void readFace(const std::vector<std::string_view>& tokens, const SourceLocation& where) {
        if (tokens.size() < 4)
            throw SceneError(where, "face with fewer than 3 vertices (" +
                                        std::to_string(tokens.size() - 1) + ")");
        std::vector<int> cycle;
        for (size_t k = 1; k < tokens.size(); ++k) {
            int v = faceVertex(tokens[k], where);
            if (cycle.empty() || cycle.back() != v) cycle.push_back(v);
        }
        while (cycle.size() > 1 && cycle.back() == cycle.front()) cycle.pop_back();
        if (std::set<int>(cycle.begin(), cycle.end()).size() < 3) {
            diag.warn(where, "degenerate face (fewer than 3 distinct vertices) dropped");
            ++droppedFaces;
            return;
        }
        if (std::set<int>(cycle.begin(), cycle.end()).size() < cycle.size()) {
            // A face written around several times (assimp's box_longline.obj goes around its
            // square 117 times) is the face once; any other repeated vertex (a polygon with a
            // hole joined by a bridge edge, a figure eight) has no orientation dmesh could keep.
            const size_t period = cyclePeriod(cycle);
            if (period == cycle.size()) {
                ++droppedFaces;
                diag.warn(where,
                          "face is not a simple polygon (it passes through a vertex more "
                          "than once, as a polygon with a hole or a figure eight does): "
                          "dropped; split it into simple faces");
                return;
            }
            diag.warn(where, "face goes around its vertices " +
                                 std::to_string(cycle.size() / period) + " times: kept once");
            cycle.resize(period);
        }
        addFace(std::move(cycle), where);
    }

    /// The length of the shortest prefix of `cycle` that repeats to make all of it.
    static size_t cyclePeriod(const std::vector<int>& cycle) {
        for (size_t p = 3; p < cycle.size(); ++p) {
            if (cycle.size() % p != 0) continue;
            bool repeats = true;
            for (size_t i = p; i < cycle.size() && repeats; ++i) repeats = cycle[i] == cycle[i - p];
            if (repeats) return p;
        }
        return cycle.size();
    }

    void addFace(std::vector<int> vertices, const SourceLocation& where) {
        // The same vertices with another material are a second surface in contact with the
        // first (a box's bottom on a floor, a light set into a ceiling, triangulated alike in a
        // mesh export): both are kept, and the mesher decides which covers the other.
        auto& same = facesByCycle[cycleKey(vertices)];
        for (int kept : same)
            if (scene.faces[kept].material == material) {  // the same usemtl name
                diag.warn(where, "duplicate face (same vertices as the face at line " +
                                     std::to_string(scene.faces[kept].where.line) + ") dropped");
                ++droppedFaces;
                return;
            }
        same.push_back(int(scene.faces.size()));
        Face face;
        face.vertices = std::move(vertices);
        face.material = material;  // a usemtl name for now: resolveMaterials() maps it
        face.object = object;
        face.group = group;
        face.where = where;
        scene.faces.push_back(std::move(face));
    }

    /// `mtllib a.mtl b.mtl` names several files, but exporters also write a single name that
    /// contains spaces ("mtllib my scene.mtl"): the whole rest of the line is tried first.
    void readMtllib(const std::vector<std::string_view>& tokens, std::string_view line,
                    const SourceLocation& where) {
        if (tokens.size() < 2) {
            diag.warn(where, "mtllib without a file name");
            return;
        }
        std::string_view rest = withoutComment(line);
        rest.remove_prefix(rest.find("mtllib") + 6);
        rest.remove_prefix(std::min(rest.size(), rest.find_first_not_of(kSpace)));
        rest = rest.substr(0, rest.find_last_not_of(kSpace) + 1);
        std::error_code ec;
        if (tokens.size() > 2 && fs::is_regular_file(mtlPath(std::string(rest)), ec)) {
            loadMtl(std::string(rest), where);
            return;
        }
        for (size_t i = 1; i < tokens.size(); ++i) loadMtl(std::string(tokens[i]), where);
    }

    /// An MTL file name relative to the OBJ's folder. Windows exporters write `.\name.mtl`:
    /// where the name as written does not exist, backslashes are read as slashes.
    std::string mtlPath(std::string name) const {
        const fs::path folder = fs::path(scene.path).parent_path();
        std::string path = (folder / name).string();
        std::error_code ec;
        if (name.find('\\') != std::string::npos && !fs::exists(path, ec)) {
            std::replace(name.begin(), name.end(), '\\', '/');
            path = (folder / name).string();
        }
        return path;
    }

    void loadMtl(const std::string& name, const SourceLocation& where) {
        const std::string path = mtlPath(name);
        if (!loadedMtl.insert(path).second) return;
        std::string text, error;
        if (!readWholeFile(path, text, error)) {
            diag.warn(where, "MTL file '" + path + "': " + error + "; default material used");
            return;
        }
        MtlReader(diag, materialByName, scene.materials).read(path, text);
    }

    /// Maps each face's usemtl name to its material, once every MTL file is read (some
    /// exporters write `mtllib` after the first `usemtl`). An unknown name gets the default
    /// material and one warning, at its first `usemtl`.
    void resolveMaterials() {
        std::vector<int> index(usedMaterials.size(), 0);
        for (size_t i = 0; i < usedMaterials.size(); ++i) {
            auto it = materialByName.find(usedMaterials[i].first);
            if (it != materialByName.end())
                index[i] = it->second;
            else
                diag.warn(usedMaterials[i].second, "unknown material '" + usedMaterials[i].first +
                                                       "', default material used");
        }
        for (Face& f : scene.faces) f.material = f.material < 0 ? 0 : index[f.material];
    }

    Diagnostics& diag;
    const LoadOptions& options;
    Scene scene;
    std::map<Vec3d, int> weld;     ///< coordinates -> welded index
    std::vector<int> objToWelded;  ///< OBJ vertex (0-based) -> welded index
    /// cycleKey -> the kept faces with those vertices (one per usemtl material)
    std::map<std::vector<int>, std::vector<int>> facesByCycle;
    std::map<std::string, int> materialByName;  ///< MTL materials only, not "default"
    std::map<std::string, int> materialNames;   ///< usemtl name -> index in usedMaterials
    std::vector<std::pair<std::string, SourceLocation>> usedMaterials;  ///< name, first usemtl
    std::set<std::string> loadedMtl;
    std::set<std::string> warnedKeywords;
    std::string object, group;
    int material = -1;  ///< index into usedMaterials; -1: before any usemtl (default material)
    bool sawLinesOrPoints = false;
    long droppedFaces = 0;  ///< degenerate, duplicate or not simple
};

}  // namespace

Scene loadScene(const std::string& path, Diagnostics& diag, const LoadOptions& options) {
    Scene scene = ObjReader(path, diag, options).read();
    if (options.requireLight && !scene.hasLight())
        throw SceneError({path, 0}, "no light: no face has a material with Ke > 0");
    return scene;
}

}  // namespace dmesh
