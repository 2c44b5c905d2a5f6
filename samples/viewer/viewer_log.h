// The viewer's error and warning lines ("stepmap-viewer: error: ...").
#pragma once

#include <cstdio>
#include <string>

namespace stepmap::viewer {

// Print one error line and return the exit status for it (1).
inline int fail(const std::string& message) {
    std::fprintf(stderr, "stepmap-viewer: error: %s\n", message.c_str());
    return 1;
}

inline void warn(const std::string& message) {
    std::fprintf(stderr, "stepmap-viewer: warning: %s\n", message.c_str());
}

} // namespace stepmap::viewer
