// Built instead of the generated page when three.js was not found at configure time.
#include "viewer/page.h"

namespace dmesh {

std::optional<ViewerPageTemplate> viewerPageTemplate() { return std::nullopt; }

}  // namespace dmesh
