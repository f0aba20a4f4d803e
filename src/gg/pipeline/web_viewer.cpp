#include "gg/pipeline/web_viewer.h"

// With GG_HAVE_WEB_VIEWER the definition is generated from the bundle (cmake/web.cmake).
#ifndef GG_HAVE_WEB_VIEWER
namespace gg {
std::string_view web_viewer_bundle() { return {}; }
}  // namespace gg
#endif
