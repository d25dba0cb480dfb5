// OBJ/MTL/JSON export of the discontinuity mesh.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/atomic_file.h"
#include "io/mesh_obj_writer.h"
#include "io/report.h"

namespace dmesh {

namespace {

std::string stripExtension(const std::string& path) {
    const auto slash = path.find_last_of('/');
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path;
    return path.substr(0, dot);
}

std::string baseName(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

/// OBJ names end at white space: replace it.
std::string objName(const std::string& s) {
    std::string r = s.empty() ? "unnamed" : s;
    for (char& c : r)
        if (std::isspace(static_cast<unsigned char>(c))) c = '_';
    return r;
}

void writeDouble(std::ostream& os, double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v + 0.0);  // + 0.0: no "-0"
    os << buf;
}

/// Appends v as writeDouble writes it: std::to_chars in the general format with a precision
/// is specified as printf's %.17g in the C locale.
void appendDouble(std::string& s, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v + 0.0, std::chars_format::general, 17);
    s.append(buf, r.ptr);
}

void appendInt(std::string& s, long v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
}

/// Writes `count` lines in order, each appended to a string by `line(i, s)`: formatted in
/// parallel, in chunks (on `threads` threads; 0: all), a bounded batch of chunks at a time, and
/// written in order, so the bytes are those of a serial loop. `wrote` is called once per line.
template <class Line>
void writeLines(std::ostream& os, size_t count, int threads, const Line& line,
                const std::function<void()>& wrote) {
    constexpr size_t chunk = 2048, batch = 32;
    std::vector<std::string> text(batch);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    for (size_t b = 0; b < count; b += chunk * batch) {
        const size_t e = std::min(count, b + chunk * batch);
        const size_t chunks = (e - b + chunk - 1) / chunk;
        arena.execute([&] {
            tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
                std::string& s = text[c];
                s.clear();
                for (size_t i = b + c * chunk; i < std::min(e, b + (c + 1) * chunk); ++i)
                    line(i, s);
            });
        });
        for (size_t c = 0; c < chunks; ++c) {
            const size_t lines = std::min(e, b + (c + 1) * chunk) - (b + c * chunk);
            for (size_t k = 0; k < lines; ++k) wrote();
            os << text[c];
        }
    }
}

/// MTL: the scene's materials, unchanged.
void writeMtl(std::ostream& mtl, const DiscontinuityMesh& mesh) {
    mtl << "# dmesh: materials of the discontinuity mesh\n";
    for (const auto& m : mesh.materials) {
        mtl << "newmtl " << objName(m.name) << "\n";
        // %.17g: the solver reads the materials back from here, and must get the same doubles.
        mtl << "Kd";
        for (double c : m.kd) writeDouble(mtl << ' ', c);
        mtl << "\n";
        if (m.emits()) {
            mtl << "Ke";
            for (double c : m.ke) writeDouble(mtl << ' ', c);
            mtl << "\n";
        }
        mtl << "\n";
    }
}

/// OBJ: one `v` per node (positions repeat where the mesh is cracked along D0 curves), one
/// group per polygon. Lines starting with "#@" carry structure for dmesh's own reader; other
/// tools skip them as comments. `wrote` is called once per line of nodes and triangles.
void writeNodesAndPolygons(std::ostream& obj, const DiscontinuityMesh& mesh,
                           const std::string& mtlName, const std::function<void()>& wrote) {
    obj << "# dmesh discontinuity mesh\n";
    obj << "# " << mesh.nodes.size() << " nodes, " << mesh.vertices.size() << " vertices, "
        << mesh.triangles.size() << " triangles, " << mesh.curves.size() << " curves\n";
    obj << "mtllib " << mtlName << "\n";
    const int threads = mesh.stats.threads;
    writeLines(
        obj, mesh.nodes.size(), threads,
        [&](size_t i, std::string& s) {
            const Vec3d& p = mesh.vertices[mesh.nodes[i].vertex];
            s += "v ";
            appendDouble(s, p[0]);
            s += ' ';
            appendDouble(s, p[1]);
            s += ' ';
            appendDouble(s, p[2]);
            s += '\n';
        },
        wrote);
    // The triangles in the order they are written, and the lines that come before some of them
    // (polygon and group headers) by their place in that order; the headers after the last
    // triangle are written at the end.
    std::vector<int> order;
    order.reserve(mesh.triangles.size());
    std::vector<size_t> headerAt;
    std::vector<std::string> headers;
    std::ostringstream header;
    for (size_t pi = 0; pi < mesh.polygons.size(); ++pi) {
        const MeshPolygon& p = mesh.polygons[pi];
        header << "#@polygon " << pi << " face " << p.face << " light " << (p.light ? 1 : 0)
               << "\n";
        // The corners as input doubles: the solver builds occluders and patches from them.
        header << "#@outline " << pi << ' ' << p.outline.size();
        for (const Vec3d& c : p.outline)
            for (double x : c) writeDouble(header << ' ', x);
        header << "\n";
        // A polygon merged from several coplanar faces lists them all (its name is the first's).
        if (p.faces.size() > 1) {
            header << "#@faces " << pi << ' ' << p.faces.size();
            for (int f : p.faces) header << ' ' << f;
            header << "\n";
        }
        for (int hidden = 0; hidden < 2; ++hidden) {
            bool any = false;
            for (int t = p.firstTriangle; t < p.firstTriangle + p.triangleCount; ++t) {
                const MeshTriangle& tri = mesh.triangles[t];
                if (tri.hidden != bool(hidden)) continue;
                if (!any) {
                    header << "#@hidden " << hidden << "\n";
                    header << "g " << objName(p.name) << (hidden ? "_hidden" : "") << "\n";
                    header << "usemtl " << objName(mesh.materials[p.material].name) << "\n";
                    headerAt.push_back(order.size());
                    headers.push_back(header.str());
                    header.str("");
                    any = true;
                }
                order.push_back(t);
            }
        }
    }
    writeLines(
        obj, order.size(), threads,
        [&](size_t i, std::string& s) {
            const auto h = std::lower_bound(headerAt.begin(), headerAt.end(), i);
            if (h != headerAt.end() && *h == i) s += headers[size_t(h - headerAt.begin())];
            const MeshTriangle& tri = mesh.triangles[size_t(order[i])];
            s += "f ";
            appendInt(s, long(tri.node[0]) + 1);
            s += ' ';
            appendInt(s, long(tri.node[1]) + 1);
            s += ' ';
            appendInt(s, long(tri.node[2]) + 1);
            s += '\n';
        },
        wrote);
    obj << header.str();
}

/// The curves as `l` polylines grouped by type, each after its "#@curve" generators line,
/// formatted in parallel (writeLines).
void writeCurves(std::ostream& obj, const DiscontinuityMesh& mesh,
                 const std::function<void()>& wrote) {
    // A curve vertex is written as the first node of that vertex on the curve's polygon.
    auto key = [](int polygon, int vertex) {
        return (uint64_t(uint32_t(polygon)) << 32) | uint64_t(uint32_t(vertex));
    };
    std::unordered_map<uint64_t, int> nodeOf;  // (polygon, vertex) -> node
    nodeOf.reserve(mesh.nodes.size());
    for (size_t i = 0; i < mesh.nodes.size(); ++i)
        nodeOf.emplace(key(mesh.nodes[i].polygon, mesh.nodes[i].vertex), int(i));
    // The curves in the order they are written, and where each type's group starts.
    std::vector<int> order;
    std::vector<size_t> groupAt;
    std::vector<EdgeType> groupType;
    order.reserve(mesh.curves.size());
    for (EdgeType type : {EdgeType::D0, EdgeType::EV, EdgeType::VE, EdgeType::EEE}) {
        bool any = false;
        for (size_t c = 0; c < mesh.curves.size(); ++c) {
            if (mesh.curves[c].type != type) continue;
            if (!any) {
                groupAt.push_back(order.size());
                groupType.push_back(type);
                any = true;
            }
            order.push_back(int(c));
        }
    }
    writeLines(
        obj, order.size(), mesh.stats.threads,
        [&](size_t i, std::string& s) {
            const auto h = std::lower_bound(groupAt.begin(), groupAt.end(), i);
            if (h != groupAt.end() && *h == i) {
                s += "g ";
                s += edgeTypeName(groupType[size_t(h - groupAt.begin())]);
                s += '\n';
            }
            const MeshCurve& c = mesh.curves[size_t(order[i])];
            const CurveGenerators& g = c.gen;
            auto field = [&](const char* name, long v) {
                s += name;
                appendInt(s, v);
            };
            field("#@curve polygon ", c.receiver);
            field(" light ", g.light);
            field(" light_vertex ", g.lightVertex);
            field(" light_edge ", g.lightEdge);
            field(" occluder ", g.occluder);
            field(" occluder_vertex ", g.occluderVertex);
            field(" occluder_edge ", g.occluderEdge);
            // EEE curves name their second occluder edge; other lines keep the seven keys.
            if (g.occluderEdge2 >= 0) field(" occluder_edge2 ", g.occluderEdge2);
            if (g.occluderEdge3 >= 0) field(" occluder_edge3 ", g.occluderEdge3);
            s += "\nl";
            for (int v : c.vertices) {
                s += ' ';
                appendInt(s, long(nodeOf.at(key(c.receiver, v))) + 1);
            }
            s += '\n';
        },
        wrote);
}

/// The mesh's JSON report: counts, curves, invariants, seconds (with the write's), and `extra`
/// merged in key by key.
nlohmann::ordered_json meshReport(const DiscontinuityMesh& mesh, const MeshInvariants* inv,
                                  const nlohmann::ordered_json& extra, double secondsWrite) {
    const MeshStats& st = mesh.stats;
    nlohmann::ordered_json j;
    j["format"] = "dmesh-mesh-1";
    j["counts"] = {{"polygons", st.polygons},
                   {"receivers", st.receivers},
                   {"lights", st.lights},
                   {"vertices", st.vertices},
                   {"nodes", st.nodes},
                   {"triangles", st.triangles},
                   {"hidden_triangles", st.hiddenTriangles},
                   {"occluder_candidates", st.occluderCandidates},
                   {"eee_triples_considered", st.eeeConsidered},
                   {"eee_triples_kept", st.eeeKept},
                   {"eee_occluder_triples_considered", st.eeeOccluderConsidered},
                   {"eee_occluder_triples_kept", st.eeeOccluderKept},
                   {"curves_hidden_whole", st.curvesHiddenWhole},
                   {"t_junctions", st.tJunctions},
                   {"sync_rounds", st.syncRounds},
                   {"curve_segments", st.curveSegments},
                   {"threads", st.threads}};
    j["curves"] = {{"d0", st.curvesD0},
                   {"ev", st.curvesEV},
                   {"ve", st.curvesVE},
                   {"eee", st.curvesEEE},
                   {"ev_occluder", st.curvesEVOccluder},
                   {"ev_face_plane", st.curvesFacePlane},
                   {"eee_occluder", st.curvesEEEOccluder},
                   {"ev_ve_length", st.curveLengthTotal},
                   {"hidden_length_removed", st.curveLengthRemoved}};
    if (inv) {
        j["invariants"] = {{"ok", inv->ok()},
                           {"area_mismatches", inv->areaMismatches},
                           {"curves_not_on_edges", inv->curvesNotOnEdges},
                           {"degenerate_triangles", inv->degenerateTriangles},
                           {"t_junctions", inv->tJunctions},
                           {"small_angle_triangles", inv->smallAngleTriangles},
                           {"small_angle_excused", inv->smallAngleExcused},
                           {"visible_triangles", inv->visibleTriangles},
                           {"min_angle_degrees", inv->minAngleDegrees}};
    }
    j["seconds"] = {{"load", st.secondsLoad},
                    {"exact_scene", st.secondsExactScene},
                    {"contacts", st.secondsContacts},
                    {"events", st.secondsEvents},
                    {"clipping", st.secondsClipping},
                    {"triangulation", st.secondsTriangulation},
                    {"refinement", st.secondsRefinement},
                    {"exchange", st.secondsExchange},
                    {"invariants", st.secondsInvariants},
                    {"nodes", st.secondsNodes},
                    {"release", st.secondsRelease},
                    {"write", secondsWrite}};
    if (st.secondsTotal > 0) j["seconds"]["command"] = st.secondsTotal + secondsWrite;
    if (extra.is_object())
        for (auto& [k, v] : extra.items()) {
            if (v.is_object() && j.contains(k) && j[k].is_object())
                for (auto& [k2, v2] : v.items()) j[k][k2] = v2;  // merge, key by key
            else
                j[k] = v;
        }
    return j;
}

}  // namespace

void writeMeshObj(const DiscontinuityMesh& mesh, const std::string& objPath,
                  const MeshInvariants* inv, const nlohmann::ordered_json& extra,
                  const ProgressFn& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    // Lines written so far against all of them, reported every 4096 lines.
    const double lines = double(mesh.nodes.size() + mesh.triangles.size() + mesh.curves.size());
    size_t written = 0;
    const std::function<void()> wrote = [&] {
        if (progress && (++written & 4095) == 0) progress("write", double(written) / lines);
    };
    const std::string stem = stripExtension(objPath);
    const std::string mtlPath = stem + ".mtl";
    AtomicFiles files;
    std::ofstream& obj = files.open(objPath);
    std::ofstream& mtl = files.open(mtlPath);
    std::ofstream& js = files.open(stem + ".json");
    writeMtl(mtl, mesh);
    writeNodesAndPolygons(obj, mesh, baseName(mtlPath), wrote);
    writeCurves(obj, mesh, wrote);
    // Formatting the OBJ is the write stage; the JSON itself and the renames take a few
    // milliseconds more.
    const double secondsWrite =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeReport(js, meshReport(mesh, inv, extra, secondsWrite));
    files.commit();
}

void writeMeshObj(const DiscontinuityMesh& mesh, const std::string& objPath,
                  const MeshInvariants* inv, const ProgressFn& progress) {
    writeMeshObj(mesh, objPath, inv, nlohmann::ordered_json::object(), progress);
}

}  // namespace dmesh
