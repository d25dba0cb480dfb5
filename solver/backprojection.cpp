#include "solver/backprojection.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/geometry.h"
#include "solver/form_factor.h"

namespace dmesh {

using namespace geo;

// ---------------------------------------------------------------------------------------------
// Occluder pieces and their hierarchy

OccluderSet::OccluderSet(const DiscontinuityMesh& mesh) {
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        const auto& outline = mesh.polygons[p].outline;
        if (outline.size() < 3) continue;
        const Vec3d n = newellNormal(outline);
        if (norm(n) == 0) continue;
        auto addPiece = [&](std::vector<Vec3d> corners) {
            Piece piece;
            for (const auto& c : corners) piece.box.add(c);
            piece.corners = std::move(corners);
            piece.polygon = int(p);
            pieces_.push_back(std::move(piece));
        };
        if (isConvex(outline, n)) {
            addPiece(outline);
        } else {
            for (const auto& t : triangulate(outline, n))
                addPiece({outline[t[0]], outline[t[1]], outline[t[2]]});
        }
    }
    std::vector<Box3> boxes(pieces_.size());
    for (size_t i = 0; i < pieces_.size(); ++i) boxes[i] = pieces_[i].box;
    tree_ = BoxTree(std::move(boxes));
}

// ---------------------------------------------------------------------------------------------
// Lights

std::vector<LightSource> meshLights(const DiscontinuityMesh& mesh) {
    std::vector<LightSource> lights;
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        const MeshPolygon& poly = mesh.polygons[p];
        if (!poly.light || poly.outline.size() < 3) continue;
        LightSource l;
        l.polygon = int(p);
        const Vec3d nn = newellNormal(poly.outline);
        if (norm(nn) == 0) continue;
        l.normal = normalize(nn);
        l.origin = poly.outline[0];
        l.radiance = mesh.materials[poly.material].ke;
        l.area = 0.5 * norm(nn);
        if (isConvex(poly.outline, nn)) {
            l.convex.push_back(poly.outline);
        } else {
            for (const auto& t : triangulate(poly.outline, nn))
                l.convex.push_back({poly.outline[t[0]], poly.outline[t[1]], poly.outline[t[2]]});
        }
        lights.push_back(std::move(l));
    }
    return lights;
}

// ---------------------------------------------------------------------------------------------
// Backprojection

namespace {

using Vec2 = std::array<double, 2>;
using Poly2 = std::vector<Vec2>;

double signedArea(const Poly2& p) {
    double a = 0;
    for (size_t i = 0, k = p.size(); i < k; ++i)
        a += p[i][0] * p[(i + 1) % k][1] - p[(i + 1) % k][0] * p[i][1];
    return 0.5 * a;
}

/// The part of convex `poly` on the left of the directed line a->b (sign +1) or on its right
/// (sign -1).
Poly2 clipLine(const Poly2& poly, const Vec2& a, const Vec2& b, double sign) {
    Poly2 out;
    const size_t k = poly.size();
    if (k == 0) return out;
    const double ex = b[0] - a[0], ey = b[1] - a[1];
    auto side = [&](const Vec2& p) { return sign * (ex * (p[1] - a[1]) - ey * (p[0] - a[0])); };
    double sp = side(poly[k - 1]);
    for (size_t i = 0; i < k; ++i) {
        const Vec2& p = poly[(i + k - 1) % k];
        const Vec2& q = poly[i];
        const double sq = side(q);
        if ((sp > 0) != (sq > 0) && sp != sq) {
            const double t = sp / (sp - sq);
            if (sp > 0 || sq > 0)
                out.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])});
        }
        if (sq > 0) out.push_back(q);
        sp = sq;
    }
    return out.size() >= 3 ? out : Poly2{};
}

struct Box2 {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    explicit Box2(const Poly2& p) {
        for (const auto& v : p) {
            x0 = std::min(x0, v[0]);
            y0 = std::min(y0, v[1]);
            x1 = std::max(x1, v[0]);
            y1 = std::max(y1, v[1]);
        }
    }
    bool overlaps(const Box2& b) const {
        return !(b.x0 >= x1 || b.x1 <= x0 || b.y0 >= y1 || b.y1 <= y0);
    }
};

/// Appends the convex pieces of v minus the convex, counter-clockwise polygon c to `out`.
void subtractConvex(const Poly2& v, const Poly2& c, double minArea, std::vector<Poly2>& out) {
    Poly2 rest = v;
    for (size_t i = 0, k = c.size(); i < k && !rest.empty(); ++i) {
        const Vec2& a = c[i];
        const Vec2& b = c[(i + 1) % k];
        Poly2 outside = clipLine(rest, a, b, -1);
        if (!outside.empty() && signedArea(outside) > minArea) out.push_back(std::move(outside));
        rest = clipLine(rest, a, b, +1);
    }
}

/// Clips a 3D convex polygon to the half-space dot(s, q - x) > 0.
void clipPlane(std::vector<Vec3d>& poly, const Vec3d& x, const Vec3d& s, std::vector<Vec3d>& tmp) {
    tmp.clear();
    const size_t k = poly.size();
    if (k == 0) return;
    double dp = dot(s, sub(poly[k - 1], x));
    for (size_t i = 0; i < k; ++i) {
        const Vec3d& p = poly[(i + k - 1) % k];
        const Vec3d& q = poly[i];
        const double dq = dot(s, sub(q, x));
        if ((dp > 0) != (dq > 0)) {
            const double t = dp / (dp - dq);
            tmp.push_back(
                {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2])});
        }
        if (dq > 0) tmp.push_back(q);
        dp = dq;
    }
    poly.swap(tmp);
    if (poly.size() < 3) poly.clear();
}

}  // namespace

std::vector<std::vector<Vec3d>> backproject(const Vec3d& x, const Vec3d& n, int receiverPolygon,
                                            const LightSource& light, const OccluderSet& occluders,
                                            int64_t* tests) {
    std::vector<std::vector<Vec3d>> result;
    const Vec3d& nl = light.normal;
    const double hx = dot(nl, sub(x, light.origin));  // height of x over the light's plane
    if (!(hx > 0)) return result;
    // A chart of the light's plane in which counter-clockwise means counter-clockwise seen from
    // the front (u x v = nl).
    const Vec3d u = normalize(sub(light.convex[0][1], light.convex[0][0]));
    const Vec3d v = cross(nl, u);
    auto to2 = [&](const Vec3d& p) {
        const Vec3d d = sub(p, light.origin);
        return Vec2{dot(d, u), dot(d, v)};
    };
    auto to3 = [&](const Vec2& p) {
        return Vec3d{light.origin[0] + p[0] * u[0] + p[1] * v[0],
                     light.origin[1] + p[0] * u[1] + p[1] * v[1],
                     light.origin[2] + p[0] * u[2] + p[1] * v[2]};
    };
    std::vector<Vec3d> clipped, tmp;
    std::vector<Poly2> visible, next;
    for (const auto& piece : light.convex) {
        const std::vector<Vec3d> lc = clipToFront(piece, x, n);
        if (lc.size() < 3) continue;
        Poly2 base;
        for (const auto& p : lc) base.push_back(to2(p));
        const double baseArea = signedArea(base);
        if (!(baseArea > 0)) continue;
        const double minArea = 1e-15 * baseArea;
        const double mergeTol = 1e-9 * std::sqrt(baseArea);
        visible.assign(1, base);

        // The shaft: the pyramid with apex x over lc. Its side planes have inward normals.
        Vec3d centre{0, 0, 0};
        for (const auto& p : lc) centre = add(centre, p);
        centre = mul(centre, 1.0 / lc.size());
        std::vector<Vec3d> sides;
        for (size_t i = 0; i < lc.size(); ++i) {
            Vec3d s = cross(sub(lc[i], x), sub(lc[(i + 1) % lc.size()], x));
            if (dot(s, sub(centre, x)) < 0) s = mul(s, -1);
            if (norm(s) > 0) sides.push_back(s);
        }
        // Occluder points on (or within rounding of) the light's plane cannot hide it.
        const double planeTol = 1e-9 * hx;
        const Vec3d basePoint = madd(light.origin, nl, planeTol);

        Box3 shaft;
        shaft.add(x);
        for (const auto& p : lc) shaft.add(p);
        occluders.query(shaft, [&](int pi) {
            const OccluderSet::Piece& occ = occluders.pieces()[pi];
            if (occ.polygon == receiverPolygon || occ.polygon == light.polygon) return;
            if (visible.empty()) return;
            clipped = occ.corners;
            clipPlane(clipped, basePoint, nl, tmp);
            for (const auto& s : sides) {
                if (clipped.empty()) break;
                clipPlane(clipped, x, s, tmp);
            }
            if (tests) ++*tests;
            if (clipped.empty()) return;
            // Central projection from x onto the light's plane.
            Poly2 proj;
            proj.reserve(clipped.size());
            for (const auto& q : clipped) {
                const double hq = dot(nl, sub(q, light.origin));
                const double denom = hx - hq;
                if (!(denom > 1e-300)) return;  // q at x's height: only the apex, no area
                const double t = hx / denom;
                proj.push_back(to2(madd(x, sub(q, x), t)));
            }
            // Near-coincident corners (an occluder edge seen end-on, or clipped to a sliver) make
            // edges whose direction is rounding noise: merge them before cutting with their lines.
            {
                size_t kept = 0;
                for (size_t i = 0; i < proj.size(); ++i) {
                    if (kept > 0 && std::abs(proj[i][0] - proj[kept - 1][0]) <= mergeTol &&
                        std::abs(proj[i][1] - proj[kept - 1][1]) <= mergeTol)
                        continue;
                    proj[kept++] = proj[i];
                }
                while (kept > 1 && std::abs(proj[kept - 1][0] - proj[0][0]) <= mergeTol &&
                       std::abs(proj[kept - 1][1] - proj[0][1]) <= mergeTol)
                    --kept;
                proj.resize(kept);
                if (proj.size() < 3) return;
            }
            double a = signedArea(proj);
            if (std::abs(a) <= minArea) return;
            if (a < 0) std::reverse(proj.begin(), proj.end());
            const Box2 pb(proj);
            next.clear();
            for (auto& w : visible) {
                if (!Box2(w).overlaps(pb)) {
                    next.push_back(std::move(w));
                    continue;
                }
                subtractConvex(w, proj, minArea, next);
            }
            visible.swap(next);
        });
        for (const auto& w : visible) {
            std::vector<Vec3d> p3;
            p3.reserve(w.size());
            for (const auto& p : w) p3.push_back(to3(p));
            result.push_back(std::move(p3));
        }
    }
    return result;
}

double visibleFormFactor(const Vec3d& x, const Vec3d& n, int receiverPolygon,
                         const LightSource& light, const OccluderSet& occluders, int64_t* tests) {
    double f = 0;
    for (const auto& piece : backproject(x, n, receiverPolygon, light, occluders, tests))
        f += lambertFormFactor(x, n, piece);
    return std::max(0.0, f);
}

double unoccludedFormFactor(const Vec3d& x, const Vec3d& n, const LightSource& light) {
    if (!(dot(light.normal, sub(x, light.origin)) > 0)) return 0;
    double f = 0;
    for (const auto& piece : light.convex) f += lambertFormFactor(x, n, clipToFront(piece, x, n));
    return std::max(0.0, f);
}

}  // namespace dmesh
