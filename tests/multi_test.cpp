// Several step maps (reference/multi.h, multi_shared.h; passes/multi.h): the CPU reference against
// its definition (one map per light = each light's own step map; clusters partition the sources,
// weights sum to 1, one cluster is the paper's map exactly), and the GPU passes against the CPU
// reference path.
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "grid_compare.h"
#include "reference/multi.h"
#include "reference/reference.h"
#include "render_both.h"
#include "render/light_list.h"
#include "render/renderer.h"
#include "scene/density.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

struct CpuGrid {
    reference::VoxelGrid grid;
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;
};

// Voxelize, light and cost `mesh` at resolution N for `lights` (object = grid frame), then the
// sources of `settings` (several maps when settings.multi()), propagate and radiance.
CpuGrid cpuGrid(const Mesh& mesh, int resolution, const shader::LightList& lights,
                const PropagationSettings& settings, const Material& material = defaultScene().material) {
    CpuGrid c;
    c.positions = mesh.weldedPositions;
    for (uint32_t i : mesh.indices)
        c.indices.push_back(mesh.weldIndex[i]);
    c.grid = reference::voxelize(c.positions, c.indices, fitGrid(mesh.bounds(), resolution));
    c.grid.channels = material.isGrey() ? 1 : 3;
    reference::light(c.positions, c.indices, lights, material.transmittance, c.grid);
    reference::cost(material, glm::mat4(1.0f), c.grid);
    if (settings.multi())
        reference::multiSources(c.positions, c.indices, lights, material.transmittance, settings, c.grid);
    reference::propagate(settings, c.grid);
    reference::radiance(settings, c.grid);
    return c;
}

PropagationSettings multi(int clusters) {
    PropagationSettings p;
    p.method = PropagationMethod::Multi;
    p.clusters = clusters;
    return p;
}

TEST(Multi, OneClusterIsThePapersStepMapExactly) {
    const shader::LightList light =
        reference::singleDirectionalLight(glm::normalize(glm::vec3(1, 0.2f, 0.1f)));
    CpuGrid paper = cpuGrid(makeTorus(), 24, light, {});
    CpuGrid one = cpuGrid(makeTorus(), 24, light, multi(1));
    ASSERT_EQ(one.grid.maps, 1);
    EXPECT_EQ(one.grid.mapWeights, std::vector<float>{1.0f});
    EXPECT_EQ(one.grid.w, paper.grid.w);
    EXPECT_EQ(one.grid.radiance, paper.grid.radiance);
}

TEST(Multi, ClustersPartitionTheSourcesAndNeverBrightenThePaper) {
    const shader::LightList light =
        reference::singleDirectionalLight(glm::normalize(glm::vec3(0.2f, -0.1f, 1.0f)));
    CpuGrid paper = cpuGrid(makeSphere(), 24, light, {});
    for (int k : {2, 4, 8}) {
        CpuGrid c = cpuGrid(makeSphere(), 24, light, multi(k));
        const size_t count = c.grid.spec.voxelCount();
        ASSERT_EQ(c.grid.maps, k);
        std::vector<size_t> perCluster(size_t(k), 0);
        for (size_t v = 0; v < count; ++v) {
            int holders = 0;
            for (int m = 0; m < k; ++m) {
                float a = c.grid.mapSources[size_t(m) * count + v];
                if (std::isfinite(a)) {
                    EXPECT_EQ(a, c.grid.a[v]);
                    ++holders;
                    ++perCluster[size_t(m)];
                }
            }
            EXPECT_EQ(holders, std::isfinite(c.grid.a[v]) ? 1 : 0) << "voxel " << v;
        }
        float weightSum = 0.0f;
        for (int m = 0; m < k; ++m) {
            EXPECT_GT(perCluster[size_t(m)], 0u) << "cluster " << m << " of " << k << " is empty";
            EXPECT_GT(c.grid.mapWeights[size_t(m)], 0.0f);
            weightSum += c.grid.mapWeights[size_t(m)];
        }
        EXPECT_NEAR(weightSum, 1.0f, 1e-5f);
        // Each map's w is at least the paper's (fewer sources), so the weighted mean is at most
        // exp(-w); and it is darker somewhere.
        size_t darker = 0;
        for (size_t i = 0; i < paper.grid.radiance.size(); ++i) {
            for (int m = 0; m < k; ++m)
                EXPECT_GE(c.grid.w[size_t(m) * count + i], paper.grid.w[i]);
            EXPECT_LE(c.grid.radiance[i], paper.grid.radiance[i] * (1.0f + 1e-5f));
            darker += c.grid.radiance[i] < 0.9f * paper.grid.radiance[i];
        }
        EXPECT_GT(darker, 50u) << k << " clusters";
    }
}

TEST(Multi, OneMapPerLightIsEachLightsOwnStepMap) {
    std::vector<Light> lights(2);
    lights[0].direction = glm::normalize(glm::vec3(1, 0, 0.2f));
    lights[1].type = LightType::Point;
    lights[1].position = {-0.2f, 0.1f, -2.0f};
    lights[1].intensity = 3.0f;
    auto frame = makeLightFrame(lights, glm::mat4(1.0f), glm::vec3(0.0f));
    ASSERT_TRUE(frame);
    CpuGrid both = cpuGrid(makeTorus(), 20, frame->list, multi(4));
    ASSERT_EQ(both.grid.maps, 2); // per light: the cluster count does not apply
    EXPECT_EQ(both.grid.mapWeights, (std::vector<float>{1.0f, 1.0f}));
    CpuGrid single = cpuGrid(makeTorus(), 20, frame->list, {});
    const size_t count = both.grid.spec.voxelCount();
    std::vector<float> sum(count, 0.0f);
    for (int k = 0; k < 2; ++k) {
        shader::LightList one{};
        one.count = glm::ivec4(1, 0, 0, 0);
        one.lights[0] = frame->list.lights[k]; // with its share of the irradiance
        CpuGrid alone = cpuGrid(makeTorus(), 20, one, {});
        EXPECT_EQ(std::vector<float>(both.grid.w.begin() + std::ptrdiff_t(k * count),
                                     both.grid.w.begin() + std::ptrdiff_t((k + 1) * count)),
                  alone.grid.w)
            << "light " << k;
        for (size_t v = 0; v < count; ++v)
            sum[v] += alone.grid.radiance[v];
    }
    EXPECT_EQ(both.grid.radiance, sum);
    // Light adds: never darker than the one map of the lights' summed sources (up to rounding).
    for (size_t v = 0; v < count; ++v)
        EXPECT_GE(both.grid.radiance[v], single.grid.radiance[v] * (1.0f - 1e-5f));
}

TEST(Multi, SceneKeysAreChecked) {
    PropagationSettings p = multi(4);
    EXPECT_EQ(reference::planStepMaps(p, 1).maps, 4);
    EXPECT_FALSE(reference::planStepMaps(p, 1).perLight);
    EXPECT_EQ(reference::planStepMaps(p, 3).maps, 3);
    EXPECT_TRUE(reference::planStepMaps(p, 3).perLight);
    EXPECT_EQ(reference::planStepMaps(PropagationSettings{}, 3).maps, 1);
}

// --- GPU vs CPU ----------------------------------------------------------------------------

struct MultiCase {
    const char* name;
    int resolution;
    int clusters;
    int lights; // 1: clusters; more: one map per light
    bool rgb;
    bool core;
    bool cutoff;
    glm::vec3 light;
};
void PrintTo(const MultiCase& c, std::ostream* out) {
    *out << c.name;
}

const MultiCase kMultiCases[] = {
    {"sphere_n24_k4_back", 24, 4, 1, false, false, true, {0, 0, 1}},
    {"torus_n32_k3_rgb_side", 32, 3, 1, true, false, true, {1, 0, 0}},
    {"box_n20_k8_core_exact", 20, 8, 1, false, true, false, {0.3f, -0.2f, 1.0f}},
    {"torus_n24_k1_side", 24, 1, 1, false, false, true, {1, 0.1f, 0.2f}},
    {"sphere_n24_lights3_rgb", 24, 4, 3, true, false, true, {0.2f, 0, 1}},
};

class GpuMulti : public test::GpuParamTest<MultiCase> {};

Scene multiScene(const MultiCase& c) {
    Material material = test::testMaterial(c.rgb);
    Mesh mesh = test::meshForCaseName(c.name);
    if (c.core) material.density = bakeCoreDensity(mesh.bounds(), 17, CoreDensity{});
    PropagationSettings propagation = multi(c.clusters);
    if (!c.cutoff) propagation.cutoffRadiance = 0.0f;
    Scene scene = test::makeTestScene(std::move(mesh), c.resolution, material, c.light, propagation);
    for (int l = 1; l < c.lights; ++l) {
        Light extra;
        extra.type = l == 1 ? LightType::Point : LightType::Spot;
        extra.position = l == 1 ? glm::vec3(1.5f, 0.5f, 0.0f) : glm::vec3(0.0f, -2.0f, 0.3f);
        extra.direction = glm::normalize(-extra.position);
        extra.spotAngleDegrees = 40.0f;
        extra.colour = l == 1 ? glm::vec3(1.0f, 0.6f, 0.4f) : glm::vec3(0.5f, 0.7f, 1.0f);
        extra.intensity = 2.0f;
        scene.moreLights.push_back(extra);
    }
    return scene;
}

TEST_P(GpuMulti, MatchesTheCpuReference) {
    const MultiCase& c = GetParam();
    Scene scene = multiScene(c);
    auto both = test::renderBoth(ctx(), scene);
    ASSERT_TRUE(both) << both.error().message;
    Renderer& gpu = *both->gpu;
    Renderer& cpu = *both->cpu;
    EXPECT_TRUE(test::passRan(gpu.stats(), "multisources"));
    auto gg = gpu.readGrid();
    auto cg = cpu.readGrid();
    ASSERT_TRUE(gg && cg);
    const int maps = c.lights > 1 ? c.lights : c.clusters;
    ASSERT_EQ(gg->maps, maps);
    ASSERT_EQ(cg->maps, maps);
    // Sources of each map: the same voxels, a to reference.h's 1e-5.
    ASSERT_EQ(gg->mapSources.size(), cg->mapSources.size());
    test::Mismatches sources("map sources");
    for (size_t i = 0; i < cg->mapSources.size(); ++i)
        if (!test::closeEnough(gg->mapSources[i], cg->mapSources[i], 0.0, 1e-5))
            sources.add(i, gg->mapSources[i], cg->mapSources[i]);
    sources.expectNone();
    ASSERT_EQ(gg->mapWeights.size(), cg->mapWeights.size());
    for (size_t k = 0; k < cg->mapWeights.size(); ++k)
        EXPECT_NEAR(gg->mapWeights[k], cg->mapWeights[k], 1e-5f) << "map " << k;
    // Every map's w (maps x channels planes) and the summed radiance.
    test::expectGridsMatch(*gg, *cg, scene.propagation.cutoffDepth());
    auto gv = gpu.readVertexRadiance();
    auto cv = cpu.readVertexRadiance();
    ASSERT_TRUE(gv && cv);
    test::expectVertexRadianceMatch(*gv, *cv);
    // The GPU's maps are each the exact step map of the GPU's own sources.
    reference::VoxelGrid dijkstra = *gg;
    reference::propagate(scene.propagation, dijkstra);
    reference::radiance(scene.propagation, dijkstra);
    test::expectGridsMatch(*gg, dijkstra, scene.propagation.cutoffDepth());
}

INSTANTIATE_TEST_SUITE_P(Cases, GpuMulti, ::testing::ValuesIn(kMultiCases),
                         [](const ::testing::TestParamInfo<MultiCase>& i) {
                             return std::string(i.param.name);
                         });

class GpuMultiOne : public test::GpuTest {};

TEST_F(GpuMultiOne, OneClusterGivesThePapersStepMapAndImage) {
    Scene scene = test::makeTestScene(makeTorus(), 24, defaultScene().material, {0.3f, -0.2f, 1.0f});
    auto exact = Renderer::create(ctx(), scene, RenderOptions{});
    scene.propagation = multi(1);
    auto one = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(exact) << exact.error().message;
    ASSERT_TRUE(one) << one.error().message;
    ASSERT_TRUE((*exact)->renderFrame());
    ASSERT_TRUE((*one)->renderFrame());
    auto ge = (*exact)->readGrid();
    auto go = (*one)->readGrid();
    ASSERT_TRUE(ge && go);
    EXPECT_EQ(go->w, ge->w);
    EXPECT_EQ(go->radiance, ge->radiance);
    std::vector<float> a, b;
    ASSERT_TRUE((*exact)->readImage(a));
    ASSERT_TRUE((*one)->readImage(b));
    EXPECT_EQ(a, b);
}

TEST_F(GpuMultiOne, ChangingTheLightCountOfPerLightMapsIsAnError) {
    Scene scene = test::makeTestScene(makeSphere(), 16, defaultScene().material, {0, 0, 1}, multi(4));
    scene.moreLights.push_back(Light{});
    auto r = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE((*r)->renderFrame());
    Status s = (*r)->setLights({Light{}});
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("new Renderer"), std::string::npos) << s.error().message;
    std::vector<Light> moved(2);
    moved[1].direction = glm::normalize(glm::vec3(1, 0, 0));
    EXPECT_TRUE((*r)->setLights(moved));
    EXPECT_TRUE((*r)->renderFrame());
}

} // namespace
} // namespace stepmap
