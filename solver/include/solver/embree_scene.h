// Embree visibility and ray casting behind a move-only RAII wrapper (no Embree types leak out).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/mesh.h"

namespace dmesh {

/// The mesh's polygon outlines as triangles (each outline triangulated on its own, corners
/// repeated per polygon): the occluders that shadow rays test.
struct TriangleSoup {
    std::vector<Vec3d> vertices;
    std::vector<std::array<int, 3>> triangles;
    std::vector<int> polygon;  ///< polygon index of each triangle
};
TriangleSoup polygonTriangles(const DiscontinuityMesh& mesh);

/// The closest hit of a ray: triangle index (as given to the constructor) and barycentrics.
struct RayHit {
    bool hit = false;
    int triangle = -1;
    double t = 0;           ///< distance along the (unit) ray direction
    double b1 = 0, b2 = 0;  ///< barycentrics of corners 1 and 2 (corner 0 gets 1 - b1 - b2)
};

/// A static triangle scene in Embree (single precision inside Embree). Thread-safe queries.
class EmbreeScene {
public:
    /// Builds the scene; throws std::runtime_error with Embree's message on failure.
    EmbreeScene(const std::vector<Vec3d>& vertices,
                const std::vector<std::array<int, 3>>& triangles);
    ~EmbreeScene();
    EmbreeScene(EmbreeScene&&) noexcept;
    EmbreeScene& operator=(EmbreeScene&&) noexcept;
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// True when a triangle crosses the open segment from `from` to `to`, shortened by `tnear`
    /// and `tfar` fractions of its length at either end.
    bool occluded(const Vec3d& from, const Vec3d& to, double tnear, double tfar) const;

    /// Occlusion of up to 16 segments at once (a packet): result[i] for from[i] -> to[i].
    void occluded16(int count, const Vec3d* from, const Vec3d* to, double tnear, double tfar,
                    bool* result) const;

    /// Closest hit along origin + t * dir (dir need not be unit; t in [tnear, tfar] units of dir).
    RayHit intersect(const Vec3d& origin, const Vec3d& dir, double tnear, double tfar) const;

    int triangleCount() const { return triangles_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int triangles_ = 0;
};

}  // namespace dmesh
