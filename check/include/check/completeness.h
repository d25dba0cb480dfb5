// The completeness oracle of a discontinuity mesh (`dmesh check`): recall (every place where the
// structure of some light's backprojection changes is crossed by a discontinuity edge) and
// precision (every EV, VE and EEE edge separates two different structures), per curve type.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mesh.h"
#include "mesher/mesher.h"

namespace dmesh {

/// Options of the completeness oracle.
struct CompletenessOptions {
    int segments = 200;         ///< random segments, over all receivers in proportion to their
                                ///< area (at least one each while there are enough)
    int samples = 2000;         ///< evenly spaced samples per segment, end points included
    uint64_t seed = 1;          ///< of the segments' end points (the result depends on it only)
    double marginRel = 1e-3;    ///< segments stay this fraction of their receiver's diameter
                                ///< inside its outline
    double sideStepRel = 1e-6;  ///< precision: step from an edge's midpoint to either side, as a
                                ///< fraction of the scene diagonal (at most a tenth of the edge)
    double eeeSlackRel = 1e-3;  ///< EEE edges are chords of a conic: their step grows (x4 at a
                                ///< time) up to this fraction of the receiver's bounding-box
                                ///< diagonal, the mesher's default chordal tolerance
    int threads = 0;            ///< worker threads (0: all cores); results do not depend on it
    int maxListed = 10;         ///< misses and spurious edges listed per type
};

/// Counts of one curve type (or of all).
struct CompletenessCounts {
    long changes = 0;        ///< structure changes between consecutive samples of this type
    long found = 0;          ///< ... crossed by a discontinuity edge there (recall)
    long foundSameType = 0;  ///< ... by an edge of this very type
    long edges = 0;          ///< mesh edges of this type tested (precision)
    long real = 0;           ///< ... with different structures on their two sides
    long realFirstStep = 0;  ///< ... already at the smallest step (EEE: within the chord)
    long spuriousDark = 0;   ///< not real, and no light seen on either side (umbra, covered)
    /// found / changes; NaN when there were no changes of this type.
    double recall() const;
    /// real / edges; NaN when there were no edges of this type.
    double precision() const;
};

/// What the oracle measured.
struct CompletenessReport {
    enum Index { kD0 = 0, kEV = 1, kVE = 2, kEEE = 3, kAll = 4 };
    /// Index of a discontinuity type (D0, EV, VE, EEE); -1 for others.
    static int index(EdgeType t);

    std::array<CompletenessCounts, 5> counts;

    /// What changed, finer than the type (see completeness.cpp): index into kindNames.
    enum Kind {
        kContact,              ///< D0: a polygon touches or crosses the receiver there
        kLightPlane,           ///< EV: the point crossed the light's plane
        kFacePlane,            ///< EV: it crossed the plane of an occluder face (silhouette swap)
        kLightVertex,          ///< EV: a light vertex appeared or disappeared
        kOccluderVertexLight,  ///< VE: an occluder vertex crossed a light edge
        kOccluderVertex,       ///< EV: an occluder vertex crossed another occluder's edge
        kEdgeCrossing,         ///< EEE: a crossing of two occluder edges met a third edge
        kOther,                ///< EV: anything else
        kKinds
    };
    static const char* const kindNames[kKinds];
    std::array<long, kKinds> changesByKind{};  ///< changes per kind (classified by labels)
    std::array<long, kKinds> foundByKind{};    ///< ... found
    long segments = 0;                         ///< segments sampled
    long samples = 0;                          ///< structures computed along them
    long skippedEdges = 0;         ///< EV/VE/EEE edges whose side points leave the receiver
    double eeeLargestStepRel = 0;  ///< largest step at which an EEE edge was found real,
                                   ///< relative to its receiver's diagonal (how far chords stray)
    std::vector<long> eeeRealAtStep;  ///< EEE edges found real at step k (sideStep * 4^k, the
                                      ///< last one capped at eeeSlackRel)
    double secondsRecall = 0, secondsPrecision = 0;

    /// A structure change with no discontinuity edge crossing the segment there.
    struct Miss {
        EdgeType type = EdgeType::EV;  ///< classified from what changed (see completeness.cpp)
        Kind kind = kOther;
        int polygon = -1;    ///< the receiver
        Vec3d from{}, to{};  ///< the two consecutive samples
        std::string change;  ///< the corners that appear and disappear, in words
    };
    std::vector<Miss> misses;  ///< at most maxListed per type, in segment order

    /// A critical-curve edge with the same structure on both sides.
    struct Spurious {
        EdgeType type = EdgeType::EV;
        int polygon = -1;
        CurveGenerators gen;
        Vec3d from{}, to{};  ///< the mesh edge
        bool dark = false;   ///< no light seen on either side
    };
    std::vector<Spurious> spurious;  ///< at most maxListed per type, in curve order
};

/// Runs the oracle on a mesh. D0 edges count as real by definition (they are discontinuities of
/// the interreflected light too, even in full shadow); precision over "all" is over the EV, VE
/// and EEE edges that were tested. `progress` is called from the calling thread only (it may
/// throw to stop the run).
CompletenessReport checkCompleteness(const DiscontinuityMesh& mesh,
                                     const CompletenessOptions& options,
                                     const ProgressFn& progress = {});

/// The report as a JSON object: {"recall": {"d0", "ev", "ve", "eee", "all"}, "precision": {...},
/// "counts", "changes_by_kind", "segments", "samples", "skipped_edges", "misses", "spurious",
/// "seconds"}; a ratio with nothing to count is null.
nlohmann::ordered_json completenessJson(const CompletenessReport& report);

}  // namespace dmesh
