// Error and leak metrics of a radiosity solution against the exact reference, over dense
// stratified samples on every receiver: relative L1, RMS and maximum error, light leak (light
// where there is none), shadow leak (darkness leaking from a shadow into the fully lit points
// next to it) and lit undershoot (darkness anywhere the lights are fully visible), over all
// receivers and in a band around the D0 curves.
#pragma once

#include <functional>

#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "solver/radiosity.h"

namespace dmesh {

/// Options of the metrics.
struct MetricOptions {
    long minSamples = 1000000;    ///< at least this many samples in all
    int samplesPerElement = 100;  ///< ... and at least this many per triangle of the finer mesh
    long maxSamples = 8000000;    ///< but never more (large scenes; the count is reported)
    double d0BandRel = 0.02;     ///< half-width of the D0 band, relative to the receiver's diameter
    double darkFraction = 0.01;  ///< "dark": exact direct light below this fraction of the
                                 ///< receiver's maximum (umbrae and hidden regions)
    int threads = 0;
    uint64_t seed = 7;
    /// Called from the worker threads with the fraction of samples done (stages "reference"
    /// and "measure"); it may throw (a time limit) to stop.
    std::function<void(const char*, double)> progress;
};

/// The samples and their exact reference values, shared by every mesh of the same scene.
struct ReferenceSamples {
    struct Sample {
        int polygon = -1;
        Vec3d position{0, 0, 0};
        double weight = 0;        ///< area the sample stands for
        double reference = 0;     ///< exact radiosity B (luminance, W m^-2)
        bool dark = false;        ///< exact direct light below darkFraction of the receiver's max
        bool fullyLit = false;    ///< sees all of every light that faces it (and one does)
        bool d0Band = false;      ///< within the band around a D0 curve of its receiver
        bool nearShadow = false;  ///< fully lit, and within shadowBand of a sample of the same
                                  ///< receiver that is not (set by markShadowBand)
    };
    std::vector<Sample> samples;
    double shadowBand = 0;  ///< the width h of the nearShadow band (0: not marked, no band)
    double seconds = 0;
    int64_t backprojections = 0;
};

/// Builds the samples on every receiver (non-light polygon) of `mesh` (the discontinuity mesh:
/// its D0 curves define the band, its solution the indirect part of the reference) and the
/// reference at each: pi*Le + rho*(exact direct irradiance by backprojection) + the indirect
/// reflected radiosity of `solution` interpolated there (zero with `withIndirect` false).
/// `elements` is the triangle count that sets the per-element sample minimum.
ReferenceSamples referenceSamples(const DiscontinuityMesh& mesh, const Solution& solution,
                                  bool withIndirect, long elements, const MetricOptions& options);

/// Marks the fully lit samples that lie within `h` (3D distance) of a sample of the same
/// receiver that is not fully lit (penumbra, umbra, or facing no light): where a mesh of element
/// size h can leak a shadow. The samples are dense (spacing well below h), so the distance to the
/// nearest such sample stands for the distance to the shadow region itself.
void markShadowBand(ReferenceSamples& reference, double h, const MetricOptions& options);

/// Error figures of one mesh (relative, dimensionless).
struct ErrorFigures {
    double l1 = 0;          ///< integral of |B^ - B| / integral of B
    double rms = 0;         ///< sqrt(mean (B^ - B)^2) / mean B
    double max = 0;         ///< max |B^ - B| / max B
    double lightLeak = 0;   ///< integral over dark points of max(B^ - B, 0) / integral of B
    double shadowLeak = 0;  ///< integral over nearShadow points of max(B - B^, 0) / integral of B
    double litUndershoot = 0;  ///< integral over fully lit points of max(B - B^, 0) / integral
                               ///< of B (mostly the h^2 undershoot of linear interpolation)
};

struct MeshMetrics {
    ErrorFigures all;
    ErrorFigures d0Band;  ///< the same, every integral restricted to the D0 band
    long samples = 0, d0BandSamples = 0;
    double seconds = 0;
};

/// The figures of a solution (`radiosity` per node of `mesh`, which must have the same polygons
/// as the mesh the samples were built on), reconstructed linearly.
MeshMetrics measureMesh(const DiscontinuityMesh& mesh, const std::vector<Vec3d>& radiosity,
                        const ReferenceSamples& reference, const MetricOptions& options);

}  // namespace dmesh
