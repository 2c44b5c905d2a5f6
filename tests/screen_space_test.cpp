// The screen-space technique (passes/screen_space.h): the separable kernel of Burley's profile
// (reference::screenSpaceKernel) on the CPU, and on lavapipe the GPU's blur against
// reference::screenSpaceBlur applied to the very image the draw gave it (the same frame rendered
// without the blur), no light bleeding onto the background, and no voxel pass in the graph.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "reference/screen_space.h"
#include "render/renderer.h"
#include "render_both.h"
#include "screen_space_shared.h"

namespace stepmap {
namespace {

Material referenceMedium() {
    Material m;
    m.sigmaS = glm::vec3(20.0f);
    m.sigmaA = glm::vec3(1.0f);
    return m;
}

TEST(ScreenSpaceKernel, WeightsSumToOneAndAreSymmetricAndPeaked) {
    for (int taps : {3, 9, 25, 63}) {
        shader::ScreenSpaceParams p{};
        reference::screenSpaceKernel(referenceMedium(), taps, p);
        ASSERT_EQ(p.size.z, taps);
        glm::vec3 sum(0.0f);
        for (int i = 0; i < taps; ++i) {
            sum += glm::vec3(p.taps[i]);
            const glm::vec4 mirror = p.taps[taps - 1 - i];
            EXPECT_NEAR(p.taps[i].w, -mirror.w, 1e-6f);
            EXPECT_NEAR(p.taps[i].x, mirror.x, 1e-6f);
            if (i > 0) {
                EXPECT_GT(p.taps[i].w, p.taps[i - 1].w) << "offsets increase";
            }
        }
        EXPECT_NEAR(sum.x, 1.0f, 1e-5f);
        EXPECT_NEAR(sum.z, 1.0f, 1e-5f);
        EXPECT_EQ(p.taps[taps / 2].w, 0.0f);
        EXPECT_NEAR(p.projection.y, -p.taps[0].w, 1e-6f) << "the outer taps sit at the radius";
    }
}

TEST(ScreenSpaceKernel, WidthFollowsTheMediumAndColour) {
    const glm::vec3 d = reference::burleyDistance(referenceMedium());
    // sigma_t' = 21, A = 0.523: s = 1.85 - A + 7 |A - 0.8|^3, d = 1 / (sigma_t' s).
    const float a = 0.52345f, s = 1.85f - a + 7.0f * std::pow(0.8f - a, 3.0f);
    EXPECT_NEAR(d.x, 1.0f / (21.0f * s), 1e-4f);
    Material denser = referenceMedium();
    denser.sigmaS *= 2.0f;
    denser.sigmaA *= 2.0f;
    EXPECT_NEAR(reference::burleyDistance(denser).x, 0.5f * d.x, 1e-5f) << "twice the coefficients, half the width";
    Material skin = referenceMedium();
    skin.sigmaA = {0.5f, 2.0f, 8.0f}; // red absorbs least: widest
    const glm::vec3 ds = reference::burleyDistance(skin);
    EXPECT_GT(ds.x, ds.y);
    EXPECT_GT(ds.y, ds.z);
    // The narrower channel puts more weight on the centre tap.
    shader::ScreenSpaceParams p{};
    reference::screenSpaceKernel(skin, 25, p);
    EXPECT_GT(p.taps[12].z, p.taps[12].x);
}

class GpuScreenSpace : public test::GpuTest {};

TEST_F(GpuScreenSpace, TheBlurMatchesItsReferenceOnTheDrawnImage) {
    Material material = test::testMaterial(true);
    material.sigmaS /= 8.0f;
    material.sigmaA /= 8.0f;
    Scene scene = test::makeTestScene(makeTorus(), 16, material, {0.2f, -0.3f, -1.0f}); // lit from the camera's side
    scene.imageSize = {96, 80};
    scene.technique.kind = Technique::ScreenSpace;
    scene.technique.mapSize = 64;
    scene.technique.taps = 17;
    RenderOptions unblurred;
    unblurred.screenSpaceBlur = false;
    auto input = Renderer::create(ctx(), scene, unblurred);
    auto output = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(input) << input.error().message;
    ASSERT_TRUE(output) << output.error().message;
    ASSERT_TRUE((*input)->renderFrame());
    ASSERT_TRUE((*output)->renderFrame());
    const FrameStats& stats = (*output)->stats();
    for (const char* pass : {"lightdepth", "irradiance", "draw", "ssblur"}) EXPECT_TRUE(test::passRan(stats, pass)) << pass;
    for (const char* voxelPass : {"voxelize", "light", "propagate", "radiance", "shade", "fluence", "thickness"})
        EXPECT_FALSE(test::hasPass(stats, voxelPass)) << voxelPass;
    EXPECT_FALSE(test::hasPass((*input)->stats(), "ssblur"));

    std::vector<float> in, out;
    ASSERT_TRUE((*input)->readImage(in));
    ASSERT_TRUE((*output)->readImage(out));
    const size_t pixels = size_t(scene.imageSize.x) * scene.imageSize.y;
    std::vector<glm::vec4> drawn(pixels);
    size_t object = 0;
    for (size_t i = 0; i < pixels; ++i) {
        drawn[i] = glm::vec4(in[4 * i], in[4 * i + 1], in[4 * i + 2], in[4 * i + 3]);
        object += drawn[i].w > 0.0f;
    }
    EXPECT_GT(object, pixels / 10);
    shader::ScreenSpaceParams params{};
    reference::screenSpaceKernel(scene.material, scene.technique.taps, params);
    params.size = glm::ivec4(scene.imageSize.x, scene.imageSize.y, params.size.z, 0);
    params.projection.x = float(scene.imageSize.y) / (2.0f * std::tan(glm::radians(scene.camera.fovYDegrees) * 0.5f));
    params.projection.z = 1.0f; // the default look: no gain, no tone map
    params.projection.w = 0.0f;
    const std::vector<glm::vec4> expected = reference::screenSpaceBlur(drawn, params);
    float peak = 0.0f, worst = 0.0f, changed = 0.0f;
    for (size_t i = 0; i < pixels; ++i)
        for (int c = 0; c < 3; ++c) {
            const float e = expected[i][c], g = out[4 * i + size_t(c)];
            peak = std::max(peak, e);
            worst = std::max(worst, std::fabs(e - g));
            changed = std::max(changed, std::fabs(g - drawn[i][c]));
            if (drawn[i].w == 0.0f) {
                EXPECT_EQ(g, drawn[i][c]) << "background pixel " << i << " must keep the background";
            }
        }
    for (size_t i = 0; i < pixels; ++i) EXPECT_EQ(out[4 * i + 3], 1.0f);
    EXPECT_GT(peak, 0.0f);
    EXPECT_GT(changed, 0.01f * peak) << "the blur should change the image";
    EXPECT_LE(worst, 2e-3f * peak) << "half-float colour: a few units in the last place";
    std::printf("  %zu object pixels, peak %.4f, largest change %.4f, worst GPU-CPU difference %.2e\n", object, peak, changed, worst);
}

} // namespace
} // namespace stepmap
