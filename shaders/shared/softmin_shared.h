// Soft-min propagation (shaders/propagate_softmin.comp, engine/reference/softmin.cpp): layouts and
// the running log-sum-exp both sides compute the same way.
//
// After the exact step map w*, every voxel v with w*(v) below the cutoff gets
//     s(v) = -tau ln( exp(-a(v) / tau) + sum_{u in F(v)} exp(-(s(u) + cost(v) R(u, v)) / tau) ),
// where F(v) = the 26-neighbours u with w*(u) < w*(v) - cost(v) h / 2 (the "forward" neighbours:
// at least half a face step closer to the light, which the shortest path's predecessor always is,
// and which keeps exact ties of w* out) and the source term is there only where v is a light
// source. Because w* strictly increases along F, the
// equations form a DAG and have exactly one solution; s <= w* (the shortest path is one of the
// terms), and exp(-s / tau) with tau = 1 sums exp(-path depth) over every forward path.
#ifndef STEPMAP_SOFTMIN_SHARED_H
#define STEPMAP_SOFTMIN_SHARED_H

#include "glsl_cpp.h"

#ifdef __cplusplus
namespace stepmap::shader {
using std::exp;
using std::log;
} // namespace stepmap::shader
#endif

SHADER_NS_BEGIN

// The sweeps are recorded ahead as indirect dispatches; the control step after each empties the
// dispatch once a sweep lowered nothing, so the remaining sweeps cost nothing.
struct SoftminControl {
    uvec4 dispatch; // xyz = indirect dispatch arguments of the next sweep, w = 1 if the last sweep lowered a
                    // value
    uvec4 state;    // x = sweeps run, y = workgroups of a sweep, zw unused
};

struct SoftminPush {
    vec4 params; // x = 1 / tau, y = tau
    uvec4 value; // x = mode (0 = sweep, 1 = control), y = voxel count, z = channels
};

#define STEPMAP_SOFTMIN_SWEEP 0u
#define STEPMAP_SOFTMIN_CONTROL 1u

// Running log-sum-exp of the candidates x seen so far: m = their minimum, sum = sum exp(-(x - m) / tau).
SHADER_INLINE void softminAdd(INOUT(float) m, INOUT(float) sum, float x, float invTau) {
    if (!(x < m)) {
        sum += exp((m - x) * invTau);
    } else {
        sum = sum * exp((x - m) * invTau) + 1.0f;
        m = x;
    }
}

// s = m - tau ln(sum); m itself when there was no candidate.
SHADER_INLINE float softminResult(float m, float sum, float tau) {
    if (!(sum > 0.0f)) return m;
    return m - tau * log(sum);
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::SoftminControl) == 32);
static_assert(sizeof(stepmap::shader::SoftminPush) == 32);
#endif

#endif
