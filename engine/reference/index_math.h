// Small helpers shared by the reference stages (not part of the public interface).
#pragma once

#include <cmath>
#include <limits>

namespace stepmap::reference::detail {

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

// floor(v) as an int clamped into [lo, hi]; NaN gives lo. Clamping before the conversion keeps a
// point far outside the grid from overflowing the int.
inline int clampedFloor(float v, int lo, int hi) {
    float f = std::floor(v);
    if (!(f >= float(lo))) return lo;
    if (f >= float(hi)) return hi;
    return int(f);
}

} // namespace stepmap::reference::detail
