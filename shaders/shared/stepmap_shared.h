// Layouts shared by the shaders and the C++ passes: written once, checked with static_assert.
// All members are vec4-sized so std140/std430 and C++ agree without padding rules.
#ifndef STEPMAP_SHARED_H
#define STEPMAP_SHARED_H

#include "density_shared.h"
#include "glsl_cpp.h"

SHADER_NS_BEGIN

// Workgroup sizes, used by the shaders' local_size and by dispatchThreads on the C++ side.
#define STEPMAP_WG_LINEAR 64     // one thread per triangle, voxel or vertex
#define STEPMAP_VOXELIZE_TRIANGLES_PER_THREAD 2 // voxelize_columns.comp's listing step
#define STEPMAP_WG_BRICKS 8      // propagate: one thread per 4x4x4 brick (and channel); lavapipe runs 8 lanes at once
#define STEPMAP_BRICK 4          // voxels per brick edge (propagate_bricks.comp is written for 4)

// The light pass sums eq. (2)'s terms per voxel as 64-bit fixed point (two uints with carry), in
// units of 2^-40 of a voxel face's area: fine enough that a single small or grazing triangle's
// term keeps about 1e-7 of its value, with headroom for triangles thousands of voxels large.
#define STEPMAP_LIGHT_FIXED_SCALE 1099511627776.0

// Voxel flag bits (voxel flags buffer, one uint per voxel).
#define STEPMAP_FLAG_SOLID 1u
#define STEPMAP_FLAG_SURFACE 2u

// The radiance grid (voxel radiance buffer) holds I(v) >= 0 for every voxel, with the sign bit
// set on the voxels that are not surface voxels (-0.0 where I(v) = 0). The shade pass, which
// reads only surface voxels, then needs one load per voxel instead of a flag and a radiance;
// Renderer::readGrid returns the magnitudes.
#define STEPMAP_RADIANCE_NOT_SURFACE 0x80000000u

// Per-frame grid and light parameters (uniform buffer "grid").
struct GridParams {
    ivec4 dims;    // xyz voxels per axis, w = uint words per z column in the solid bit mask
    vec4 origin;   // xyz grid origin (object frame), w = voxel size h
    vec4 steps;    // x, y, z = the 26-neighbour step lengths h, h*sqrt2, h*sqrt3; w = 1 / h
    vec4 light;    // xyz = direction the light travels (object frame, unit), w = transmittance T
    vec4 medium;   // x = cutoff depth (-ln cutoff radiance, +inf when off), yzw = homogeneous cost per unit, RGB
    ivec4 counts;  // x = triangles, y = welded vertices, z = channels (1 or 3), w = 1 if heterogeneous
    vec4 densityMin;  // heterogeneous: xyz = density box min (object frame), w unused
    vec4 densityMax;  // xyz = density box max
    ivec4 densityDims; // xyz = density samples per axis
    DensityWarp densityWarp; // heterogeneous: from a deformed voxel back to the rest pose (density_shared.h)
};

// Propagation control block (host-visible). The step map is relaxed brick by brick: a round
// visits the bricks on one work list (list[round % 2]) and appends to the other the bricks whose
// inputs it changed. The last workgroup of a round empties the list it consumed, so once a round
// appends nothing every later round dispatches no workgroups.
struct PropagateControl {
    uvec4 list0;   // xyz = indirect dispatch arguments (workgroups, 1, 1) of work list 0, w = bricks on it
    uvec4 list1;   // the same for work list 1
    uvec4 state;   // x = rounds run, y = workgroups finished in the current round, z = brick visits, w unused
};

// The propagation work buffer (uints), for bricks per channel B and channels C:
//   [0, B*C)            state per (channel, brick): bit 0 = on a work list, bit 1 = has solid voxels
//   [B*C, B*C + 2B)     solid voxel mask per brick (uvec2: bit x + 4y + 16z of the brick's voxels)
//   then work list 0 and work list 1, B*C entries each (channel * B + brick)
#define STEPMAP_BRICK_QUEUED 1u
#define STEPMAP_BRICK_SOLID 2u

// Statistics the passes count on the GPU.
struct GridCounters {
    uvec4 voxels;  // x = solid voxels, y = surface voxels, z = surface voxels that are sources, w = unshaded vertices
};

struct PropagatePush {
    uvec4 value;   // x = round (its work list is x % 2), y = voxel count, z = bricks per channel, w = channels
};

// voxelize_columns: which way the parity rays run. The shader sees coordinates with that axis
// last: along x (y, z, x), along y (z, x, y), along z (x, y, z); a ray's bits are stored as a
// column of `words` uints per (u, v), u fastest. Open meshes vote over all three axes.
struct VoxelizePush {
    uvec4 axis;    // x = 0, 1, 2 for rays along x, y, z; y = words per ray; zw unused
};

// shade_draw: the number of render vertices to give their welded vertex's radiance.
struct ShadeDrawPush {
    uvec4 count;   // x = render vertices; yzw unused
};

// voxelize_columns: the head of one ray axis's part of the rayTriangles buffer; the list of
// triangles that may cross a ray (one uint each) follows it.
struct RayTriangleHeader {
    uvec4 value;   // xyz = workgroup counts of the indirect dispatch over the list, w = the list's length
};

SHADER_NS_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::shader::GridParams) == 17 * 16);
static_assert(sizeof(stepmap::shader::PropagateControl) == 48);
static_assert(sizeof(stepmap::shader::GridCounters) == 16);
static_assert(sizeof(stepmap::shader::PropagatePush) == 16);
static_assert(sizeof(stepmap::shader::VoxelizePush) == 16);
static_assert(sizeof(stepmap::shader::RayTriangleHeader) == 16);
static_assert(sizeof(stepmap::shader::ShadeDrawPush) == 16);
#endif

#endif
