#include "solver/embree_scene.h"

#include "core/geometry.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dmesh {

namespace {

void errorCallback(void* userPtr, RTCError code, const char* message) {
    auto* last = static_cast<std::string*>(userPtr);
    *last =
        std::string("Embree error ") + std::to_string(int(code)) + ": " + (message ? message : "");
}

}  // namespace

struct EmbreeScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::string lastError;
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    void check(const char* what) const {
        if (!lastError.empty()) throw std::runtime_error(std::string(what) + ": " + lastError);
    }
};

EmbreeScene::EmbreeScene(const std::vector<Vec3d>& vertices,
                         const std::vector<std::array<int, 3>>& triangles)
    : impl_(std::make_unique<Impl>()), triangles_(int(triangles.size())) {
    impl_->device = rtcNewDevice(nullptr);
    if (!impl_->device) throw std::runtime_error("cannot create the Embree device");
    rtcSetDeviceErrorFunction(impl_->device, errorCallback, &impl_->lastError);
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
    if (!triangles.empty()) {
        RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               vertices.size()));
        auto* ib = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), triangles.size()));
        impl_->check("Embree geometry buffers");
        for (size_t i = 0; i < vertices.size(); ++i)
            for (int k = 0; k < 3; ++k) vb[3 * i + k] = float(vertices[i][k]);
        for (size_t i = 0; i < triangles.size(); ++i)
            for (int k = 0; k < 3; ++k) ib[3 * i + k] = unsigned(triangles[i][k]);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(impl_->scene, geom);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(impl_->scene);
    impl_->check("Embree scene build");
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

namespace {
/// Embree asserts on rays with non-finite numbers: such a ray (from degenerate input) counts
/// as blocked instead.
bool finiteRay(const Vec3d& a, const Vec3d& b) {
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(a[k]) || !std::isfinite(b[k]) || !std::isfinite(float(b[k] - a[k])) ||
            !std::isfinite(float(a[k])))
            return false;
    return true;
}
}  // namespace

bool EmbreeScene::occluded(const Vec3d& from, const Vec3d& to, double tnear, double tfar) const {
    if (!finiteRay(from, to)) return true;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray;
    ray.org_x = float(from[0]);
    ray.org_y = float(from[1]);
    ray.org_z = float(from[2]);
    ray.dir_x = float(to[0] - from[0]);
    ray.dir_y = float(to[1] - from[1]);
    ray.dir_z = float(to[2] - from[2]);
    ray.tnear = float(tnear);
    ray.tfar = float(1.0 - tfar);
    ray.time = 0;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(impl_->scene, &ctx, &ray);
    return ray.tfar == -std::numeric_limits<float>::infinity();
}

void EmbreeScene::occluded16(int count, const Vec3d* from, const Vec3d* to, double tnear,
                             double tfar, bool* result) const {
    alignas(64) int valid[16];
    alignas(64) RTCRay16 rays;
    for (int i = 0; i < 16; ++i) {
        const bool on = i < count && finiteRay(from[i], to[i]);
        valid[i] = on ? -1 : 0;
        static const Vec3d zero{0, 0, 0}, one{0, 0, 1};
        const Vec3d& f = on ? from[i] : zero;
        const Vec3d& t = on ? to[i] : one;
        rays.org_x[i] = float(f[0]);
        rays.org_y[i] = float(f[1]);
        rays.org_z[i] = float(f[2]);
        rays.dir_x[i] = float(t[0] - f[0]);
        rays.dir_y[i] = float(t[1] - f[1]);
        rays.dir_z[i] = float(t[2] - f[2]);
        rays.tnear[i] = float(tnear);
        rays.tfar[i] = float(1.0 - tfar);
        rays.time[i] = 0;
        rays.mask[i] = 0xFFFFFFFFu;
        rays.id[i] = unsigned(i);
        rays.flags[i] = 0;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded16(valid, impl_->scene, &ctx, &rays);
    for (int i = 0; i < count; ++i)
        result[i] = valid[i] == 0 || rays.tfar[i] == -std::numeric_limits<float>::infinity();
}

RayHit EmbreeScene::intersect(const Vec3d& origin, const Vec3d& dir, double tnear,
                              double tfar) const {
    if (!finiteRay(origin, {origin[0] + dir[0], origin[1] + dir[1], origin[2] + dir[2]})) return {};
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = float(origin[0]);
    rh.ray.org_y = float(origin[1]);
    rh.ray.org_z = float(origin[2]);
    rh.ray.dir_x = float(dir[0]);
    rh.ray.dir_y = float(dir[1]);
    rh.ray.dir_z = float(dir[2]);
    rh.ray.tnear = float(tnear);
    rh.ray.tfar = std::isfinite(tfar) ? float(tfar) : std::numeric_limits<float>::infinity();
    rh.ray.time = 0;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, &rh);
    RayHit out;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
    out.hit = true;
    out.triangle = int(rh.hit.primID);
    out.t = rh.ray.tfar;
    out.b1 = rh.hit.u;
    out.b2 = rh.hit.v;
    return out;
}

TriangleSoup polygonTriangles(const DiscontinuityMesh& mesh) {
    TriangleSoup soup;
    for (size_t p = 0; p < mesh.polygons.size(); ++p) {
        const auto& outline = mesh.polygons[p].outline;
        if (outline.size() < 3) continue;
        const int base = int(soup.vertices.size());
        soup.vertices.insert(soup.vertices.end(), outline.begin(), outline.end());
        for (const auto& t : geo::triangulate(outline, geo::newellNormal(outline))) {
            soup.triangles.push_back({base + t[0], base + t[1], base + t[2]});
            soup.polygon.push_back(int(p));
        }
    }
    return soup;
}

}  // namespace dmesh
