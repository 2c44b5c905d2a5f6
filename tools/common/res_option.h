// --res (N or "auto") and --budget-ms, parsed alike by stepmap-render, stepmap-bench and
// stepmap-viewer into a ResolutionRequest (engine/render/auto_res.h says how N is then chosen).
#pragma once

#include <cmath>
#include <string>

#include "cli.h"
#include "render/auto_res.h"

namespace stepmap::cli {

// One --res value: "auto" or an integer N >= 2. The message names the option and the value.
inline Status parseResolutionValue(const std::string& value, ResolutionRequest& request) {
    if (value == "auto") {
        request.automatic = true;
        request.fixed = -1;
        return {};
    }
    int n = 0;
    if (!parseInt(value, n))
        return makeError("--res: expected an integer N >= 2 or \"auto\", got \"" + value + "\"");
    if (n < 2) return makeError("--res " + value + ": the resolution must be at least 2");
    request.fixed = n;
    request.automatic = false;
    return {};
}

// One --budget-ms value: a frame time in milliseconds, > 0 (and at most 1e7).
inline Status parseBudgetValue(const std::string& value, ResolutionRequest& request) {
    float ms = 0.0f;
    if (!parseFloat(value, ms) || !std::isfinite(ms) || !(ms > 0.0f) || ms > 1e7f)
        return makeError("--budget-ms: expected a frame time in milliseconds, > 0, got \"" + value + "\"");
    request.budgetMs = ms;
    return {};
}

// After every option is read: a fixed N and a budget contradict each other.
inline Status checkResolutionRequest(const ResolutionRequest& request) {
    if (request.fixed > 0 && request.budgetMs >= 0.0)
        return makeError("--budget-ms chooses N itself: it cannot be combined with --res " +
                         std::to_string(request.fixed) +
                         " (use --res auto to bound it by the accuracy table as well)");
    return {};
}

} // namespace stepmap::cli
