// Physics tests of the fluence method's CPU reference (engine/reference/fluence.h): power balance,
// the 1D slab and the radially symmetric sphere against their analytic diffusion solutions,
// positivity, the Robin boundary's A, the self-shadow march, and the source's independence of the
// tessellation.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "core/grid.h"
#include "fluence_shared.h"
#include "geometry.h"
#include "light_shared.h"
#include "reference/fluence.h"
#include "reference/reference.h"
#include "scene/mesh_io.h"

namespace stepmap::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct TestMesh {
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;
};

TestMesh fromMesh(const Mesh& m) {
    return {m.positions, m.indices};
}

void append(TestMesh& to, const TestMesh& from) {
    const uint32_t base = uint32_t(to.positions.size());
    to.positions.insert(to.positions.end(), from.positions.begin(), from.positions.end());
    for (uint32_t i : from.indices) to.indices.push_back(base + i);
}

// An axis-aligned box [lo, hi] whose faces are split into cells[a] quads along axis a (two
// triangles each), outward and counter-clockwise: cells = (1, 1, 1) is the 12-triangle box.
TestMesh tessellatedBox(glm::vec3 lo, glm::vec3 hi, glm::ivec3 cells) {
    TestMesh m;
    auto coordinate = [&](int axis, int i) {
        if (i == 0) return lo[axis];
        if (i == cells[axis]) return hi[axis];
        return lo[axis] + (hi[axis] - lo[axis]) * float(i) / float(cells[axis]);
    };
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            // (u, v) such that cross(e_u, e_v) = +e_axis; the low side reverses the winding.
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const uint32_t base = uint32_t(m.positions.size());
            const uint32_t row = uint32_t(cells[u]) + 1;
            for (int j = 0; j <= cells[v]; ++j)
                for (int i = 0; i <= cells[u]; ++i) {
                    glm::vec3 p;
                    p[axis] = side ? hi[axis] : lo[axis];
                    p[u] = coordinate(u, i);
                    p[v] = coordinate(v, j);
                    m.positions.push_back(p);
                }
            for (int j = 0; j < cells[v]; ++j)
                for (int i = 0; i < cells[u]; ++i) {
                    const uint32_t a = base + uint32_t(j) * row + uint32_t(i), b = a + 1, c = a + row + 1, d = a + row;
                    if (side)
                        m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
                    else
                        m.indices.insert(m.indices.end(), {a, c, b, a, d, c});
                }
        }
    return m;
}

Bounds boundsOf(const TestMesh& m) {
    Bounds b{m.positions[0], m.positions[0]};
    for (glm::vec3 p : m.positions) {
        b.min = glm::min(b.min, p);
        b.max = glm::max(b.max, p);
    }
    return b;
}

Material medium(glm::vec3 sigmaS, glm::vec3 sigmaA, float ior = 1.0f, float transmittance = 0.8f) {
    Material m;
    m.sigmaS = sigmaS;
    m.sigmaA = sigmaA;
    m.ior = ior;
    m.transmittance = transmittance;
    m.calibration = Calibration::Paper;
    return m;
}

// The grid the renderer would build for the fluence method: voxelized, channels and (for a
// heterogeneous material) densities from reference::cost.
VoxelGrid gridFor(const TestMesh& m, int N, const Material& material) {
    VoxelGrid g = voxelize(m.positions, m.indices, fitGrid(boundsOf(m), N));
    cost(material, glm::mat4(1.0f), g);
    return g;
}

shader::LightList directional(glm::vec3 travel) {
    return singleDirectionalLight(glm::normalize(travel));
}

// sum over triangles and lights of litFacing / 2: the lit projected area, the power (per unit
// irradiance, before T) that reaches the surface.
double litArea(const TestMesh& m, const shader::LightList& lights) {
    double sum = 0.0;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
        glm::vec3 n = shader::crossPrecise(b - a, c - a);
        for (int l = 0; l < lights.count.x; ++l) sum += double(shader::litFacing(lights.lights[l], a, b, c, n)) / 2.0;
    }
    return sum;
}

double relative(double value, double expected) {
    return std::abs(value - expected) / std::abs(expected);
}

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// --- a. Power balance ------------------------------------------------------------------------

struct BalanceCase {
    const char* name;
    TestMesh mesh;
    glm::vec3 light;
    Material material;
    bool unshadowed; // no true self-shadow: injected = T * lit area (per channel) less the false shadow
};

Material heterogeneous(Material m, const Bounds& b) {
    DensityField f;
    f.dims = {5, 4, 3};
    f.boxMin = b.min;
    f.boxMax = b.max;
    for (int z = 0; z < f.dims.z; ++z)
        for (int y = 0; y < f.dims.y; ++y)
            for (int x = 0; x < f.dims.x; ++x)
                f.values.push_back(0.4f + 0.35f * float((x * 7 + y * 3 + z * 5) % 6));
    m.density = f;
    return m;
}

// injected = absorbed + escaped (measured 1e-11 to 1e-12 relative), nothing lost, and injected =
// T * lit area less the shadowed power. Measured at N = 32: the spheres (no true self-shadow) come
// out at most 0.8 % short at an oblique light and exactly at T * lit area along an axis, the torus
// lit along its axis exactly; the torus lit at a grazing angle 8.5 % short (its own shadow).
TEST(FluenceReference, PowerBalance) {
    const Material grey = medium(glm::vec3(20.0f), glm::vec3(2.0f), 1.3f);
    const Material rgb = medium({20.0f, 15.0f, 10.0f}, {1.0f, 2.0f, 4.0f}, 1.3f);
    const TestMesh sphere = fromMesh(makeSphere(0.5f, 96, 64));
    const TestMesh torus = fromMesh(makeTorus(0.35f, 0.15f, 96, 48));
    const glm::vec3 oblique = glm::normalize(glm::vec3(0.4f, -0.3f, -1.0f));
    std::vector<BalanceCase> cases = {
        {"sphere grey", sphere, oblique, grey, true},
        {"sphere rgb", sphere, oblique, rgb, true},
        {"sphere heterogeneous", sphere, oblique, heterogeneous(grey, boundsOf(sphere)), true},
        {"sphere heterogeneous rgb", sphere, {0.0f, -1.0f, 0.0f}, heterogeneous(rgb, boundsOf(sphere)), true},
        {"torus grey, along the axis", torus, {0.0f, 0.0f, -1.0f}, grey, true},
        {"torus rgb, along the axis", torus, {0.0f, 0.0f, -1.0f}, rgb, true},
        {"torus grey, grazing", torus, glm::normalize(glm::vec3(1.0f, 0.2f, -0.35f)), grey, false},
        {"torus heterogeneous rgb, grazing", torus, glm::normalize(glm::vec3(1.0f, 0.2f, -0.35f)),
         heterogeneous(rgb, boundsOf(torus)), false},
    };
    for (const BalanceCase& c : cases) {
        SCOPED_TRACE(c.name);
        VoxelGrid g = gridFor(c.mesh, 32, c.material);
        const shader::LightList lights = directional(c.light);
        const FluenceGrid f = fluence(c.mesh.positions, c.mesh.indices, lights, c.material, g);
        const FluenceMedium m = fluenceMedium(c.material);
        const std::vector<float> density = fluenceDensity(c.material, g);
        const FluenceBalance b = fluenceBalance(m, density, g, f);
        const double reaching = double(g.channels) * double(c.material.transmittance) * litArea(c.mesh, lights);
        std::printf("%-34s injected %.6f of T * lit area %.6f (%.2e short), absorbed %.6f, escaped %.6f, "
                    "balance %.1e\n",
                    c.name, b.injected, reaching, 1.0 - b.injected / reaching, b.absorbed, b.escaped,
                    relative(b.absorbed + b.escaped, b.injected));
        EXPECT_GT(b.injected, 0.0);
        EXPECT_LT(relative(b.absorbed + b.escaped, b.injected), 1e-6);
        EXPECT_EQ(f.lostPower, 0.0);
        EXPECT_LE(b.injected, reaching * (1.0 + 1e-6));
        if (c.unshadowed)
            EXPECT_LT(relative(b.injected, reaching), 1e-2); // no false shadow (NoFalseShadowOnAConvexBody)
        else
            EXPECT_LT(b.injected, 0.97 * reaching); // the tube shadows itself at a grazing light
        EXPECT_GT(b.absorbed, 0.0);
        EXPECT_GT(b.escaped, 0.0);
    }
}

// A convex body casts no shadow on itself. The march's first samples, one voxel and more from a
// surface point, can land in solid voxels of the staircase around it wherever the surface is steep
// to the light (a solid voxel's centre is inside the mesh but its box reaches past it); the march
// counts solid voxels only once it has left the object, so they cast no false shadow, as long as
// they are surface voxels or the first sample (an interior one past the first means a buried start:
// ShadowAcrossAGapTheGridFills).
// Along an axis nothing is lost; at an oblique light a little, where the march from a surface
// voxel's centre (the shadow of the samples near it) leaves through one staircase voxel and grazes
// the next, or meets an interior voxel before it has left: 0.59 % (N = 32) and 0.73 % (N = 64)
// measured. Counting from the first sample instead loses 2.5 % (N = 32) and 1.3 % (N = 64) along -y.
TEST(FluenceReference, NoFalseShadowOnAConvexBody) {
    const TestMesh sphere = fromMesh(makeSphere(0.5f, 96, 64));
    const Material material = medium(glm::vec3(20.0f), glm::vec3(2.0f), 1.0f, 1.0f);
    for (glm::vec3 direction : {glm::vec3(0.0f, -1.0f, 0.0f), glm::normalize(glm::vec3(0.4f, -0.3f, -1.0f))}) {
        const shader::LightList lights = directional(direction);
        const bool alongAxis = direction.x == 0.0f;
        for (int N : {32, 64}) {
            VoxelGrid g = gridFor(sphere, N, material);
            FluenceGrid f;
            fluenceSource(sphere.positions, sphere.indices, lights, fluenceMedium(material), fluenceDensity(material, g), g, f);
            EXPECT_EQ(f.lostPower, 0.0);
            const double shortfall = 1.0 - std::accumulate(f.source.begin(), f.source.end(), 0.0) / litArea(sphere, lights);
            std::printf("sphere, light (%.2f, %.2f, %.2f), N = %d: injected short of T * lit area by %.2e\n", direction.x,
                        direction.y, direction.z, N, shortfall);
            EXPECT_GT(shortfall, -1e-6);
            EXPECT_LT(shortfall, alongAxis ? 1e-6 : 1e-2);
        }
    }
}

// fluenceDensity recovers the field from reference::cost, and is 1 for a homogeneous material.
TEST(FluenceReference, DensityFromCost) {
    const TestMesh sphere = fromMesh(makeSphere(0.5f, 48, 32));
    const Material plain = medium(glm::vec3(20.0f), glm::vec3(2.0f));
    const Material varied = heterogeneous(plain, boundsOf(sphere));
    VoxelGrid g = gridFor(sphere, 16, varied);
    const std::vector<float> density = fluenceDensity(varied, g);
    const std::vector<float> ones = fluenceDensity(plain, g);
    ASSERT_EQ(density.size(), g.spec.voxelCount());
    size_t checked = 0;
    for (int z = 0; z < g.spec.dims.z; ++z)
        for (int y = 0; y < g.spec.dims.y; ++y)
            for (int x = 0; x < g.spec.dims.x; ++x) {
                const size_t v = g.spec.index(x, y, z);
                EXPECT_EQ(ones[v], 1.0f);
                if (!g.solid[v]) continue;
                const float expected = sampleDensity(varied.density, g.spec.center(x, y, z));
                EXPECT_NEAR(density[v], expected, 2e-6f * expected);
                ++checked;
            }
    EXPECT_GT(checked, 1000u);
}

// Each channel is its own solve: an RGB material's channel c equals the grey material with that
// channel's coefficients (same source, same matrix).
TEST(FluenceReference, ChannelsAreIndependentSolves) {
    const TestMesh torus = fromMesh(makeTorus(0.35f, 0.15f, 64, 32));
    const glm::vec3 sigmaS(20.0f, 15.0f, 10.0f), sigmaA(1.0f, 2.0f, 4.0f);
    const shader::LightList lights = directional({0.3f, 0.5f, -1.0f});
    VoxelGrid rgbGrid = gridFor(torus, 24, medium(sigmaS, sigmaA));
    ASSERT_EQ(rgbGrid.channels, 3);
    const FluenceGrid rgb = fluence(torus.positions, torus.indices, lights, medium(sigmaS, sigmaA), rgbGrid);
    const size_t count = rgbGrid.spec.voxelCount();
    for (int c = 0; c < 3; ++c) {
        SCOPED_TRACE(c);
        const Material grey = medium(glm::vec3(sigmaS[c]), glm::vec3(sigmaA[c]));
        VoxelGrid g = gridFor(torus, 24, grey);
        ASSERT_EQ(g.channels, 1);
        const FluenceGrid f = fluence(torus.positions, torus.indices, lights, grey, g);
        double worstPhi = 0.0, largest = 0.0;
        for (size_t v = 0; v < count; ++v) {
            largest = std::max(largest, f.phi[v]);
            worstPhi = std::max(worstPhi, std::abs(f.phi[v] - rgb.phi[size_t(c) * count + v]));
            EXPECT_NEAR(f.source[v], rgb.source[size_t(c) * count + v], 1e-12 * (1.0 + f.source[v]));
            EXPECT_NEAR(g.radiance[v], rgbGrid.radiance[size_t(c) * count + v], 1e-6f * (1.0f + g.radiance[v]));
        }
        EXPECT_LT(worstPhi, 1e-8 * largest);
    }
    // The channels differ: the lower the albedo, the darker the surface.
    double sum[3] = {0.0, 0.0, 0.0};
    for (int c = 0; c < 3; ++c)
        for (size_t v = 0; v < count; ++v) sum[c] += double(rgbGrid.radiance[size_t(c) * count + v]);
    EXPECT_GT(sum[0], 1.1 * sum[1]);
    EXPECT_GT(sum[1], 1.1 * sum[2]);
}

// --- Self-shadow march -----------------------------------------------------------------------

// A small box above a large one, lit from straight above: the large box's top face under the
// small one gets exp(-sigma_t * thickness) of the light (every face on voxel boundaries, every
// triangle inside one voxel column, so the march counts exactly the small box's voxels).
TEST(FluenceReference, ShadowOfOneBoxOnAnother) {
    // Grid: x, y in [-1, 1] with N = 32, h = 1/16; z in [-1, 0.25], 20 voxels.
    TestMesh scene = tessellatedBox({-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, -0.5f}, {32, 32, 8});
    append(scene, tessellatedBox({-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.25f}, {16, 16, 4}));
    for (float sigmaT : {8.0f, 400.0f}) { // optical depth 2, then 100 (the march stops at 40)
        SCOPED_TRACE(sigmaT);
        const Material material = medium(glm::vec3(0.9f * sigmaT), glm::vec3(0.1f * sigmaT), 1.0f, 0.7f);
        VoxelGrid g = gridFor(scene, 32, material);
        ASSERT_FLOAT_EQ(g.spec.voxelSize, 0.0625f);
        const FluenceMedium m = fluenceMedium(material);
        const std::vector<float> density = fluenceDensity(material, g);
        FluenceGrid f;
        fluenceSource(scene.positions, scene.indices, directional({0.0f, 0.0f, -1.0f}), m, density, g, f);
        const double injected = std::accumulate(f.source.begin(), f.source.end(), 0.0);
        // Lit: the small box's top (area 1), the large box's top outside the shadow (3), the shadow (1).
        const double expected = 0.7 * (1.0 + 3.0 + std::exp(-double(sigmaT) * 0.25));
        EXPECT_LT(relative(injected, expected), 2e-6) << injected << " vs " << expected;
        EXPECT_EQ(f.lostPower, 0.0);
    }
}

// The same boxes with a gap thinner than half a voxel between them: the voxelization fills it, so
// the march from the large box's top under the small box never leaves the object before it has
// crossed the small box. Under the small box's inner 14 x 14 voxel columns it meets interior voxels:
// it is buried, every solid sample counts (11 of them, from h above the top face to the small box's
// top) and the shadow stays. In the ring of columns along the small box's walls every voxel is a
// surface voxel, which a march cannot tell from the staircase of a surface it grazes: that ring,
// 1 - (14/16)^2 of the footprint, stays lit.
TEST(FluenceReference, ShadowAcrossAGapTheGridFills) {
    TestMesh scene = tessellatedBox({-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, -0.5f}, {32, 32, 8});
    append(scene, tessellatedBox({-0.5f, -0.5f, -0.48f}, {0.5f, 0.5f, 0.25f}, {16, 16, 4}));
    const float sigmaT = 8.0f;
    const Material material = medium(glm::vec3(0.9f * sigmaT), glm::vec3(0.1f * sigmaT), 1.0f, 0.7f);
    VoxelGrid g = gridFor(scene, 32, material);
    ASSERT_FLOAT_EQ(g.spec.voxelSize, 0.0625f);
    FluenceGrid f;
    fluenceSource(scene.positions, scene.indices, directional({0.0f, 0.0f, -1.0f}), fluenceMedium(material),
                  fluenceDensity(material, g), g, f);
    const double injected = std::accumulate(f.source.begin(), f.source.end(), 0.0);
    const double ring = 1.0 - (14.0 / 16.0) * (14.0 / 16.0);
    const double expected = 0.7 * (1.0 + 3.0 + ring + (1.0 - ring) * std::exp(-double(sigmaT) * 11.0 * 0.0625));
    EXPECT_LT(relative(injected, expected), 2e-6) << injected << " vs " << expected;
    EXPECT_EQ(f.lostPower, 0.0);
}

// A point light between the two boxes: the march stops at the light, so neither box shadows the
// other (ignoring the light's distance would put the small box in the large one's shadow and the
// large box's top under the small one's).
TEST(FluenceReference, MarchStopsAtAPointLight) {
    TestMesh scene = tessellatedBox({-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, -0.5f}, {32, 32, 8});
    append(scene, tessellatedBox({-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.25f}, {16, 16, 4}));
    const Material material = medium(glm::vec3(9.0f), glm::vec3(1.0f), 1.0f, 0.7f);
    VoxelGrid g = gridFor(scene, 32, material);
    shader::LightList lights{};
    lights.count.x = 1;
    lights.lights[0].place = glm::vec4(0.1f, -0.05f, -0.3f, float(STEPMAP_LIGHT_POINT));
    lights.lights[0].weights = glm::vec4(1.0f, 0.09f, 1000.0f, 0.0f);
    const FluenceMedium m = fluenceMedium(material);
    const std::vector<float> density = fluenceDensity(material, g);
    FluenceGrid f;
    fluenceSource(scene.positions, scene.indices, lights, m, density, g, f);
    const double injected = std::accumulate(f.source.begin(), f.source.end(), 0.0);
    const double expected = 0.7 * litArea(scene, lights);
    EXPECT_GT(expected, 0.5);
    EXPECT_LT(relative(injected, expected), 1e-6) << injected << " vs " << expected;
    EXPECT_EQ(f.lostPower, 0.0);
}

// The deposit rule on a hand-made 5^3 grid (h = 1) and one small triangle at z = 2.3 facing the
// light (one sample, its centroid p = (2.4, 2.45, 2.3)), depth 1 / sigma_t' = 2: the candidates
// are z = 0.3 (voxel z 0), z = 1.8 (z 1) and p (z 2) in column (2, 2); then the nearest solid
// centre of the 3x3x3 block around (2, 2, 2); else the power is lost.
TEST(FluenceReference, DepositRules) {
    VoxelGrid g;
    g.spec.dims = {5, 5, 5};
    g.spec.origin = glm::vec3(0.0f);
    g.spec.voxelSize = 1.0f;
    g.channels = 1;
    const glm::vec3 a(2.3f, 2.35f, 2.3f);
    const TestMesh triangle{{a, a + glm::vec3(0.3f, 0.0f, 0.0f), a + glm::vec3(0.0f, 0.3f, 0.0f)}, {0, 1, 2}};
    const Material material = medium(glm::vec3(0.4f), glm::vec3(0.1f), 1.0f, 0.5f);
    const FluenceMedium m = fluenceMedium(material);
    ASSERT_EQ(1.0f / m.reducedExtinction.x, 2.0f);
    const double power = 0.5 * 0.09 / 2.0; // T * |n| / 2, to the float rounding of the corners (3e-7)
    struct Case {
        std::vector<glm::ivec3> solid;
        int expected; // voxel index, or -1: lost
    };
    const GridSpec& s = g.spec;
    const std::vector<Case> cases = {
        {{{2, 2, 0}, {2, 2, 1}, {2, 2, 2}}, int(s.index(2, 2, 0))},
        {{{2, 2, 1}, {2, 2, 2}}, int(s.index(2, 2, 1))},
        {{{2, 2, 2}, {1, 2, 2}}, int(s.index(2, 2, 2))},
        {{{3, 2, 2}, {2, 3, 1}}, int(s.index(3, 2, 2))},           // d^2 = 1.2525 against 1.7525
        {{{3, 2, 2}, {2, 3, 1}, {1, 2, 2}}, int(s.index(1, 2, 2))}, // d^2 = 0.8525
        {{{0, 0, 0}, {4, 4, 4}, {2, 2, 4}}, -1},                    // outside the block ((2, 2, 4) shadows too)
    };
    for (size_t k = 0; k < cases.size(); ++k) {
        SCOPED_TRACE(k);
        g.solid.assign(s.voxelCount(), 0);
        for (glm::ivec3 v : cases[k].solid) g.solid[s.index(v.x, v.y, v.z)] = 1;
        g.surface = g.solid; // every solid voxel of these grids has a face neighbour outside
        FluenceGrid f;
        fluenceSource(triangle.positions, triangle.indices, directional({0.0f, 0.0f, -1.0f}), m,
                      fluenceDensity(material, g), g, f);
        const double total = std::accumulate(f.source.begin(), f.source.end(), 0.0);
        if (cases[k].expected < 0) {
            EXPECT_EQ(total, 0.0);
            // (2, 2, 4), above p, is in the march: exp(-sigma_t * 1) of the light reaches p.
            EXPECT_NEAR(f.lostPower, power * std::exp(-0.5), 1e-5 * power);
        } else {
            EXPECT_EQ(f.lostPower, 0.0);
            EXPECT_NEAR(f.source[size_t(cases[k].expected)], power, 1e-5 * power);
            EXPECT_NEAR(total, power, 1e-5 * power);
        }
    }
}

// --- b. The slab against the 1D solution ------------------------------------------------------

// -D phi'' + sigma_a phi = S delta(z - z0) on depth z in [0, L], phi - 2 A D phi' = 0 at z = 0 and
// phi + 2 A D phi' = 0 at z = L.
struct Slab1D {
    double D, kappa, A, L, z0, S;
    double left(double z) const { return 2.0 * A * D * kappa * std::cosh(kappa * z) + std::sinh(kappa * z); }
    double leftDerivative(double z) const {
        return kappa * (2.0 * A * D * kappa * std::sinh(kappa * z) + std::cosh(kappa * z));
    }
    double right(double z) const { return left(L - z); }
    double rightDerivative(double z) const { return -leftDerivative(L - z); }
    double phi(double z) const {
        const double wronskian = left(z0) * rightDerivative(z0) - leftDerivative(z0) * right(z0);
        const double alpha = -S / (D * wronskian);
        return z <= z0 ? alpha * right(z0) * left(z) : alpha * left(z0) * right(z);
    }
};

struct SlabError {
    double worst = 0.0;     // largest |phi - phi_1D| / max phi_1D along the central column
    double atSurface = 0.0; // the same at the lit face's voxel
    double shifted = 0.0;   // the worst error against the 1D solution with its source at the depth of the
                            // centre of the voxel the source went to (the deposit rounds z0 to a voxel)
};

// A 6 x 6 x 1 box (faces on voxel boundaries) lit at normal incidence from +z, every face split
// into squares of one voxel so that every column under the lit face takes h^2 T exactly.
SlabError slabError(int N, float ior) {
    const float h = 6.0f / float(N);
    const int thick = int(std::lround(1.0f / h));
    const TestMesh slab = tessellatedBox({-3.0f, -3.0f, -0.5f}, {3.0f, 3.0f, 0.5f}, {N, N, thick});
    const Material material = medium(glm::vec3(2.0f), glm::vec3(0.5f), ior, 0.9f); // sigma_t' = 2.5, z0 = 0.4
    VoxelGrid g = gridFor(slab, N, material);
    EXPECT_EQ(g.spec.voxelSize, h);
    EXPECT_EQ(g.spec.dims, glm::ivec3(N + 2, N + 2, thick + 2));
    const FluenceGrid f = fluence(slab.positions, slab.indices, directional({0.0f, 0.0f, -1.0f}), material, g);
    const FluenceMedium m = fluenceMedium(material);
    const double D = 1.0 / (3.0 * m.reducedExtinction.x);
    const double z0 = 1.0 / double(m.reducedExtinction.x);
    const Slab1D exact{D, std::sqrt(double(m.absorption.x) / D), double(m.robinA), 1.0, z0, double(m.transmittance)};
    Slab1D shifted = exact;
    shifted.z0 = (std::floor(z0 / double(h)) + 0.5) * double(h);
    const int cx = g.spec.dims.x / 2, cy = g.spec.dims.y / 2;
    // Every column under the lit face holds T h^2 in the voxel at depth z0.
    EXPECT_NEAR(f.source[g.spec.index(cx, cy, thick - int(std::floor(z0 / double(h))))], 0.9 * double(h) * double(h),
                1e-6 * double(h) * double(h));
    double largest = 0.0;
    for (int z = 1; z <= thick; ++z) largest = std::max(largest, exact.phi(0.5 - double(g.spec.center(cx, cy, z).z)));
    SlabError e;
    for (int z = 1; z <= thick; ++z) {
        const double depth = 0.5 - double(g.spec.center(cx, cy, z).z);
        const double phi = f.phi[g.spec.index(cx, cy, z)];
        const double err = std::abs(phi - exact.phi(depth)) / largest;
        e.worst = std::max(e.worst, err);
        e.shifted = std::max(e.shifted, std::abs(phi - shifted.phi(depth)) / largest);
        if (z == thick) e.atSurface = err;
    }
    return e;
}

// Measured (h = 1/8, then 1/16; sigma_t' = 2.5, so h = 0.31 then 0.16 mean free paths): eta 1:
// worst 7.6 %, 1.4 %; eta 1.4: 6.9 %, 1.3 %. Most of it is the deposit's rounding of z0 = 0.4 to
// the centre of the voxel holding it (0.4375, then 0.40625), first order in h: against the 1D
// solution with its source there, 0.97 %, 0.25 % (eta 1) and 0.93 %, 0.28 % (eta 1.4), second order.
TEST(FluenceReference, SlabMatchesTheOneDimensionalSolution) {
    for (float ior : {1.0f, 1.4f}) {
        SCOPED_TRACE(ior);
        const SlabError coarse = slabError(48, ior); // h = 1/8: 8 voxels through the slab
        const SlabError fine = slabError(96, ior);   // h = 1/16
        std::printf("slab, eta %.1f: worst error along the column %.4f (h = 1/8), %.4f (h = 1/16); at the lit face "
                    "%.4f, %.4f; with the source at its voxel's centre %.5f, %.5f\n",
                    double(ior), coarse.worst, fine.worst, coarse.atSurface, fine.atSurface, coarse.shifted,
                    fine.shifted);
        EXPECT_LT(coarse.worst, 0.09);
        EXPECT_LT(fine.worst, 0.02);
        EXPECT_LT(fine.worst, 0.5 * coarse.worst);
        EXPECT_LT(coarse.shifted, 0.015);
        EXPECT_LT(fine.shifted, 0.35 * coarse.shifted);
    }
}

// Two layers: the slab above with density 1 in its upper half and 4 in its lower half (a density
// field sampled exactly at the voxel centres), against the 1D solution with phi and D phi'
// continuous at the interface. Measured: 3.1 % (h = 1/8, 1.25 mean free paths in the dense layer),
// 0.89 % (h = 1/16), second order; the arithmetic mean of D instead of the harmonic one gives 5.6 %,
// 3.6 %.
struct TwoLayer1D {
    double D[2], kappa[2], A, z0, S, interface, L;
    // phi = c[2r] cosh(kappa_r z) + c[2r + 1] sinh(kappa_r z) on region r: [0, z0], [z0, interface]
    // (layer 0), [interface, L] (layer 1).
    double c[6] = {0, 0, 0, 0, 0, 0};
    static int layerOf(int region) { return region < 2 ? 0 : 1; }
    void solve() {
        double M[6][7] = {};
        auto basis = [&](int region, double z, double& cv, double& sv, double& cd, double& sd) {
            const double k = kappa[layerOf(region)];
            cv = std::cosh(k * z), sv = std::sinh(k * z), cd = k * std::sinh(k * z), sd = k * std::cosh(k * z);
        };
        double cv, sv, cd, sd;
        // phi - 2 A D phi' = 0 at z = 0.
        basis(0, 0.0, cv, sv, cd, sd);
        M[0][0] = cv - 2.0 * A * D[0] * cd, M[0][1] = sv - 2.0 * A * D[0] * sd;
        // At z0: phi continuous, D (phi'(z0+) - phi'(z0-)) = -S.
        basis(0, z0, cv, sv, cd, sd);
        M[1][0] = cv, M[1][1] = sv, M[1][2] = -cv, M[1][3] = -sv;
        M[2][0] = -D[0] * cd, M[2][1] = -D[0] * sd, M[2][2] = D[0] * cd, M[2][3] = D[0] * sd, M[2][6] = -S;
        // At the interface: phi and D phi' continuous.
        double cv2, sv2, cd2, sd2;
        basis(1, interface, cv, sv, cd, sd);
        basis(2, interface, cv2, sv2, cd2, sd2);
        M[3][2] = cv, M[3][3] = sv, M[3][4] = -cv2, M[3][5] = -sv2;
        M[4][2] = D[0] * cd, M[4][3] = D[0] * sd, M[4][4] = -D[1] * cd2, M[4][5] = -D[1] * sd2;
        // phi + 2 A D phi' = 0 at z = L.
        basis(2, L, cv, sv, cd, sd);
        M[5][4] = cv + 2.0 * A * D[1] * cd, M[5][5] = sv + 2.0 * A * D[1] * sd;
        for (int col = 0; col < 6; ++col) { // Gaussian elimination with partial pivoting
            int pivot = col;
            for (int r = col + 1; r < 6; ++r)
                if (std::abs(M[r][col]) > std::abs(M[pivot][col])) pivot = r;
            std::swap(M[col], M[pivot]);
            for (int r = 0; r < 6; ++r) {
                if (r == col) continue;
                const double f = M[r][col] / M[col][col];
                for (int k = col; k < 7; ++k) M[r][k] -= f * M[col][k];
            }
        }
        for (int r = 0; r < 6; ++r) c[r] = M[r][6] / M[r][r];
    }
    double phi(double z) const {
        const int region = z <= z0 ? 0 : (z <= interface ? 1 : 2);
        const double k = kappa[layerOf(region)];
        return c[2 * region] * std::cosh(k * z) + c[2 * region + 1] * std::sinh(k * z);
    }
};

double twoLayerError(int N) {
    const float h = 6.0f / float(N);
    const int thick = int(std::lround(1.0f / h));
    const TestMesh slab = tessellatedBox({-3.0f, -3.0f, -0.5f}, {3.0f, 3.0f, 0.5f}, {N, N, thick});
    Material material = medium(glm::vec3(2.0f), glm::vec3(0.5f), 1.3f, 0.9f);
    DensityField field; // samples every 1/32 along z: every voxel centre (h = 1/8 or 1/16) is on one
    field.dims = {2, 2, 33};
    field.boxMin = {-3.0f, -3.0f, -0.5f};
    field.boxMax = {3.0f, 3.0f, 0.5f};
    for (int z = 0; z < field.dims.z; ++z)
        for (int k = 0; k < 4; ++k) field.values.push_back(z < 16 ? 4.0f : 1.0f);
    material.density = field;
    VoxelGrid g = gridFor(slab, N, material);
    const FluenceGrid f = fluence(slab.positions, slab.indices, directional({0.0f, 0.0f, -1.0f}), material, g);
    const FluenceMedium m = fluenceMedium(material);
    TwoLayer1D exact{};
    for (int layer = 0; layer < 2; ++layer) {
        const double density = layer == 0 ? 1.0 : 4.0;
        exact.D[layer] = 1.0 / (3.0 * double(m.reducedExtinction.x) * density);
        exact.kappa[layer] = std::sqrt(double(m.absorption.x) * density / exact.D[layer]);
    }
    exact.A = double(m.robinA);
    // The source at the centre of the voxel holding z0 = 1 / sigma_t' (the slab test shows the
    // first-order part of rounding z0 to a voxel).
    exact.z0 = (std::floor(1.0 / double(m.reducedExtinction.x) / double(h)) + 0.5) * double(h);
    exact.S = double(m.transmittance);
    exact.interface = 0.5;
    exact.L = 1.0;
    exact.solve();
    const int cx = g.spec.dims.x / 2, cy = g.spec.dims.y / 2;
    double largest = 0.0, worst = 0.0;
    for (int z = 1; z <= thick; ++z) largest = std::max(largest, exact.phi(0.5 - double(g.spec.center(cx, cy, z).z)));
    for (int z = 1; z <= thick; ++z) {
        const double depth = 0.5 - double(g.spec.center(cx, cy, z).z);
        worst = std::max(worst, std::abs(f.phi[g.spec.index(cx, cy, z)] - exact.phi(depth)) / largest);
    }
    return worst;
}

TEST(FluenceReference, TwoLayerSlabMatchesTheOneDimensionalSolution) {
    const double coarse = twoLayerError(48), fine = twoLayerError(96);
    std::printf("two-layer slab: worst error along the column %.5f (h = 1/8), %.5f (h = 1/16)\n", coarse, fine);
    EXPECT_LT(coarse, 0.04);
    EXPECT_LT(fine, 0.015);
    EXPECT_LT(fine, 0.4 * coarse);
}

// --- c. The sphere against the radially symmetric solution -------------------------------------

// phi(r) = q / sigma_a (1 - C sinh(kappa r) / (kappa r)), phi + 2 A D phi' = 0 at r = R.
struct Sphere1D {
    double q, sigmaA, D, A, R;
    double kappa() const { return std::sqrt(sigmaA / D); }
    double shape(double r) const { return r > 0.0 ? std::sinh(kappa() * r) / (kappa() * r) : 1.0; }
    double shapeDerivative(double r) const {
        const double k = kappa();
        return (k * r * std::cosh(k * r) - std::sinh(k * r)) / (k * r * r);
    }
    double C() const { return 1.0 / (shape(R) + 2.0 * A * D * shapeDerivative(R)); }
    double phi(double r) const { return q / sigmaA * (1.0 - C() * shape(r)); }
    // Escaped over injected: 4 pi R^2 (-D phi'(R)) / (q 4/3 pi R^3).
    double escapedShare() const { return 3.0 * D * C() * shapeDerivative(R) / (sigmaA * R); }
};

struct SphereError {
    double interior = 0.0; // largest |phi - phi(r)| / phi(0) over voxels with r < 0.7 R
    double escaped = 0.0;  // escaped share, the solve's minus the analytic one
};

SphereError sphereError(int N, float ior, double robinScale = 1.0) {
    const float R = 0.5f;
    const TestMesh sphere = fromMesh(makeSphere(R, 192, 128));
    const Material material = medium(glm::vec3(9.0f), glm::vec3(1.0f), ior); // sigma_t' = 10, kappa R = 2.7
    VoxelGrid g = gridFor(sphere, N, material);
    const FluenceMedium m = fluenceMedium(material);
    const std::vector<float> density = fluenceDensity(material, g);
    const double q = 1.0, h = g.spec.voxelSize;
    FluenceGrid f;
    f.source.assign(g.spec.voxelCount(), 0.0);
    for (size_t v = 0; v < g.spec.voxelCount(); ++v)
        if (g.solid[v]) f.source[v] = q * h * h * h;
    fluenceSolve(m, density, g, f);
    const FluenceBalance b = fluenceBalance(m, density, g, f);
    EXPECT_LT(relative(b.absorbed + b.escaped, b.injected), 1e-6);
    const Sphere1D exact{q, double(m.absorption.x), 1.0 / (3.0 * double(m.reducedExtinction.x)),
                         double(m.robinA) * robinScale, double(R)};
    SphereError e;
    const glm::vec3 centre = boundsOf(sphere).center();
    for (int z = 0; z < g.spec.dims.z; ++z)
        for (int y = 0; y < g.spec.dims.y; ++y)
            for (int x = 0; x < g.spec.dims.x; ++x) {
                const size_t v = g.spec.index(x, y, z);
                const double r = glm::length(glm::dvec3(g.spec.center(x, y, z) - centre));
                if (!g.solid[v] || r >= 0.7 * R) continue;
                e.interior = std::max(e.interior, std::abs(f.phi[v] - exact.phi(r)) / exact.phi(0.0));
            }
    e.escaped = b.escaped / b.injected - exact.escapedShare();
    return e;
}

// The staircase's open faces add up to about 1.5 times the sphere's area (the mean of |n_x| + |n_y|
// + |n_z| over a sphere), and each takes the Robin flux phi / (2 A + h / (2 D)): the solve
// converges to the sphere with A / 1.5, not A. Measured (sigma_t' = 10, sigma_a = 1, R = 0.5,
// kappa R = 2.7), N = 16, 32, 48: against A, interior 4.4, 4.7, 4.9 % (eta 1) and 7.1, 7.4, 7.6 %
// (eta 1.4), escaped share 3.7 % and 6.6 % above the analytic one at every N; against A / 1.5,
// interior 0.75 to 1.0 %, escaped share within 0.2 %.
TEST(FluenceReference, SphereMatchesTheRadialSolution) {
    for (float ior : {1.0f, 1.4f}) {
        SCOPED_TRACE(ior);
        for (int N : {16, 32, 48}) {
            SCOPED_TRACE(N);
            const SphereError plain = sphereError(N, ior), staircase = sphereError(N, ior, 1.0 / 1.5);
            std::printf("sphere, eta %.1f, N = %d: interior error %.4f, escaped share minus the analytic %.4f; "
                        "against A / 1.5: %.4f, %.4f\n",
                        double(ior), N, plain.interior, plain.escaped, staircase.interior, staircase.escaped);
            EXPECT_LT(staircase.interior, 0.015);
            EXPECT_LT(std::abs(staircase.escaped), 0.004);
            // The staircase's systematic against the true A: too much escapes, by an amount that
            // does not shrink with h.
            EXPECT_LT(plain.interior, ior == 1.0f ? 0.055 : 0.085);
            EXPECT_GT(plain.escaped, ior == 1.0f ? 0.03 : 0.055);
            EXPECT_LT(plain.escaped, ior == 1.0f ? 0.045 : 0.075);
        }
    }
}

// --- d. Positivity ----------------------------------------------------------------------------

TEST(FluenceReference, FluenceAndExitanceAreNonNegative) {
    // Two tori side by side, not touching: the light from -x reaches both, so every solid voxel is
    // connected to a lit one.
    TestMesh scene = fromMesh(makeTorus(0.35f, 0.15f, 64, 32));
    TestMesh other = scene;
    for (glm::vec3& p : other.positions) p = glm::vec3(p.x + 1.1f, -p.z, p.y); // stood up, beside the first
    append(scene, other);
    const Material material = medium({20.0f, 15.0f, 10.0f}, {1.0f, 2.0f, 4.0f}, 1.3f);
    VoxelGrid g = gridFor(scene, 32, material);
    const FluenceGrid f = fluence(scene.positions, scene.indices, directional({0.2f, 1.0f, -0.4f}), material, g);
    const size_t count = g.spec.voxelCount();
    for (int c = 0; c < g.channels; ++c) {
        // Solid voxels connected (through solid face neighbours) to one with a source.
        std::vector<uint8_t> reached(count, 0);
        std::deque<size_t> queue;
        for (size_t v = 0; v < count; ++v)
            if (f.source[size_t(c) * count + v] > 0.0) {
                reached[v] = 1;
                queue.push_back(v);
            }
        while (!queue.empty()) {
            const size_t v = queue.front();
            queue.pop_front();
            const int x = int(v % size_t(g.spec.dims.x)), y = int(v / size_t(g.spec.dims.x) % size_t(g.spec.dims.y)),
                      z = int(v / (size_t(g.spec.dims.x) * size_t(g.spec.dims.y)));
            const int steps[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
            for (const auto& s : steps) {
                if (!g.spec.contains(x + s[0], y + s[1], z + s[2])) continue;
                const size_t u = g.spec.index(x + s[0], y + s[1], z + s[2]);
                if (g.solid[u] && !reached[u]) {
                    reached[u] = 1;
                    queue.push_back(u);
                }
            }
        }
        size_t solid = 0, connected = 0;
        double smallest = 1e300;
        for (size_t v = 0; v < count; ++v) {
            const double phi = f.phi[size_t(c) * count + v];
            const float exitance = g.radiance[size_t(c) * count + v];
            EXPECT_GE(phi, 0.0);
            EXPECT_GE(exitance, 0.0f);
            if (!g.solid[v]) { EXPECT_EQ(phi, 0.0); }
            if (!g.surface[v]) { EXPECT_EQ(exitance, 0.0f); }
            solid += g.solid[v];
            if (!reached[v]) continue;
            ++connected;
            EXPECT_GT(phi, 0.0);
            if (g.surface[v]) { EXPECT_GT(exitance, 0.0f); }
            smallest = std::min(smallest, phi);
        }
        EXPECT_EQ(connected, solid) << "channel " << c;
        std::printf("channel %d: smallest phi %.3e\n", c, smallest);
    }
}

// A solid component without a source keeps phi = 0 exactly; the lit one is positive throughout.
TEST(FluenceReference, UnlitComponentStaysDark) {
    TestMesh scene = tessellatedBox({-1.0f, -0.5f, -0.5f}, {-0.25f, 0.5f, 0.5f}, {1, 1, 1});
    append(scene, tessellatedBox({0.25f, -0.5f, -0.5f}, {1.0f, 0.5f, 0.5f}, {1, 1, 1}));
    const Material material = medium(glm::vec3(20.0f), glm::vec3(2.0f));
    VoxelGrid g = gridFor(scene, 32, material);
    const FluenceMedium m = fluenceMedium(material);
    const std::vector<float> density = fluenceDensity(material, g);
    FluenceGrid f;
    f.source.assign(g.spec.voxelCount(), 0.0);
    size_t lit = 0, dark = 0;
    for (int z = 0; z < g.spec.dims.z; ++z)
        for (int y = 0; y < g.spec.dims.y; ++y)
            for (int x = 0; x < g.spec.dims.x; ++x)
                if (g.solid[g.spec.index(x, y, z)] && g.spec.center(x, y, z).x < -0.9f)
                    f.source[g.spec.index(x, y, z)] = 1e-3;
    fluenceSolve(m, density, g, f);
    for (int z = 0; z < g.spec.dims.z; ++z)
        for (int y = 0; y < g.spec.dims.y; ++y)
            for (int x = 0; x < g.spec.dims.x; ++x) {
                const size_t v = g.spec.index(x, y, z);
                if (!g.solid[v]) continue;
                if (g.spec.center(x, y, z).x < 0.0f) {
                    EXPECT_GT(f.phi[v], 0.0);
                    ++lit;
                } else {
                    EXPECT_EQ(f.phi[v], 0.0);
                    ++dark;
                }
            }
    EXPECT_GT(lit, 1000u);
    EXPECT_GT(dark, 1000u);
}

// --- e. The Robin boundary's A ------------------------------------------------------------------

TEST(FluenceReference, RobinA) {
    EXPECT_EQ(shader::fluenceRobinA(1.0f), 1.0f);
    float previous = 1.0f;
    for (float eta = 1.05f; eta <= 2.0f; eta += 0.05f) {
        const float A = shader::fluenceRobinA(eta);
        EXPECT_GT(A, previous) << eta;
        previous = A;
    }
    // Egan and Hilgeman's fit as Jensen et al. (2001) use it: F_dr(1.4) = 0.5296, A = 3.251;
    // F_dr(1.3) = 0.4448, A = 2.603.
    EXPECT_NEAR(shader::fluenceRobinA(1.4f), 3.2514f, 1e-3f);
    EXPECT_NEAR(shader::fluenceRobinA(1.3f), 2.6026f, 1e-3f);
    EXPECT_EQ(fluenceMedium(medium(glm::vec3(1.0f), glm::vec3(1.0f), 1.4f)).robinA, shader::fluenceRobinA(1.4f));
    // Below 1 (a medium optically thinner than its surroundings) A stays above 1, close to 1 near 1.
    EXPECT_GT(shader::fluenceRobinA(0.7f), 1.0f);
    EXPECT_NEAR(shader::fluenceRobinA(0.999f), 1.0f, 0.01f);

    // A larger A keeps more light in: more is absorbed, less escapes, the surface is darker.
    const TestMesh sphere = fromMesh(makeSphere(0.5f, 48, 32));
    const shader::LightList lights = directional({0.3f, -1.0f, 0.2f});
    double previousExitance = 1e300, previousAbsorbed = 0.0;
    for (float ior : {1.0f, 1.2f, 1.4f, 1.6f}) {
        const Material material = medium(glm::vec3(20.0f), glm::vec3(2.0f), ior);
        VoxelGrid g = gridFor(sphere, 24, material);
        const FluenceGrid f = fluence(sphere.positions, sphere.indices, lights, material, g);
        const FluenceBalance b = fluenceBalance(fluenceMedium(material), fluenceDensity(material, g), g, f);
        double exitance = 0.0;
        for (float l : g.radiance) exitance += double(l);
        EXPECT_LT(exitance, previousExitance) << ior;
        EXPECT_GT(b.absorbed, previousAbsorbed) << ior;
        previousExitance = exitance;
        previousAbsorbed = b.absorbed;
    }
}

// --- f. The source does not depend on the tessellation ------------------------------------------

TEST(FluenceReference, SourceIndependentOfTessellation) {
    const glm::vec3 lo(-0.5f, -0.3f, -0.2f), hi(0.5f, 0.3f, 0.2f);
    const TestMesh coarse = tessellatedBox(lo, hi, {1, 1, 1});
    const TestMesh fine = tessellatedBox(lo, hi, {40, 24, 16});
    ASSERT_EQ(coarse.indices.size(), 36u);
    const Material material = medium({20.0f, 15.0f, 10.0f}, {1.0f, 2.0f, 4.0f});
    for (glm::vec3 travel : {glm::vec3(0.3f, -0.5f, -1.0f), glm::vec3(-1.0f, 0.2f, 0.1f)}) {
        SCOPED_TRACE(travel.x);
        const shader::LightList lights = directional(travel);
        double injected[2] = {0.0, 0.0};
        int k = 0;
        for (const TestMesh* mesh : {&coarse, &fine}) {
            VoxelGrid g = gridFor(*mesh, 20, material);
            FluenceGrid f;
            fluenceSource(mesh->positions, mesh->indices, lights, fluenceMedium(material),
                          fluenceDensity(material, g), g, f);
            injected[k++] = std::accumulate(f.source.begin(), f.source.end(), 0.0);
            EXPECT_EQ(f.lostPower, 0.0);
        }
        const double reaching = 3.0 * 0.8 * litArea(coarse, lights);
        std::printf("box: injected %.8f (12 triangles), %.8f (%zu triangles), T * lit area %.8f\n", injected[0],
                    injected[1], fine.indices.size() / 3, reaching);
        EXPECT_LT(relative(injected[0], injected[1]), 1e-4);
        EXPECT_LT(relative(injected[0], reaching), 1e-4);
    }
}

// --- Size --------------------------------------------------------------------------------------

// N = 64 (66^3 voxels, about 110k solid): the whole method in a few seconds, still balanced.
TEST(FluenceReference, SphereAtN64) {
    const TestMesh sphere = fromMesh(makeSphere(0.5f, 96, 64));
    const Material material = medium(glm::vec3(20.0f), glm::vec3(2.0f), 1.3f);
    VoxelGrid g = gridFor(sphere, 64, material);
    const auto start = std::chrono::steady_clock::now();
    const FluenceMedium m = fluenceMedium(material);
    const std::vector<float> density = fluenceDensity(material, g);
    FluenceGrid f;
    fluenceSource(sphere.positions, sphere.indices, directional({0.3f, -1.0f, 0.2f}), m, density, g, f);
    const double sourceSeconds = seconds(start);
    const auto solveStart = std::chrono::steady_clock::now();
    fluenceSolve(m, density, g, f);
    const double solveSeconds = seconds(solveStart);
    const size_t solid = size_t(std::count(g.solid.begin(), g.solid.end(), uint8_t(1)));
    std::printf("N = 64: %zu solid voxels, source %.2f s, solve %.2f s\n", solid, sourceSeconds, solveSeconds);
    EXPECT_GT(solid, 100000u);
    const FluenceBalance b = fluenceBalance(m, density, g, f);
    EXPECT_LT(relative(b.absorbed + b.escaped, b.injected), 1e-6);
}

} // namespace
} // namespace stepmap::reference
