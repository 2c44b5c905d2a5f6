// draw (graphics): the mesh with its per-vertex subsurface radiance times the material colour,
// plus a plain specular reflection (draw.vert, draw.frag). Depth tested; MSAA optional.
// Reads: drawParams, draw mesh buffers (drawRadiance among them, from shade). Writes: the colour (and depth) target,
// within the frame's draw area only (chooseDrawArea): the rest of the colour image keeps the background
// an earlier frame cleared it to.
#pragma once

#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "core/mesh.h"
#include "gpu/context.h"
#include "gpu/resources.h"
#include "passes/frame_resources.h"
#include "passes/pass_graph.h"
#include "draw_shared.h"

namespace stepmap::passes {

struct DrawTargets {
    gpu::Image colour;      // single-sampled result (resolve target when MSAA is on)
    gpu::Image colourMsaa;  // multisampled colour, only when samples > 1
    gpu::Image depth;
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
};

// The lights the draw's lighting (draw_lighting.glsl) is compiled for (its specialisation
// constants, draw_shared.h): their number and their types, 2 bits each. lavapipe runs every branch
// of a shader, masked, so the general shader's loop over a uniform number of lights of any type
// made the draw about three times slower than one unrolled for the scene's lights. `count` -1 is
// the general shader.
struct DrawLights {
    int32_t count = -1;
    uint32_t types = 0;
    // The material's shininess as a whole-number exponent (STEPMAP_DRAW_SPEC_SHININESS), or 0 for
    // the general pow of the uniform shininess.
    int32_t shininess = 0;
    // Where the lighting is evaluated: false, at every pixel (draw.vert + draw.frag, from the
    // interpolated radiance, normal and position); true, at every vertex (draw_vertex_lit.vert +
    // .frag, the colour interpolated, as the paper draws its per-vertex colours: faster on
    // lavapipe, softer highlights on a coarse mesh). RenderOptions::vertexLighting.
    bool perVertex = false;
    // The screen-space technique's draw (STEPMAP_DRAW_SPEC_DEPTH_ALPHA): linear colour and the
    // eye distance in alpha, lit per pixel (perVertex must be false).
    bool depthInAlpha = false;
    bool operator==(const DrawLights&) const = default;
};

// The specialisation for the lights of `params` (lightCount, and each light's type in lightPlace[].w)
// and its shininess (material.w) when that is a whole number from 1 to STEPMAP_DRAW_MAX_SPEC_SHININESS.
DrawLights drawLightsOf(const shader::DrawParams& params);

struct DrawPipelineVariant {
    DrawLights lights;
    VkPipeline pipeline = VK_NULL_HANDLE;
};

struct DrawPass {
    VkPipeline pipeline = VK_NULL_HANDLE; // the variant useDrawLights chose last
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VkFormat colourFormat = VK_FORMAT_UNDEFINED;
    VkFormat depthFormat = VK_FORMAT_UNDEFINED;
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    std::vector<DrawPipelineVariant> variants; // one per light setup met so far, kept until destroyDrawPass
};

// Back-face culling halves the triangles lavapipe rasterizes, but is only invisible for a closed,
// consistently wound mesh (Mesh::outwardClosed) seen from outside with no part of it clipped by
// the near plane (shouldCullBackFaces). `mirrored`: the model matrix flips handedness, so the
// object's counter-clockwise triangles appear clockwise.
struct DrawCulling {
    bool cullBackFaces = false;
    bool mirrored = false;
};

// Culling for a mesh with object-space `bounds` drawn with `model` by a perspective camera at
// `eye` (world) with the given near plane, vertical field of view, aspect ratio and image shift
// (Camera::imageShift, which moves the near rectangle off the axis). Culls only when
// outwardClosed and every point of the mesh's world bounding box is farther from the eye than any
// point of the near rectangle (so clipping cannot open a view into the inside).
DrawCulling chooseCulling(bool outwardClosed, const glm::mat4& model, const Bounds& bounds, glm::vec3 eye, float nearPlane,
                          float fovYDegrees, float aspect, glm::vec2 imageShift = glm::vec2(0.0f));

// The pixels of an image of `imageSize` that the object-space `bounds` drawn with `model` and
// `viewProjection` (the draw's matrices, Vulkan clip space, the viewport the whole image) can
// cover: the rectangle around the projections of the bounds' eight corners, a pixel wider on every
// side, clamped to the image. The whole image when a corner is not in front of the eye (w at most
// a millionth of the largest |w|: there the projection is unbounded).
VkRect2D drawAreaOf(const glm::mat4& model, const glm::mat4& viewProjection, const Bounds& bounds, glm::ivec2 imageSize);
// The whole image of `imageSize` as a rectangle.
VkRect2D wholeImageArea(glm::ivec2 imageSize);
// The smallest rectangle holding both (either may be empty: zero width or height).
VkRect2D unionOf(const VkRect2D& a, const VkRect2D& b);
// The rectangle the draw clears and rasterizes this frame: from the image's top-left corner to the
// far corner of the object's area now (`object`, drawAreaOf) joined with the one it was drawn in
// last (`dirty`; outside both the image holds the background already). The corner stays at the
// origin because lavapipe clears in its rasterizer's threads, tile by tile, only a render area
// that starts there (it then renders into a framebuffer of the area's size); any other area goes
// through its generic clear, which made the draw of the scanned bunny slower, up to three times
// for an object small on screen (docs/benchmarks.md).
VkRect2D chooseDrawArea(const VkRect2D& object, const VkRect2D& dirty);

// The median over the mesh's triangles of their longest edge, in object units (welded rest
// positions; zero-area triangles count too). 0 for a mesh without triangles.
float medianLongestEdge(const Mesh& mesh);

// World units per pixel of an image `imageHeight` pixels high with vertical field of view
// `fovYDegrees`, at the eye's distance from the object-space `bounds` drawn with `model` (measured
// in the object's frame, brought back to world units by the model's smallest scale: the estimate
// errs towards near, so towards small pixels). 0 when the eye is inside the bounds.
float pixelSizeAtBounds(const glm::mat4& model, const Bounds& bounds, glm::vec3 eye, float fovYDegrees, int imageHeight);

// The largest scale of `model`'s linear part (rotation times scale: orthogonal columns).
float maxScaleOf(const glm::mat4& model);

// On screen, triangles this many pixels across or smaller are lit per vertex on a CPU device
// when the renderer chooses (useVertexLighting). The scanned meshes at 800x600 are 4.4-6.7.
inline constexpr float kVertexLightingMaxPixels = 8.0f;

// The choice of RenderOptions::vertexLighting -1: whether the draw should light the vertices
// instead of the pixels (DrawLights::perVertex). Only on a CPU device (lavapipe), and only when
// the mesh's triangles (median longest edge `medianEdge`, object units) appear at most
// kVertexLightingMaxPixels across where the object is nearest to the eye (the closest point of
// its object-space `bounds`, turned and scaled by `model`, the largest scale taken) in an image
// `imageHeight` pixels high with vertical field of view `fovYDegrees`. lavapipe shades pixels in
// 4x4 blocks, so for a triangle of a few pixels most of the per-pixel lighting falls outside it:
// lit per vertex, the scanned bunny's draw at 800x600 takes about half the rasterizer's work
// (docs/benchmarks.md). An eye inside the bounds gets per-pixel lighting.
bool useVertexLighting(bool cpuDevice, float medianEdge, const glm::mat4& model, const Bounds& bounds, glm::vec3 eye,
                       float fovYDegrees, int imageHeight);

// The triangles of `indices` (a triangle list over `vertexCount` vertices) in an order that lets the
// driver's post-transform vertex cache reuse shaded vertices (meshoptimizer's
// optimizeVertexCache). With a 32-entry cache, the scanned bunny's own order shades each vertex
// about four times, this order a little over once. The same triangles, each with its own
// winding, so the image is the same except where two triangles tie in depth exactly.
std::vector<uint32_t> drawOrder(const std::vector<uint32_t>& indices, size_t vertexCount);

inline constexpr VkFormat kColourFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

// The pass, with its pipeline specialised for `lights`.
Expected<DrawPass> createDrawPass(const gpu::Context& ctx, VkFormat colourFormat, VkSampleCountFlagBits samples,
                                  DrawLights lights);
// Make `pass.pipeline` the one specialised for `lights`, creating it the first time (lavapipe
// compiles it: tens of milliseconds). Call it outside command recording, with none of the pass's
// command buffers pending; the pipelines made before stay for a later switch back.
Status useDrawLights(const gpu::Context& ctx, DrawPass& pass, DrawLights lights);
void destroyDrawPass(const gpu::Context& ctx, DrawPass& pass);

// Colour (+ MSAA colour) and depth targets of `extent`. `extraUsage` is added to the colour
// image (transfer source for readback).
Expected<DrawTargets> createDrawTargets(const gpu::Context& ctx, VkExtent2D extent, VkFormat colourFormat,
                                        VkSampleCountFlagBits samples, VkImageUsageFlags extraUsage);
void destroyDrawTargets(const gpu::Context& ctx, DrawTargets& targets);
// The targets' images as the frame's colour, colourMsaa and depth (frame_resources.h), which
// the draw and the readback get through their RecordContext.
void setDrawTargets(FrameResources& r, const DrawTargets& targets);

// What the next draw takes, which the renderer sets before each submit: `area` (within the colour
// image) is cleared to `background` and drawn, so it must hold every pixel the mesh covers this
// frame and every pixel not background yet (chooseDrawArea); the face culling.
struct DrawFrame {
    VkRect2D area{};
    glm::vec3 background{0.0f};
    DrawCulling culling;
    float clearAlpha = 1.0f; // 0 for the screen-space technique's draw (DrawLights::depthInAlpha)
};

// Declares the draw (no steps: one render pass into colour and depth, and colourMsaa with MSAA,
// resolved into colour) and records it with `pass`'s pipeline and `frame`. The colour image keeps
// its content outside the area: the graph's barrier keeps the layout's content.
graph::PassId addDrawPass(PassGraph& graph, DrawPass& pass, const DrawFrame& frame);

} // namespace stepmap::passes
