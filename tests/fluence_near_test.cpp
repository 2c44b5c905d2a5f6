// Physics tests of the fluence method's near-surface terms in its CPU reference
// (engine/reference/fluence.h, shaders/shared/fluence_shared.h): the unscattered share conserves
// power and matches exp(-sigma_t t) through a slab; the marched single scattering matches the
// classical single-scattering term of a lit half-space; the directional exit is (2 + 3 cos_o) / 4.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "core/grid.h"
#include "fluence_shared.h"
#include "light_shared.h"
#include "reference/fluence.h"
#include "reference/reference.h"
#include "scene/mesh_io.h"

namespace stepmap::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;

Material medium(float sigmaS, float sigmaA, float transmittance = 0.8f) {
    Material m;
    m.sigmaS = glm::vec3(sigmaS);
    m.sigmaA = glm::vec3(sigmaA);
    m.transmittance = transmittance;
    m.calibration = Calibration::Paper;
    return m;
}

VoxelGrid gridFor(const Mesh& m, int N, const Material& material) {
    VoxelGrid g = voxelize(m.positions, m.indices, fitGrid(m.bounds(), N));
    g.channels = 1;
    cost(material, glm::mat4(1.0f), g);
    return g;
}

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// Power taken off for the unscattered share, plus the power that still feeds the diffusion, equals
// the power the source has without it: to rounding, on a thick sphere, a thin plate and a box lit
// at an angle.
TEST(FluenceNearSurface, UnscatteredShareConservesPower) {
    struct Case {
        const char* name;
        Mesh mesh;
        glm::vec3 light;
        float expectedAtMost; // the unscattered share of the power
    };
    const Case cases[] = {{"sphere", makeSphere(0.5f, 96, 64), {0.3f, -1.0f, 0.2f}, 0.03f},
                          {"plate", makePlate(1.0f, 0.7f, 0.05f), {0.0f, 0.2f, -1.0f}, 0.6f},
                          {"box", makeBox({0.5f, 0.3f, 0.2f}), {0.5f, -0.4f, -1.0f}, 0.1f}};
    const Material material = medium(20.0f, 1.0f);
    for (const Case& c : cases) {
        for (int N : {32, 64}) {
            VoxelGrid g = gridFor(c.mesh, N, material);
            const shader::LightList lights = singleDirectionalLight(glm::normalize(c.light));
            const std::vector<float> density = fluenceDensity(material, g);
            FluenceGrid without, with;
            FluenceMedium m = fluenceMedium(material);
            fluenceSource(c.mesh.positions, c.mesh.indices, lights, m, density, g, without);
            m.unscattered = true;
            fluenceSource(c.mesh.positions, c.mesh.indices, lights, m, density, g, with);
            const double total = sum(without.source);
            ASSERT_GT(total, 0.0);
            const double share = with.unscatteredPower / total;
            std::printf("%s, N = %d: %.2f %% of the power crosses unscattered\n", c.name, N, 100.0 * share);
            EXPECT_NEAR((sum(with.source) + with.unscatteredPower) / total, 1.0, 1e-9);
            EXPECT_GT(share, 0.0);
            EXPECT_LT(share, c.expectedAtMost);
        }
    }
}

// Light along the normal of a slab of thickness t crosses it unscattered with probability
// exp(-sigma_t t): the share the source leaves out, within the voxels' rounding of t.
TEST(FluenceNearSurface, UnscatteredShareThroughASlab) {
    const Mesh plate = makePlate(1.0f, 1.0f, 0.125f);
    for (float sigmaT : {8.0f, 16.0f}) {
        const Material material = medium(sigmaT - 0.5f, 0.5f);
        VoxelGrid g = gridFor(plate, 64, material);
        const shader::LightList lights = singleDirectionalLight({0.0f, 0.0f, -1.0f});
        FluenceMedium m = fluenceMedium(material);
        m.unscattered = true;
        FluenceGrid f;
        fluenceSource(plate.positions, plate.indices, lights, m, fluenceDensity(material, g), g, f);
        const double share = f.unscatteredPower / (sum(f.source) + f.unscatteredPower);
        // The solid voxels across the plate set the chord the march sees.
        int across = 0;
        const glm::ivec3 mid = g.spec.dims / 2;
        for (int z = 0; z < g.spec.dims.z; ++z) across += g.solid[g.spec.index(mid.x, mid.y, z)];
        const double voxelThickness = double(across) * g.spec.voxelSize;
        std::printf("sigma_t %.0f: unscattered %.4f, exp(-sigma_t t) %.4f at t = 0.125, %.4f at the voxels' %.4f\n", sigmaT, share,
                    std::exp(-sigmaT * 0.125), std::exp(-sigmaT * voxelThickness), voxelThickness);
        EXPECT_NEAR(share, std::exp(-sigmaT * voxelThickness), 0.05 * std::exp(-sigmaT * voxelThickness));
        EXPECT_NEAR(share, std::exp(-sigmaT * 0.125), 0.25 * std::exp(-sigmaT * 0.125));
    }
}

// The shading of one vertex on the lit face of a thick box, with the diffusion part 0.
float shadeOneVertex(const Mesh& box, int N, const Material& material, glm::vec3 vertex, glm::vec3 normal, glm::vec3 eye,
                     glm::vec3 light, bool single, bool exit, float radiance) {
    VoxelGrid g = gridFor(box, N, material);
    g.radiance.assign(g.spec.voxelCount(), 0.0f);
    for (size_t v = 0; v < g.radiance.size(); ++v)
        if (g.surface[v]) g.radiance[v] = radiance;
    const shader::LightList lights = singleDirectionalLight(glm::normalize(light));
    const std::vector<float> density = fluenceDensity(material, g);
    PropagationSettings s;
    s.method = PropagationMethod::Fluence;
    s.singleScattering = single;
    s.directionalExit = exit;
    const FluenceMedium m = fluenceMedium(material, s);
    const std::vector<float> depth = fluenceLightDepth(lights, m, density, g);
    uint32_t unshaded = 0;
    const std::vector<float> out = fluenceShade({vertex}, {normal}, eye, lights, m, s, density, g, depth, &unshaded);
    EXPECT_EQ(unshaded, 0u);
    return out[0];
}

// On the lit face of a half-space the marched term is the classical single scattering
// E T a p cos_i / (cos_i + cos_o); a box many mean free paths thick stands in for the half-space.
TEST(FluenceNearSurface, SingleScatteringMatchesTheHalfSpace) {
    const Mesh box = makeBox({0.5f, 0.5f, 0.5f});
    const Material material = medium(19.0f, 1.0f, 0.8f); // sigma_t 20: 20 mean free paths across
    const glm::vec3 x(0.02f, -0.03f, 0.5f), n(0.0f, 0.0f, 1.0f);
    for (float incidence : {0.0f, 30.0f, 60.0f})
        for (float view : {0.0f, 45.0f}) {
            const float ti = glm::radians(incidence), to = glm::radians(view);
            const glm::vec3 light(std::sin(ti), 0.0f, -std::cos(ti));
            const glm::vec3 eye = x + 3.0f * glm::vec3(0.0f, std::sin(to), std::cos(to));
            const double cosI = std::cos(ti), cosO = std::cos(to);
            const double expected = 0.8 * (19.0 / 20.0) / (4.0 * kPi) * cosI / (cosI + cosO);
            for (int N : {64, 128}) {
                const float got = shadeOneVertex(box, N, material, x, n, eye, light, true, false, 0.0f);
                std::printf("incidence %2.0f, view %2.0f, N = %3d: marched %.5f, closed form %.5f (%.1f %%)\n", incidence, view, N,
                            got, expected, 100.0 * (got / expected - 1.0));
                EXPECT_NEAR(got, expected, (N == 64 ? 0.15 : 0.08) * expected);
            }
        }
}

// The directional exit multiplies the gathered exitance by (2 + 3 cos_o) / 4: 5/4 seen along the
// normal, 1/2 at grazing, and a vertex that faces away gets neither more exit nor single scattering.
TEST(FluenceNearSurface, DirectionalExit) {
    const Mesh box = makeBox({0.5f, 0.5f, 0.5f});
    const Material material = medium(19.0f, 1.0f);
    const glm::vec3 x(0.02f, -0.03f, 0.5f), n(0.0f, 0.0f, 1.0f);
    const float plain = shadeOneVertex(box, 32, material, x, n, x + glm::vec3(0, 0, 2), {0, 0, -1}, false, false, 0.25f);
    EXPECT_FLOAT_EQ(plain, 0.25f);
    for (float view : {0.0f, 45.0f, 80.0f}) {
        const float to = glm::radians(view);
        const glm::vec3 eye = x + 2.0f * glm::vec3(std::sin(to), 0.0f, std::cos(to));
        const float got = shadeOneVertex(box, 32, material, x, n, eye, {0, 0, -1}, false, true, 0.25f);
        EXPECT_NEAR(got, 0.25f * (2.0f + 3.0f * std::cos(to)) / 4.0f, 1e-6f);
    }
    const float away = shadeOneVertex(box, 32, material, x, n, x - glm::vec3(0, 0, 2), {0, 0, -1}, true, true, 0.25f);
    EXPECT_FLOAT_EQ(away, 0.25f * 0.5f);
}

} // namespace
} // namespace stepmap::reference
