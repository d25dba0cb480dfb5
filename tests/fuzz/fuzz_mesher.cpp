// libFuzzer target: the exact mesher on tiny scenes decoded from the input bytes.
//
// Input: byte 0 gives the number of receivers (1 + b % 6); then the light and each receiver as
// one header byte (3 + (b & 1) vertices) and 3 bytes per vertex, each coordinate
// (byte % 17 - 8) / 4, a multiple of 1/4 in [-2, 2], so that coincident vertices, shared edges,
// coplanar and touching polygons are frequent. Missing bytes read as 0. The decoded scene obeys
// what the OBJ loader guarantees (welded vertices, at least 3 distinct vertices, no repeated
// face) and the mesher's documented assumption that polygons are simple; other inputs are
// skipped. dmesh::meshScene must then succeed with exact invariants ok(), or throw SceneError
// (e.g. the light is degenerate) or LimitError; anything else is a finding and aborts.
//
// DMESH_FUZZ_DUMP=PATH.obj writes the decoded scene as PATH.obj + PATH.mtl (receivers without
// usemtl, so material 0; then `usemtl light`), which `dmesh mesh` reads back as the same Scene;
// DMESH_FUZZ_DUMP_ONLY=1 then skips the meshing.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "mesher/mesher.h"

namespace {

using IVec = std::array<int64_t, 3>;  // coordinates in quarter units, exact

IVec sub(const IVec& a, const IVec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
IVec cross(const IVec& a, const IVec& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
int64_t dot(const IVec& a, const IVec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

using P2 = std::array<int64_t, 2>;

int64_t orient(const P2& a, const P2& b, const P2& c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}
int sign(int64_t x) { return (x > 0) - (x < 0); }
bool onSegment(const P2& a, const P2& b, const P2& p) {  // p collinear with ab
    return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
           std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1]);
}
bool segmentsMeet(const P2& a, const P2& b, const P2& c, const P2& d) {  // closed segments
    const int o1 = sign(orient(a, b, c)), o2 = sign(orient(a, b, d));
    const int o3 = sign(orient(c, d, a)), o4 = sign(orient(c, d, b));
    if (o1 * o2 < 0 && o3 * o4 < 0) return true;  // proper crossing
    if (o1 == 0 && onSegment(a, b, c)) return true;
    if (o2 == 0 && onSegment(a, b, d)) return true;
    if (o3 == 0 && onSegment(c, d, a)) return true;
    if (o4 == 0 && onSegment(c, d, b)) return true;
    return false;
}

/// A planar polygon (all corners exactly on one plane) that is simple: non-adjacent edges do
/// not meet, adjacent edges meet only at their common corner (no spike back along an edge).
/// Non-planar polygons are split into fan triangles by the mesher, so they pass.
bool acceptable(const std::vector<IVec>& pts) {
    const size_t n = pts.size();
    IVec normal{0, 0, 0};
    for (size_t i = 1; i + 1 < n; ++i) {
        IVec c = cross(sub(pts[i], pts[0]), sub(pts[i + 1], pts[0]));
        for (int k = 0; k < 3; ++k) normal[k] += c[k];
    }
    bool planar = true;
    for (const IVec& p : pts) planar = planar && dot(normal, sub(p, pts[0])) == 0;
    if (normal == IVec{0, 0, 0}) return true;  // zero area: the mesher drops it
    if (!planar) return true;
    int axis = 0;  // drop the dominant axis of the normal
    for (int k = 1; k < 3; ++k)
        if (std::abs(normal[k]) > std::abs(normal[axis])) axis = k;
    std::vector<P2> q;
    for (const IVec& p : pts) q.push_back({p[(axis + 1) % 3], p[(axis + 2) % 3]});
    for (size_t i = 0; i < n; ++i) {
        const P2 &a = q[i], &b = q[(i + 1) % n], &c = q[(i + 2) % n];
        // adjacent edges ab, bc: collinear and turning back = overlap
        if (orient(a, b, c) == 0 &&
            (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]) < 0)
            return false;
        for (size_t j = i + 2; j < n; ++j) {
            if ((j + 1) % n == i) continue;  // adjacent (wrap-around)
            if (segmentsMeet(q[i], q[(i + 1) % n], q[j], q[(j + 1) % n])) return false;
        }
    }
    return true;
}

std::vector<int> cycleKey(const std::vector<int>& cycle) {  // as the loader's duplicate test
    const size_t n = cycle.size();
    std::vector<int> best = cycle, candidate(n);
    for (int reversed = 0; reversed < 2; ++reversed)
        for (size_t start = 0; start < n; ++start) {
            for (size_t k = 0; k < n; ++k)
                candidate[k] = reversed ? cycle[(start + n - k) % n] : cycle[(start + k) % n];
            best = std::min(best, candidate);
        }
    return best;
}

/// Decodes the input; false if it is outside the domain (see the file comment).
bool decode(const uint8_t* data, size_t size, dmesh::Scene& scene) {
    size_t pos = 0;
    auto next = [&]() -> int { return pos < size ? data[pos++] : 0; };
    scene.path = "fuzz.obj";
    scene.materials.push_back(dmesh::Material{"default", {0.5, 0.5, 0.5}, {0, 0, 0}});
    scene.materials.push_back(dmesh::Material{"light", {0, 0, 0}, {1, 1, 1}});
    const int receivers = 1 + next() % 6;
    std::vector<std::vector<IVec>> polys;  // light first as decoded
    for (int p = 0; p <= receivers; ++p) {
        const int count = 3 + (next() & 1);
        std::vector<IVec> pts;
        for (int v = 0; v < count; ++v) {
            IVec c;
            for (int k = 0; k < 3; ++k) c[k] = next() % 17 - 8;
            pts.push_back(c);
        }
        polys.push_back(pts);
    }
    // Receivers first, the light last (so that the OBJ dump lists faces in Scene order).
    std::rotate(polys.begin(), polys.begin() + 1, polys.end());
    std::map<IVec, int> weld;
    std::set<std::vector<int>> keys;
    int line = 0;
    for (size_t p = 0; p < polys.size(); ++p) {
        const bool light = p + 1 == polys.size();
        std::vector<int> ids;
        for (const IVec& c : polys[p]) {
            auto [it, fresh] = weld.try_emplace(c, int(scene.positions.size()));
            if (fresh) scene.positions.push_back({c[0] / 4.0, c[1] / 4.0, c[2] / 4.0});
            if (ids.empty() || ids.back() != it->second) ids.push_back(it->second);
        }
        while (ids.size() > 1 && ids.back() == ids.front()) ids.pop_back();
        if (std::set<int>(ids.begin(), ids.end()).size() != ids.size() || ids.size() < 3)
            return false;  // the loader drops < 3 distinct; a repeated vertex is not simple
        std::vector<IVec> pts;
        for (int id : ids) {
            const auto& d = scene.positions[id];
            pts.push_back({int64_t(d[0] * 4), int64_t(d[1] * 4), int64_t(d[2] * 4)});
        }
        if (!acceptable(pts)) return false;
        if (!keys.insert(cycleKey(ids)).second) return false;  // the loader drops repeats
        dmesh::Face f;
        f.vertices = ids;
        f.material = light ? 1 : 0;
        f.group = light ? "light" : "r" + std::to_string(p);
        f.where = {scene.path, ++line};
        scene.faces.push_back(f);
    }
    return true;
}

void dump(const dmesh::Scene& scene, const std::string& objPath) {
    std::string base = objPath;
    if (base.size() > 4 && base.compare(base.size() - 4, 4, ".obj") == 0)
        base.resize(base.size() - 4);
    const std::string mtlPath = base + ".mtl";
    const std::string mtlName = mtlPath.substr(mtlPath.find_last_of('/') + 1);
    std::FILE* m = std::fopen(mtlPath.c_str(), "w");
    std::FILE* o = std::fopen(objPath.c_str(), "w");
    if (!m || !o) {
        std::perror("DMESH_FUZZ_DUMP");
        std::abort();
    }
    std::fprintf(m, "newmtl light\nKd 0 0 0\nKe 1 1 1\n");
    std::fprintf(o, "# decoded by tests/fuzz/fuzz_mesher (receivers: default material)\n");
    std::fprintf(o, "mtllib %s\n", mtlName.c_str());
    for (const auto& p : scene.positions)
        std::fprintf(o, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
    for (const auto& f : scene.faces) {
        if (f.material == 1) std::fprintf(o, "usemtl light\n");
        std::fprintf(o, "g %s\nf", f.group.c_str());
        for (int v : f.vertices) std::fprintf(o, " %d", v + 1);
        std::fprintf(o, "\n");
    }
    std::fclose(m);
    std::fclose(o);
}

void finding(const std::string& what) {
    std::fprintf(stderr, "FINDING: %s\n", what.c_str());
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    dmesh::Scene scene;
    if (!decode(data, size, scene)) return -1;  // -1: not added to the corpus
    if (const char* path = std::getenv("DMESH_FUZZ_DUMP")) {
        dump(scene, path);
        if (std::getenv("DMESH_FUZZ_DUMP_ONLY")) return 0;
    }
    dmesh::MeshOptions options;
    options.maxEdgeRelative = 0.2;
    options.maxVertices = 20000;
    options.maxCurves = 2000;
    dmesh::Diagnostics diag;
    dmesh::MeshInvariants inv;
    try {
        dmesh::DiscontinuityMesh mesh = dmesh::meshScene(scene, options, diag, &inv, {});
        if (!inv.ok())
            finding("mesh invariant failed: areaMismatches " + std::to_string(inv.areaMismatches) +
                    ", curvesNotOnEdges " + std::to_string(inv.curvesNotOnEdges) +
                    ", degenerateTriangles " + std::to_string(inv.degenerateTriangles) +
                    ", tJunctions " + std::to_string(inv.tJunctions));
        if (std::getenv("DMESH_FUZZ_VERBOSE"))
            std::fprintf(stderr, "ok: %zu polygons, %zu triangles, %zu curves, min angle %.2f\n",
                         mesh.polygons.size(), mesh.triangles.size(), mesh.curves.size(),
                         inv.minAngleDegrees);
    } catch (const dmesh::SceneError&) {
    } catch (const dmesh::LimitError&) {
    } catch (const std::exception& e) {
        finding(std::string("exception other than SceneError/LimitError: ") + e.what());
    }
    return 0;
}
