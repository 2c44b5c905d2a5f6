// Written by tools/accuracy/fit_calibration.py; do not edit by hand. The fit and its training
// scenes are recorded in tests/data/references/calibration.json (a test checks the two agree).
#pragma once

namespace stepmap {

inline constexpr float kPaperScaledRadianceScale = 0.0662434f;
inline constexpr float kDiffusionRadianceScale = 0.169366f;

} // namespace stepmap
