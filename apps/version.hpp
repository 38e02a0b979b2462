// The programs' version line: "caldera <VERSION> (git <describe>)", generated at build time by
// cmake/version.cmake (apps/CMakeLists.txt).
#pragma once

namespace caldera {
const char* versionText();
}
