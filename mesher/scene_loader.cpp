// OBJ/MTL loading into a Scene: strict parsing, welding, duplicate and degenerate faces.
#include "mesher/scene.h"

#include <tiny_obj_loader.h>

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

constexpr const char* kSpace = " \t\f\v\r";

/// Reads a whole file into `text`; on failure sets `error` ("cannot open: No such file or
/// directory", "is a directory, not a file", ...) and returns false.
bool readWholeFile(const std::string& path, std::string& text, std::string& error) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        error = "is a directory, not a file";
        return false;
    }
    // A device never ends (/dev/zero) or waits for a terminal: reading it would not return.
    const fs::file_type type = fs::status(path, ec).type();
    if (type == fs::file_type::character || type == fs::file_type::block) {
        error = "is a device, not a file";
        return false;
    }
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) {
        error = std::string("cannot open: ") + std::strerror(errno);
        return false;
    }
    text.clear();
    char buffer[1 << 16];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) text.append(buffer, n);
    int readErrno = std::ferror(file) ? errno : 0;
    std::fclose(file);
    if (readErrno != 0) {
        error = std::string("cannot read: ") + std::strerror(readErrno);
        return false;
    }
    return true;
}

/// The lines of a text, without their "\n" or "\r\n" ends (and without a UTF-8 BOM).
std::vector<std::string_view> splitLines(std::string_view text) {
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    std::vector<std::string_view> lines;
    while (!text.empty()) {
        size_t end = text.find('\n');
        std::string_view line = text.substr(0, end);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        lines.push_back(line);
        if (end == std::string_view::npos) break;
        text.remove_prefix(end + 1);
    }
    return lines;
}

/// True for NUL and control bytes that never occur in a text file (UTF-8 bytes are fine).
bool isBinaryLine(std::string_view line) {
    return std::any_of(line.begin(), line.end(), [](char ch) {
        auto c = static_cast<unsigned char>(ch);
        return (c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f;
    });
}

/// Whitespace-separated tokens of a line, a trailing `#` comment removed.
std::vector<std::string_view> tokenize(std::string_view line) {
    line = line.substr(0, line.find('#'));
    std::vector<std::string_view> tokens;
    for (size_t i = line.find_first_not_of(kSpace); i != std::string_view::npos;
         i = line.find_first_not_of(kSpace, i)) {
        size_t end = std::min(line.find_first_of(kSpace, i), line.size());
        tokens.push_back(line.substr(i, end - i));
        i = end;
    }
    return tokens;
}

/// tokens[1..] joined with single spaces: the name of an `o`, `g`, `usemtl` or `newmtl`.
std::string joinArguments(const std::vector<std::string_view>& tokens) {
    std::string name;
    for (size_t i = 1; i < tokens.size(); ++i) (name += i > 1 ? " " : "") += tokens[i];
    return name;
}

/// Strict number parsing: the whole token must be a number (strtod syntax, so "nan" and
/// "inf" parse; callers check finiteness).
bool parseDouble(std::string_view token, double& value) {
    std::string s(token);  // strtod needs a terminated string
    char* end = nullptr;
    value = std::strtod(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size();
}

bool parseInt(std::string_view token, int& value) {
    auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    return !token.empty() && ec == std::errc() && end == token.data() + token.size();
}

std::string formatNumber(double x) {
    std::ostringstream out;
    out << x;
    return out.str();
}

/// Start of the lexicographically smallest rotation of `s`, in O(n) (the two-candidate scan of
/// the minimum cyclic shift; trying every rotation took O(n^2): a face of 30,000 vertices took
/// seconds).
size_t smallestRotation(const std::vector<int>& s) {
    const size_t n = s.size();
    size_t i = 0, j = 1, k = 0;
    while (i < n && j < n && k < n) {
        const int a = s[(i + k) % n], b = s[(j + k) % n];
        if (a == b) {
            ++k;
            continue;
        }
        (a > b ? i : j) += k + 1;
        if (i == j) ++j;
        k = 0;
    }
    return std::min(i, j);
}

/// The lexicographically smallest rotation of the cycle in either direction: two faces with
/// the same vertex cycle (either orientation, any start) have the same key.
std::vector<int> cycleKey(const std::vector<int>& cycle) {
    const size_t n = cycle.size();
    std::vector<int> best(n), candidate(n);
    const std::vector<int> reversed(cycle.rbegin(), cycle.rend());
    const size_t a = smallestRotation(cycle), b = smallestRotation(reversed);
    for (size_t k = 0; k < n; ++k) {
        best[k] = cycle[(a + k) % n];
        candidate[k] = reversed[(b + k) % n];
    }
    return std::min(best, candidate);
}

/// Lines of a material's statements in its MTL text (tinyobj keeps no line numbers).
struct MtlLines {
    int newmtl = 0;  ///< 0: not found
    int kd = 0;      ///< the last `Kd` of the material (the one tinyobj keeps)
    int ke = 0;
    size_t kdCount = 3;  ///< numbers on that line: 1 means grey (g = b = r)
    size_t keCount = 3;
};

/// Finds each material's `newmtl`, `Kd` and `Ke` lines and checks the Kd/Ke numbers strictly,
/// because tinyobj silently reads "nan", "abc" or a missing component as 0.
std::map<std::string, MtlLines> scanMtl(const std::string& file, std::string_view text) {
    std::map<std::string, MtlLines> found;
    MtlLines* current = nullptr;
    std::string currentName;
    std::vector<std::string_view> lines = splitLines(text);
    for (size_t i = 0; i < lines.size(); ++i) {
        SourceLocation where{file, static_cast<int>(i + 1)};
        if (isBinaryLine(lines[i])) throw SceneError(where, "binary data, not an MTL file");
        std::vector<std::string_view> tokens = tokenize(lines[i]);
        if (tokens.empty()) continue;
        if (tokens[0] == "newmtl") {
            currentName = joinArguments(tokens);
            auto [it, isNew] = found.try_emplace(currentName);
            current = isNew ? &it->second : nullptr;  // tinyobj keeps the first definition
            if (current) current->newmtl = where.line;
        } else if (tokens[0] == "Kd" || tokens[0] == "Ke") {
            std::string what = "material '" + currentName + "': " + std::string(tokens[0]);
            if (tokens.size() != 2 && tokens.size() != 4)
                throw SceneError(where, what + " needs 1 or 3 numbers");
            for (size_t k = 1; k < tokens.size(); ++k) {
                double value;
                if (!parseDouble(tokens[k], value))
                    throw SceneError(where, what + ": '" + std::string(tokens[k]) +
                                                "' is not a number");
                if (!std::isfinite(value))
                    throw SceneError(where, what + " " + std::string(tokens[k]) +
                                                " is not finite");
            }
            if (!current) continue;
            (tokens[0] == "Kd" ? current->kd : current->ke) = where.line;
            (tokens[0] == "Kd" ? current->kdCount : current->keCount) = tokens.size() - 1;
        }
    }
    return found;
}

/// OBJ geometry is read by this line-based reader rather than tinyobj::LoadObj, because every
/// error and warning must name `file:line`, and tinyobj reports no line for most problems
/// (it reads "v 1 abc 2" as a vertex and skips bad indices). MTL files go through tinyobj.
class ObjReader {
public:
    ObjReader(const std::string& path, Diagnostics& diag) : diag(diag) {
        scene.path = path;
        scene.materials.push_back(Material{"default", {0.5, 0.5, 0.5}, {0, 0, 0}});
    }

    Scene read() {
        std::string text, error;
        if (!readWholeFile(scene.path, text, error)) throw SceneError({scene.path, 0}, error);
        std::vector<std::string_view> lines = splitLines(text);
        for (size_t i = 0; i < lines.size(); ++i) {
            SourceLocation where{scene.path, static_cast<int>(i + 1)};
            if (isBinaryLine(lines[i])) throw SceneError(where, "binary data, not an OBJ file");
            std::vector<std::string_view> tokens = tokenize(lines[i]);
            if (!tokens.empty()) readStatement(tokens, where);
        }
        if (scene.faces.empty()) throw SceneError({scene.path, 0}, "no faces");
        return std::move(scene);
    }

private:
    void readStatement(const std::vector<std::string_view>& tokens, const SourceLocation& where) {
        const std::string_view keyword = tokens[0];
        if (keyword == "v") {
            readVertex(tokens, where);
        } else if (keyword == "f") {
            readFace(tokens, where);
        } else if (keyword == "o") {
            object = joinArguments(tokens);
            group.clear();  // a group belongs to its object
        } else if (keyword == "g") {
            group = joinArguments(tokens);
        } else if (keyword == "usemtl") {
            std::string name = joinArguments(tokens);
            auto it = materialByName.find(name);
            material = it == materialByName.end() ? 0 : it->second;
            if (it == materialByName.end())
                diag.warn(where, "unknown material '" + name + "', default material used");
        } else if (keyword == "mtllib") {
            if (tokens.size() < 2) diag.warn(where, "mtllib without a file name");
            for (size_t i = 1; i < tokens.size(); ++i) loadMtl(std::string(tokens[i]), where);
        } else if (keyword == "vt" || keyword == "vn" || keyword == "vp" || keyword == "s" ||
                   keyword == "l" || keyword == "p") {
            // Texture coordinates, normals, smoothing groups, lines and points: not needed.
        } else if (warnedKeywords.insert(std::string(keyword)).second) {
            diag.warn(where, "unknown keyword '" + std::string(keyword) + "' ignored");
        }
    }

    void readVertex(const std::vector<std::string_view>& tokens, const SourceLocation& where) {
        if (tokens.size() != 4 && tokens.size() != 5)
            throw SceneError(where, "malformed vertex: expected 3 or 4 numbers, found " +
                                        std::to_string(tokens.size() - 1));
        Vec3d p;
        for (size_t k = 1; k < tokens.size(); ++k) {
            double value;
            if (!parseDouble(tokens[k], value))
                throw SceneError(where, "malformed vertex: '" + std::string(tokens[k]) +
                                            "' is not a number");
            if (!std::isfinite(value))
                throw SceneError(where, "non-finite vertex coordinate '" +
                                            std::string(tokens[k]) + "'");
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
            wellFormed = parts[1].empty() ? slash2 != std::string_view::npos
                                          : parseInt(parts[1], unused);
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
            throw SceneError(where, "vertex index " + std::to_string(index) +
                                        " is out of range" + defined);
        return objToWelded[index > 0 ? index - 1 : count + index];
    }

    void readFace(const std::vector<std::string_view>& tokens, const SourceLocation& where) {
        if (tokens.size() < 4)
            throw SceneError(where, "face with fewer than 3 vertices (" +
                                        std::to_string(tokens.size() - 1) + ")");
        Face face;
        for (size_t k = 1; k < tokens.size(); ++k) {
            int v = faceVertex(tokens[k], where);
            if (face.vertices.empty() || face.vertices.back() != v) face.vertices.push_back(v);
        }
        while (face.vertices.size() > 1 && face.vertices.back() == face.vertices.front())
            face.vertices.pop_back();
        if (std::set<int>(face.vertices.begin(), face.vertices.end()).size() < 3) {
            diag.warn(where, "degenerate face (fewer than 3 distinct vertices) dropped");
            return;
        }
        // The same vertices with another material are a second surface in contact with the
        // first (a box's bottom on a floor, a light set into a ceiling, triangulated alike in a
        // mesh export): both are kept, and the mesher decides which covers the other.
        auto& same = facesByCycle[cycleKey(face.vertices)];
        for (int kept : same)
            if (scene.faces[kept].material == material) {
                diag.warn(where, "duplicate face (same vertices as the face at line " +
                                     std::to_string(scene.faces[kept].where.line) + ") dropped");
                return;
            }
        same.push_back(int(scene.faces.size()));
        face.material = material;
        face.object = object;
        face.group = group;
        face.where = where;
        scene.faces.push_back(std::move(face));
    }

    void loadMtl(const std::string& name, const SourceLocation& where) {
        const std::string path = (fs::path(scene.path).parent_path() / name).string();
        if (!loadedMtl.insert(path).second) return;
        std::string text, error;
        if (!readWholeFile(path, text, error)) {
            diag.warn(where, "MTL file '" + path + "': " + error + "; default material used");
            return;
        }
        std::map<std::string, MtlLines> lines = scanMtl(path, text);

        std::map<std::string, int> tinyMap;
        std::vector<tinyobj::material_t> tinyMaterials;
        std::string tinyWarn, tinyErr;
        std::istringstream stream(text);
        tinyobj::LoadMtl(&tinyMap, &tinyMaterials, &stream, &tinyWarn, &tinyErr);
        std::istringstream messages(tinyWarn + tinyErr);
        for (std::string message; std::getline(messages, message);)
            if (!message.empty()) diag.warn({path, 0}, message);

        // tinyobjloader::tinyobjloader is tinyobj's float build (real_t = float), so Kd/Ke carry
        // float rounding and a huge Ke becomes inf (checked below); the double build is
        // tinyobjloader::tinyobjloader_double.
        for (const tinyobj::material_t& m : tinyMaterials) {
            if (materialByName.count(m.name)) continue;  // first definition wins, as in tinyobj
            const MtlLines& at = lines[m.name];
            Material mat{m.name, {}, {}};
            for (int c = 0; c < 3; ++c) {
                mat.kd[c] = m.diffuse[at.kdCount == 1 ? 0 : c];
                mat.ke[c] = m.emission[at.keCount == 1 ? 0 : c];
            }
            const std::string what = "material '" + m.name + "': ";
            for (int c = 0; c < 3; ++c) {
                if (!(mat.kd[c] >= 0 && mat.kd[c] < 1))  // Kd = 1 would keep energy forever
                    throw SceneError({path, at.kd ? at.kd : at.newmtl},
                                     what + "Kd " + formatNumber(mat.kd[c]) +
                                         " is outside [0, 1)");
                if (!std::isfinite(mat.ke[c]))
                    throw SceneError({path, at.ke ? at.ke : at.newmtl},
                                     what + "Ke " + formatNumber(mat.ke[c]) + " is not finite");
                if (mat.ke[c] < 0)
                    throw SceneError({path, at.ke ? at.ke : at.newmtl},
                                     what + "Ke " + formatNumber(mat.ke[c]) + " is negative");
            }
            materialByName[m.name] = static_cast<int>(scene.materials.size());
            scene.materials.push_back(mat);
        }
    }

    Diagnostics& diag;
    Scene scene;
    std::map<Vec3d, int> weld;                  ///< coordinates -> welded index
    std::vector<int> objToWelded;               ///< OBJ vertex (0-based) -> welded index
    /// cycleKey -> the kept faces with those vertices (one per material)
    std::map<std::vector<int>, std::vector<int>> facesByCycle;
    std::map<std::string, int> materialByName;  ///< MTL materials only, not "default"
    std::set<std::string> loadedMtl;
    std::set<std::string> warnedKeywords;
    std::string object, group;
    int material = 0;
};

}  // namespace

Scene loadScene(const std::string& path, Diagnostics& diag, const LoadOptions& options) {
    Scene scene = ObjReader(path, diag).read();
    if (options.requireLight &&
        std::none_of(scene.faces.begin(), scene.faces.end(),
                     [&](const Face& f) { return scene.materials[f.material].emits(); }))
        throw SceneError({path, 0}, "no light: no face has a material with Ke > 0");
    return scene;
}

}  // namespace dmesh
