// The fluence method on the GPU (passes/fluence.h) against its CPU reference (reference/fluence.h,
// solved with Eigen): the deposited light power, the fluence, the surface voxels' exitance and the
// shaded vertices, on the shapes and media the step-map tests use (grey and RGB, homogeneous and
// heterogeneous, one light and several), the light-depth volume and the near-surface terms of the
// shaded vertices; and the solve's convergence and warm start.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "reference/fluence.h"
#include "render_both.h"
#include "render/renderer.h"
#include "scene/density.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

struct FluenceCase {
    std::string name;
    int resolution;
    bool rgb;
    bool heterogeneous;
    glm::vec3 light;
    bool pointLight; // a second light: a point light beside the object
};

std::ostream& operator<<(std::ostream& os, const FluenceCase& c) { return os << c.name; }

// The largest |gpu - cpu| over `count` values per block of `cpu`, relative to the block's largest
// |cpu| (values far below the peak are solved to the same absolute, not relative, accuracy).
double worstRelativeToPeak(const std::vector<double>& gpu, const std::vector<double>& cpu) {
    double peak = 0.0, worst = 0.0;
    for (double c : cpu) peak = std::max(peak, std::fabs(c));
    for (size_t i = 0; i < cpu.size(); ++i) worst = std::max(worst, std::fabs(gpu[i] - cpu[i]));
    return peak > 0.0 ? worst / peak : worst;
}

template <class T> std::vector<double> asDouble(const std::vector<T>& v) { return std::vector<double>(v.begin(), v.end()); }

class GpuFluence : public test::GpuParamTest<FluenceCase> {};

TEST_P(GpuFluence, MatchesTheEigenReference) {
    const FluenceCase& c = GetParam();
    Material material = test::testMaterial(c.rgb);
    material.sigmaS /= 4.0f; // a few mean free paths across the object, so light reaches its inside
    material.sigmaA /= 4.0f;
    Mesh mesh = test::meshForCaseName(c.name);
    if (c.heterogeneous) material.density = bakeCoreDensity(mesh.bounds(), 17, CoreDensity{});
    PropagationSettings propagation;
    propagation.method = PropagationMethod::Fluence;
    propagation.tolerance = 1e-5f;
    Scene scene = test::makeTestScene(std::move(mesh), c.resolution, material, c.light, propagation);
    if (c.pointLight) {
        Light point;
        point.type = LightType::Point;
        point.position = {0.9f, 0.4f, 0.6f};
        point.intensity = 0.5f;
        scene.moreLights.push_back(point);
    }

    auto both = test::renderBoth(ctx(), scene);
    ASSERT_TRUE(both) << both.error().message;
    Renderer& gpu = *both->gpu;
    Renderer& cpu = *both->cpu;
    const FrameStats& stats = gpu.stats();
    EXPECT_TRUE(test::passRan(stats, "fluence"));
    EXPECT_FALSE(test::hasPass(stats, "propagate"));
    EXPECT_FALSE(stats.fluenceCapped);
    EXPECT_LE(stats.fluenceResidual, propagation.tolerance);
    EXPECT_GE(stats.fluenceCycles, 1u);
    EXPECT_LE(stats.fluenceCycles, 20u); // multigrid: a few cycles per decade of residual
    EXPECT_EQ(stats.fluenceLostSamples, 0u);
    std::printf("  %s: %u V-cycles to relative residual %.2e, %u submit(s)\n", c.name.c_str(), stats.fluenceCycles,
                stats.fluenceResidual, stats.submits);

    auto gg = gpu.readGrid();
    auto cg = cpu.readGrid();
    ASSERT_TRUE(gg && cg);
    ASSERT_EQ(gg->solid, cg->solid);
    ASSERT_EQ(gg->surface, cg->surface);
    ASSERT_EQ(gg->fluenceSource.size(), cg->fluenceSource.size());
    ASSERT_EQ(gg->fluence.size(), cg->fluence.size());
    // The source: the same samples, marches and deposits; the GPU rounds each sample to 2^-32 of a
    // voxel face and its exp may differ in the last bits.
    double total = 0.0;
    for (double p : cg->fluenceSource) total += p;
    ASSERT_GT(total, 0.0);
    size_t sourceMismatches = 0;
    for (size_t i = 0; i < cg->fluenceSource.size(); ++i)
        if (std::fabs(gg->fluenceSource[i] - cg->fluenceSource[i]) > 1e-4 * std::fabs(cg->fluenceSource[i]) + 1e-9 * total)
            ++sourceMismatches;
    EXPECT_EQ(sourceMismatches, 0u);
    // The fluence and the exitance: the GPU's multigrid to a relative residual of 1e-5 in float,
    // Eigen's CG to 1e-10 in double. Measured: within 3e-5 of the peak (exitance 5e-6); asserted 1e-3.
    const double phiError = worstRelativeToPeak(asDouble(gg->fluence), asDouble(cg->fluence));
    // Exitance at the surface voxels (the GPU's grid read-back has it at every solid voxel, the
    // reference only where shade reads it).
    std::vector<double> gpuExitance, cpuExitance;
    const size_t voxels = gg->spec.voxelCount();
    for (size_t i = 0; i < gg->radiance.size(); ++i)
        if (gg->surface[i % voxels]) {
            gpuExitance.push_back(gg->radiance[i]);
            cpuExitance.push_back(cg->radiance[i]);
        }
    const double exitanceError = worstRelativeToPeak(gpuExitance, cpuExitance);
    std::printf("  fluence within %.2e of the peak, exitance within %.2e\n", phiError, exitanceError);
    EXPECT_LT(phiError, 1e-3);
    EXPECT_LT(exitanceError, 1e-3);
    for (float phi : gg->fluence) ASSERT_GE(phi, -1e-6f * float(total));
    // The light-depth volume (single scattering is on by default): the same marches in float.
    ASSERT_FALSE(cg->fluenceLightDepth.empty());
    ASSERT_EQ(gg->fluenceLightDepth.size(), cg->fluenceLightDepth.size());
    const double depthError = worstRelativeToPeak(asDouble(gg->fluenceLightDepth), asDouble(cg->fluenceLightDepth));
    std::printf("  light-depth volume within %.2e of the peak\n", depthError);
    EXPECT_LT(depthError, 1e-5);
    // The shaded vertices with the near-surface terms (all on by default): the gather, the
    // directional exit and the marched single scattering.
    auto gv = gpu.readVertexRadiance();
    auto cv = cpu.readVertexRadiance();
    ASSERT_TRUE(gv && cv);
    const double vertexError = worstRelativeToPeak(asDouble(*gv), asDouble(*cv));
    std::printf("  shaded vertices within %.2e of the peak\n", vertexError);
    EXPECT_LT(vertexError, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Shapes, GpuFluence,
                         ::testing::Values(FluenceCase{"torus_back_grey", 24, false, false, {0.0f, 0.0f, -1.0f}, false},
                                           FluenceCase{"sphere_side_rgb", 20, true, false, {1.0f, -0.2f, 0.1f}, false},
                                           FluenceCase{"box_core_rgb", 20, true, true, {0.3f, -0.5f, -1.0f}, false},
                                           FluenceCase{"torus_two_lights", 24, false, true, {0.2f, 0.1f, -1.0f}, true}),
                         [](const ::testing::TestParamInfo<FluenceCase>& p) { return p.param.name; });

class GpuFluenceFrames : public test::GpuTest {};

// A second frame after a small change of the light starts from the first frame's fluence and needs
// fewer V-cycles than the first, which started from 0; a frame where nothing changed runs no solve.
TEST_F(GpuFluenceFrames, WarmStartNeedsFewerCycles) {
    PropagationSettings propagation;
    propagation.method = PropagationMethod::Fluence;
    propagation.tolerance = 1e-4f;
    Material material = test::testMaterial(false);
    Scene scene = test::makeTestScene(makeTorus(), 32, material, {0.0f, 0.0f, -1.0f}, propagation);
    auto r = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE((*r)->renderFrame());
    const uint32_t cold = (*r)->stats().fluenceCycles;
    ASSERT_TRUE((*r)->renderFrame());
    EXPECT_FALSE(test::passRan((*r)->stats(), "fluence"));
    Light turned = scene.light;
    turned.direction = glm::normalize(glm::vec3(0.05f, 0.0f, -1.0f));
    (*r)->setLight(turned);
    ASSERT_TRUE((*r)->renderFrame());
    const uint32_t warm = (*r)->stats().fluenceCycles;
    std::printf("  V-cycles from 0: %u; after the light turned by 3 degrees: %u (start residual %.2e)\n", cold, warm,
                (*r)->stats().fluenceStartResidual);
    EXPECT_TRUE(test::passRan((*r)->stats(), "fluence"));
    EXPECT_LT(warm, cold);
    EXPECT_LT((*r)->stats().fluenceStartResidual, 0.5f);
}

// The hard cap stops a solve that the tolerance would not: the frame says so and still draws.
TEST_F(GpuFluenceFrames, TheCapStopsTheSolve) {
    PropagationSettings propagation;
    propagation.method = PropagationMethod::Fluence;
    propagation.tolerance = 1e-7f;
    propagation.maxCycles = 2;
    Scene scene = test::makeTestScene(makeSphere(), 32, test::testMaterial(false), {0.0f, 0.0f, -1.0f}, propagation);
    auto r = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE((*r)->renderFrame());
    EXPECT_EQ((*r)->stats().fluenceCycles, 2u);
    EXPECT_TRUE((*r)->stats().fluenceCapped);
    EXPECT_GT((*r)->stats().fluenceResidual, 1e-7f);
}

} // namespace
} // namespace stepmap
