// Several step maps (issue 6; shaders/propagate_multi_sources.comp, radiance.comp,
// engine/reference/multi.cpp): layouts and the source-cluster rule both sides compute the same way.
//
// The paper counts only the best entry point: I(v) = exp(-min_s (a(s) + d(s, v))). With several
// step maps the sources are split into M groups, each group k gets its own exact step map w_k
// (same eq. (3) costs, only its own sources), and the radiance is summed over the maps:
//     I(v) = sum_k weight_k exp(-w_k(v)).
// Several lights: one map per light, sources a_k = -ln(share_k e_k T) from that light alone
// (share_k = its share of the irradiance, as the light pass weights it), weight_k = 1: light adds,
// each light reaching v by its own best path. One light: M clusters of its sources (sectors about
// the light's axis through the grid's centre, sourceCluster below), sources a as the paper's,
// weight_k = the share of the entering light that cluster k carries, sum over its source voxels of
// exp(-a) = e T over the same sum for all sources. The weights sum to 1, so the result is the
// weighted mean of the clusters' best paths: never brighter than the paper's single map, equal to
// it for one cluster, darker where the light that reaches v through its best path really entered
// elsewhere.
#ifndef STEPMAP_MULTI_SHARED_H
#define STEPMAP_MULTI_SHARED_H

#include "glsl_cpp.h"

SHADER_NS_BEGIN

#define STEPMAP_MAX_STEP_MAPS 8
// propagate_multi_sources.comp modes (MultiPush.mode.x)
#define STEPMAP_MULTI_CLUSTERS 0u // split the light pass's sources into clusters
#define STEPMAP_MULTI_LIGHT 1u    // write map mode.y's sources from this light's own sums

// The entering light each cluster carries, as fixed point sums (64-bit, two uints each, low word
// first): sum over the cluster's source voxels of exp(-a) * STEPMAP_MULTI_FIXED_SCALE.
#define STEPMAP_MULTI_FIXED_SCALE 4294967296.0
struct MultiShares {
    uvec4 sums[STEPMAP_MAX_STEP_MAPS / 2]; // map 2i: xy, map 2i + 1: zw
};

struct MultiPush {
    uvec4 mode;     // x = STEPMAP_MULTI_CLUSTERS or STEPMAP_MULTI_LIGHT, y = the light's map, z = maps, w =
                    // colour channels
    vec4 tangent;   // clusters: xyz = unit vector across the light's axis (grid frame), w unused
    vec4 bitangent; // xyz = axis x tangent
};

// Which of `clusters` sectors about the light's axis the voxel with grid coordinates p (dims
// `dims`) belongs to. The voxel centre relative to the grid's centre, in voxel units (exact:
// half-integers), is projected on tangent and bitangent; the angle about the axis is measured as a
// "diamond angle" in [0, 4) (no transcendental, so both sides round alike), turned by 0.37 so that
// no sector edge lies along a symmetry plane of the grid. A voxel on the axis is in cluster 0.
SHADER_INLINE int sourceCluster(ivec3 p, ivec3 dims, vec3 tangent, vec3 bitangent, int clusters) {
    if (clusters <= 1) return 0;
    PRECISE vec3 d = (vec3(p) + 0.5f) - vec3(dims) * 0.5f;
    PRECISE float u = (d.x * tangent.x + d.y * tangent.y) + d.z * tangent.z;
    PRECISE float v = (d.x * bitangent.x + d.y * bitangent.y) + d.z * bitangent.z;
    PRECISE float s = abs(u) + abs(v);
    if (!(s > 0.0f)) return 0;
    PRECISE float angle;
    if (v >= 0.0f)
        angle = u >= 0.0f ? v / s : 2.0f - v / s;
    else
        angle = u < 0.0f ? 2.0f - v / s : 4.0f + v / s;
    angle = angle + 0.37f;
    if (angle >= 4.0f) angle = angle - 4.0f;
    PRECISE float scaled = angle * (float(clusters) * 0.25f);
    return min(int(scaled), clusters - 1);
}

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::MultiShares) == 16 * STEPMAP_MAX_STEP_MAPS / 2);
static_assert(sizeof(stepmap::shader::MultiPush) == 48);
#endif

#endif
