#include "passes/draw.h"

#include "gpu/pipeline.h"
#include "gpu/vk_check.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace stepmap::passes {

namespace {

// The eye's distance to the object-space `bounds`, measured in the object's frame (a box turned
// by the model matrix is not inflated into its world-axis box) and brought back to world units by
// the smallest scale of the model (its linear part is rotation times scale: orthogonal columns).
// 0 when the eye is inside the bounds.
float eyeDistanceToBounds(const glm::mat4& model, const Bounds& bounds, glm::vec3 eye) {
    const glm::mat3 linear(model);
    const float minScale = std::min({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    const glm::vec3 eyeObject = glm::vec3(glm::inverse(model) * glm::vec4(eye, 1.0f));
    const glm::vec3 outside = glm::max(glm::vec3(0.0f), glm::max(bounds.min - eyeObject, eyeObject - bounds.max));
    return minScale * glm::length(outside);
}

} // namespace

VkRect2D wholeImageArea(glm::ivec2 imageSize) {
    return {{0, 0}, {uint32_t(std::max(imageSize.x, 0)), uint32_t(std::max(imageSize.y, 0))}};
}

VkRect2D drawAreaOf(const glm::mat4& model, const glm::mat4& viewProjection, const Bounds& bounds, glm::ivec2 imageSize) {
    const VkRect2D whole = wholeImageArea(imageSize);
    const glm::mat4 m = viewProjection * model;
    glm::vec4 clip[8];
    float largestW = 0.0f;
    for (int c = 0; c < 8; ++c) {
        const glm::vec3 corner((c & 1) ? bounds.max.x : bounds.min.x, (c & 2) ? bounds.max.y : bounds.min.y,
                               (c & 4) ? bounds.max.z : bounds.min.z);
        clip[c] = m * glm::vec4(corner, 1.0f);
        largestW = std::max(largestW, std::abs(clip[c].w));
    }
    if (!(largestW > 0.0f) || !std::isfinite(largestW)) return whole;
    glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::vec4& p : clip) {
        if (!(p.w > 1e-6f * largestW)) return whole; // at or behind the eye
        // The viewport transform of the whole image: x_ndc -1 .. 1 to 0 .. width, y likewise.
        const glm::vec2 pixel = (glm::vec2(p) / p.w * 0.5f + 0.5f) * glm::vec2(imageSize);
        lo = glm::min(lo, pixel);
        hi = glm::max(hi, pixel);
    }
    if (!std::isfinite(lo.x) || !std::isfinite(lo.y) || !std::isfinite(hi.x) || !std::isfinite(hi.y)) return whole;
    // A pixel more on every side than the pixels whose centres the corners' hull can hold.
    const glm::vec2 first = glm::clamp(glm::floor(lo) - 1.0f, glm::vec2(0.0f), glm::vec2(imageSize));
    const glm::vec2 end = glm::clamp(glm::ceil(hi) + 1.0f, glm::vec2(0.0f), glm::vec2(imageSize));
    VkRect2D area{{int32_t(first.x), int32_t(first.y)}, {0u, 0u}};
    area.extent.width = uint32_t(std::max(0.0f, end.x - first.x));
    area.extent.height = uint32_t(std::max(0.0f, end.y - first.y));
    return area;
}

VkRect2D unionOf(const VkRect2D& a, const VkRect2D& b) {
    const bool emptyA = a.extent.width == 0 || a.extent.height == 0, emptyB = b.extent.width == 0 || b.extent.height == 0;
    if (emptyA) return b;
    if (emptyB) return a;
    const int32_t x0 = std::min(a.offset.x, b.offset.x), y0 = std::min(a.offset.y, b.offset.y);
    const int32_t x1 = std::max(a.offset.x + int32_t(a.extent.width), b.offset.x + int32_t(b.extent.width));
    const int32_t y1 = std::max(a.offset.y + int32_t(a.extent.height), b.offset.y + int32_t(b.extent.height));
    return {{x0, y0}, {uint32_t(x1 - x0), uint32_t(y1 - y0)}};
}

VkRect2D chooseDrawArea(const VkRect2D& object, const VkRect2D& dirty) {
    const VkRect2D area = unionOf(object, dirty);
    if (area.extent.width == 0 || area.extent.height == 0) return {{0, 0}, {0u, 0u}};
    return {{0, 0}, {uint32_t(area.offset.x) + area.extent.width, uint32_t(area.offset.y) + area.extent.height}};
}

DrawCulling chooseCulling(bool outwardClosed, const glm::mat4& model, const Bounds& bounds, glm::vec3 eye, float nearPlane,
                          float fovYDegrees, float aspect, glm::vec2 imageShift) {
    DrawCulling c;
    c.mirrored = glm::determinant(glm::mat3(model)) < 0.0f;
    if (!outwardClosed) return c;
    const float distance = eyeDistanceToBounds(model, bounds, eye);
    // The near rectangle's corners are the points of the clipped-away region farthest from the eye.
    // A shifted image sees NDC -1 - shift .. 1 - shift of the unshifted frustum on each axis.
    float t = std::tan(glm::radians(fovYDegrees) * 0.5f);
    float halfX = t * aspect * (1.0f + std::abs(imageShift.x));
    float halfY = t * (1.0f + std::abs(imageShift.y));
    float nearReach = nearPlane * std::sqrt(1.0f + halfX * halfX + halfY * halfY);
    // A little margin for the rounding of the transform.
    c.cullBackFaces = distance > nearReach * 1.01f + 1e-6f;
    return c;
}

DrawLights drawLightsOf(const shader::DrawParams& params) {
    DrawLights lights;
    lights.count = std::clamp(params.lightCount.x, 0, STEPMAP_MAX_LIGHTS);
    for (int l = 0; l < lights.count; ++l) lights.types |= (uint32_t(params.lightPlace[l].w) & 3u) << (2 * l);
    const float shininess = params.material.w;
    if (shininess >= 1.0f && shininess <= float(STEPMAP_DRAW_MAX_SPEC_SHININESS) && shininess == std::floor(shininess))
        lights.shininess = int32_t(shininess);
    return lights;
}

float medianLongestEdge(const Mesh& mesh) {
    const size_t triangles = mesh.indices.size() / 3;
    if (triangles == 0) return 0.0f;
    std::vector<float> longest(triangles);
    for (size_t t = 0; t < triangles; ++t) {
        glm::vec3 p[3];
        for (int k = 0; k < 3; ++k) p[k] = mesh.weldedPositions[mesh.weldIndex[mesh.indices[3 * t + k]]];
        longest[t] = std::max({glm::length(p[1] - p[0]), glm::length(p[2] - p[1]), glm::length(p[0] - p[2])});
    }
    std::nth_element(longest.begin(), longest.begin() + triangles / 2, longest.end());
    return longest[triangles / 2];
}

float pixelSizeAtBounds(const glm::mat4& model, const Bounds& bounds, glm::vec3 eye, float fovYDegrees, int imageHeight) {
    if (imageHeight <= 0) return 0.0f;
    const float distance = eyeDistanceToBounds(model, bounds, eye);
    if (!(distance > 0.0f)) return 0.0f;
    // One pixel at that distance spans 2 d tan(fov / 2) / height world units.
    return 2.0f * distance * std::tan(glm::radians(fovYDegrees) * 0.5f) / float(imageHeight);
}

float maxScaleOf(const glm::mat4& model) {
    const glm::mat3 linear(model);
    return std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
}

bool useVertexLighting(bool cpuDevice, float medianEdge, const glm::mat4& model, const Bounds& bounds, glm::vec3 eye,
                       float fovYDegrees, int imageHeight) {
    if (!cpuDevice || !(medianEdge > 0.0f)) return false;
    // The distance errs towards near, and the edge, in world units by the model's largest scale,
    // towards long: the estimate errs towards large triangles.
    const float pixel = pixelSizeAtBounds(model, bounds, eye, fovYDegrees, imageHeight);
    if (!(pixel > 0.0f)) return false;
    return medianEdge * maxScaleOf(model) <= kVertexLightingMaxPixels * pixel;
}

std::vector<uint32_t> drawOrder(const std::vector<uint32_t>& indices, size_t vertexCount) {
    std::vector<uint32_t> ordered(indices.size());
    if (!indices.empty()) meshopt_optimizeVertexCache(ordered.data(), indices.data(), indices.size(), vertexCount);
    return ordered;
}

namespace {

Expected<VkPipeline> createDrawPipeline(const gpu::Context& ctx, const DrawPass& p, DrawLights lights) {
    const char* vsName = lights.perVertex ? "draw_vertex_lit.vert" : "draw.vert";
    const char* fsName = lights.perVertex ? "draw_vertex_lit.frag" : "draw.frag";
    auto vertexModule = gpu::createShaderModule(ctx, vsName);
    if (!vertexModule) return vertexModule.error();
    auto fragmentModule = gpu::createShaderModule(ctx, fsName);
    if (!fragmentModule) {
        vkDestroyShaderModule(ctx.device, *vertexModule, nullptr);
        return fragmentModule.error();
    }
    const VkShaderModule vs = *vertexModule, fs = *fragmentModule;
    const int32_t constants[4] = {lights.count, int32_t(lights.types), lights.shininess, lights.depthInAlpha ? 1 : 0};
    const VkSpecializationMapEntry entries[4] = {{STEPMAP_DRAW_SPEC_LIGHT_COUNT, 0, 4},
                                                 {STEPMAP_DRAW_SPEC_LIGHT_TYPES, 4, 4},
                                                 {STEPMAP_DRAW_SPEC_SHININESS, 8, 4},
                                                 {STEPMAP_DRAW_SPEC_DEPTH_ALPHA, 12, 4}};
    // The vertex-lit shaders have no depth-in-alpha constant: it goes to draw.frag only.
    const VkSpecializationInfo specialization{lights.perVertex ? 3u : 4u, entries, sizeof(constants), constants};
    VkPipelineShaderStageCreateInfo stages[2] = {
        // The stage that runs draw_lighting.glsl gets the lights' constants.
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vs, "main",
         lights.perVertex ? &specialization : nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, fs, "main",
         lights.perVertex ? nullptr : &specialization},
    };
    // Position, normal and the subsurface radiance from shade (drawRadiance, vec4s).
    VkVertexInputBindingDescription vb[3] = {{0, 12, VK_VERTEX_INPUT_RATE_VERTEX},
                                             {1, 12, VK_VERTEX_INPUT_RATE_VERTEX},
                                             {2, 16, VK_VERTEX_INPUT_RATE_VERTEX}};
    VkVertexInputAttributeDescription va[3] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                               {1, 1, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                               {2, 2, VK_FORMAT_R32G32B32_SFLOAT, 0}};
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = 3;
    vi.pVertexBindingDescriptions = vb;
    vi.vertexAttributeDescriptionCount = 3;
    vi.pVertexAttributeDescriptions = va;
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    // Culling and winding are dynamic (recordDraw): only a closed, consistently wound mesh seen
    // from outside may lose its back faces.
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = p.samples;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState cba{};
    cba.colorWriteMask = 0xF;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &cba;
    VkDynamicState dyn[4] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_CULL_MODE,
                             VK_DYNAMIC_STATE_FRONT_FACE};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 4;
    dy.pDynamicStates = dyn;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachmentFormats = &p.colourFormat;
    rendering.depthAttachmentFormat = p.depthFormat;

    VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
    gci.stageCount = 2;
    gci.pStages = stages;
    gci.pVertexInputState = &vi;
    gci.pInputAssemblyState = &ia;
    gci.pViewportState = &vp;
    gci.pRasterizationState = &rs;
    gci.pMultisampleState = &ms;
    gci.pDepthStencilState = &ds;
    gci.pColorBlendState = &cb;
    gci.pDynamicState = &dy;
    gci.layout = p.layout;
    std::string name = std::string(vsName) + "+" + fsName;
    if (lights.count >= 0) name += " (" + std::to_string(lights.count) + " lights, types " + std::to_string(lights.types) + ")";
    if (lights.shininess > 0) name += " (shininess " + std::to_string(lights.shininess) + ")";
    if (lights.depthInAlpha) name += " (depth in alpha)";
    auto pipeline = gpu::createGraphicsPipeline(ctx, gci, name);
    vkDestroyShaderModule(ctx.device, vs, nullptr);
    vkDestroyShaderModule(ctx.device, fs, nullptr);
    return pipeline;
}

} // namespace

Expected<DrawPass> createDrawPass(const gpu::Context& ctx, VkFormat colourFormat, VkSampleCountFlagBits samples,
                                  DrawLights lights) {
    DrawPass p;
    p.colourFormat = colourFormat;
    p.depthFormat = kDepthFormat;
    p.samples = samples;
    VkDescriptorSetLayoutBinding bindings[1] = {
        {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
    };
    auto layout = gpu::createPipelineLayout(ctx, bindings, nullptr, "draw");
    if (!layout) return layout.error();
    p.setLayout = layout->setLayout;
    p.layout = layout->layout;

    Status s = useDrawLights(ctx, p, lights);
    if (!s) {
        destroyDrawPass(ctx, p);
        return s.error();
    }
    return p;
}

Status useDrawLights(const gpu::Context& ctx, DrawPass& p, DrawLights lights) {
    for (const DrawPipelineVariant& v : p.variants) {
        if (v.lights == lights) {
            p.pipeline = v.pipeline;
            return {};
        }
    }
    auto pipeline = createDrawPipeline(ctx, p, lights);
    if (!pipeline) return pipeline.error();
    p.variants.push_back({lights, *pipeline});
    p.pipeline = *pipeline;
    return {};
}

void destroyDrawPass(const gpu::Context& ctx, DrawPass& p) {
    for (DrawPipelineVariant& v : p.variants) gpu::destroyPipeline(ctx, v.pipeline);
    gpu::PipelineLayout layout{p.setLayout, p.layout};
    gpu::destroyPipelineLayout(ctx, layout);
    p = DrawPass{};
}

Expected<DrawTargets> createDrawTargets(const gpu::Context& ctx, VkExtent2D extent, VkFormat colourFormat,
                                        VkSampleCountFlagBits samples, VkImageUsageFlags extraUsage) {
    DrawTargets t;
    t.samples = samples;
    auto colour = gpu::createImage(ctx, extent, colourFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | extraUsage,
                                   VK_IMAGE_ASPECT_COLOR_BIT, VK_SAMPLE_COUNT_1_BIT, "draw.colour");
    if (!colour) return colour.error();
    t.colour = *colour;
    if (samples != VK_SAMPLE_COUNT_1_BIT) {
        auto msaa = gpu::createImage(ctx, extent, colourFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                     VK_IMAGE_ASPECT_COLOR_BIT, samples, "draw.colour.msaa");
        if (!msaa) {
            destroyDrawTargets(ctx, t);
            return msaa.error();
        }
        t.colourMsaa = *msaa;
    }
    auto depth = gpu::createImage(ctx, extent, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                  VK_IMAGE_ASPECT_DEPTH_BIT, samples, "draw.depth");
    if (!depth) {
        destroyDrawTargets(ctx, t);
        return depth.error();
    }
    t.depth = *depth;
    return t;
}

void setDrawTargets(FrameResources& r, const DrawTargets& t) {
    for (Res image : {Res::colour, Res::colourMsaa, Res::depth}) {
        r.images[size_t(image)] = image == Res::colour ? t.colour : image == Res::colourMsaa ? t.colourMsaa : t.depth;
        r.imageAspects[size_t(image)] = image == Res::depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
    }
}

void destroyDrawTargets(const gpu::Context& ctx, DrawTargets& t) {
    gpu::destroyImage(ctx, t.colour);
    gpu::destroyImage(ctx, t.colourMsaa);
    gpu::destroyImage(ctx, t.depth);
}

namespace {

void recordDraw(RecordContext& r, const DrawPass& p, const DrawFrame& in) {
    const FrameInfo& f = r.info();
    VkCommandBuffer cmd = r.cmd();
    const VkImageView colourView = r.image(Res::colour).view;
    const VkExtent2D extent = r.image(Res::colour).extent;
    VkRenderingAttachmentInfo colour{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colour.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colour.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    colour.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    colour.clearValue.color = {{in.background.r, in.background.g, in.background.b, in.clearAlpha}};
    if (p.samples != VK_SAMPLE_COUNT_1_BIT) {
        colour.imageView = r.image(Res::colourMsaa).view;
        colour.resolveMode = VK_RESOLVE_MODE_AVERAGE_BIT;
        colour.resolveImageView = colourView;
        colour.resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        colour.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    } else {
        colour.imageView = colourView;
    }
    VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth.imageView = r.image(Res::depth).view;
    depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
    // An object small on screen need not pay for clearing and binning every 64x64 tile of the image.
    ri.renderArea = in.area;
    ri.layerCount = 1;
    ri.colorAttachmentCount = 1;
    ri.pColorAttachments = &colour;
    ri.pDepthAttachment = &depth;
    vkCmdBeginRendering(cmd, &ri);
    VkViewport viewport{0, 0, float(extent.width), float(extent.height), 0, 1};
    VkRect2D scissor = in.area; // no fragment outside the render area (the viewport is the whole image)
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.pipeline);
    vkCmdSetCullMode(cmd, in.culling.cullBackFaces ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE);
    vkCmdSetFrontFace(cmd, in.culling.mirrored ? VK_FRONT_FACE_CLOCKWISE : VK_FRONT_FACE_COUNTER_CLOCKWISE);
    VkDescriptorBufferInfo info{r.buffer(Res::drawParams).buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstBinding = 0;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    write.pBufferInfo = &info;
    r.ctx().cmdPushDescriptorSet(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.layout, 0, 1, &write);
    VkBuffer vbs[3] = {r.buffer(Res::drawPositions).buffer, r.buffer(Res::drawNormals).buffer,
                       r.buffer(f.drawVerticesAreWelded ? Res::vertexRadiance : Res::drawRadiance).buffer};
    VkDeviceSize offsets[3] = {0, 0, 0};
    vkCmdBindVertexBuffers(cmd, 0, 3, vbs, offsets);
    vkCmdBindIndexBuffer(cmd, r.buffer(Res::drawIndices).buffer, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, f.drawIndexCount, 1, f.drawFirstIndex, 0, 0);
    vkCmdEndRendering(cmd);
}


} // namespace

graph::PassId addDrawPass(PassGraph& graph, DrawPass& p, const DrawFrame& frame) {
    PassDeclaration pass = graph.addPass("draw", [&p, &frame](RecordContext& r) { recordDraw(r, p, frame); });
    pass.read({Res::view, Res::light, Res::look}, Usage::ParameterRead)
        .read(Res::drawParams, Usage::UniformRead)
        .read({graph.info().drawVerticesAreWelded ? Res::vertexRadiance : Res::drawRadiance, Res::drawPositions,
               Res::drawNormals},
              Usage::VertexInput)
        .read(Res::drawIndices, Usage::IndexInput)
        .write(Res::colour, Usage::ColorAttachment)
        .write(Res::depth, Usage::DepthAttachment);
    if (p.samples != VK_SAMPLE_COUNT_1_BIT) pass.write(Res::colourMsaa, Usage::ColorAttachment);
    return pass;
}

} // namespace stepmap::passes
