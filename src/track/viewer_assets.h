// The viewer page's assets, compiled into the library by cmake/priortrack_viewer.cmake from
// viewer/viewer.html, viewer/viewer.js and npm `three` (viewer/node_modules/three/build):
// three.js is empty when the npm package was not installed at configure time.
#pragma once
#include <string_view>

namespace priortrack::detail {
std::string_view viewer_page_template();   ///< viewer/viewer.html with @NAME@ placeholders
std::string_view viewer_app_js();          ///< viewer/viewer.js (an ES module)
std::string_view viewer_three_core_js();   ///< three/build/three.core.js ("" when absent)
std::string_view viewer_three_module_js(); ///< three/build/three.module.js ("" when absent)
std::string_view viewer_three_version();   ///< three's package.json version ("" when absent)
}  // namespace priortrack::detail
