// viewer.html: the page built into dmesh (viewer/page.h) around the baked glTF files of a
// command's output (io/viewer_page.h).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "core/error.h"
#include "io/viewer_page.h"
#include "viewer/camera.h"
#include "viewer/page.h"

namespace dmesh::cli {

/// The camera as camera.json has it.
inline nlohmann::ordered_json cameraJson(const Camera& c) {
    return {{"eye", c.eye},
            {"target", c.target},
            {"up", c.up},
            {"fov", c.fovDegrees},
            {"size", {c.width, c.height}}};
}

/// Writes the page to `path` and returns true; when this dmesh was built without three.js,
/// warns instead, writes nothing and returns false.
inline bool writePage(const std::string& path, const PageData& data, Diagnostics& diag) {
    const auto page = viewerPageTemplate();
    if (!page) {
        diag.warn({path, 0},
                  "not written: this dmesh was built without three.js (bash .ci/setup.sh "
                  "installs it into build/npm; then configure and build again)");
        return false;
    }
    writeViewerPage(path, page->before, page->after, data);
    return true;
}

}  // namespace dmesh::cli
