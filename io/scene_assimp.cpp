// Model files through Assimp: the only file that includes Assimp's headers. Assimp is built
// with single-precision floats (ai_real is float: ASSIMP_DOUBLE_PRECISION is off in Debian's
// build), so every matrix and vertex is converted to double first and the node transforms are
// composed here, in double (aiProcess_PreTransformVertices would compose them in float).
#include "io/scene_assimp.h"

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>
#include <assimp/ProgressHandler.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/srgb.h"
#include "core/text_file.h"
#include "face_cycle.h"
#include "texture_image.h"

namespace dmesh {

namespace {

namespace fs = std::filesystem;

using Matrix = std::array<double, 16>;  ///< row-major 4x4, as aiMatrix4x4 (a1..a4 first row)

Matrix toDouble(const aiMatrix4x4& m) {
    return {m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4,
            m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4};
}

Matrix multiply(const Matrix& a, const Matrix& b) {
    Matrix r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[4 * i + k] * b[4 * k + j];
            r[4 * i + j] = s;
        }
    return r;
}

/// The point `m` * (x, y, z, 1); glTF, COLLADA and FBX node matrices are affine (a projective
/// last row would be divided out).
Vec3d transformPoint(const Matrix& m, const aiVector3D& v) {
    const double x = v.x, y = v.y, z = v.z;
    Vec3d p;
    for (int i = 0; i < 3; ++i)
        p[i] = m[4 * i] * x + m[4 * i + 1] * y + m[4 * i + 2] * z + m[4 * i + 3];
    const double w = m[12] * x + m[13] * y + m[14] * z + m[15];
    if (w != 1)
        for (double& c : p) c /= w;
    for (double& c : p) c += 0.0;  // no -0
    return p;
}

/// The determinant of the upper 3x3 block: negative for a mirroring transform.
double linearDeterminant(const Matrix& m) {
    return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
           m[2] * (m[4] * m[9] - m[5] * m[8]);
}

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext;
}

bool readBytes(const std::string& path, std::string& bytes) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return !in.bad();
}

/// What dmesh reads of a glTF material from the JSON itself: Assimp 5.2 does not read
/// KHR_materials_emissive_strength.
struct GltfMaterial {
    std::string name;
    Vec3d base{1, 1, 1};      ///< baseColorFactor (rgb)
    Vec3d emissive{0, 0, 0};  ///< emissiveFactor
    double strength = 1;      ///< KHR_materials_emissive_strength.emissiveStrength
};

/// The materials of a glTF file, read from its JSON (the .gltf file, or the JSON chunk of a
/// .glb). Empty when the JSON cannot be read (Assimp has then refused the file already).
std::vector<GltfMaterial> gltfMaterials(const std::string& path) {
    std::string bytes;
    if (!readBytes(path, bytes)) return {};
    std::string_view json = bytes;
    if (bytes.size() >= 20 && bytes.compare(0, 4, "glTF") == 0) {
        auto u32 = [&](size_t at) {
            std::uint32_t v;
            std::memcpy(&v, bytes.data() + at, 4);  // little-endian, as the machine
            return v;
        };
        const std::uint32_t length = u32(12);
        if (u32(16) != 0x4E4F534Au || 20 + size_t(length) > bytes.size()) return {};
        json = json.substr(20, length);
    }
    const nlohmann::json j = nlohmann::json::parse(json.begin(), json.end(), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("materials") ||
        !j["materials"].is_array())
        return {};
    auto numbers = [](const nlohmann::json& o, const char* key, Vec3d& out) {
        auto it = o.find(key);
        if (it == o.end() || !it->is_array() || it->size() < 3) return;
        for (int k = 0; k < 3; ++k)
            if ((*it)[k].is_number()) out[k] = (*it)[k].get<double>();
    };
    std::vector<GltfMaterial> out;
    for (const auto& m : j["materials"]) {
        GltfMaterial g;
        if (m.is_object()) {
            if (m.contains("name") && m["name"].is_string()) g.name = m["name"];
            numbers(m, "emissiveFactor", g.emissive);
            auto pbr = m.find("pbrMetallicRoughness");
            if (pbr != m.end() && pbr->is_object()) numbers(*pbr, "baseColorFactor", g.base);
            auto ext = m.find("extensions");
            if (ext != m.end() && ext->is_object()) {
                auto it = ext->find("KHR_materials_emissive_strength");
                if (it != ext->end() && it->is_object()) {
                    auto v = it->find("emissiveStrength");
                    if (v != it->end() && v->is_number()) g.strength = v->get<double>();
                }
            }
        }
        out.push_back(std::move(g));
    }
    return out;
}

/// Equal up to Assimp's rounding of the JSON's numbers to float.
bool sameFloat(const Vec3d& a, const Vec3d& b) {
    for (int k = 0; k < 3; ++k)
        if (std::abs(a[k] - b[k]) > 1e-6 * std::max(1.0, std::abs(b[k]))) return false;
    return true;
}

/// Turns the progress callback's exception (the time limit) into a cancelled import, rethrown
/// once Assimp has returned: Assimp catches exceptions itself and would report a read error.
class Progress : public Assimp::ProgressHandler {
public:
    explicit Progress(const LoadOptions& options) : options_(options) {}
    bool Update(float percentage) override {
        if (!options_.progress || stopped_) return !stopped_;
        try {
            options_.progress(std::clamp(double(percentage), 0.0, 1.0) * 0.9);
        } catch (...) {
            stopped_ = std::current_exception();
        }
        return !stopped_;
    }
    void rethrow() const {
        if (stopped_) std::rethrow_exception(stopped_);
    }

private:
    const LoadOptions& options_;
    std::exception_ptr stopped_;
};

class AssimpReader {
public:
    AssimpReader(const std::string& path, Diagnostics& diagnostics, const LoadOptions& options)
        : path_(path), diag_(diagnostics), options_(options) {
        scene_.path = path;
        scene_.materials.push_back(Material{"default", {0.5, 0.5, 0.5}, {0, 0, 0}});
        const std::string ext = lowerExtension(path);
        gltf_ = ext == ".gltf" || ext == ".glb";
    }

    Scene read() {
        std::string bytes, error;
        if (!text::readWholeFile(path_, bytes, error)) throw SceneError({path_, 0}, error);
        bytes.clear();
        Assimp::Importer importer;
        auto* progress = new Progress(options_);  // owned by the importer
        importer.SetProgressHandler(progress);
        ai_ = importer.ReadFile(path_, aiProcess_ValidateDataStructure);
        progress->rethrow();
        if (!ai_) {
            std::string message = importer.GetErrorString();
            while (!message.empty() && std::isspace((unsigned char)message.back()))
                message.pop_back();
            throw SceneError({path_, 0}, "cannot read the model: " +
                                             (message.empty() ? "unknown format" : message));
        }
        if (ai_->mFlags & AI_SCENE_FLAGS_INCOMPLETE || !ai_->mRootNode)
            throw SceneError({path_, 0}, "no meshes (the file holds no geometry Assimp reads)");
        if (gltf_) gltfMaterials_ = gltfMaterials(path_);
        materialOf_.assign(ai_->mNumMaterials, -1);
        walk(ai_->mRootNode, identity());
        if (skippedPrimitives_ > 0)
            diag_.warn({path_, 0}, std::to_string(skippedPrimitives_) +
                                       " points and lines skipped (they have no area to mesh)");
        if (scene_.faces.empty())
            throw SceneError({path_, 0}, dropped_ > 0
                                             ? "no faces left (" + std::to_string(dropped_) +
                                                   " dropped: see the warnings)"
                                             : "no faces");
        if (options_.progress) options_.progress(1.0);
        return std::move(scene_);
    }

private:
    static Matrix identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

    void walk(const aiNode* node, const Matrix& parent) {
        const Matrix world = multiply(parent, toDouble(node->mTransformation));
        for (unsigned i = 0; i < node->mNumMeshes; ++i)
            if (node->mMeshes[i] < ai_->mNumMeshes)
                addMesh(*ai_->mMeshes[node->mMeshes[i]], world, node->mName.C_Str());
        for (unsigned i = 0; i < node->mNumChildren; ++i) walk(node->mChildren[i], world);
    }

    void addMesh(const aiMesh& mesh, const Matrix& world, const std::string& nodeName) {
        const std::string meshName = mesh.mName.length ? mesh.mName.C_Str() : nodeName;
        const std::string what = "mesh '" + meshName + "'";
        const int material = materialIndex(mesh.mMaterialIndex);
        const bool mirrored = linearDeterminant(world) < 0;
        std::vector<int> welded(mesh.mNumVertices);
        for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
            const aiVector3D& a = mesh.mVertices[v];
            if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.z))
                throw SceneError({path_, 0}, what + ": vertex " + std::to_string(v) +
                                                 " has a non-finite coordinate");
            const Vec3d p = transformPoint(world, a);
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
                throw SceneError({path_, 0}, what + ": vertex " + std::to_string(v) +
                                                 " is not finite after its node transform");
            auto [it, isNew] = weld_.try_emplace(p, int(scene_.positions.size()));
            if (isNew) scene_.positions.push_back(p);
            welded[v] = it->second;
        }
        long degenerate = 0, notSimple = 0, duplicate = 0;
        for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
            const aiFace& face = mesh.mFaces[f];
            if (face.mNumIndices < 3) {
                ++skippedPrimitives_;
                continue;
            }
            std::vector<int> cycle;
            for (unsigned k = 0; k < face.mNumIndices; ++k) {
                const unsigned index = face.mIndices[mirrored ? face.mNumIndices - 1 - k : k];
                if (index >= mesh.mNumVertices)
                    throw SceneError({path_, 0}, what + ": face " + std::to_string(f) +
                                                     " has a vertex index out of range");
                const int v = welded[index];
                if (cycle.empty() || cycle.back() != v) cycle.push_back(v);
            }
            while (cycle.size() > 1 && cycle.back() == cycle.front()) cycle.pop_back();
            const std::set<int> distinct(cycle.begin(), cycle.end());
            if (distinct.size() < 3) {
                ++degenerate;
                continue;
            }
            if (distinct.size() < cycle.size()) {
                ++notSimple;
                continue;
            }
            auto& same = facesByCycle_[facecycle::cycleKey(cycle)];
            if (std::any_of(same.begin(), same.end(),
                            [&](int kept) { return scene_.faces[kept].material == material; })) {
                ++duplicate;
                continue;
            }
            same.push_back(int(scene_.faces.size()));
            Face out;
            out.vertices = std::move(cycle);
            out.material = material;
            out.object = nodeName;
            out.group = meshName;
            out.where = {path_, 0};
            scene_.faces.push_back(std::move(out));
        }
        auto warn = [&](long n, const std::string& text) {
            if (n == 0) return;
            dropped_ += n;
            diag_.warn({path_, 0}, what + ": " + std::to_string(n) + " " + text + " dropped");
        };
        warn(degenerate, "degenerate faces (fewer than 3 distinct vertices)");
        warn(notSimple, "faces that pass through a vertex twice (not simple polygons)");
        warn(duplicate, "duplicate faces (the same vertices as another face)");
    }

    /// The Scene material of Assimp material `i`, made on first use (unused materials are
    /// left out).
    int materialIndex(unsigned i) {
        if (i >= materialOf_.size()) return 0;
        if (materialOf_[i] < 0) materialOf_[i] = makeMaterial(i);
        return materialOf_[i];
    }

    int makeMaterial(unsigned i) {
        const aiMaterial& m = *ai_->mMaterials[i];
        aiString aiName;
        std::string name = m.Get(AI_MATKEY_NAME, aiName) == AI_SUCCESS ? aiName.C_Str() : "";
        aiColor4D c, e;
        const bool hasBase = m.Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS ||
                             m.Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS;
        const bool hasEmissive = m.Get(AI_MATKEY_COLOR_EMISSIVE, e) == AI_SUCCESS;
        const Vec3d base = hasBase ? Vec3d{c.r, c.g, c.b} : Vec3d{1, 1, 1};
        const Vec3d emissive = hasEmissive ? Vec3d{e.r, e.g, e.b} : Vec3d{0, 0, 0};
        // glTF: the JSON material this is. Assimp numbers the materials in the order the meshes
        // first use them, not in the file's order, so it is found by its name and factors.
        const GltfMaterial* source = nullptr;
        bool ambiguous = false;
        if (gltf_)
            for (const GltfMaterial& g : gltfMaterials_)
                if (g.name == name && sameFloat(base, g.base) && sameFloat(emissive, g.emissive)) {
                    ambiguous = ambiguous || (source && source->strength != g.strength);
                    if (!source) source = &g;
                }
        // The material Assimp adds for faces without one (glTF: one that is not in the file;
        // formats without materials, such as PLY and STL: unnamed, or AI_DEFAULT_MATERIAL_NAME)
        // is dmesh's default material.
        if (gltf_ ? !source && name.empty() : name.empty() || name == AI_DEFAULT_MATERIAL_NAME)
            return 0;
        if (name.empty()) name = "material" + std::to_string(i);
        for (int k = 2; usedNames_.count(name); ++k) {  // names are unique within the scene
            const std::string candidate = name + "-" + std::to_string(k);
            if (!usedNames_.count(candidate)) name = candidate;
        }
        usedNames_.insert(name);
        const std::string what = "material '" + name + "'";

        Material out{name, {0.5, 0.5, 0.5}, emissive};
        Vec3d factor = base;
        if (hasBase) out.kd = factor;
        aiString texture;
        if (m.GetTexture(aiTextureType_BASE_COLOR, 0, &texture) == AI_SUCCESS ||
            m.GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS) {
            // glTF multiplies the factor by the texture; in other formats the diffuse
            // texture takes the place of the colour.
            if (!gltf_) factor = {1, 1, 1};
            Vec3d mean;
            long pixels = 0;
            std::string error;
            if (textureMean(texture.C_Str(), mean, pixels, error)) {
                for (int k = 0; k < 3; ++k) out.kd[k] = factor[k] * mean[k];
                char buf[200];
                std::snprintf(buf, sizeof buf,
                              "the mean over its %ld pixels (linear %.4g %.4g %.4g) is used: Kd "
                              "%.4g %.4g %.4g",
                              pixels, mean[0], mean[1], mean[2], out.kd[0], out.kd[1], out.kd[2]);
                diag_.warn({path_, 0},
                           what + ": base colour texture '" + texture.C_Str() + "': " + buf);
            } else {
                for (int k = 0; k < 3; ++k) out.kd[k] = 0.5 * factor[k];
                diag_.warn({path_, 0}, what + ": base colour texture '" + texture.C_Str() +
                                           "' cannot be read (" + error +
                                           "): Kd is 0.5 times the base colour factor");
            }
        }
        double strength = 1;
        float intensity;
        if (source) {
            strength = source->strength;
            if (ambiguous)
                diag_.warn({path_, 0}, what +
                                           ": several materials of this name and these "
                                           "factors have other emissive strengths: the "
                                           "first one's is used");
        } else if (m.Get(AI_MATKEY_EMISSIVE_INTENSITY, intensity) == AI_SUCCESS)
            strength = intensity;
        if (!std::isfinite(strength) || strength < 0)
            throw SceneError({path_, 0}, what + ": emissive strength " + std::to_string(strength) +
                                             " is negative or not finite");
        for (double& v : out.ke) v *= strength;
        bool clamped = false;
        for (int k = 0; k < 3; ++k) {
            for (double* v : {&out.kd[k], &out.ke[k]}) {
                if (!std::isfinite(*v))
                    throw SceneError({path_, 0}, what + ": a colour is not finite");
                if (*v < 0) throw SceneError({path_, 0}, what + ": a colour is negative");
                *v += 0.0;  // no -0
            }
            if (out.kd[k] > 1) clamped = true, out.kd[k] = 1;
        }
        if (clamped) diag_.warn({path_, 0}, what + ": base colour above 1: clamped to 1");
        scene_.materials.push_back(out);
        return int(scene_.materials.size()) - 1;
    }

    /// The mean linear colour of a texture: embedded in the file ("*0", or a name Assimp
    /// keeps), else a file relative to the model's folder.
    bool textureMean(const std::string& name, Vec3d& mean, long& pixels, std::string& error) {
        if (const aiTexture* t = ai_->GetEmbeddedTexture(name.c_str())) {
            if (t->mHeight == 0)  // compressed: mWidth bytes of a PNG, JPEG, ... file
                return meanLinearColour(reinterpret_cast<const unsigned char*>(t->pcData),
                                        t->mWidth, mean, pixels, error);
            const long count = long(t->mWidth) * long(t->mHeight);
            Vec3d sum{0, 0, 0};
            for (long p = 0; p < count; ++p) {
                const aiTexel& x = t->pcData[p];
                sum[0] += srgbDecode(x.r / 255.0), sum[1] += srgbDecode(x.g / 255.0),
                    sum[2] += srgbDecode(x.b / 255.0);
            }
            if (count == 0) {
                error = "embedded texture without pixels";
                return false;
            }
            for (int k = 0; k < 3; ++k) mean[k] = sum[k] / double(count);
            pixels = count;
            return true;
        }
        if (!name.empty() && name[0] == '*') {
            error = "no such embedded texture";
            return false;
        }
        std::string file = name;
        std::replace(file.begin(), file.end(), '\\', '/');
        const fs::path folder = fs::path(path_).parent_path();
        fs::path full = folder / file;
        std::error_code ec;
        if (!fs::is_regular_file(full, ec) &&
            fs::is_regular_file(folder / fs::path(file).filename(), ec))
            full = folder / fs::path(file).filename();  // an absolute path of the author's
        std::string bytes;
        if (!fs::is_regular_file(full, ec) || !readBytes(full.string(), bytes)) {
            error = "cannot open " + full.string();
            return false;
        }
        return meanLinearColour(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                                mean, pixels, error);
    }

    const std::string path_;
    Diagnostics& diag_;
    const LoadOptions& options_;
    const aiScene* ai_ = nullptr;
    bool gltf_ = false;
    std::vector<GltfMaterial> gltfMaterials_;  ///< glTF: the materials of the JSON
    std::vector<int> materialOf_;  ///< Assimp material -> Scene material (-1: not yet made)
    std::set<std::string> usedNames_{"default"};
    Scene scene_;
    std::map<Vec3d, int> weld_;
    std::map<std::vector<int>, std::vector<int>> facesByCycle_;
    long skippedPrimitives_ = 0, dropped_ = 0;
};

}  // namespace

Scene loadAssimpScene(const std::string& path, Diagnostics& diag, const LoadOptions& options) {
    Scene scene = AssimpReader(path, diag, options).read();
    if (options.requireLight && !scene.hasLight())
        throw SceneError({path, 0}, "no light: no face has a material with Ke > 0");
    return scene;
}

}  // namespace dmesh
