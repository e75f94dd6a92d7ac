#pragma once

#include <string_view>

namespace ident {

/// The pages' scripts, each a reports/web/ entry bundled by esbuild at
/// build time with what it imports (plot.js, three.js) into one classic
/// script: no imports, no network, inlined into every page.
std::string_view PreviewSceneScript();  // preview_scene.js: the 3D view
std::string_view PreviewPlotsScript();  // preview_plots.js
std::string_view ReportPageScript();    // report_page.js
std::string_view PayloadPageScript();   // payload_page.js

}  // namespace ident
