// The interactive viewer page (viewer.html): one HTML file holding a scene's baked glTF files
// (base64) and its camera, inside the page template built into dmesh (viewer/page.h, which the
// command line passes in: io does not depend on the viewer).
#pragma once

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace dmesh {

/// One solution the page shows: its .glb file (gltfBinary), a short name for the page's URL
/// hash ("discontinuity", "uniform") and the label of its switch.
struct PageSolution {
    std::string name, label, glb;
};

/// What goes into the page besides the template.
struct PageData {
    std::string title;                    ///< shown in the page (the scene's name)
    nlohmann::ordered_json camera;        ///< as camera.json: eye, target, up, fov, size
    std::vector<PageSolution> solutions;  ///< the last one is shown first
};

/// Base64 of `bytes` (RFC 4648, standard alphabet, padded).
std::string base64(const std::string& bytes);

/// Writes the page: `before`, the data as a JavaScript object literal (JSON, with '<' written
/// as \u003c so that nothing in it ends the script element), `after`.
void writeViewerPage(std::ostream& out, const std::string& before, const std::string& after,
                     const PageData& data);

/// Writes the page to `path`, all or nothing (OutputError on failure).
void writeViewerPage(const std::string& path, const std::string& before, const std::string& after,
                     const PageData& data);

}  // namespace dmesh
