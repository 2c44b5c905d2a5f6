// The GPU buffers the passes share. Created by the renderer, sized for one grid and one mesh.
#pragma once

#include <cstdint>

#include "gpu/context.h"
#include "gpu/resources.h"
#include "fluence_shared.h"
#include "stepmap_shared.h"

namespace stepmap::passes {

struct FrameResources {
    // Host-written parameters.
    gpu::Buffer gridParams;       // GridParams (uniform)
    shader::GridParams grid{};    // host copy of gridParams
    gpu::Buffer lightList;        // LightList (uniform, light_shared.h): the lights in the object's frame
    // Mesh, welded for voxelization and shading.
    gpu::Buffer weldedPositions;  // vec4 per welded vertex
    gpu::Buffer weldedIndices;    // 3 uints per triangle, into weldedPositions
    uint32_t triangleCount = 0;
    uint32_t weldedVertexCount = 0;
    // Mesh, as drawn.
    gpu::Buffer drawPositions;    // vec3 per render vertex
    gpu::Buffer drawNormals;      // vec3 per render vertex
    gpu::Buffer drawWeldIds;      // uint per render vertex: its welded vertex
    gpu::Buffer drawIndices;      // uint32 indices
    gpu::Buffer drawRadiance;     // vec4 per render vertex: its welded vertex's vertexRadiance (a vertex attribute)
    uint32_t drawFirstIndex = 0;  // the draw's triangles: drawIndexCount indices from here (passes/draw_levels.h)
    uint32_t drawIndexCount = 0;
    uint32_t drawVertexCount = 0;
    // Render vertex i is welded vertex i for every i (a mesh without seams or repeated positions):
    // the draw then reads vertexRadiance itself, and drawRadiance is neither filled nor used.
    bool drawVerticesAreWelded = false;
    // Voxel grid.
    gpu::Buffer columnBits;       // solid parity bits, dims.w words per (x, y) column
    gpu::Buffer raysX, raysY;     // open meshes: parity along x per (y, z), along y per (z, x)
    gpu::Buffer rayTriangles;     // voxelize: per ray axis the triangles that may cross a ray
    gpu::Buffer flags;            // uint per voxel: STEPMAP_FLAG_SOLID | STEPMAP_FLAG_SURFACE
    gpu::Buffer surfaceBits;      // surface voxels as bits, laid out like columnBits
    gpu::Buffer density;          // heterogeneous density samples (a dummy when homogeneous)
    gpu::Buffer cost;             // per voxel and channel step cost per unit (heterogeneous only)
    gpu::Buffer accum;            // 2 uint64 per voxel: eq. (2) sums (lambert, area) as fixed point
    gpu::Buffer sourceDepth;      // a, eq. (1), per voxel
    gpu::Buffer stepMap;          // w, per voxel and channel
    gpu::Buffer radiance;         // exp(-w), per voxel and channel; sign bit set off the surface (STEPMAP_RADIANCE_NOT_SURFACE)
    gpu::Buffer control;          // PropagateControl (host-visible)
    gpu::Buffer propagateWork;    // propagation bricks: state, solid masks, two work lists (stepmap_shared.h)
    VkBufferView stepMapTexels = VK_NULL_HANDLE; // stepMap as an r32f texel buffer (propagate reads through it)
    VkBufferView costTexels = VK_NULL_HANDLE;    // cost as an r32f texel buffer
    VkBufferView flagTexels = VK_NULL_HANDLE;    // flags as an r32ui texel buffer
    VkBufferView radianceTexels = VK_NULL_HANDLE; // radiance as an r32f texel buffer (shade reads through it)
    VkBufferView positionTexels = VK_NULL_HANDLE; // weldedPositions as an rgba32f texel buffer (voxelize and light read through it)
    VkBufferView indexTexels = VK_NULL_HANDLE;    // weldedIndices as an r32ui texel buffer
    VkBufferView surfaceBitTexels = VK_NULL_HANDLE; // surfaceBits as an r32ui texel buffer (light reads through it)
    VkBufferView fluenceMatrixTexels = VK_NULL_HANDLE; // fluenceMatrix as an rgba32f texel buffer (the fluence steps read through it)
    VkBufferView fluencePhiTexels = VK_NULL_HANDLE;    // fluencePhi as an r32f texel buffer
    VkBufferView fluenceRhsTexels = VK_NULL_HANDLE;    // fluenceRhs as an r32f texel buffer
    gpu::Buffer softStepMap;      // soft-min propagation only: s per voxel and channel (else a dummy)
    gpu::Buffer softminControl;   // soft-min propagation only: SoftminControl (host-visible)
    bool softmin = false;         // the radiance pass reads softStepMap instead of stepMap
    // Several step maps (passes/multi.h): stepMap holds stepMaps * channels planes, map-major.
    uint32_t stepMaps = 1;
    bool perLightMaps = false;    // one map per light (else clusters of one light's sources)
    gpu::Buffer mapSources;       // several maps: a per map and voxel (else a dummy)
    gpu::Buffer mapAccum;         // per-light maps: one light's eq. (2) sums, as accum (else a dummy)
    gpu::Buffer mapLights;        // per-light maps: one LightList per light, multiLightStride apart (host-visible)
    gpu::Buffer multiShares;      // MultiShares: the clusters' share sums (host-visible; always made, radiance binds it)
    // The fluence method only (passes/fluence.h; else 16-byte dummies).
    bool fluence = false;
    gpu::Buffer fluenceParams;    // FluenceParams (uniform, host-visible)
    shader::FluenceParams fluenceHost{}; // host copy of fluenceParams
    gpu::Buffer fluenceSource;    // P per voxel and channel, uint64 fixed point
    gpu::Buffer fluenceMatrix;    // vec4 per cell of every multigrid level and channel
    gpu::Buffer fluencePhi;       // float per cell of every level and channel; level 0 is the fluence
    gpu::Buffer fluenceRhs;       // float per cell of every level and channel
    gpu::Buffer fluenceControl;   // FluenceControl (host-visible)
    gpu::Buffer fluencePartials;  // vec2 per workgroup of the norm
    gpu::Buffer fluenceShadow;    // float per light (up to STEPMAP_MAX_LIGHTS) and voxel: a surface voxel's self-shadow march, then as many chords
    gpu::Buffer fluenceLightDepth; // float per light (up to STEPMAP_MAX_LIGHTS) and voxel: the light-depth volume (single scattering)
    gpu::Buffer weldedNormalRefs; // per welded vertex its render vertices (shade_fluence.comp's normalRefs)
    gpu::Buffer vertexRadiance;   // vec4 per welded vertex
    gpu::Buffer voxelCounters;    // GridCounters: x = solid, y = surface (voxelize)
    gpu::Buffer sourceCounters;   // GridCounters: z = sources (light)
    gpu::Buffer shadeCounters;    // GridCounters: w = unshaded vertices (shade)
    bool heterogeneous = false;
    bool robustVoxelization = false; // open mesh: vote of parity along x, y and z
    uint32_t channels = 1;

    uint32_t stepMapPlanes() const { return channels * stepMaps; }
    uint32_t voxelCount() const { return uint32_t(grid.dims.x) * uint32_t(grid.dims.y) * uint32_t(grid.dims.z); }
};

} // namespace stepmap::passes
