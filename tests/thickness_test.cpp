// The thickness technique on the GPU (passes/thickness.h) against its CPU reference
// (reference/thickness.h) on lavapipe: every light's depth map texel for texel and the radiance of
// every render vertex, for grey and coloured media, one light and several (a point and a spot light
// among them), a static and a deforming mesh; and that no voxel pass is in the frame graph.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "render/renderer.h"
#include "render_both.h"
#include "thickness_shared.h"

namespace stepmap {
namespace {

struct ThicknessCase {
    std::string name;
    bool rgb;
    glm::vec3 light;
    int extraLights; // 0; 1: a point light; 2: a point and a spot light
    bool deforming;
};

std::ostream& operator<<(std::ostream& os, const ThicknessCase& c) { return os << c.name; }

class GpuThickness : public test::GpuParamTest<ThicknessCase> {};

TEST_P(GpuThickness, MatchesTheCpuReference) {
    const ThicknessCase& c = GetParam();
    Material material = test::testMaterial(c.rgb);
    material.sigmaS /= 8.0f; // light gets through the object
    material.sigmaA /= 8.0f;
    Scene scene = test::makeTestScene(test::meshForCaseName(c.name), 16, material, c.light);
    scene.technique.kind = Technique::Thickness;
    scene.technique.mapSize = 128;
    if (c.extraLights >= 1) {
        Light point;
        point.type = LightType::Point;
        point.position = {0.9f, 0.4f, -1.2f};
        point.intensity = 0.5f;
        scene.moreLights.push_back(point);
    }
    if (c.extraLights >= 2) {
        Light spot;
        spot.type = LightType::Spot;
        spot.position = {-1.0f, 0.2f, -1.5f};
        spot.direction = glm::normalize(-spot.position);
        spot.spotAngleDegrees = 25.0f;
        scene.moreLights.push_back(spot);
    }
    if (c.deforming) {
        scene.deform.kind = DeformKind::Twist;
        scene.deform.amplitude = 1.0f;
        scene.time = 0.7;
    }

    auto both = test::renderBoth(ctx(), scene);
    ASSERT_TRUE(both) << both.error().message;
    const FrameStats& stats = both->gpu->stats();
    EXPECT_TRUE(test::passRan(stats, "lightdepth"));
    EXPECT_TRUE(test::passRan(stats, "thickness"));
    EXPECT_TRUE(test::passRan(stats, "draw"));
    for (const char* voxelPass : {"voxelize", "light", "propagate", "radiance", "shade", "fluence", "softmin", "multisources"})
        EXPECT_FALSE(test::hasPass(stats, voxelPass)) << voxelPass;
    EXPECT_EQ(test::hasPass(stats, "deform"), c.deforming);

    auto gpuMaps = both->gpu->readLightDepthMaps();
    auto cpuMaps = both->cpu->readLightDepthMaps();
    ASSERT_TRUE(gpuMaps) << gpuMaps.error().message;
    ASSERT_TRUE(cpuMaps) << cpuMaps.error().message;
    ASSERT_EQ(gpuMaps->size(), cpuMaps->size());
    ASSERT_EQ(gpuMaps->size(), size_t(128 * 128) * (1 + c.extraLights));
    size_t covered = 0, coverageDiffers = 0;
    float worstDepth = 0.0f;
    for (size_t i = 0; i < cpuMaps->size(); ++i) {
        const uint32_t g = (*gpuMaps)[i], r = (*cpuMaps)[i];
        covered += r != STEPMAP_THICKNESS_EMPTY;
        if ((g == STEPMAP_THICKNESS_EMPTY) != (r == STEPMAP_THICKNESS_EMPTY)) {
            ++coverageDiffers;
            continue;
        }
        if (r != STEPMAP_THICKNESS_EMPTY) worstDepth = std::max(worstDepth, std::fabs(std::bit_cast<float>(g) - std::bit_cast<float>(r)));
    }
    EXPECT_GT(covered, cpuMaps->size() / 10) << "the object should fill a good part of each map";
    EXPECT_LE(coverageDiffers, covered / 1000) << "texels covered on one side only";
    EXPECT_LE(worstDepth, 1e-5f);

    auto gpuRadiance = both->gpu->readDrawRadiance();
    auto cpuRadiance = both->cpu->readDrawRadiance();
    ASSERT_TRUE(gpuRadiance) << gpuRadiance.error().message;
    ASSERT_TRUE(cpuRadiance) << cpuRadiance.error().message;
    ASSERT_EQ(gpuRadiance->size(), cpuRadiance->size());
    double peak = 0.0, worst = 0.0;
    size_t lit = 0;
    for (size_t i = 0; i < cpuRadiance->size(); ++i) {
        ASSERT_TRUE(std::isfinite((*gpuRadiance)[i])) << "value " << i;
        peak = std::max(peak, double((*cpuRadiance)[i]));
        worst = std::max(worst, std::fabs(double((*gpuRadiance)[i]) - double((*cpuRadiance)[i])));
        lit += (*cpuRadiance)[i] > 0.0f;
    }
    EXPECT_GT(peak, 0.0);
    EXPECT_GT(lit, cpuRadiance->size() / 4) << "most of the object should get light, lit or through it";
    EXPECT_LE(worst, 1e-4 * peak);
    std::printf("  %s: %zu of %zu map texels covered, %zu differ; radiance peak %.4f, worst difference %.2e\n", c.name.c_str(),
                covered, cpuMaps->size(), coverageDiffers, peak, worst);
}

INSTANTIATE_TEST_SUITE_P(Cases, GpuThickness,
                         ::testing::Values(ThicknessCase{"sphere_back", false, {0.3f, -0.2f, -1.0f}, 0, false},
                                           ThicknessCase{"torus_rgb_two_lights", true, {0.0f, 0.0f, -1.0f}, 1, false},
                                           ThicknessCase{"box_three_lights", false, {1.0f, 0.0f, 0.0f}, 2, false},
                                           ThicknessCase{"torus_twisting", true, {0.3f, -0.2f, -1.0f}, 0, true}),
                         [](const ::testing::TestParamInfo<ThicknessCase>& p) { return p.param.name; });

class GpuThicknessFrames : public test::GpuTest {};

// A deforming mesh's maps follow it: the next pose's map differs from the first's; a live light
// change reruns the technique's passes, a camera change only the draw.
TEST_F(GpuThicknessFrames, FollowsTheMeshAndTheLight) {
    Scene scene = test::makeTestScene(makeTorus(), 16, test::testMaterial(false), {0.3f, -0.2f, -1.0f});
    scene.technique.kind = Technique::Thickness;
    scene.technique.mapSize = 64;
    scene.deform.kind = DeformKind::Twist;
    auto renderer = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(renderer) << renderer.error().message;
    ASSERT_TRUE((*renderer)->renderFrame());
    auto first = (*renderer)->readLightDepthMaps();
    ASSERT_TRUE(first);
    (*renderer)->setTime(1.0);
    ASSERT_TRUE((*renderer)->renderFrame());
    EXPECT_TRUE(test::passRan((*renderer)->stats(), "lightdepth"));
    auto second = (*renderer)->readLightDepthMaps();
    ASSERT_TRUE(second);
    EXPECT_NE(*first, *second);

    Scene still = scene;
    still.deform.kind = DeformKind::None;
    auto r = Renderer::create(ctx(), still, RenderOptions{});
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE((*r)->renderFrame());
    Camera camera = still.camera;
    camera.position.x += 0.3f;
    (*r)->setCamera(camera);
    ASSERT_TRUE((*r)->renderFrame());
    EXPECT_FALSE(test::passRan((*r)->stats(), "lightdepth"));
    EXPECT_FALSE(test::passRan((*r)->stats(), "thickness"));
    EXPECT_TRUE(test::passRan((*r)->stats(), "draw"));
    Light light = still.light;
    light.direction = glm::normalize(glm::vec3(1.0f, 0.0f, -1.0f));
    (*r)->setLight(light);
    ASSERT_TRUE((*r)->renderFrame());
    EXPECT_TRUE(test::passRan((*r)->stats(), "lightdepth"));
    EXPECT_TRUE(test::passRan((*r)->stats(), "thickness"));
    EXPECT_FALSE((*r)->readGrid()) << "no voxel grid to read";
}

} // namespace
} // namespace stepmap
