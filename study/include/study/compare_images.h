// The pictures of the leak comparison: the uniform and the discontinuity mesh side by side with
// the exact reference, their error maps on one scale, and the error-against-nodes plot.
#pragma once

#include <optional>
#include <string>

#include "study/leak_compare.h"
#include "viewer/image.h"
#include "viewer/renderer.h"

namespace dmesh {

struct CompareImages {
    /// uniform | discontinuity | reference, their wireframes below; display values.
    Image sideBySide;
    Image errorUniform, errorDiscontinuity;  ///< one colour scale (the render's error scale)
    std::optional<Image> errorVsNodes;       ///< with a sweep (more than one budget)
};

/// Renders the uniform side of `r` at the camera and exposure of its discontinuity side, which
/// must have been viewed (CompareOptions::run.camera set), and composes the pictures. `render`
/// gives the samples, threads and error scale; `title` heads the plot.
CompareImages compareImages(const CompareResult& r, const RenderOptions& render,
                            const std::string& title);

/// L1 error against node count, log-log: the uniform meshes of the sweep (blue, joined) and the
/// discontinuity mesh (red).
Image errorPlot(const CompareResult& r, const std::string& title);

}  // namespace dmesh
