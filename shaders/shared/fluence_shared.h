// The fluence method (a diffusion solve on the voxel grid): its parameters and the rules both the
// GPU passes (fluence_*.comp) and the CPU reference (engine/reference/fluence.cpp) follow, written
// once. docs/method.md describes the method.
//
// Per solid voxel i and channel, with density d_i (1 for a homogeneous medium):
//   sigma_t'_i = (sigma_s (1 - g) + sigma_a) d_i, sigma_a_i = sigma_a d_i, D_i = 1 / (3 sigma_t'_i).
// The system, every row divided by h (so the values stay of order one):
//   diag_i phi_i + sum_j off_ij phi_j = b_i,
//   off_ij = -2 D_i D_j / (D_i + D_j) for each solid face neighbour j,
//   diag_i = sum_j -off_ij + open_i * h / (2 A + h / (2 D_i)) + sigma_a_i h^2,
//   b_i = P_i / h,
// open_i the faces of i whose neighbour is not solid (or outside the grid), P_i the light power
// deposited in i (per unit irradiance of the lights together, light_shared.h shares). Through an
// open face the outward flux per area is J_i = phi_i / (2 A + h / (2 D_i)) (a Robin boundary h / 2
// from the centre), and a surface voxel's exitance is L_i = J_i / pi.
#ifndef STEPMAP_FLUENCE_SHARED_H
#define STEPMAP_FLUENCE_SHARED_H

#include "glsl_cpp.h"
#include "light_shared.h"

#ifdef __cplusplus
namespace stepmap::shader {
using glm::length;
using std::ceil;
using std::clamp;
using std::exp;
using std::floor;
using std::log;
using std::sqrt;
} // namespace stepmap::shader
#endif

SHADER_NS_BEGIN

#define STEPMAP_FLUENCE_MAX_LEVELS 10
// Multigrid levels stop once no axis of the coarsest has more than this many cells.
#define STEPMAP_FLUENCE_COARSEST_CELLS 4
// Red-black sweeps on the coarsest level of each cycle.
#define STEPMAP_FLUENCE_COARSEST_SWEEPS 8
// Source power per voxel as 64-bit fixed point, in units of 2^-32 of h^2 (a voxel face's area at
// unit irradiance): a small triangle keeps about 1e-9 of a face's power.
#define STEPMAP_FLUENCE_FIXED_SCALE 4294967296.0
// A triangle is split into m x m sub-triangles with m = ceil(longest edge / (h / 2)), at most this.
#define STEPMAP_FLUENCE_MAX_SUBDIVISIONS 16
// Density multipliers below this count as this in the solve (a density of 0 would make D infinite).
#define STEPMAP_FLUENCE_MIN_DENSITY 1e-3
// Self-shadow: a march stops once the optical depth passes this (exp(-40) is 4e-18).
#define STEPMAP_FLUENCE_SHADOW_LIMIT 40.0
// Marched single scattering: samples along the view ray below each shaded vertex.
#define STEPMAP_FLUENCE_SINGLE_SAMPLES 16
// Workgroup of the check step (fluence_check.comp), which sums the norm's partial sums.
#define STEPMAP_FLUENCE_WG_CHECK 256

// Indirect dispatch slots in FluenceControl.args, per level l: smooth (half the cells), restrict
// (the coarser level's cells), prolong (the level's cells); then the norm and the check.
#define STEPMAP_FLUENCE_SLOT_SMOOTH(l) (3 * (l))
#define STEPMAP_FLUENCE_SLOT_RESTRICT(l) (3 * (l) + 1)
#define STEPMAP_FLUENCE_SLOT_PROLONG(l) (3 * (l) + 2)
#define STEPMAP_FLUENCE_SLOT_NORM (3 * STEPMAP_FLUENCE_MAX_LEVELS)
#define STEPMAP_FLUENCE_SLOT_CHECK (3 * STEPMAP_FLUENCE_MAX_LEVELS + 1)
#define STEPMAP_FLUENCE_SLOTS (3 * STEPMAP_FLUENCE_MAX_LEVELS + 2)

// The solve's parameters (uniform). Coefficients per world unit at density 1, RGB in xyz.
struct FluenceParams {
    vec4 reducedExtinction; // xyz = sigma_t' = sigma_s (1 - g) + sigma_a; w = A, the Robin boundary's (1 + F_dr) / (1 - F_dr)
    vec4 absorption;        // xyz = sigma_a; w = T, the share of the light that enters the object
    vec4 extinction;        // xyz = sigma_s + sigma_a (the unscattered light's, for the self-shadow); w = tolerance (relative residual)
    ivec4 levels;           // x = multigrid levels, y = hard cap on V-cycles, z = partial sums of the norm, w unused
    ivec4 terms;            // the near-surface terms, 1 = on: x = unscattered share, y = single scattering, z = directional exit, w unused
    vec4 phase;             // x = g (Henyey-Greenstein), yzw unused
    ivec4 levelDims[STEPMAP_FLUENCE_MAX_LEVELS]; // xyz = cells per axis, w = cells
    uvec4 levelFirst[STEPMAP_FLUENCE_MAX_LEVELS]; // x = the level's first cell in the all-levels arrays (times channels: first * channels), yzw unused
};

// Host-visible control block of the solve.
struct FluenceControl {
    uvec4 args[STEPMAP_FLUENCE_SLOTS]; // indirect dispatch arguments (xyz groups), zeroed by the check once converged
    uvec4 state;    // x = V-cycles run, y = 1 once converged (or the cap reached), z = 1 if the cap stopped it, w = unused
    vec4 residual;  // x = relative residual after the last cycle, y = |b|^2, z = |r|^2, w = relative residual before the first cycle
};

// Push constants of the per-level steps.
struct FluencePush {
    uvec4 value;    // x = level, y = red-black colour (smooth), z = after a cycle (check), w unused
    vec4 eye;       // shade: the camera's position in the object's frame
};

// Sub-triangles per side for triangle (a, b, c) on a grid of voxel size h.
SHADER_INLINE int fluenceSubdivisions(vec3 a, vec3 b, vec3 c, float h) {
    PRECISE float e0 = length(b - a);
    PRECISE float e1 = length(c - b);
    PRECISE float e2 = length(a - c);
    PRECISE float longest = max(e0, max(e1, e2));
    int m = int(ceil(longest / (0.5f * h)));
    return min(max(m, 1), STEPMAP_FLUENCE_MAX_SUBDIVISIONS);
}

// The centroid of sub-triangle (i, j) of an m x m split (i + j <= m - 1 for `up`, i + j <= m - 2
// for the others): a + (b - a) u + (c - a) v with u = (i + 1/3) / m, v = (j + 1/3) / m for an
// upward sub-triangle and (i + 2/3) / m, (j + 2/3) / m for a downward one.
SHADER_INLINE vec3 fluenceSamplePoint(vec3 a, vec3 b, vec3 c, int m, int i, int j, bool up) {
    PRECISE float offset = up ? (1.0f / 3.0f) : (2.0f / 3.0f);
    PRECISE float u = (float(i) + offset) / float(m);
    PRECISE float v = (float(j) + offset) / float(m);
    PRECISE vec3 p = a + (b - a) * u + (c - a) * v;
    return p;
}

// The voxel holding point q (may lie outside the grid).
SHADER_INLINE ivec3 fluenceVoxelOf(vec3 q, vec3 origin, float invH) {
    PRECISE vec3 f = (q - origin) * invH;
    return ivec3(floor(f.x), floor(f.y), floor(f.z));
}

// Sample k (from 0) of the self-shadow march from p towards the light: p + toLight * h (k + 1).
SHADER_INLINE vec3 fluenceMarchPoint(vec3 p, vec3 toLight, float h, int k) {
    PRECISE float s = h * float(k + 1);
    PRECISE vec3 q = p + toLight * s;
    return q;
}

// The unit direction from p towards light `place` (LightParams.place: a directional light's xyz
// is the way it travels, a point or spot light's its position) and, through `distance`, how far
// the light is (a very large number for a directional light).
SHADER_INLINE vec3 fluenceTowardLight(vec4 place, vec3 p, OUT(float) distance) {
    if (int(place.w) == 0) {
        distance = 3.0e38f;
        return -vec3(place);
    }
    PRECISE vec3 d = vec3(place) - p;
    PRECISE float d2 = (d.x * d.x + d.y * d.y) + d.z * d.z;
    distance = sqrt(d2);
    if (!(distance > 0.0f)) return vec3(0.0f);
    PRECISE vec3 u = d / distance;
    return u;
}

// Candidate k (0 to 2) for a sample's shadow voxel: the sample itself, then half a voxel and a
// voxel inside along the inward normal.
SHADER_INLINE vec3 fluenceShadowPoint(vec3 p, vec3 unitNormal, float h, int candidate) {
    PRECISE float s = 0.5f * h * float(candidate);
    PRECISE vec3 q = p - unitNormal * s;
    return q;
}

// Where a sample's power goes, first candidate first: the point one reduced mean free path
// (depth) inside along the inward normal, then half a voxel inside, then the sample itself.
// (If none of these voxels is solid the nearest solid voxel of the 3x3x3 block around the
// sample's voxel takes it; if there is none the power is lost and counted.)
SHADER_INLINE vec3 fluenceDepositPoint(vec3 p, vec3 unitNormal, float depth, float h, int candidate) {
    PRECISE float s = candidate == 0 ? depth : (candidate == 1 ? 0.5f * h : 0.0f);
    PRECISE vec3 q = p - unitNormal * s;
    return q;
}

// The Robin boundary's A for a relative index of refraction eta (1 = index matched): A = (1 + F_dr)
// / (1 - F_dr) with the polynomial fit of the internal diffuse reflectance F_dr (Egan and
// Hilgeman), exactly 1 at eta = 1.
SHADER_INLINE float fluenceRobinA(float eta) {
    if (eta == 1.0f) return 1.0f;
    float fdr = eta < 1.0f ? -0.4399f + 0.7099f / eta - 0.3319f / (eta * eta) + 0.0636f / (eta * eta * eta)
                           : -1.4399f / (eta * eta) + 0.7099f / eta + 0.6681f + 0.0636f * eta;
    return (1.0f + fdr) / (1.0f - fdr);
}

// Conductance of an open face per unit h (the Robin term of diag_i): h / (2 A + h / (2 D)).
SHADER_INLINE float fluenceOpenConductance(float h, float diffusion, float robinA) {
    PRECISE float c = h / (2.0f * robinA + h / (2.0f * diffusion));
    return c;
}

// A surface voxel's exitance (radiance leaving it, per unit irradiance): phi / (pi (2 A + h / (2 D))).
SHADER_INLINE float fluenceExitance(float phi, float h, float diffusion, float robinA) {
    PRECISE float l = phi / (3.14159265358979f * (2.0f * robinA + h / (2.0f * diffusion)));
    return l;
}

// --- The near-surface terms ---------------------------------------------------------------------
// lightDepth (per light and solid voxel): the density-weighted length of solid voxels between the
// voxel's centre and the light, the voxel's own half (density * h / 2) included, then density * h
// for every sample fluenceMarchPoint(centre, toward the light, h, k) whose voxel is solid; the march
// stops as fluenceSource's does (outside the grid, at the light, past STEPMAP_FLUENCE_SHADOW_LIMIT).
// chord (per light and surface voxel): the density-weighted length the light crosses from that
// voxel on through the object: density * h for the voxel itself, then for every solid voxel of the
// samples centre + travel * h (k + 1), until two samples in a row are not solid (a single one is
// the voxel staircase), outside the grid or past STEPMAP_FLUENCE_SHADOW_LIMIT. A lit triangle's
// power that feeds the diffusion is its power times 1 - exp(-sigma_t chord): the rest crosses the
// object unscattered.

// Distance of single-scattering sample k along the view ray: s_k = -ln(1 - (k + 1/2) / K) / sigma_t
// (the quantiles of the exponential free path).
SHADER_INLINE float fluenceSingleDistance(int k, float sigmaT) {
    PRECISE float u = 1.0f - (float(k) + 0.5f) / float(STEPMAP_FLUENCE_SINGLE_SAMPLES);
    PRECISE float s = -log(u) / sigmaT;
    return s;
}

// The Henyey-Greenstein phase function (isotropic, 1 / (4 pi), at g = 0); cosTheta between the way
// the light travels and the way it leaves.
SHADER_INLINE float fluencePhase(float g, float cosTheta) {
    PRECISE float d = (1.0f + g * g) - 2.0f * g * cosTheta;
    PRECISE float p = (1.0f - g * g) / (4.0f * 3.14159265358979f * d * sqrt(d));
    return p;
}

// The diffusion radiance leaving a Robin boundary is not isotropic: L (2 + 3 cos_o) / 4 for the
// exitance L = J / pi, cos_o between the outward normal and the way to the camera (clamped to 0..1).
SHADER_INLINE float fluenceExitFactor(float cosO) {
    PRECISE float r = (2.0f + 3.0f * clamp(cosO, 0.0f, 1.0f)) * 0.25f;
    return r;
}

// Light `light`'s irradiance at point p per unit irradiance of the lights together (its share,
// its inverse-square falloff and its spot cone, as litFacing weighs a triangle), and through
// `travel` the unit direction its light travels at p.
SHADER_INLINE float fluenceLightWeight(LightParams light, vec3 p, OUT(vec3) travel) {
    int type = int(light.place.w);
    if (type == STEPMAP_LIGHT_DIRECTIONAL) {
        travel = vec3(light.place);
        return light.weights.x;
    }
    PRECISE vec3 d = p - vec3(light.place);
    PRECISE float d2 = (d.x * d.x + d.y * d.y) + d.z * d.z;
    travel = vec3(0.0f);
    if (!(d2 > 0.0f)) return 0.0f;
    PRECISE float dist = sqrt(d2);
    travel = d / dist;
    PRECISE float weight = light.weights.x * min(light.weights.y / d2, light.weights.z);
    if (type == STEPMAP_LIGHT_SPOT) {
        PRECISE float cosAngle = (travel.x * light.axis.x + travel.y * light.axis.y) + travel.z * light.axis.z;
        weight = weight * spotCone(cosAngle, light.axis.w, light.weights.w);
    }
    return weight;
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::FluenceParams) == 6 * 16 + 2 * 16 * STEPMAP_FLUENCE_MAX_LEVELS);
static_assert(sizeof(stepmap::shader::FluenceControl) == 16 * STEPMAP_FLUENCE_SLOTS + 32);
static_assert(sizeof(stepmap::shader::FluencePush) == 32);
#endif

#endif
