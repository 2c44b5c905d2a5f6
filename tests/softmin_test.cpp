// Soft-min propagation (reference.h: softminPropagate; shaders/propagate_softmin.comp): the CPU
// reference against a brute-force sum over forward paths and its limits, and the GPU pass
// against the CPU reference path.
#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "grid_compare.h"
#include "reference/reference.h"
#include "render_both.h"
#include "render/renderer.h"
#include "scene/density.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

// The exact step map of `mesh` at resolution N, directional light along `light`.
reference::VoxelGrid exactGrid(const Mesh& mesh, int resolution, glm::vec3 light,
                               const PropagationSettings& settings,
                               const Material& material = defaultScene().material) {
    std::vector<uint32_t> indices;
    for (uint32_t i : mesh.indices)
        indices.push_back(mesh.weldIndex[i]);
    reference::VoxelGrid g =
        reference::voxelize(mesh.weldedPositions, indices, fitGrid(mesh.bounds(), resolution));
    reference::light(mesh.weldedPositions, indices, glm::normalize(light), material.transmittance, g);
    reference::cost(material, glm::mat4(1.0f), g);
    reference::propagate(settings, g);
    return g;
}

PropagationSettings exactEverywhere() {
    PropagationSettings p;
    p.cutoffRadiance = 0.0f;
    return p;
}

TEST(Softmin, TemperatureZeroIsTheExactStepMap) {
    reference::VoxelGrid g = exactGrid(makeSphere(), 16, {0, 0, 1}, {});
    reference::VoxelGrid s = g;
    reference::softminPropagate(0.0f, {}, s);
    EXPECT_EQ(s.w, g.w);
}

TEST(Softmin, EqualsTheSumOverEveryForwardPath) {
    // exp(-s(v) / tau) = sum over forward paths P ending at v (from a source) of
    // exp(-depth(P) / tau), depth = a(source) + the step costs: enumerated path by path here
    // (no sharing of subproblems, no ordering), on a grid small enough to do so.
    const float tau = 0.7f;
    PropagationSettings settings = exactEverywhere();
    reference::VoxelGrid g = exactGrid(makeBox(), 4, {0.3f, -0.2f, 1.0f}, settings);
    reference::VoxelGrid s = g;
    reference::softminPropagate(tau, settings, s);
    const GridSpec& spec = g.spec;
    const glm::vec3 lengths = reference::stepLengths(spec.voxelSize);
    // Sum of exp(-(depth of the path from a source to v) / tau) over every forward path to v.
    std::function<double(size_t)> paths = [&](size_t v) -> double {
        double total = std::isfinite(g.a[v]) ? std::exp(-double(g.a[v]) / tau) : 0.0;
        int x = int(v % size_t(spec.dims.x)), y = int(v / size_t(spec.dims.x) % size_t(spec.dims.y)),
            z = int(v / (size_t(spec.dims.x) * spec.dims.y));
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    int moved = (dx != 0) + (dy != 0) + (dz != 0);
                    if (!moved || !spec.contains(x + dx, y + dy, z + dz)) continue;
                    size_t u = spec.index(x + dx, y + dy, z + dz);
                    if (!(g.w[u] < g.w[v] - 0.5f * (g.cost[v] * lengths.x)))
                        continue; // forward: half a face step below
                    double step = double(g.cost[v] * lengths[moved - 1]);
                    total += paths(u) * std::exp(-step / tau);
                }
        return total;
    };
    size_t checked = 0;
    for (size_t v = 0; v < g.w.size(); ++v) {
        if (!std::isfinite(g.w[v])) continue;
        double expected = -double(tau) * std::log(paths(v));
        EXPECT_NEAR(s.w[v], expected, 1e-4 * (1.0 + std::fabs(expected))) << "voxel " << v;
        ++checked;
    }
    EXPECT_GT(checked, 20u);
}

TEST(Softmin, IsBelowTheShortestPathAndFallsWithTheTemperature) {
    PropagationSettings settings;
    reference::VoxelGrid g = exactGrid(makeTorus(), 24, {1, 0, 0.3f}, settings);
    reference::VoxelGrid cold = g, warm = g, hot = g;
    reference::softminPropagate(0.01f, settings, cold);
    reference::softminPropagate(0.1f, settings, warm);
    reference::softminPropagate(0.5f, settings, hot);
    const float cutoff = settings.cutoffDepth();
    size_t lowered = 0;
    for (size_t v = 0; v < g.w.size(); ++v) {
        if (!(g.w[v] < cutoff)) {
            EXPECT_EQ(hot.w[v], g.w[v]); // at or past the cutoff: kept
            continue;
        }
        EXPECT_LE(cold.w[v], g.w[v]);
        EXPECT_LE(warm.w[v], cold.w[v] + 1e-5f);
        EXPECT_LE(hot.w[v], warm.w[v] + 1e-5f);
        if (hot.w[v] < g.w[v] - 0.1f) ++lowered;
    }
    EXPECT_GT(lowered, 100u); // many near-shortest paths add up
    // Near tau = 0 it approaches the exact map: each step's soft-min is within tau ln(27) of the
    // min, and a path below the cutoff has at most cutoff / (cheapest step) steps.
    const float cheapest = stepCostPerUnit(defaultScene().material, 0) * g.spec.voxelSize;
    const float bound = 0.01f * std::log(27.0f) * (cutoff / cheapest + 1.0f);
    for (size_t v = 0; v < g.w.size(); ++v)
        if (g.w[v] < cutoff) {
            EXPECT_GE(cold.w[v], g.w[v] - bound) << "voxel " << v;
        }
}

// --- GPU vs CPU ----------------------------------------------------------------------------

struct SoftminCase {
    const char* name;
    int resolution;
    float temperature;
    bool rgb;
    bool core; // heterogeneous: a dense core
    bool cutoff;
    glm::vec3 light;
};
void PrintTo(const SoftminCase& c, std::ostream* out) {
    *out << c.name;
}

const SoftminCase kSoftminCases[] = {
    {"sphere_n24_t01_back", 24, 0.1f, false, false, true, {0, 0, 1}},
    {"torus_n32_t005_rgb_side", 32, 0.05f, true, false, true, {1, 0, 0}},
    {"torus_n16_t05_core_exact", 16, 0.5f, false, true, false, {0.3f, -0.2f, 1.0f}},
    {"box_n24_t03_oblique", 24, 0.3f, false, false, true, {0.3f, -0.2f, 1.0f}},
};

class GpuSoftmin : public test::GpuParamTest<SoftminCase> {};

TEST_P(GpuSoftmin, MatchesTheCpuReference) {
    const SoftminCase& c = GetParam();
    Material material = test::testMaterial(c.rgb);
    Mesh mesh = test::meshForCaseName(c.name);
    if (c.core) material.density = bakeCoreDensity(mesh.bounds(), 17, CoreDensity{});
    PropagationSettings propagation;
    if (!c.cutoff) propagation.cutoffRadiance = 0.0f;
    propagation.method = PropagationMethod::Softmin;
    propagation.temperature = c.temperature;
    Scene scene = test::makeTestScene(std::move(mesh), c.resolution, material, c.light, propagation);

    auto both = test::renderBoth(ctx(), scene);
    ASSERT_TRUE(both) << both.error().message;
    Renderer& gpu = *both->gpu;
    Renderer& cpu = *both->cpu;
    EXPECT_TRUE(test::passRan(gpu.stats(), "softmin"));
    std::printf("  %u submit(s)\n", gpu.stats().submits);
    auto gg = gpu.readGrid();
    auto cg = cpu.readGrid();
    ASSERT_TRUE(gg && cg);
    ASSERT_EQ(gg->exactW.size(), gg->w.size());
    ASSERT_EQ(cg->exactW.size(), cg->w.size());
    const float cutoff = scene.propagation.cutoffDepth();
    // The exact step map it started from, as every GPU stage test checks it.
    {
        reference::VoxelGrid gpuExact = *gg, cpuExact = *cg;
        gpuExact.w = gg->exactW;
        cpuExact.w = cg->exactW;
        reference::radiance(scene.propagation, gpuExact);
        reference::radiance(scene.propagation, cpuExact);
        test::expectGridsMatch(gpuExact, cpuExact, cutoff);
    }
    // The soft-min stage: the CPU reference run on the GPU's own w* (its forward neighbours are
    // decided by comparing w*, so the inputs must be the same bits), then radiance and shading.
    reference::VoxelGrid expected = *gg;
    expected.w = gg->exactW;
    reference::softminPropagate(c.temperature, scene.propagation, expected);
    reference::radiance(scene.propagation, expected);
    test::expectGridsMatch(*gg, expected, cutoff, /* wAbsolute = */ 1e-6);
    auto gv = gpu.readVertexRadiance();
    ASSERT_TRUE(gv);
    test::expectVertexRadianceMatch(*gv, reference::shade(scene.mesh.weldedPositions, expected));
    // And the whole CPU path: the forward margin of half a face step keeps w*'s last bits from
    // deciding which neighbours count.
    test::expectGridsMatch(*gg, *cg, cutoff, /* wAbsolute = */ 1e-6);
    auto cv = cpu.readVertexRadiance();
    ASSERT_TRUE(cv);
    test::expectVertexRadianceMatch(*gv, *cv);

    // Soft-min lowered w somewhere (it is not the exact map in disguise) and never raised it.
    PropagationSettings exact = scene.propagation;
    exact.method = PropagationMethod::Exact;
    Scene plain = scene;
    plain.propagation = exact;
    auto reference = Renderer::create(ctx(), plain, RenderOptions{});
    ASSERT_TRUE(reference) << reference.error().message;
    ASSERT_TRUE((*reference)->renderFrame());
    auto hard = (*reference)->readGrid();
    ASSERT_TRUE(hard);
    size_t lowered = 0;
    for (size_t i = 0; i < hard->w.size(); ++i) {
        EXPECT_LE(gg->w[i], hard->w[i]);
        lowered += gg->w[i] < hard->w[i] - 1e-3f;
    }
    EXPECT_GT(lowered, 10u);
}

INSTANTIATE_TEST_SUITE_P(Cases, GpuSoftmin, ::testing::ValuesIn(kSoftminCases),
                         [](const ::testing::TestParamInfo<SoftminCase>& i) {
                             return std::string(i.param.name);
                         });

class GpuSoftminZero : public test::GpuTest {};

TEST_F(GpuSoftminZero, TemperatureZeroRunsThePapersPassesAndImage) {
    Scene scene = test::makeTestScene(makeTorus(), 24, defaultScene().material, {0.3f, -0.2f, 1.0f});
    auto exact = Renderer::create(ctx(), scene, RenderOptions{});
    scene.propagation.method = PropagationMethod::Softmin;
    scene.propagation.temperature = 0.0f;
    auto zero = Renderer::create(ctx(), scene, RenderOptions{});
    ASSERT_TRUE(exact && zero);
    ASSERT_TRUE((*exact)->renderFrame());
    ASSERT_TRUE((*zero)->renderFrame());
    EXPECT_FALSE(test::hasPass((*zero)->stats(), "softmin"));
    std::vector<float> a, b;
    ASSERT_TRUE((*exact)->readImage(a));
    ASSERT_TRUE((*zero)->readImage(b));
    EXPECT_EQ(a, b);
}

} // namespace
} // namespace stepmap
