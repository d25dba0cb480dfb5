// The labelled backprojection of the completeness oracle on configurations whose structure is
// known by hand: full light, behind the light, penumbra and umbra of one rectangle, a square split
// into two triangles (the diagonal is no boundary), and a face of the receiver's own box behind
// its tangent plane (no spurious horizon corners).
#include "check/structure.h"

#include <algorithm>
#include <catch2/catch.hpp>

#include "core/geometry.h"

using namespace dmesh;
using namespace dmesh::geo;

namespace {

/// Bare polygons (the oracle needs outlines only). Polygon 0 is the receiver, the plane z = 0
/// (normal +z); polygon 1 the light [-1/2,1/2]^2 at z = 1, facing down.
struct Bare {
    DiscontinuityMesh mesh;
    Bare() {
        Material grey, light;
        light.kd = {0, 0, 0};
        light.ke = {1, 1, 1};
        mesh.materials = {grey, light};
        add({{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}});
        add({{-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {0.5, 0.5, 1}, {0.5, -0.5, 1}}, true);
    }
    void add(std::vector<Vec3d> outline, bool isLight = false) {
        MeshPolygon p;
        p.outline = std::move(outline);
        p.light = isLight;
        p.material = isLight ? 1 : 0;
        p.normal = normalize(newellNormal(p.outline));
        p.area = polygonArea(p.outline);
        mesh.polygons.push_back(p);
    }
    void rect(double x0, double x1, double y0, double y1, double z) {
        add({{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
    }
};

using L = StructureLabel;

int countCorners(const LightStructure& s, int lightSide, int occluder) {
    int n = 0;
    for (const auto& v : s.vertices) {
        int a = 0, b = 0;
        for (const auto& l : v) (l.lightSide() ? a : b)++;
        n += a == lightSide && b == occluder;
    }
    return n;
}

}  // namespace

TEST_CASE("structure in full light: the light's own corners", "[solver][check]") {
    Bare b;
    const StructureOracle oracle(b.mesh);
    const LightStructure s = oracle.lightStructure({0.1, 0.2, 0}, {0, 0, 1}, 0, 0);
    CHECK_FALSE(s.behind);
    REQUIRE(s.vertices.size() == 4);
    // Corner k joins light edges k-1 and k (edge k runs from outline corner k to k+1).
    for (int k = 0; k < 4; ++k) {
        const StructureVertex want = {L{L::LightEdge, 0, k}, L{L::LightEdge, 0, (k + 3) % 4}};
        StructureVertex sorted = want;
        std::sort(sorted.begin(), sorted.end());
        CHECK(std::count(s.vertices.begin(), s.vertices.end(), sorted) == 1);
    }
}

TEST_CASE("structure behind the light or facing away: nothing", "[solver][check]") {
    Bare b;
    const StructureOracle oracle(b.mesh);
    const LightStructure above = oracle.lightStructure({0, 0, 2}, {0, 0, 1}, 0, 0);
    CHECK(above.behind);
    CHECK(above.vertices.empty());
    const LightStructure away = oracle.lightStructure({0, 0, 0}, {0, 0, -1}, 0, 0);
    CHECK_FALSE(away.behind);
    CHECK(away.vertices.empty());
}

TEST_CASE("structure in the penumbra and umbra of one rectangle", "[solver][check]") {
    Bare b;
    b.rect(-0.25, 0.25, -0.2, 0.2, 0.5);  // from height 0 it projects twice as large
    const StructureOracle oracle(b.mesh);
    SECTION("penumbra: the projection [-0.8,0.2] x [-0.4,0.4] covers the light's left part") {
        const LightStructure s = oracle.lightStructure({0.3, 0, 0}, {0, 0, 1}, 0, 0);
        REQUIRE(s.vertices.size() == 8);
        CHECK(countCorners(s, 2, 0) == 4);  // every light corner is still visible
        CHECK(countCorners(s, 1, 1) == 2);  // the top and bottom shadow edges meet x = -1/2
        CHECK(countCorners(s, 0, 2) == 2);  // two occluder corners, on its edge x = 1/4
        for (const auto& v : s.vertices) {
            if (countCorners({false, {v}}, 0, 2) == 0) continue;
            bool onRight = false;  // one of the two edges is the occluder's edge x = 1/4
            for (const auto& l : v)
                onRight |= oracle.vertex(l.a)[0] == 0.25 && oracle.vertex(l.b)[0] == 0.25;
            CHECK(onRight);
        }
    }
    SECTION("moving across the EV event of corner (1/2, 1/2) and the edge y = 1/5") {
        // The top shadow edge reaches the light's corner y = 1/2 when 2 * 0.2 - y = 0.5.
        const LightStructure before = oracle.lightStructure({-0.95, -0.09, 0}, {0, 0, 1}, 0, 0);
        const LightStructure after = oracle.lightStructure({-0.95, -0.11, 0}, {0, 0, 1}, 0, 0);
        CHECK(before != after);
        CHECK(countCorners(before, 2, 0) == 4);
        CHECK(countCorners(after, 2, 0) == 3);  // the corner (1/2, 1/2) is covered
    }
    SECTION("umbra: the projection covers the whole light") {
        Bare c;
        c.rect(-0.4, 0.4, -0.4, 0.4, 0.5);
        const StructureOracle o(c.mesh);
        const LightStructure s = o.lightStructure({0.02, 0.03, 0}, {0, 0, 1}, 0, 0);
        CHECK_FALSE(s.behind);
        CHECK(s.vertices.empty());
    }
}

TEST_CASE("structure: a square as two triangles has no diagonal on the boundary",
          "[solver][check]") {
    Bare one, two;
    one.rect(-0.25, 0.25, -0.2, 0.2, 0.5);
    two.add({{-0.25, -0.2, 0.5}, {0.25, -0.2, 0.5}, {0.25, 0.2, 0.5}});
    two.add({{-0.25, -0.2, 0.5}, {0.25, 0.2, 0.5}, {-0.25, 0.2, 0.5}});
    const StructureOracle a(one.mesh), b(two.mesh);
    for (const Vec3d& x : {Vec3d{0.3, 0, 0}, Vec3d{0.31, -0.12, 0}, Vec3d{-0.2, 0.33, 0}}) {
        const LightStructure sa = a.lightStructure(x, {0, 0, 1}, 0, 0);
        const LightStructure sb = b.lightStructure(x, {0, 0, 1}, 0, 0);
        // The corners are welded in the same order in both meshes, so the labels are equal.
        CHECK(sa == sb);
        CHECK_FALSE(sa.vertices.empty());
        for (const auto& v : sb.vertices)
            for (const auto& l : v)
                if (l.kind == L::OccluderEdge) {
                    const Vec3d p = b.vertex(l.a), q = b.vertex(l.b);
                    CHECK_FALSE((p[0] != q[0] && p[1] != q[1]));  // not the diagonal
                }
    }
}

TEST_CASE("structure: a face behind the receiver's tangent plane adds nothing", "[solver][check]") {
    // The receiver is the wall y = 0 (normal +y): the horizon y = 0 halves the light. The face
    // x = 0.3, y in [-1, 0] is the wall's neighbour on a box, touching it along an edge.
    DiscontinuityMesh mesh;
    Material grey, light;
    light.ke = {1, 1, 1};
    mesh.materials = {grey, light};
    auto add = [&](std::vector<Vec3d> outline, bool isLight) {
        MeshPolygon p;
        p.outline = std::move(outline);
        p.light = isLight;
        p.material = isLight ? 1 : 0;
        p.normal = normalize(newellNormal(p.outline));
        p.area = polygonArea(p.outline);
        mesh.polygons.push_back(p);
    };
    add({{-1, 0, 0}, {-1, 0, 0.9}, {1, 0, 0.9}, {1, 0, 0}}, false);
    add({{-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {0.5, 0.5, 1}, {0.5, -0.5, 1}}, true);
    const StructureOracle bare(mesh);
    add({{0.3, -1, 0}, {0.3, 0, 0}, {0.3, 0, 0.9}, {0.3, -1, 0.9}}, false);
    const StructureOracle withFace(mesh);
    const Vec3d x{0.25, 0, 0.2}, n{0, 1, 0};
    const LightStructure s = bare.lightStructure(x, n, 0, 0);
    CHECK(s.vertices.size() == 4);  // two light corners, two where the horizon cuts the light
    CHECK(countCorners(s, 2, 0) == 4);
    CHECK(withFace.lightStructure(x, n, 0, 0) == s);
}
