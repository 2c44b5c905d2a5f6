// Point, spot and several lights (core/material.h Light, render/light_list.h, light_shared.h):
// the CPU reference's light stage against independent expectations, and the GPU passes against
// the CPU reference path for a point light, a spot light and two lights at once.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "grid_compare.h"
#include "image_compare.h"
#include "reference/reference.h"
#include "render_both.h"
#include "passes/light.h"
#include "render/light_list.h"
#include "render/renderer.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A sphere's grid after voxelize, ready for the light stage.
struct LitSphere {
    Mesh mesh = makeSphere();
    std::vector<uint32_t> indices;
    reference::VoxelGrid grid;
    explicit LitSphere(int resolution) {
        for (uint32_t i : mesh.indices)
            indices.push_back(mesh.weldIndex[i]);
        grid = reference::voxelize(mesh.weldedPositions, indices, fitGrid(mesh.bounds(), resolution));
    }
    reference::VoxelGrid lit(const std::vector<Light>& lights, glm::mat4 model = glm::mat4(1.0f)) const {
        reference::VoxelGrid g = grid;
        glm::vec3 centre = glm::vec3(model * glm::vec4((mesh.bounds().min + mesh.bounds().max) * 0.5f, 1.0f));
        auto frame = makeLightFrame(lights, model, centre);
        EXPECT_TRUE(frame) << frame.error().message;
        reference::light(mesh.weldedPositions, indices, frame->list, 0.5f, g);
        return g;
    }
};

Light directional(glm::vec3 d, float intensity = 1.0f) {
    Light l;
    l.direction = glm::normalize(d);
    l.intensity = intensity;
    return l;
}
Light point(glm::vec3 p, float intensity = 1.0f) {
    Light l;
    l.type = LightType::Point;
    l.position = p;
    l.intensity = intensity;
    return l;
}
Light spot(glm::vec3 p, glm::vec3 axis, float angle, float soft, float intensity = 1.0f) {
    Light l = point(p, intensity);
    l.type = LightType::Spot;
    l.direction = glm::normalize(axis);
    l.spotAngleDegrees = angle;
    l.spotSoftDegrees = soft;
    return l;
}

size_t sources(const reference::VoxelGrid& g) {
    return size_t(std::count_if(g.a.begin(), g.a.end(), [](float a) { return std::isfinite(a); }));
}

TEST(Lights, OneDirectionalLightInTheListIsThePapersLight) {
    LitSphere s(16);
    const glm::vec3 d = glm::normalize(glm::vec3(0.3f, -0.2f, 1.0f));
    reference::VoxelGrid paper = s.grid;
    reference::light(s.mesh.weldedPositions, s.indices, d, 0.5f, paper);
    reference::VoxelGrid listed = s.lit({directional(d, 3.0f)});
    EXPECT_GT(sources(paper), 0u);
    EXPECT_EQ(listed.a, paper.a); // bit for bit: share 1, the same direction
    EXPECT_EQ(listed.lambertSum, paper.lambertSum);
}

TEST(Lights, InitialRadianceOfSeveralLightsAddsWithTheirShares) {
    // eq. (2) summed over lights: e = sum_i share_i e_i, share_i = E_i / sum E.
    LitSphere s(16);
    const Light a = directional({0.0f, 0.0f, 1.0f}, 1.0f);
    const Light b = directional({1.0f, 0.0f, 0.0f}, 3.0f);
    reference::VoxelGrid ga = s.lit({a}), gb = s.lit({b}), both = s.lit({a, b});
    size_t checked = 0;
    for (size_t v = 0; v < both.a.size(); ++v) {
        if (!s.grid.surface[v]) continue;
        double expected = 0.25 * ga.lambertSum[v] + 0.75 * gb.lambertSum[v];
        EXPECT_NEAR(both.lambertSum[v], expected, 1e-6 * (1.0 + expected)) << "voxel " << v;
        EXPECT_EQ(both.areaSum[v], ga.areaSum[v]);
        if (expected > 0.0) ++checked;
    }
    EXPECT_GT(checked, 50u);
    // Lit from two sides, more of the surface is a source than from either alone.
    EXPECT_GT(sources(both), std::max(sources(ga), sources(gb)));
}

TEST(Lights, TwoEqualLightsAreOneLight) {
    LitSphere s(16);
    const Light l = point({0.3f, 0.2f, -2.0f}, 2.0f);
    reference::VoxelGrid one = s.lit({l}), two = s.lit({l, l});
    for (size_t v = 0; v < one.a.size(); ++v) {
        if (std::isinf(one.a[v])) {
            EXPECT_EQ(two.a[v], kInf);
        } else {
            EXPECT_NEAR(two.a[v], one.a[v], 1e-5f);
        }
    }
}

TEST(Lights, AFarPointLightIsADirectionalLight) {
    LitSphere s(16);
    const glm::vec3 d = glm::normalize(glm::vec3(0.2f, 0.1f, 1.0f));
    reference::VoxelGrid far = s.lit({point(-d * 5000.0f)}), dir = s.lit({directional(d)});
    size_t compared = 0;
    for (size_t v = 0; v < dir.a.size(); ++v) {
        if (std::isinf(dir.a[v]) || std::isinf(far.a[v])) continue;
        // Compared as e T = exp(-a): at grazing light a = -ln(e T) magnifies tiny differences.
        // Across the sphere the falloff varies by 2 x 0.5 / 5000 relative and the direction by
        // 0.5 / 5000 radians, which moves a Lambert term (at most 1) by at most 1e-4.
        double eFar = std::exp(-double(far.a[v])), eDir = std::exp(-double(dir.a[v]));
        EXPECT_NEAR(eFar, eDir, 1e-3 * eDir + 1e-4) << "voxel " << v;
        ++compared;
    }
    EXPECT_GT(compared, 50u);
}

TEST(Lights, APointLightFallsOffWithTheInverseSquare) {
    // The light's irradiance at the centre scales the draw; within the object the falloff is
    // (d_centre / d)^2: the side near a close light gets a larger e than a distant light's.
    EXPECT_FLOAT_EQ(lightIrradianceAt(point({0.0f, 0.0f, -2.0f}, 4.0f), glm::vec3(0.0f)), 1.0f);
    EXPECT_FLOAT_EQ(lightIrradianceAt(point({0.0f, 0.0f, -4.0f}, 4.0f), glm::vec3(0.0f)), 0.25f);
    EXPECT_FLOAT_EQ(lightIrradianceAt(directional({0, 0, 1}, 4.0f), glm::vec3(0.0f)), 4.0f);
    LitSphere s(16);
    reference::VoxelGrid close = s.lit({point({0.0f, 0.0f, -0.8f})}),
                         far = s.lit({point({0.0f, 0.0f, -50.0f})});
    // The voxel nearest the light: its e (share 1) is larger than 1 for the close light.
    size_t nearest = 0;
    float best = kInf;
    for (size_t v = 0; v < close.a.size(); ++v)
        if (std::isfinite(close.a[v]) && close.a[v] < best) best = close.a[v], nearest = v;
    ASSERT_TRUE(std::isfinite(best));
    EXPECT_LT(close.a[nearest], far.a[nearest] - 0.3f); // a = -ln(e T): brighter is smaller
    // A close light lights less of the sphere than a far one (the tangent cone is narrower).
    EXPECT_LT(sources(close), sources(far));
}

TEST(Lights, ASpotLightLightsOnlyInsideItsCone) {
    LitSphere s(24);
    const glm::vec3 from{0.0f, 0.0f, -3.0f};
    reference::VoxelGrid wide = s.lit({spot(from, {0, 0, 1}, 60.0f, 0.0f)});
    reference::VoxelGrid narrow = s.lit({spot(from, {0, 0, 1}, 4.0f, 0.0f)});
    reference::VoxelGrid away = s.lit({spot(from, {0, 0, -1}, 60.0f, 5.0f)});
    reference::VoxelGrid all = s.lit({point(from)});
    EXPECT_EQ(sources(wide), sources(all)); // 60 degrees holds the whole sphere (radius 0.5 at 3)
    EXPECT_GT(sources(narrow), 0u);
    EXPECT_LT(sources(narrow), sources(all) / 4);
    EXPECT_EQ(sources(away), 0u);
    // Every lit voxel of the narrow cone lies near its axis (cone radius ~0.2 at the sphere plus a voxel's
    // reach).
    for (int z = 0; z < s.grid.spec.dims.z; ++z)
        for (int y = 0; y < s.grid.spec.dims.y; ++y)
            for (int x = 0; x < s.grid.spec.dims.x; ++x) {
                size_t v = s.grid.spec.index(x, y, z);
                if (!std::isfinite(narrow.a[v])) continue;
                glm::vec3 c = s.grid.spec.center(x, y, z);
                EXPECT_LT(std::hypot(c.x, c.y), 0.2f + 2.0f * s.grid.spec.voxelSize)
                    << x << " " << y << " " << z;
            }
    // The soft edge: a wider soft edge with the same angle lights the same voxels no more brightly.
    reference::VoxelGrid soft = s.lit({spot(from, {0, 0, 1}, 10.0f, 10.0f)});
    reference::VoxelGrid hard = s.lit({spot(from, {0, 0, 1}, 10.0f, 0.0f)});
    for (size_t v = 0; v < soft.a.size(); ++v)
        EXPECT_GE(soft.a[v], hard.a[v] - 1e-6f);
}

// The GPU's triangle order (spatial, for the light pass's pairs) is a permutation of the mesh's
// triangles, and pairs are chosen for triangles small against a voxel only.
TEST(Lights, SpatialTriangleOrderAndTrianglePairs) {
    const Mesh mesh = makeTorus();
    std::vector<uint32_t> order = passes::spatialTriangleOrder(mesh);
    ASSERT_EQ(order.size(), mesh.triangleCount());
    std::vector<uint32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k);
    // Neighbours in the order lie closer together than the mesh's triangles do on average.
    auto centroid = [&](uint32_t t) {
        glm::vec3 c(0.0f);
        for (int k = 0; k < 3; ++k) c += mesh.weldedPositions[mesh.weldIndex[mesh.indices[3 * t + k]]];
        return c / 3.0f;
    };
    double step = 0.0, spread = 0.0;
    for (size_t k = 1; k < order.size(); ++k) {
        step += glm::distance(centroid(order[k - 1]), centroid(order[k]));
        spread += glm::distance(centroid(order[k]), centroid(order[(k * 7919) % order.size()]));
    }
    EXPECT_LT(step, 0.1 * spread);
    // The torus (1 across) has 4096 triangles of about 0.03-0.05: pairs at N = 16, not at 64 or 128.
    EXPECT_TRUE(passes::useTrianglePairs(mesh, 1.0f / 16.0f));
    EXPECT_FALSE(passes::useTrianglePairs(mesh, 1.0f / 64.0f));
    EXPECT_FALSE(passes::useTrianglePairs(mesh, 1.0f / 128.0f));
}

TEST(Lights, TooManyLightsIsAnError) {
    std::vector<Light> lights(STEPMAP_MAX_LIGHTS + 1, directional({0, 0, 1}));
    auto frame = makeLightFrame(lights, glm::mat4(1.0f), glm::vec3(0.0f));
    ASSERT_FALSE(frame);
    EXPECT_NE(frame.error().message.find("at most 8"), std::string::npos) << frame.error().message;
    EXPECT_FALSE(makeLightFrame({}, glm::mat4(1.0f), glm::vec3(0.0f)));
}

// --- GPU vs CPU ----------------------------------------------------------------------------

struct LightCase {
    const char* name;
    int resolution;
    std::vector<Light> lights;
    Transform transform{};
    bool rgb = false;
    const char* mesh = "torus"; // test::meshForCaseName
};
void PrintTo(const LightCase& c, std::ostream* out) {
    *out << c.name;
}

const Transform kTurned{{0.1f, 0.0f, 0.0f}, {30.0f, 45.0f, 10.0f}, 0.5f};

const LightCase kLightCases[] = {
    {"point_behind_n32", 32, {point({0.2f, 0.1f, -1.6f}, 3.0f)}},
    {"point_close_turned_n32", 32, {point({0.9f, 0.3f, -0.2f}, 1.0f)}, kTurned},
    {"spot_side_n32", 32, {spot({-2.0f, 0.3f, 0.0f}, {1.0f, -0.1f, 0.0f}, 12.0f, 4.0f, 5.0f)}},
    {"two_lights_n32_rgb",
     32,
     {directional({0.0f, 0.0f, 1.0f}, 1.0f), point({1.5f, 0.0f, 0.5f}, 4.0f)},
     {},
     true},
    {"three_lights_turned_n16",
     16,
     {directional({0.3f, -0.2f, 1.0f}), spot({0.0f, 2.0f, 0.0f}, {0, -1, 0}, 25.0f, 10.0f, 2.0f),
      point({-1, -1, -1}, 2.0f)},
     kTurned},
    // Every light the accumulate shader unrolls when it is specialised (passes/light.h LightTypes).
    {"eight_lights_n16",
     16,
     {directional({0.3f, -0.2f, 1.0f}), point({1.0f, 1.0f, 1.5f}, 2.0f), spot({0, 0, 3}, {0, 0, -1}, 20.0f, 5.0f, 3.0f),
      directional({-0.5f, 0.4f, -1.0f}, 0.5f), spot({2, 0, 2}, {-1, 0, -1}, 30.0f, 10.0f, 4.0f),
      point({-1.5f, 0.5f, 2.0f}, 1.5f), directional({0.0f, -1.0f, -0.2f}, 0.7f), point({0.0f, -1.5f, 1.5f}, 2.5f)}},
    // Triangles of about four voxels (the box: 8 cells a side): the light pass's column-by-column path.
    {"box_large_triangles_n32", 32, {point({1.2f, 0.8f, -1.5f}, 3.0f)}, kTurned, false, "box"},
};

class GpuLights : public test::GpuParamTest<LightCase> {};

// The light pass with one triangle a thread and with two (RenderOptions::lightTrianglePairs).
void expectLightsMatchTheCpuReference(gpu::Context& ctx, const LightCase& c, int trianglePairs) {
    SCOPED_TRACE(trianglePairs ? "two triangles a thread" : "one triangle a thread");
    Scene scene = test::makeTestScene(test::meshForCaseName(c.mesh), c.resolution, test::testMaterial(c.rgb), {0, 0, 1});
    scene.transform = c.transform;
    scene.light = c.lights[0];
    scene.moreLights.assign(c.lights.begin() + 1, c.lights.end());

    auto both = test::renderBoth(ctx, scene, RenderOptions{.lightTrianglePairs = trianglePairs});
    ASSERT_TRUE(both) << both.error().message;
    Renderer& gpu = *both->gpu;
    Renderer& cpu = *both->cpu;
    auto gg = gpu.readGrid();
    auto cg = cpu.readGrid();
    ASSERT_TRUE(gg && cg);
    EXPECT_GT(gpu.stats().sourceVoxels, 0u);
    EXPECT_EQ(gpu.stats().sourceVoxels, cpu.stats().sourceVoxels);
    test::expectGridsMatch(*gg, *cg, scene.propagation.cutoffDepth());
    auto gv = gpu.readVertexRadiance();
    auto cv = cpu.readVertexRadiance();
    ASSERT_TRUE(gv && cv);
    test::expectVertexRadianceMatch(*gv, *cv);
    // The image is lit (the draw's colour from the lights' irradiance, plus their highlights).
    std::vector<float> rgba;
    ASSERT_TRUE(gpu.readImage(rgba));
    double sum = 0.0;
    for (size_t i = 0; i < rgba.size(); i += 4)
        sum += rgba[i] + rgba[i + 1] + rgba[i + 2];
    EXPECT_GT(sum, 1.0);
}

TEST_P(GpuLights, MatchTheCpuReference) {
    expectLightsMatchTheCpuReference(ctx(), GetParam(), 0);
    expectLightsMatchTheCpuReference(ctx(), GetParam(), 1);
}

// The largest difference between two images of the same size, in half-float steps (the colour
// target's precision) of the larger value; `differing` counts the values that differ at all.
double worstHalfFloatSteps(const std::vector<float>& a, const std::vector<float>& b, size_t& differing) {
    double worst = 0.0;
    differing = 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
        const double step = std::max(std::fabs(a[i]), std::fabs(b[i])) / 1024.0 + 1e-7;
        worst = std::max(worst, std::fabs(double(a[i]) - b[i]) / step);
        differing += a[i] != b[i];
    }
    return worst;
}

// Pixels of an RGBA image other than the background (the first pixel's colour, a corner).
size_t drawnPixels(const std::vector<float>& rgba) {
    size_t drawn = 0;
    for (size_t i = 0; i < rgba.size(); i += 4)
        drawn += rgba[i] != rgba[0] || rgba[i + 1] != rgba[1] || rgba[i + 2] != rgba[2];
    return drawn;
}

// The draw's fragment shader compiled for the scene's lights (their number and types unrolled as
// specialisation constants) draws what the general loop over the lights draws.
// `vertexLighting`: RenderOptions::vertexLighting of both (0 per pixel, 1 per vertex).
void expectSpecialisedDrawMatchesGeneral(gpu::Context& ctx, const Scene& scene, int vertexLighting, bool radianceOnly = false) {
    SCOPED_TRACE(vertexLighting ? "lit per vertex" : "lit per pixel");
    auto general = Renderer::create(
        ctx, scene, RenderOptions{.cpuReference = true, .generalDrawShader = true, .vertexLighting = vertexLighting});
    ASSERT_TRUE(general) << general.error().message;
    auto specialised = Renderer::create(ctx, scene, RenderOptions{.cpuReference = true, .vertexLighting = vertexLighting});
    ASSERT_TRUE(specialised) << specialised.error().message;
    (*general)->setRadianceOnly(radianceOnly);
    (*specialised)->setRadianceOnly(radianceOnly);
    ASSERT_TRUE((*general)->renderFrame());
    ASSERT_TRUE((*specialised)->renderFrame());
    std::vector<float> a, b;
    ASSERT_TRUE((*general)->readImage(a));
    ASSERT_TRUE((*specialised)->readImage(b));
    ASSERT_EQ(a.size(), b.size());
    size_t differing = 0;
    const double worst = worstHalfFloatSteps(a, b, differing);
    const size_t drawn = drawnPixels(a);
    EXPECT_GT(drawn, a.size() / 4 / 50); // the object covers more than 2 % of the image
    EXPECT_LE(worst, 1.0) << differing << " of " << a.size() << " values differ, by up to " << worst
                          << " half-float steps";
}

TEST_P(GpuLights, SpecialisedDrawShaderMatchesTheGeneralOne) {
    const LightCase& c = GetParam();
    Scene scene = test::makeTestScene(makeTorus(), 16, defaultScene().material, {0, 0, 1});
    scene.transform = c.transform;
    scene.light = c.lights[0];
    scene.moreLights.assign(c.lights.begin() + 1, c.lights.end());
    scene.imageSize = {96, 96};
    expectSpecialisedDrawMatchesGeneral(ctx(), scene, 0);
    expectSpecialisedDrawMatchesGeneral(ctx(), scene, 1);
}

// The image of a frame of `scene` with RenderOptions `options` (CPU reference path: the draw is
// what differs), and whether the draw lit the vertices.
struct DrawnImage {
    std::vector<float> rgba;
    bool vertexLighting = false;
};
Expected<DrawnImage> drawnImage(gpu::Context& ctx, const Scene& scene, RenderOptions options, bool radianceOnly = false) {
    options.cpuReference = true;
    auto r = Renderer::create(ctx, scene, options);
    if (!r) return r.error();
    (*r)->setRadianceOnly(radianceOnly);
    if (Status s = (*r)->renderFrame(); !s) return s.error();
    DrawnImage image;
    if (Status s = (*r)->readImage(image.rgba); !s) return s.error();
    image.vertexLighting = (*r)->stats().vertexLighting;
    return image;
}

// Lit per vertex (draw_vertex_lit.vert) and per pixel, a finely divided sphere (192 x 96
// segments) at 192x192, where its triangles are about 2.5 pixels across: the subsurface radiance
// alone is the per-pixel image to within one half-float step (scaled before or after the
// interpolation), and with every case's lights and highlights, back-lit rims included, the image
// is within the golden images' tolerance of the per-pixel one. (On a coarser mesh the two differ
// more: the torus of 4096 triangles lit from behind is 0.028 apart in RMSE, docs/benchmarks.md.)
// RenderOptions::vertexLighting -1 chooses per-vertex lighting here on a CPU device.
TEST_P(GpuLights, VertexLightingOfAFineMeshIsWithinTheGoldenToleranceOfPixelLighting) {
    const LightCase& c = GetParam();
    Scene scene = test::makeTestScene(makeSphere(0.5f, 192, 96), 16, defaultScene().material, {0, 0, 1});
    scene.transform = c.transform;
    scene.light = c.lights[0];
    scene.moreLights.assign(c.lights.begin() + 1, c.lights.end());
    scene.imageSize = {192, 192};
    const bool cpuDevice = ctx().properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    for (bool radianceOnly : {true, false}) {
        SCOPED_TRACE(radianceOnly ? "radiance only" : "lit");
        auto chosen = drawnImage(ctx(), scene, RenderOptions{.vertexLighting = -1}, radianceOnly);
        auto perVertex = drawnImage(ctx(), scene, RenderOptions{.vertexLighting = 1}, radianceOnly);
        auto perPixel = drawnImage(ctx(), scene, RenderOptions{}, radianceOnly);
        ASSERT_TRUE(chosen && perVertex && perPixel);
        EXPECT_EQ(chosen->vertexLighting, cpuDevice);
        EXPECT_TRUE(perVertex->vertexLighting);
        EXPECT_FALSE(perPixel->vertexLighting); // the default
        EXPECT_EQ(chosen->rgba, cpuDevice ? perVertex->rgba : perPixel->rgba);
        const std::vector<float>& a = perVertex->rgba;
        const std::vector<float>& b = perPixel->rgba;
        ASSERT_EQ(a.size(), b.size());
        EXPECT_GT(drawnPixels(b), b.size() / 4 / 20); // the sphere covers more than 5 % of the image
        if (radianceOnly) {
            size_t differing = 0;
            EXPECT_LE(worstHalfFloatSteps(a, b, differing), 1.0) << differing << " values differ";
        } else {
            const test::ImageDifference d = test::srgbDifference(a, b);
            EXPECT_LE(d.rmse, test::kMaxRmse);
            EXPECT_LE(d.badShare, test::kMaxBadShare) << d.badPixels << " pixels";
            EXPECT_NE(a, b); // the highlights are evaluated in different places
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, GpuLights, ::testing::ValuesIn(kLightCases),
                         [](const ::testing::TestParamInfo<LightCase>& i) {
                             return std::string(i.param.name);
                         });

class GpuLightsLive : public test::GpuTest {};

// The draw's simplified levels (RenderOptions::drawMesh 1, passes/draw_levels.h) on a fine torus
// (74k triangles, about the scanned bunny's count) at 400x400: the level chosen stays within a
// pixel of the surface, the image is within the golden images' tolerance of the whole mesh's,
// and as the camera comes closer the renderer draws finer levels, down to the mesh itself, whose
// image is the full mesh's exactly. The CPU reference path, so only the draw differs.
TEST_F(GpuLightsLive, SimplifiedDrawIsWithinTheGoldenToleranceAndFollowsTheCamera) {
    Scene scene = test::makeTestScene(makeTorus(0.35f, 0.15f, 384, 96), 16, defaultScene().material, {0, 0, 1});
    scene.imageSize = {400, 400};
    scene.light = directional({0.3f, -0.2f, 1.0f});
    auto full = Renderer::create(ctx(), scene, RenderOptions{.cpuReference = true});
    auto simplified = Renderer::create(ctx(), scene, RenderOptions{.cpuReference = true, .drawMesh = 1});
    ASSERT_TRUE(full && simplified);
    uint32_t previous = 0;
    for (float z : {2.2f, 1.2f, 0.8f, 0.5f}) {
        SCOPED_TRACE("camera at z = " + std::to_string(z));
        Camera camera = scene.camera;
        camera.position = {0.0f, 0.0f, z};
        for (auto* r : {&*full, &*simplified}) {
            (*r)->setCamera(camera);
            ASSERT_TRUE((*r)->renderFrame());
        }
        const FrameStats& f = (*full)->stats();
        const FrameStats& s = (*simplified)->stats();
        EXPECT_EQ(f.drawTriangles, f.triangles); // the default draws the whole mesh
        EXPECT_EQ(f.drawErrorPixels, 0.0f);
        EXPECT_LE(s.drawErrorPixels, 1.0f);
        EXPECT_GE(s.drawTriangles, previous); // nearer, never coarser
        previous = s.drawTriangles;
        std::vector<float> a, b;
        ASSERT_TRUE((*full)->readImage(a));
        ASSERT_TRUE((*simplified)->readImage(b));
        ASSERT_EQ(a.size(), b.size());
        EXPECT_GT(drawnPixels(a), a.size() / 4 / 20);
        const test::ImageDifference d = test::srgbDifference(a, b);
        std::printf("  camera at z = %.1f: %u of %u triangles drawn, within %.2f pixels; rmse %.4f, %zu pixels over the bound\n", z,
                    s.drawTriangles, s.triangles, s.drawErrorPixels, d.rmse, d.badPixels);
        EXPECT_LE(d.rmse, test::kMaxRmse);
        EXPECT_LE(d.badShare, test::kMaxBadShare) << d.badPixels << " pixels";
        if (s.drawTriangles == s.triangles) {
            EXPECT_EQ(a, b);
        }
        if (z == 2.2f) {
            EXPECT_LT(2 * s.drawTriangles, s.triangles) << "expected a simplified level at the default distance";
        }
    }
    EXPECT_EQ(previous, (*full)->stats().triangles) << "expected the whole mesh when the camera is close";
}

TEST_F(GpuLightsLive, SpecialisedDrawShaderMatchesTheGeneralOneForEightLightsAndRadianceOnly) {
    Scene scene = test::makeTestScene(makeSphere(), 16, defaultScene().material, {0, 0, 1});
    scene.imageSize = {96, 96};
    scene.light = directional({0.3f, -0.2f, 1.0f});
    scene.moreLights = {point({1.0f, 1.0f, 1.5f}, 2.0f),
                        spot({0, 0, 3}, {0, 0, -1}, 20.0f, 5.0f, 3.0f),
                        directional({-0.5f, 0.4f, -1.0f}, 0.5f),
                        spot({2, 0, 2}, {-1, 0, -1}, 30.0f, 10.0f, 4.0f),
                        point({-1.5f, 0.5f, 2.0f}, 1.5f),
                        directional({0.0f, -1.0f, -0.2f}, 0.7f),
                        point({0.0f, -1.5f, 1.5f}, 2.5f)};
    ASSERT_EQ(scene.lights().size(), size_t(STEPMAP_MAX_LIGHTS));
    for (int vertexLighting : {0, 1}) {
        expectSpecialisedDrawMatchesGeneral(ctx(), scene, vertexLighting);
        expectSpecialisedDrawMatchesGeneral(ctx(), scene, vertexLighting, /*radianceOnly=*/true);
    }
}

// RenderOptions::vertexLighting -1 follows the triangles' size on screen frame by frame: the
// torus far away in a small image is lit per vertex (on a CPU device), brought close or drawn
// large per pixel, and back; 1 forces per-vertex lighting, the default 0 per-pixel, and anything
// else is refused.
TEST_F(GpuLightsLive, VertexLightingFollowsTheTrianglesSizeOnScreen) {
    Scene scene = test::makeTestScene(makeTorus(), 16, defaultScene().material, {0, 0, 1});
    scene.imageSize = {128, 128};
    const bool cpuDevice = ctx().properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    auto byDefault = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(byDefault) << byDefault.error().message;
    ASSERT_TRUE((*byDefault)->renderFrame());
    EXPECT_FALSE((*byDefault)->stats().vertexLighting);
    auto r = Renderer::create(ctx(), scene, RenderOptions{.vertexLighting = -1});
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE((*r)->renderFrame());
    EXPECT_EQ((*r)->stats().vertexLighting, cpuDevice);
    Camera close = scene.camera;
    close.position = glm::vec3(0.0f) + glm::normalize(scene.camera.position) * 0.7f; // 0.55 from the torus's box
    close.target = glm::vec3(0.0f);
    (*r)->setCamera(close);
    ASSERT_TRUE((*r)->renderFrame());
    EXPECT_FALSE((*r)->stats().vertexLighting);
    (*r)->setCamera(scene.camera);
    ASSERT_TRUE((*r)->renderFrame());
    EXPECT_EQ((*r)->stats().vertexLighting, cpuDevice);

    Scene large = scene;
    large.imageSize = {2048, 2048};
    auto big = Renderer::create(ctx(), large, RenderOptions{.vertexLighting = -1});
    ASSERT_TRUE(big) << big.error().message;
    ASSERT_TRUE((*big)->renderFrame());
    EXPECT_FALSE((*big)->stats().vertexLighting);
    auto forced = Renderer::create(ctx(), large, RenderOptions{.vertexLighting = 1});
    ASSERT_TRUE(forced) << forced.error().message;
    ASSERT_TRUE((*forced)->renderFrame());
    EXPECT_TRUE((*forced)->stats().vertexLighting);

    auto bad = Renderer::create(ctx(), scene, RenderOptions{.vertexLighting = 2});
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("vertexLighting"), std::string::npos) << bad.error().message;
}

TEST_F(GpuLightsLive, SetLightsEqualsAFreshRenderer) {
    Scene scene = test::makeTestScene(makeSphere(), 24, defaultScene().material, {0, 0, 1});
    auto live = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(live) << live.error().message;
    ASSERT_TRUE((*live)->renderFrame());
    const std::vector<Light> moved = {point({1.0f, 1.0f, -1.0f}, 2.0f),
                                      spot({0, 0, 3}, {0, 0, -1}, 20.0f, 5.0f)};
    ASSERT_TRUE((*live)->setLights(moved));
    ASSERT_TRUE((*live)->renderFrame());
    scene.light = moved[0];
    scene.moreLights = {moved[1]};
    auto fresh = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(fresh) << fresh.error().message;
    ASSERT_TRUE((*fresh)->renderFrame());
    std::vector<float> a, b;
    ASSERT_TRUE((*live)->readImage(a));
    ASSERT_TRUE((*fresh)->readImage(b));
    EXPECT_EQ(a, b);
    std::vector<Light> tooMany(STEPMAP_MAX_LIGHTS + 1, moved[0]);
    EXPECT_FALSE((*live)->setLights(tooMany));
    EXPECT_FALSE((*live)->setLights({}));
}

} // namespace
} // namespace stepmap
