// Point-to-polygon form factors (double precision: the result is a number, not a topology).
#pragma once

#include <vector>

#include "core/scene.h"

namespace dmesh {

/// The part of `polygon` in the open half-space in front of the plane through `x` with normal
/// `n` (points p with (p - x)·n > eps·scale), as one polygon (the half-space is convex, so the
/// clipped part of a planar polygon is a single polygon, possibly with collinear edges).
std::vector<Vec3d> clipToFront(const std::vector<Vec3d>& polygon, const Vec3d& x, const Vec3d& n);

/// Lambert's point-to-polygon form factor (Baum, Rushmeier & Winget 1989):
///   F = 1/(2 pi) sum_i gamma_i n · (R_i x R_{i+1}) / |R_i x R_{i+1}|,  R_i = P_i - x,
/// for a polygon already in front of the receiver point `x` with unit normal `n`. The result is
/// positive when the polygon's front faces x (it winds counter-clockwise seen from x, the
/// scene's convention) and negative for the opposite winding, so that the loops of a polygon
/// with holes add up with their orientation. Dimensionless.
double lambertFormFactor(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& polygon);

/// Unoccluded form factor from the point x (unit normal n) to a polygon: clipped to the front
/// of x, then Lambert's formula, with the sign made positive. In [0, 1].
double pointPolygonFormFactor(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& polygon);

/// pointPolygonFormFactor for a polygon of at most 8 corners, without allocating and with a
/// polynomial arc tangent (the gather calls it for every node and patch): the same value to
/// about 1e-7 relative, far below the gather's visibility sampling error.
double pointPolygonFormFactorSmall(const Vec3d& x, const Vec3d& n, const Vec3d* corners, int count);

/// Options of nearFieldQuadrature.
struct NearFieldOptions {
    double factor = 2;  ///< split a piece while x is nearer to it than factor x its diameter
    int depth = 4;      ///< at most this many times
    int rays = 2;       ///< samples per piece side (rays x rays per piece, at most 8)
};

/// A point of a source patch with its share of the point-to-patch form factor.
struct WeightedPoint {
    Vec3d pos{0, 0, 0};
    double weight = 0;
};

/// The near field of a point-to-patch integral (Hanrahan, Salzman & Aupperle 1991 refine links
/// the same way): the planar triangle or convex quad `corners` (count 3 or 4) is split in four
/// over its (s, t) parameter square, recursively, while x is nearer to a piece than
/// options.factor times the piece's diameter (at most options.depth times); each piece gets its
/// unoccluded factor by Lambert's formula (pointPolygonFormFactorSmall), shared among
/// options.rays^2 stratified points in proportion to cos cos / r^2 times the area element.
/// Appends the points to `out`; their weights add up to the unoccluded form factor from x
/// (unit normal n) to the patch, and sum(weight x g(pos)) estimates the integral of g over the
/// patch's differential form factor (g: visibility times radiosity). `seed` and `stream` fix
/// the jitter.
void nearFieldQuadrature(const Vec3d& x, const Vec3d& n, const Vec3d* corners, int count,
                         const NearFieldOptions& options, uint64_t seed, uint64_t stream,
                         std::vector<WeightedPoint>& out);

}  // namespace dmesh
