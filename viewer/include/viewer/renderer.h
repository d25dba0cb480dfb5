// Renders a solved discontinuity mesh with Embree primary rays: shaded (linear
// reconstruction), flat (constant per element), wire (mesh edges coloured by discontinuity
// type), reference (exact direct light per sample plus the solution's indirect light) and error
// (false colour of the relative difference between shaded and reference).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/rng.h"
#include "viewer/camera.h"
#include "viewer/image.h"

namespace dmesh {

enum class RenderMode { Shaded, Flat, Wire, Reference, Error };

/// "shaded", "flat", ...; parseRenderMode returns false for an unknown name.
const char* renderModeName(RenderMode m);
bool parseRenderMode(const std::string& name, RenderMode& mode);

/// Colours of the wire overlay (display values in [0, 1]), documented in the README.
Rgb overlayColour(EdgeType type);

/// False colour of |shaded - reference| / reference (luminance; reference values below 1% of the
/// image's 99th percentile count as that), `scale` at the top of the colour bar, with the bar
/// in the bottom-left corner when `legend`. Both images linear and of the same size.
Image errorImage(const Image& shaded, const Image& reference, double scale, bool legend = true);

/// kk x kk sample offsets in [0, 1)^2 (into sx, sy), multi-jittered (Chiu, Shirley & Wang,
/// "Multi-jittered sampling", Graphics Gems IV, 1994): one sample in each of the kk x kk cells,
/// and also one in each of the kk^2 columns and each of the kk^2 rows of width 1 / kk^2. The
/// second property matters at edges: across a nearly horizontal or vertical edge (a floor's
/// front edge, a wall's side) the covered fraction of a pixel is counted in steps of 1 / kk^2
/// rather than 1 / kk. The pixel sampler of SceneView uses it.
void multiJittered(int kk, SplitMix64& rng, std::vector<double>& sx, std::vector<double>& sy);

/// Options of a rendering.
struct RenderOptions {
    RenderMode mode = RenderMode::Shaded;
    int samples = 4;  ///< per pixel, multi-jittered (rounded up to a square)
    /// Pixels whose first samples see different polygons (a silhouette, a crease, a contact)
    /// or whose shaded values differ by more than `aaContrast` of the largest (a D0 crack, a
    /// sharp shadow) are sampled again with this many (rounded up to a square) in their place;
    /// at most `samples`: no second pass.
    int edgeSamples = 64;
    double aaContrast = 0.05;
    double lineWidth = 1.5;    ///< wire mode: width of mesh edges, in pixels
    bool legend = true;        ///< wire and error modes: draw the legend / colour bar
    double errorScale = 0.1;   ///< error mode: relative error shown as the top of the colour bar
    bool autoExposure = true;  ///< wire mode: pick the exposure from the shaded image
    double exposure = 0;       ///< stops, used by wire mode when autoExposure is off
    /// Wire mode: the shaded image (linear, the camera's size) under the lines, instead of a
    /// rendering of its own at `samples` (the shaded mode's image, its edges antialiased).
    const Image* background = nullptr;
    int threads = 0;  ///< 0: all cores; the image does not depend on it
    uint64_t seed = 1;
    std::function<void(double)> progress;  ///< fraction of rows done (from any thread, throttled)
};

/// Counts and time of a rendering.
struct RenderStats {
    int64_t primaryRays = 0;
    int64_t backprojections = 0;  ///< reference and error modes: exact direct-light evaluations
    int64_t densePixels = 0;      ///< pixels sampled again with RenderOptions::edgeSamples
    double seconds = 0;
    double exposure = 0;          ///< stops used for the display (wire, and suggested for PNG)
    double backFaceFraction = 0;  ///< of the samples that hit something, those on a back face
                                  ///< (most of them: the camera is inside an object)
};

/// A solved mesh prepared for rendering (Embree scene of its visible triangles, reconstruction,
/// occluders and lights for the reference). Keeps references to `mesh` and the value arrays.
class SceneView {
public:
    /// `radiosity` and `irradiance` are per node (Solution or SolutionFile).
    SceneView(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
              const std::vector<Vec3d>& irradiance);
    ~SceneView();
    SceneView(const SceneView&) = delete;
    SceneView& operator=(const SceneView&) = delete;

    /// Renders. Shaded, flat and reference give linear radiance (W sr^-1 m^-2); wire and error
    /// give display values in [0, 1] (write them with exposure 0). Background is black.
    /// `shadedOut` and `referenceOut` receive the linear images computed on the way (the error
    /// mode computes both; the others leave the one they do not need black).
    Image render(const Camera& camera, const RenderOptions& options, RenderStats* stats = nullptr,
                 Image* shadedOut = nullptr, Image* referenceOut = nullptr) const;

    /// The mesh triangle seen through the centre of pixel (x, y), or -1.
    int triangleAt(const Camera& camera, int x, int y) const;

    /// Overlay type of edge k (corner k to k+1) of triangle t: the curve it lies on (D0 before
    /// EV/VE before EEE; a D0 curve, being a contact, on both polygons that meet along it),
    /// else boundary or refinement.
    EdgeType overlayType(int triangle, int edge) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace dmesh
