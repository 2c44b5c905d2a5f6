// propagate (eq. 3), one round: one thread per (channel, brick) on this round's work list (a
// "channel" is one step map plane: a colour channel, or with several step maps a map's channel). The
// thread loads its 4x4x4 brick and the one-voxel halo around it into registers, relaxes the brick
// to local convergence with Gauss-Seidel sweeps, forwards then backwards,
//     w(v) = min(w(v), w(u) + cost(v) * R(u, v))  over the 26 neighbours u that spread (w < cutoff),
// writes back what decreased, and puts on the next work list every neighbouring brick next to a
// voxel whose spread value decreased. Rounds repeat until a round puts nothing on the list: then
// no relaxation anywhere can lower any w, which makes w the exact multi-source shortest path that
// Dijkstra computes (every value written is the length of a real path, and float rounding is
// monotone). Values only decrease, so reading a halo another thread is lowering is harmless:
// that thread re-queues this brick.
//
// propagate_bricks_rgb.comp defines STEPMAP_RGB_BRICKS first: a work item is then a (map, brick)
// and relaxes the voxels' three colour channels together as vec3 (gen_brick_relax.py,
// brick_rgb_*.glsl), one visit and one work-list entry for all three.
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_BRICKS) in;
layout(constant_id = 0) const bool HETEROGENEOUS = false;
// A brick still changing after this many forward + backward sweep pairs goes back on the list
// instead (bounded work per visit; local convergence usually takes one or two).
layout(constant_id = 1) const int MAX_SWEEP_PAIRS = 4;

layout(std140, binding = 0) uniform GridBlock { GridParams grid; };
layout(std430, binding = 1) coherent buffer Work { uint work[]; };
layout(std430, binding = 2) coherent buffer Control { PropagateControl control; };
// stepMap and cost as r32f texel buffers: on lavapipe a texel fetch is one vector gather, an SSBO
// access a loop over the lanes.
layout(binding = 3, r32f) uniform coherent imageBuffer stepMapTexels;
layout(binding = 4, r32f) uniform readonly imageBuffer costTexels;
layout(push_constant) uniform Push { PropagatePush push; };

#include "propagate_bricks.glsl"


#define INF uintBitsToFloat(0x7f800000u)

float cutoff;
uint base;          // this step map's first voxel in stepMap
uint costBase;      // its colour channel's first voxel in cost
#ifdef STEPMAP_RGB_BRICKS
uint plane;         // voxels per colour plane
vec3 uniformCost;   // homogeneous: the channels' cost per unit
#define VALUE vec3

vec3 ownCost(uint index) {
    if (!HETEROGENEOUS) return uniformCost;
    int i = int(index);
    return vec3(imageLoad(costTexels, i).x, imageLoad(costTexels, int(plane) + i).x, imageLoad(costTexels, int(2u * plane) + i).x);
}
vec3 ownW(uint index) {
    int i = int(base + index);
    return vec3(imageLoad(stepMapTexels, i).x, imageLoad(stepMapTexels, i + int(plane)).x, imageLoad(stepMapTexels, i + int(2u * plane)).x);
}
void storeW(uint index, vec3 value) {
    int i = int(base + index);
    imageStore(stepMapTexels, i, vec4(value.x));
    imageStore(stepMapTexels, i + int(plane), vec4(value.y));
    imageStore(stepMapTexels, i + int(2u * plane), vec4(value.z));
}
vec3 spreadAt(uint index, bool valid) {
    vec3 value = ownW(index);
    return valid ? mix(vec3(INF), value, lessThan(value, vec3(cutoff))) : vec3(INF);
}
#else
float uniformCost;  // homogeneous: this channel's cost per unit
#define VALUE float

float ownCost(uint index) { return HETEROGENEOUS ? imageLoad(costTexels, int(costBase + index)).x : uniformCost; }
float ownW(uint index) { return imageLoad(stepMapTexels, int(base + index)).x; }
void storeW(uint index, float value) { imageStore(stepMapTexels, int(base + index), vec4(value)); }

// What voxel `index` spreads: its w below the cutoff, else +inf (also outside the grid).
float spreadAt(uint index, bool valid) {
    float value = imageLoad(stepMapTexels, int(base + index)).x;
    return valid && value < cutoff ? value : INF;
}
#endif

// Queue (channel, brick) `item` for the round that reads work list `list`, unless it is queued
// already or has no solid voxel.
void activate(uint list, uint item) {
    uint old = atomicOr(work[item], STEPMAP_BRICK_QUEUED);
    if ((old & (STEPMAP_BRICK_QUEUED | STEPMAP_BRICK_SOLID)) == STEPMAP_BRICK_SOLID) appendToList(list, item);
}

void visit(uint item, uint nextList) {
    uint channel = item / brickCount();
    uint brick = item - channel * brickCount();
    // Off the list before reading anything: a neighbour that lowers our halo from now on queues us again.
    atomicAnd(work[item], ~STEPMAP_BRICK_QUEUED);
    memoryBarrierBuffer();

    ivec3 dims = grid.dims.xyz;
    ivec3 bricks = brickDims(dims);
    ivec3 b = ivec3(int(brick) % bricks.x, (int(brick) / bricks.x) % bricks.y, int(brick) / (bricks.x * bricks.y));
    ivec3 origin = b * STEPMAP_BRICK;
    uvec2 solidMask = uvec2(work[maskOffset() + 2u * brick], work[maskOffset() + 2u * brick + 1u]);
    // Several step maps (multi_shared.h) are maps x colour channels planes, map-major; the cost
    // depends only on the colour channel.
#ifdef STEPMAP_RGB_BRICKS
    // `channel` is the step map; its three colour planes follow each other.
    plane = push.value.y;
    base = channel * 3u * plane;
    costBase = 0u;
    uniformCost = grid.medium.yzw;
#include "brick_rgb_load.glsl"
#else
    uint colour = channel % uint(grid.counts.z);
    base = channel * push.value.y;
    costBase = colour * push.value.y;
    uniformCost = colour == 0u ? grid.medium.y : (colour == 1u ? grid.medium.z : grid.medium.w);
#include "brick_load.glsl"
#endif

    uvec2 lowered = uvec2(0u);   // own voxels whose w decreased (written back)
    uvec2 spreading = uvec2(0u); // own voxels whose spread value decreased (their neighbours may follow)
    bool settled = false;
    for (int pair = 0; pair < MAX_SWEEP_PAIRS && !settled; ++pair) {
        bool sweepChanged = false;
#ifdef STEPMAP_RGB_BRICKS
#include "brick_rgb_forward.glsl"
        sweepChanged = false;
#include "brick_rgb_backward.glsl"
#else
#include "brick_forward.glsl"
        sweepChanged = false;
#include "brick_backward.glsl"
#endif
        // A sweep that relaxed every voxel against all its neighbours and changed nothing: local fixpoint.
        settled = !sweepChanged;
    }

#ifdef STEPMAP_RGB_BRICKS
#include "brick_rgb_changes.glsl"
#include "brick_rgb_store.glsl"
#else
#include "brick_changes.glsl"
#include "brick_store.glsl"
#endif
    memoryBarrierBuffer();

    // The bricks to queue, as bits (dx + 1) + 3 (dy + 1) + 9 (dz + 1); bit 13 is this brick.
    uint queue = settled ? 0u : 1u << 13;
    // For homogeneous media every step costs at least cost * h; a heterogeneous voxel may cost 0.
    precise VALUE lowerStep = HETEROGENEOUS ? VALUE(0.0) : uniformCost * grid.steps.x;
#ifdef STEPMAP_RGB_BRICKS
#include "brick_rgb_activate.glsl"
#else
#include "brick_activate.glsl"
#endif
    // Not beyond the grid's bricks.
    if (b.x == 0) queue &= ~0x01249249u;             // dx = -1: bits 0, 3, 6, ..., 24
    if (b.x == bricks.x - 1) queue &= ~0x04924924u;  // dx = +1: bits 2, 5, ..., 26
    if (b.y == 0) queue &= ~0x001c0e07u;             // dy = -1
    if (b.y == bricks.y - 1) queue &= ~0x070381c0u;  // dy = +1
    if (b.z == 0) queue &= ~0x000001ffu;             // dz = -1
    if (b.z == bricks.z - 1) queue &= ~0x07fc0000u;  // dz = +1
    // One loop over the set bits: on lavapipe every memory access costs a pass over all lanes,
    // whether or not a lane needs it, so the atomics run as often as the busiest lane needs.
    while (queue != 0u) {
        int k = findLSB(queue);
        queue &= queue - 1u;
        ivec3 n = b + ivec3(k % 3, (k / 3) % 3, k / 9) - 1;
        activate(nextList, channel * brickCount() + uint(n.x + bricks.x * (n.y + bricks.y * n.z)));
    }
}

void main() {
    uint list = push.value.x & 1u;
    uint count = list == 0u ? control.list0.w : control.list1.w;
    cutoff = grid.medium.x;
    uint item = gl_GlobalInvocationID.x;
    if (item < count) visit(work[listOffset(list) + item], 1u - list);

    // The last workgroup to finish closes the round: it empties the list this round consumed
    // (every thread has read it) and sizes the dispatch of the one it filled.
    memoryBarrierBuffer();
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        uint first = gl_WorkGroupID.x * uint(STEPMAP_WG_BRICKS);
        atomicAdd(control.state.z, min(count - min(count, first), uint(STEPMAP_WG_BRICKS)));
        uint finished = atomicAdd(control.state.y, 1u) + 1u;
        if (finished == gl_NumWorkGroups.x) {
            memoryBarrierBuffer();
            control.state.y = 0u;
            control.state.x += 1u;
            if (list == 0u) {
                control.list0 = uvec4(0u, 1u, 1u, 0u);
                control.list1.x = listWorkgroups(control.list1.w);
            } else {
                control.list1 = uvec4(0u, 1u, 1u, 0u);
                control.list0.x = listWorkgroups(control.list0.w);
            }
        }
    }
}
