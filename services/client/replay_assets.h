// The replay page's own HTML template and script (replay_page.html, replay.js beside this file),
// compiled in at build time (CMakeLists.txt), so that the executables need no data folder.
#pragma once

#include <string>

namespace spingrasp::services {

/// The HTML with the markers @TITLE@, @THREE_JS@, @DATA@ and @REPLAY_JS@, in that order.
const std::string& ReplayPageTemplate();
const std::string& ReplayScript();

}  // namespace spingrasp::services
