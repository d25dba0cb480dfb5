// The interactive viewer page (viewer.html): viewer/page/viewer.html with its style, its script
// and three.js inlined at build time (viewer/page/build_page.js), so that the page opens from
// the file system with no server and no network, and dmesh needs no file at run time.
#pragma once

#include <optional>
#include <string>

namespace dmesh {

/// The page around the place where a scene's data goes: `before`, then a JavaScript object
/// literal (window.dmeshData: title, camera, the glTF files in base64), then `after`.
struct ViewerPageTemplate {
    std::string before, after;
    std::string threeVersion;  ///< of the three.js inlined, "0.187.0"
};

/// The page built into dmesh; empty when dmesh was built without three.js (the npm package was
/// not in build/npm when CMake configured the build).
std::optional<ViewerPageTemplate> viewerPageTemplate();

}  // namespace dmesh
