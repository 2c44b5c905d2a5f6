// The RGB step map in one pass (RenderOptions::propagateRgbTogether, propagate_bricks_rgb.comp):
// the three colour channels relaxed together as a vec3 per voxel give every channel's exact step
// map, as the CPU Dijkstra does, and the same as the one-work-item-per-channel path.
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "grid_compare.h"
#include "reference/reference.h"
#include "render/renderer.h"
#include "scene/density.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

struct RgbCase {
    const char* name;
    int resolution;
    bool veins;
    bool cutoff;
    int sweepPairs;
    int clusters; // 0: the paper's single map; else several step maps
    glm::vec3 light;
};
void PrintTo(const RgbCase& c, std::ostream* out) {
    *out << c.name;
}

const RgbCase kRgbCases[] = {
    {"torus_n32_side", 32, false, true, 0, 0, {1, 0, 0}},
    {"sphere_n40_veins_exact", 40, true, false, 0, 0, {0.3f, -0.2f, 1.0f}},
    {"box_n24_requeue", 24, false, true, 1, 0, {0, 0, 1}},
    {"torus_n24_multi3", 24, false, true, 0, 3, {0.2f, 1, 0.3f}},
};

class GpuRgbTogether : public test::GpuParamTest<RgbCase> {};

TEST_P(GpuRgbTogether, MatchesDijkstraAndThePlanarPath) {
    const RgbCase& c = GetParam();
    Material material = defaultScene().material;
    material.sigmaS = {150.0f, 80.0f, 40.0f}; // skin-like: red scatters furthest
    material.sigmaA = {5.0f, 10.0f, 20.0f};
    const std::string name = c.name;
    Mesh mesh = name.rfind("sphere", 0) == 0 ? makeSphere()
                : name.rfind("box", 0) == 0  ? makeBox()
                                             : makeTorus();
    if (c.veins) material.density = bakeVeinDensity(mesh.bounds(), 24, VeinDensity{});
    PropagationSettings propagation;
    if (!c.cutoff) propagation.cutoffRadiance = 0.0f;
    if (c.clusters > 0) {
        propagation.method = PropagationMethod::Multi;
        propagation.clusters = c.clusters;
    }
    Scene scene = test::makeTestScene(std::move(mesh), c.resolution, material, c.light, propagation);
    auto together = Renderer::create(
        ctx(), scene, RenderOptions{.propagationSweepPairs = c.sweepPairs, .propagateRgbTogether = true});
    auto planar = Renderer::create(
        ctx(), scene, RenderOptions{.propagationSweepPairs = c.sweepPairs, .propagateRgbTogether = false});
    ASSERT_TRUE(together) << together.error().message;
    ASSERT_TRUE(planar) << planar.error().message;
    ASSERT_EQ((*together)->channels(), 3);
    ASSERT_TRUE((*together)->renderFrame());
    ASSERT_TRUE((*planar)->renderFrame());
    std::printf("  rounds: together %u, planar %u; visits together %u, planar %u\n",
                (*together)->stats().propagationRounds, (*planar)->stats().propagationRounds,
                (*together)->stats().propagationBrickVisits, (*planar)->stats().propagationBrickVisits);
    auto gt = (*together)->readGrid();
    auto gp = (*planar)->readGrid();
    ASSERT_TRUE(gt && gp);
    const float cutoff = scene.propagation.cutoffDepth();
    // Dijkstra on the very grid the GPU propagated (same sources and costs).
    reference::VoxelGrid dijkstra = *gt;
    reference::propagate(scene.propagation, dijkstra);
    reference::radiance(scene.propagation, dijkstra);
    test::expectGridsMatch(*gt, dijkstra, cutoff);
    test::expectGridsMatch(*gt, *gp, cutoff);
    auto vt = (*together)->readVertexRadiance();
    auto vp = (*planar)->readVertexRadiance();
    ASSERT_TRUE(vt && vp);
    test::expectVertexRadianceMatch(*vt, *vp);
}

INSTANTIATE_TEST_SUITE_P(Cases, GpuRgbTogether, ::testing::ValuesIn(kRgbCases),
                         [](const ::testing::TestParamInfo<RgbCase>& i) {
                             return std::string(i.param.name);
                         });

} // namespace
} // namespace stepmap
