// Every resource of a frame, declared once: the host parameters, the GPU buffers (name, size rule,
// Vulkan usage, memory, texel view, what the host does with it) and the images. One name per
// resource: the C++ enumerator (Res::stepMap), the frame graph's resource name and the Vulkan
// debug name are the same word. The passes (passes/<pass>.cpp) name these in their declarations
// and get them back from RecordContext (passes/pass_graph.h); Renderer::Impl::createBuffers makes
// every buffer of the tables below, and the frame graph registers every row.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

#include "core/error.h"
#include "core/technique.h"
#include "gpu/context.h"
#include "gpu/resources.h"
#include "fluence_shared.h"
#include "stepmap_shared.h"
#include "screen_space_shared.h"
#include "thickness_shared.h"

namespace stepmap::passes {

// Host parameters: no GPU object and no barrier; touching one (FrameGraph::touch) reruns the
// passes that read it and everything after them. Renderer's setters touch them (docs/architecture.md).
#define STEPMAP_PARAMETERS(X)                                                                                         \
    X(geometry) /* the mesh, the grid, the object's transform */                                                      \
    X(light)    /* the lights and the transmittance */                                                                \
    X(medium)   /* the scattering and absorption coefficients, the density, the calibration */                       \
    X(cutoff)   /* the propagation's cutoff depth */                                                                  \
    X(view)     /* the camera */                                                                                      \
    X(look)     /* the draw's colour, specular, shininess, radiance-only view */                                      \
    X(deform)   /* a deforming mesh's time, deformer and pose */

// The grid's and the mesh's buffers, in creation order; FrameStats::bufferBytes is their total.
// Columns: name, bytes (from BufferSizes `s`), Vulkan usage, memory, texel view, host access.
// Buffers a scene does not use are 16-byte placeholders. The shorthands are frame_resources.cpp's.
// multiShares: the host zeroes it when it is made, as radiance binds it with a single map too.
#define STEPMAP_BUFFERS(X)                                                                                               \
    X(gridParams, sizeof(shader::GridParams), UB | SB, HostVisible, NoTexels, HostWritesAndReads)                      \
    X(lightList, sizeof(shader::LightList), UB, HostVisible, NoTexels, HostWrites)                                     \
    X(weldedPositions, s.weldedVertices * 16, SB | TB, DeviceLocal, RGBA32F, Uploaded)                                 \
    X(weldedIndices, s.litIndices * 4, SB | TB, DeviceLocal, R32UI, Uploaded)                                          \
    X(drawPositions, s.renderVertices * 12, VB | (s.deforming || s.thickness ? SB : 0), DeviceLocal, NoTexels,         \
      Uploaded)                                                                                                        \
    X(drawNormals, s.renderVertices * 12, VB | (s.deforming || s.nearSurfaceShade || s.thickness ? SB : 0),            \
      DeviceLocal, NoTexels, Uploaded)                                                                                 \
    X(drawWeldIds, s.renderVertices * 4, SB, DeviceLocal, NoTexels, Uploaded)                                          \
    X(drawIndices, s.drawIndices * 4, IB, DeviceLocal, NoTexels, Uploaded)                                             \
    X(drawRadiance, s.drawVerticesAreWelded ? 16 : s.renderVertices * 16, VB | SB, DeviceLocal, NoTexels, GpuOnly)     \
    X(columnBits, s.columnWords * 4, SB, DeviceLocal, NoTexels, GpuOnly)                                               \
    X(voxelFlags, s.voxels * 4, SB | TB, DeviceLocal, R32UI, GpuOnly)                                                  \
    X(surfaceBits, s.columnWords * 4, SB | TB, DeviceLocal, R32UI, GpuOnly)                                            \
    X(raysX, s.robust ? uint64_t(s.dims.y) * s.dims.z * ((s.dims.x + 31) / 32) * 4 : 16, SB, DeviceLocal, NoTexels,    \
      GpuOnly)                                                                                                         \
    X(raysY, s.robust ? uint64_t(s.dims.z) * s.dims.x * ((s.dims.y + 31) / 32) * 4 : 16, SB, DeviceLocal, NoTexels,    \
      GpuOnly)                                                                                                         \
    X(rayTriangles, s.rayTriangleBytes, SB | IND, DeviceLocal, NoTexels, GpuOnly)                                      \
    X(density, s.heterogeneous ? s.densitySamples * 4 : 16, SB, DeviceLocal, NoTexels, Uploaded)                       \
    X(stepCost, s.heterogeneous ? s.perChannel() : 16, SB | TB, DeviceLocal, R32F, GpuOnly)                            \
    X(lightSums, s.voxels * 16, SB, DeviceLocal, NoTexels, GpuOnly)                                                    \
    X(sourceDepth, s.voxels * 4, SB, DeviceLocal, NoTexels, GpuOnly)                                                   \
    X(stepMap, s.perChannel() * s.stepMaps, SB | TB, DeviceLocal, R32F, GpuOnly)                                       \
    X(voxelRadiance, s.perChannel(), SB | TB, DeviceLocal, R32F, GpuOnly)                                              \
    X(propagateControl, sizeof(shader::PropagateControl), SB | IND, HostVisible, NoTexels, HostReads)                  \
    X(propagateWork, s.propagateWorkWords * 4, SB, DeviceLocal, NoTexels, GpuOnly)                                     \
    X(softStepMap, s.softmin ? s.perChannel() : 16, SB | TD, DeviceLocal, NoTexels, GpuOnly)                           \
    X(softminControl, sizeof(shader::SoftminControl), SB | IND, HostVisible, NoTexels, HostReads)                      \
    X(mapSources, s.multiMaps ? s.voxels * 4 * s.stepMaps : 16, SB, DeviceLocal, NoTexels, GpuOnly)                    \
    X(mapLightSums, s.perLightMaps ? s.voxels * 16 : 16, SB | TD, DeviceLocal, NoTexels, GpuOnly)                      \
    X(mapLights, s.perLightMaps ? s.mapLightStride * s.stepMaps : 16, UB, HostVisible, NoTexels, HostWrites)           \
    X(multiShares, sizeof(shader::MultiShares), SB | TD, HostVisible, NoTexels, HostWritesAndReads)                    \
    X(fluenceParams, sizeof(shader::FluenceParams), UB, HostVisible, NoTexels, HostWrites)                             \
    X(fluenceSource, s.fluence ? fluenceSourceBytes(s.voxels, s.channels) : 16, SB | TD, DeviceLocal, NoTexels,        \
      GpuOnly)                                                                                                         \
    X(fluenceMatrix, s.fluence ? fluenceCellBytes(s.dims, s.channels, 16) : 16, SB | TB, DeviceLocal, RGBA32F, GpuOnly) \
    X(fluencePhi, s.fluence ? fluenceCellBytes(s.dims, s.channels, 4) : 16, SB | TB | TD, DeviceLocal, R32F, GpuOnly)  \
    X(fluenceRhs, s.fluence ? fluenceCellBytes(s.dims, s.channels, 4) : 16, SB | TB, DeviceLocal, R32F, GpuOnly)       \
    X(fluenceControl, sizeof(shader::FluenceControl), SB | IND | TD, HostVisible, NoTexels, HostReads)                 \
    X(fluenceShadow, s.fluence ? fluenceShadowBytes(s.voxels) : 16, SB, DeviceLocal, NoTexels, GpuOnly)                \
    X(fluenceLightDepth, s.fluence && s.singleScattering ? fluenceLightDepthBytes(s.voxels) : 16, SB | TS, DeviceLocal, \
      NoTexels, GpuOnly)                                                                                               \
    X(weldedNormalRefs, s.nearSurfaceShade ? (s.weldedVertices + 1 + s.renderVertices) * 4 : 16, SB, DeviceLocal,      \
      NoTexels, Uploaded)                                                                                              \
    X(fluencePartials, s.fluence ? fluencePartialsBytes(s.voxels, s.channels) : 16, SB, DeviceLocal, NoTexels,         \
      GpuOnly)                                                                                                         \
    X(vertexRadiance, s.weldedVertices * 16, SB | VB, DeviceLocal, NoTexels, GpuOnly)                                  \
    X(voxelCounters, 16, SB, HostVisible, NoTexels, HostReads)                                                         \
    X(sourceCounters, 16, SB, HostVisible, NoTexels, HostReads)                                                        \
    X(shadeCounters, 16, SB, HostVisible, NoTexels, HostReads)

// The other buffers, not in FrameStats::bufferBytes: the draw's parameters, the image's readback
// the deform pass's own (0 bytes: not made, for a mesh that does not deform) and the thickness
// technique's (not made for the other techniques).
#define STEPMAP_OTHER_BUFFERS(X)                                                                                        \
    X(drawParams, sizeof(shader::DrawParams), UB, HostVisible, NoTexels, HostWrites)                                  \
    X(readback, s.imagePixels * 8, 0, HostVisible, NoTexels, HostReads)                                               \
    X(deformParams, s.deforming ? sizeof(shader::DeformParams) : 0, UB, HostVisible, NoTexels, HostWrites)            \
    X(deformRestPositions, s.deforming ? s.weldedVertices * 16 : 0, SB | TB, DeviceLocal, RGBA32F, Uploaded)          \
    X(deformRestNormals, s.deforming ? s.renderVertices * 16 : 0, SB | TB, DeviceLocal, RGBA32F, Uploaded)            \
    X(deformSkins, !s.deforming ? 0 : s.skinned ? s.weldedVertices * sizeof(shader::Skin) : 16, SB, DeviceLocal,      \
      NoTexels, Uploaded)                                                                                             \
    X(deformJointMatrices, !s.deforming ? 0 : s.skinned ? std::max<uint64_t>(s.joints, 1) * 64 : 64, SB, HostVisible, \
      NoTexels, HostWrites)                                                                                           \
    X(deformMorphWeights, s.deforming ? std::max<uint64_t>(s.morphTargets, 1) * 4 : 0, SB, HostVisible, NoTexels,     \
      HostWrites)                                                                                                     \
    X(deformPositionDeltas, s.deforming ? std::max<uint64_t>(s.morphTargets * s.weldedVertices * 16, 16) : 0, SB,     \
      DeviceLocal, NoTexels, Uploaded)                                                                                \
    X(deformNormalDeltas, s.deforming ? std::max<uint64_t>(s.morphTargets * s.renderVertices * 16, 16) : 0, SB,       \
      DeviceLocal, NoTexels, Uploaded)                                                                                \
    X(deformBounds, s.deforming ? sizeof(shader::DeformBounds) : 0, SB, HostVisible, NoTexels, HostReads)            \
    X(thicknessParams, s.thickness ? sizeof(shader::ThicknessParams) : 0, UB, HostVisible, NoTexels, HostWrites)      \
    X(lightDepthMaps, s.thickness ? s.lightDepthMapBytes : 0, SB | TD | TS, DeviceLocal, NoTexels, GpuOnly)           \
    X(screenSpaceParams, s.screenSpace ? sizeof(shader::ScreenSpaceParams) : 0, UB, HostVisible, NoTexels, HostWrites) \
    X(screenSpaceRows, s.screenSpace ? s.imagePixels * 16 : 0, SB, DeviceLocal, NoTexels, GpuOnly)

// The draw's targets (passes::createDrawTargets makes them; colourMsaa only with MSAA).
#define STEPMAP_IMAGES(X)                                                                                             \
    X(colour)     /* the single-sampled result, which the readback copies */                                          \
    X(colourMsaa) /* the multisampled colour, resolved into colour */                                                 \
    X(depth)

// A resource of the frame; its value is its index in the frame graph (registerFrameResources).
enum class Res : uint16_t {
#define STEPMAP_RESOURCE_ENUMERATOR(name, ...) name,
    STEPMAP_PARAMETERS(STEPMAP_RESOURCE_ENUMERATOR) STEPMAP_BUFFERS(STEPMAP_RESOURCE_ENUMERATOR)
        STEPMAP_OTHER_BUFFERS(STEPMAP_RESOURCE_ENUMERATOR) STEPMAP_IMAGES(STEPMAP_RESOURCE_ENUMERATOR)
#undef STEPMAP_RESOURCE_ENUMERATOR
};

enum class ResKind : uint8_t { Parameter, Buffer, Image };
// What the host does with a buffer: nothing, a staged upload before the frames that read it
// (graph: imported, last written by a transfer), writes to its mapped memory (imported), reads after
// the frame (FrameGraph::markHostRead), or both of the last.
enum class HostAccess : uint8_t { GpuOnly, Uploaded, HostWrites, HostReads, HostWritesAndReads };

inline constexpr size_t kResourceCount = size_t(Res::depth) + 1;

const char* resourceName(Res r);
ResKind resourceKind(Res r);
HostAccess hostAccess(Res r);

// What the buffers' sizes depend on: the grid, the mesh, the scene's options and the device.
struct BufferSizes {
    uint64_t voxels = 0;
    uint64_t columnWords = 0; // dims.x * dims.y * ceil(dims.z / 32)
    glm::ivec3 dims{0};
    uint32_t channels = 1;
    uint32_t stepMaps = 1;
    uint64_t weldedVertices = 0, renderVertices = 0;
    uint64_t litIndices = 0;  // the triangles voxelize and light read (passes/lit_mesh.h), 3 per triangle
    uint64_t drawIndices = 0; // every level the draw may take (passes/draw_levels.h)
    uint64_t densitySamples = 0;
    uint64_t imagePixels = 0;
    uint64_t rayTriangleBytes = 0;   // rayTriangleAxisBytes * rayAxisCount (passes/voxelize.h)
    uint64_t propagateWorkWords = 0; // passes/propagate.h
    uint64_t mapLightStride = 0;     // multiLightStride (passes/multi.h)
    uint64_t joints = 0, morphTargets = 0;
    bool heterogeneous = false, robust = false, softmin = false, multiMaps = false, perLightMaps = false;
    bool fluence = false, singleScattering = false, nearSurfaceShade = false, drawVerticesAreWelded = false;
    bool deforming = false, skinned = false; // a deform pass; its mesh a glTF skin or morph (else procedural)
    bool thickness = false;                  // the light depth maps: the thickness and screen-space techniques (passes/thickness.h)
    bool screenSpace = false;                // the screen-space technique's blur (passes/screen_space.h)
    uint64_t lightDepthMapBytes = 0;         // its maps (lightDepthMapBytes in passes/thickness.h)
    uint64_t perChannel() const { return voxels * 4 * channels; }
};

struct BufferRule {
    uint64_t bytes = 0; // 0: not made
    VkBufferUsageFlags usage = 0;
    gpu::MemoryKind memory = gpu::MemoryKind::DeviceLocal;
    VkFormat texelFormat = VK_FORMAT_UNDEFINED; // a storage texel view of the whole buffer, or none
    bool countedInBufferBytes = false;
};
// The row of buffer `r` for `sizes`.
BufferRule bufferRule(Res r, const BufferSizes& sizes);

// The frame's scalars that are not resources: counts, the options the passes were made for, and the
// host copies of two uniform blocks. Record code reads them through RecordContext::info().
struct FrameInfo {
    shader::GridParams grid{};            // host copy of gridParams (the deform pass moves its origin on the GPU)
    shader::FluenceParams fluenceHost{};  // host copy of fluenceParams (the fluence method only)
    uint32_t triangleCount = 0;           // the lit mesh's
    uint32_t weldedVertexCount = 0;
    uint32_t drawFirstIndex = 0;          // the draw's triangles: drawIndexCount indices from here (passes/draw_levels.h)
    uint32_t drawIndexCount = 0;
    uint32_t drawVertexCount = 0;
    // Render vertex i is welded vertex i for every i (a mesh without seams or repeated positions):
    // the draw then reads vertexRadiance itself, and drawRadiance is neither filled nor used.
    bool drawVerticesAreWelded = false;
    bool softmin = false;            // the radiance pass reads softStepMap instead of stepMap
    // Several step maps (passes/multi.h): stepMap holds stepMaps * channels planes, map-major.
    uint32_t stepMaps = 1;
    bool perLightMaps = false;       // one map per light (else clusters of one light's sources)
    bool fluence = false;            // the fluence method (passes/fluence.h)
    bool heterogeneous = false;
    bool robustVoxelization = false; // open mesh: vote of parity along x, y and z
    uint32_t channels = 1;
    bool skinned = false;            // the deform pass: a glTF skin or morph (else a procedural deformer)
    uint32_t jointCount = 0, morphTargets = 0;
    Technique technique = Technique::Voxel; // which passes the graph has (core/technique.h)
    uint32_t thicknessLights = 0;           // the thickness technique: the lights, one depth map each

    uint32_t stepMapPlanes() const { return channels * stepMaps; }
    uint32_t voxelCount() const { return uint32_t(grid.dims.x) * uint32_t(grid.dims.y) * uint32_t(grid.dims.z); }
};

// The frame's GPU objects, indexed by Res: a buffer (and its texel view) per buffer row, the draw's
// images (owned by passes::DrawTargets; copies of the handles), and the scalars.
struct FrameResources {
    FrameInfo info;
    std::array<gpu::Buffer, kResourceCount> buffers{};
    std::array<VkBufferView, kResourceCount> texelViews{};
    std::array<gpu::Image, kResourceCount> images{};
    std::array<VkImageAspectFlags, kResourceCount> imageAspects{};

    gpu::Buffer& buffer(Res r) { return buffers[size_t(r)]; }
    const gpu::Buffer& buffer(Res r) const { return buffers[size_t(r)]; }
    VkBufferView texels(Res r) const { return texelViews[size_t(r)]; }
};

// Makes every buffer of both tables for `sizes` (named after its row) and its texel view; returns
// the total of the counted ones (FrameStats::bufferBytes). Checks first that every texel view fits
// the device's limit, with a message that names what is too large. On failure nothing is left:
// the buffers made so far are freed, and the Error names the one that could not be made.
Expected<uint64_t> createFrameBuffers(const gpu::Context& ctx, const BufferSizes& sizes, FrameResources& r);
void destroyFrameBuffers(const gpu::Context& ctx, FrameResources& r);
// The texel-view limit check alone: each view must hold no more elements than the device's texel
// buffers can (maxTexelBufferElements), the deform pass's rest normals (one per render vertex) too.
Status checkTexelViewLimits(const gpu::Context& ctx, const BufferSizes& sizes);

} // namespace stepmap::passes
