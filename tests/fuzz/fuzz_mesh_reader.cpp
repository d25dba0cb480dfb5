// libFuzzer target: dmesh::readMeshObj on arbitrary mesh-export bytes (and MTL bytes after the
// marker line). MeshFileError is the only acceptable failure; any other exception, a crash, a hang
// or a sanitizer report is a finding. A mesh that reads must be consistent (indices in range).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "fuzz_common.h"
#include "io/mesh_obj_reader.h"

namespace {

void check(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "FINDING: inconsistent mesh: %s\n", what);
        std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string obj = dmesh::fuzz::writeObjAndMtl(data, size, "mesh.obj", "mesh.mtl");
    dmesh::Diagnostics diag;
    try {
        const dmesh::DiscontinuityMesh m = dmesh::readMeshObj(obj, diag);
        const int nv = int(m.vertices.size()), nn = int(m.nodes.size());
        const int np = int(m.polygons.size()), nm = int(m.materials.size());
        check(np > 0 && nm > 0, "no polygon or no material");
        for (const auto& n : m.nodes) check(n.vertex >= 0 && n.vertex < nv, "node vertex");
        for (const auto& t : m.triangles) {
            check(t.polygon >= 0 && t.polygon < np, "triangle polygon");
            for (int k : t.node) check(k >= 0 && k < nn, "triangle node");
        }
        for (const auto& p : m.polygons) {
            check(p.material >= 0 && p.material < nm, "polygon material");
            check(p.outline.size() >= 3, "outline");
            check(p.firstTriangle >= 0 && p.triangleCount >= 0 &&
                      size_t(p.firstTriangle) + size_t(p.triangleCount) <= m.triangles.size(),
                  "polygon triangles");
            check(std::isfinite(p.area) && p.area > 0, "polygon area");
        }
        for (const auto& c : m.curves) {
            check(c.receiver >= 0 && c.receiver < np, "curve receiver");
            for (int v : c.vertices) check(v >= 0 && v < nv, "curve vertex");
        }
    } catch (const dmesh::MeshFileError&) {
    } catch (const std::exception& e) {
        std::fprintf(stderr, "FINDING: exception other than MeshFileError: %s\n", e.what());
        std::abort();
    }
    return 0;
}
