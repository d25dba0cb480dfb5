#include "io/gltf_writer.h"

// The only file that includes tiny_gltf.h (declarations only: the implementation is Debian's
// libtinygltf, built against the same nlohmann json as the rest of dmesh).
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/error.h"

namespace dmesh {

namespace {

/// The binary buffer and the views and accessors into it.
class Builder {
public:
    explicit Builder(tinygltf::Model& m) : m_(m) {}

    /// A buffer view of `bytes` (target ARRAY_BUFFER or ELEMENT_ARRAY_BUFFER, stride 0: none).
    int view(const std::vector<unsigned char>& bytes, int target, int stride) {
        auto& data = m_.buffers[0].data;
        while (data.size() % 4) data.push_back(0);
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = data.size();
        v.byteLength = bytes.size();
        v.byteStride = size_t(stride);
        v.target = target;
        data.insert(data.end(), bytes.begin(), bytes.end());
        m_.bufferViews.push_back(v);
        return int(m_.bufferViews.size()) - 1;
    }

    int accessor(int view, size_t offset, size_t count, int componentType, int type) {
        tinygltf::Accessor a;
        a.bufferView = view;
        a.byteOffset = offset;
        a.count = count;
        a.componentType = componentType;
        a.type = type;
        m_.accessors.push_back(a);
        return int(m_.accessors.size()) - 1;
    }

    /// A VEC3 float accessor with its min and max (required for POSITION).
    int positions(int view, size_t first, const std::vector<float>& xyz, size_t count) {
        const int a =
            accessor(view, first * 12, count, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
        std::vector<double> lo(3, 0), hi(3, 0);
        for (int c = 0; c < 3; ++c) {
            float mn = xyz[first * 3 + c], mx = mn;
            for (size_t i = first; i < first + count; ++i) {
                mn = std::min(mn, xyz[i * 3 + c]);
                mx = std::max(mx, xyz[i * 3 + c]);
            }
            lo[c] = mn;
            hi[c] = mx;
        }
        m_.accessors[a].minValues = lo;
        m_.accessors[a].maxValues = hi;
        return a;
    }

private:
    tinygltf::Model& m_;
};

template <typename T>
std::vector<unsigned char> bytesOf(const std::vector<T>& v) {
    std::vector<unsigned char> b(v.size() * sizeof(T));
    if (!b.empty()) std::memcpy(b.data(), v.data(), b.size());
    return b;
}

int unlitMaterial(tinygltf::Model& m, const std::string& name, const std::array<double, 3>& c) {
    tinygltf::Material mat;
    mat.name = name;
    mat.pbrMetallicRoughness.baseColorFactor = {c[0], c[1], c[2], 1.0};
    mat.pbrMetallicRoughness.metallicFactor = 0;
    mat.pbrMetallicRoughness.roughnessFactor = 1;
    mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
    m.materials.push_back(mat);
    return int(m.materials.size()) - 1;
}

}  // namespace

std::array<float, 3> gltfDisplayColour(const Vec3d& b, double exposureStops) {
    const double k = std::exp2(exposureStops) / M_PI;
    std::array<float, 3> out{};
    for (int c = 0; c < 3; ++c) out[c] = float(std::clamp(k * b[c], 0.0, 1.0));
    return out;
}

namespace {

/// The solution's vertex and index arrays, grouped by polygon: each polygon's nodes in node
/// order, then its visible triangles followed by its hidden ones.
struct PolygonArrays {
    std::vector<float> xyz, colour, value;               ///< per vertex, 3 floats each
    std::vector<uint32_t> indices;                       ///< per polygon, local to its vertices
    std::vector<size_t> firstVertex, vertexCount;        ///< per polygon
    std::vector<size_t> firstIndex, indexCount, hidden;  ///< per polygon; hidden triangles
};

PolygonArrays polygonArrays(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
                            double exposureStops) {
    const size_t P = mesh.polygons.size();
    std::vector<std::vector<int>> nodesOf(P);
    for (size_t i = 0; i < mesh.nodes.size(); ++i) {
        const int p = mesh.nodes[i].polygon;
        if (p < 0 || size_t(p) >= P) throw std::logic_error("writeGltf: node without polygon");
        nodesOf[p].push_back(int(i));
    }
    PolygonArrays a;
    std::vector<uint32_t> local(mesh.nodes.size(), 0);
    a.xyz.reserve(mesh.nodes.size() * 3);
    a.colour.reserve(mesh.nodes.size() * 3);
    a.value.reserve(mesh.nodes.size() * 3);
    a.firstVertex.assign(P, 0);
    a.vertexCount.assign(P, 0);
    for (size_t p = 0; p < P; ++p) {
        a.firstVertex[p] = a.xyz.size() / 3;
        a.vertexCount[p] = nodesOf[p].size();
        for (size_t k = 0; k < nodesOf[p].size(); ++k) {
            const int n = nodesOf[p][k];
            local[n] = uint32_t(k);
            const Vec3d& x = mesh.vertices[mesh.nodes[n].vertex];
            const auto c = gltfDisplayColour(radiosity[n], exposureStops);
            for (int j = 0; j < 3; ++j) {
                a.xyz.push_back(float(x[j]));
                a.colour.push_back(c[j]);
                a.value.push_back(float(radiosity[n][j]));
            }
        }
    }
    std::vector<std::vector<uint32_t>> trianglesOf(P);
    a.hidden.assign(P, 0);
    for (const bool hidden : {false, true})
        for (const MeshTriangle& t : mesh.triangles) {
            if (t.polygon < 0 || size_t(t.polygon) >= P)
                throw std::logic_error("writeGltf: triangle without polygon");
            if (t.hidden != hidden) continue;
            for (int j = 0; j < 3; ++j) trianglesOf[t.polygon].push_back(local[t.node[j]]);
            if (hidden) ++a.hidden[t.polygon];
        }
    a.firstIndex.assign(P, 0);
    a.indexCount.assign(P, 0);
    for (size_t p = 0; p < P; ++p) {
        a.firstIndex[p] = a.indices.size();
        a.indexCount[p] = trianglesOf[p].size();
        a.indices.insert(a.indices.end(), trianglesOf[p].begin(), trianglesOf[p].end());
    }
    return a;
}

/// One node per polygon (named after it), with a mesh of its triangles when it has any.
void addPolygonNodes(tinygltf::Model& m, Builder& b, tinygltf::Scene& scene,
                     const DiscontinuityMesh& mesh, const PolygonArrays& a) {
    const int vPos = b.view(bytesOf(a.xyz), TINYGLTF_TARGET_ARRAY_BUFFER, 12);
    const int vCol = b.view(bytesOf(a.colour), TINYGLTF_TARGET_ARRAY_BUFFER, 12);
    const int vVal = b.view(bytesOf(a.value), TINYGLTF_TARGET_ARRAY_BUFFER, 12);
    const int vIdx = a.indices.empty()
                         ? -1
                         : b.view(bytesOf(a.indices), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
    const int surface = unlitMaterial(m, "solution", {1, 1, 1});
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        tinygltf::Node node;
        node.name = mesh.polygons[p].name;
        const size_t n = a.vertexCount[p], first = a.firstVertex[p];
        if (n > 0 && a.indexCount[p] > 0) {
            tinygltf::Primitive prim;
            prim.mode = TINYGLTF_MODE_TRIANGLES;
            prim.material = surface;
            prim.attributes["POSITION"] = b.positions(vPos, first, a.xyz, n);
            prim.attributes["COLOR_0"] =
                b.accessor(vCol, first * 12, n, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
            prim.attributes["_RADIOSITY"] =
                b.accessor(vVal, first * 12, n, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
            prim.indices = b.accessor(vIdx, a.firstIndex[p] * 4, a.indexCount[p],
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR);
            tinygltf::Mesh gm;
            gm.name = node.name;
            gm.primitives.push_back(prim);
            tinygltf::Value::Object extras;
            extras["dmesh_hidden_triangles"] = tinygltf::Value(int(a.hidden[p]));
            gm.extras = tinygltf::Value(extras);
            m.meshes.push_back(gm);
            node.mesh = int(m.meshes.size()) - 1;
        }
        m.nodes.push_back(node);
        scene.nodes.push_back(int(m.nodes.size()) - 1);
    }
}

/// The curves: one node per type with a LINES primitive over the mesh vertices they use.
void addCurveNodes(tinygltf::Model& m, Builder& b, tinygltf::Scene& scene,
                   const DiscontinuityMesh& mesh) {
    struct CurveKind {
        EdgeType type;
        const char* name;
        std::array<double, 3> colour;  // the wire image's overlay colours
    };
    const CurveKind kinds[] = {{EdgeType::D0, "d0", {1.0, 0.0, 1.0}},
                               {EdgeType::EV, "ev", {1.0, 0.85, 0.0}},
                               {EdgeType::VE, "ve", {1.0, 0.85, 0.0}},
                               {EdgeType::EEE, "eee", {0.0, 0.9, 1.0}}};
    for (const CurveKind& kind : kinds) {
        std::vector<int> slot(mesh.vertices.size(), -1);
        std::vector<float> cxyz;
        std::vector<uint32_t> lines;
        for (const MeshCurve& c : mesh.curves) {
            if (c.type != kind.type) continue;
            for (size_t k = 0; k + 1 < c.vertices.size(); ++k) {
                if (c.vertices[k] == c.vertices[k + 1]) continue;
                for (int v : {c.vertices[k], c.vertices[k + 1]}) {
                    if (slot[v] < 0) {
                        slot[v] = int(cxyz.size() / 3);
                        for (int j = 0; j < 3; ++j) cxyz.push_back(float(mesh.vertices[v][j]));
                    }
                    lines.push_back(uint32_t(slot[v]));
                }
            }
        }
        tinygltf::Node node;
        node.name = kind.name;
        if (!lines.empty()) {
            tinygltf::Primitive prim;
            prim.mode = TINYGLTF_MODE_LINE;
            prim.material = unlitMaterial(m, kind.name, kind.colour);
            const int pv = b.view(bytesOf(cxyz), TINYGLTF_TARGET_ARRAY_BUFFER, 0);
            prim.attributes["POSITION"] = b.positions(pv, 0, cxyz, cxyz.size() / 3);
            const int iv = b.view(bytesOf(lines), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
            prim.indices = b.accessor(iv, 0, lines.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                      TINYGLTF_TYPE_SCALAR);
            tinygltf::Mesh gm;
            gm.name = kind.name;
            gm.primitives.push_back(prim);
            m.meshes.push_back(gm);
            node.mesh = int(m.meshes.size()) - 1;
        }
        m.nodes.push_back(node);
        scene.nodes.push_back(int(m.nodes.size()) - 1);
    }
}

}  // namespace

std::string gltfBinary(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
                       double exposureStops) {
    if (radiosity.size() != mesh.nodes.size())
        throw std::logic_error("writeGltf: " + std::to_string(radiosity.size()) + " values for " +
                               std::to_string(mesh.nodes.size()) + " nodes");
    const PolygonArrays arrays = polygonArrays(mesh, radiosity, exposureStops);
    tinygltf::Model m;
    m.asset.version = "2.0";
    m.asset.generator = "dmesh";
    {
        tinygltf::Value::Object extras;
        extras["dmesh_exposure_stops"] = tinygltf::Value(exposureStops);
        m.asset.extras = tinygltf::Value(extras);
    }
    m.extensionsUsed = {"KHR_materials_unlit"};
    m.buffers.emplace_back();
    Builder b(m);
    tinygltf::Scene scene;
    scene.name = "dmesh";
    addPolygonNodes(m, b, scene, mesh, arrays);
    addCurveNodes(m, b, scene, mesh);
    m.scenes.push_back(scene);
    m.defaultScene = 0;
    m.buffers[0].data.resize((m.buffers[0].data.size() + 3) / 4 * 4, 0);

    std::ostringstream glb;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m, glb, false, true))
        throw OutputError("cannot write the glTF: serialisation failed");
    return glb.str();
}

void writeGltf(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
               double exposureStops, const std::string& path) {
    const std::string glb = gltfBinary(mesh, radiosity, exposureStops);
    AtomicFiles files;
    files.open(path) << glb;
    files.commit();
}

}  // namespace dmesh
