// GPU stage vs CPU reference (the middle layer of tests): every scene is rendered twice, once by
// the GPU passes and once with RenderOptions::cpuReference (engine/reference), and every grid
// field and the per-vertex radiance are compared with the tolerances of reference.h:
//   solid, surface         equal
//   lambertSum, areaSum    1e-5 relative
//   a                      1e-5 absolute, +inf at the same voxels
//   cost                   1e-6 relative
//   w                      1e-4 relative where the CPU's w is below the cutoff depth; elsewhere the
//                          GPU's w is also >= the cutoff depth (or +inf)
//   vertex radiance        1e-4 relative, or 1e-6 absolute for tiny values
//   voxel radiance         the same (the issue names none; exp(-w) of a w within 1e-4 meets it)
// plus sanity: something solid, lit and reached, no NaN, every vertex radiance finite.
// Runs on whatever device the context picks (lavapipe on CI), with validation on.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "render/renderer.h"
#include "render_both.h"
#include "scene/density.h"
#include "scene/mesh_io.h"
#include "test_assets.h"

namespace stepmap {
namespace {

using test::GpuParamTest;
using test::makeTestScene;
using test::renderBoth;

// --- The cases -----------------------------------------------------------------------------

enum class Shape { Sphere, FineSphere, Torus, Plate, Box, Bunny, Dragon, Buddha, BunnyOpen, HoledSphere };
enum class Medium { Grey, Rgb };
enum class Density { None, Core, Veins, Random, Serpentine, Shell, Npy };

// Light directions (the way the light travels); the camera looks from +z.
const glm::vec3 kBack{0.0f, 0.0f, 1.0f};     // from behind the object towards the camera
const glm::vec3 kFront{0.0f, 0.0f, -1.0f};   // from the camera's side
const glm::vec3 kSide{1.0f, 0.0f, 0.0f};     // from the left
const glm::vec3 kOblique{0.3f, -0.2f, 1.0f}; // the default scene's: off every axis

// Scaled, moved and turned so that no light direction above stays on an axis in the object's frame.
const Transform kTurnedScaled{{0.1f, 0.0f, 0.0f}, {30.0f, 45.0f, 10.0f}, 0.5f};

struct StageCase {
    const char* name;
    Shape shape;
    int resolution;
    Medium medium;
    Density density;
    bool cutoff; // false: cutoffRadiance = 0, the exact solution everywhere
    glm::vec3 light;
    Transform transform{}; // object to world; the stages run in the object's frame
    int sweepPairs = 0;    // RenderOptions::propagationSweepPairs (0: the default)
    int litMesh = 0;       // RenderOptions::litMesh (0: the mesh's own triangles)
};

// N = 64 only where it adds something (a thick body, a thin plate, a scan, RGB in a random
// medium), to keep the file fast.
const StageCase kCases[] = {
    {"sphere_n16_grey_front", Shape::Sphere, 16, Medium::Grey, Density::None, true, kFront},
    {"sphere_n32_rgb_side", Shape::Sphere, 32, Medium::Rgb, Density::None, true, kSide},
    {"sphere_n64_grey_back_exact", Shape::Sphere, 64, Medium::Grey, Density::None, false, kBack},
    {"sphere_n32_veins_rgb_oblique_exact", Shape::Sphere, 32, Medium::Rgb, Density::Veins, false, kOblique},
    {"torus_n16_core_back_exact", Shape::Torus, 16, Medium::Grey, Density::Core, false, kBack},
    {"torus_n32_grey_oblique", Shape::Torus, 32, Medium::Grey, Density::None, true, kOblique},
    {"torus_n32_veins_side", Shape::Torus, 32, Medium::Grey, Density::Veins, true, kSide},
    {"torus_n64_rgb_random_exact", Shape::Torus, 64, Medium::Rgb, Density::Random, false, kOblique},
    // Turned and scaled: the light reaches the stages in the object's frame, off every axis, and
    // the scale changes the step cost.
    {"torus_n32_core_turned", Shape::Torus, 32, Medium::Grey, Density::Core, true, kBack, kTurnedScaled},
    {"plate_n16_grey_back", Shape::Plate, 16, Medium::Grey, Density::None, true, kBack},
    {"plate_n32_rgb_front_exact", Shape::Plate, 32, Medium::Rgb, Density::None, false, kFront},
    {"plate_n64_random_oblique", Shape::Plate, 64, Medium::Grey, Density::Random, true, kOblique},
    {"box_n16_rgb_back", Shape::Box, 16, Medium::Rgb, Density::None, true, kBack},
    {"box_n32_random_side_exact", Shape::Box, 32, Medium::Grey, Density::Random, false, kSide},
    // Shortest paths that wind (serpentineDensity): propagation continues over several submits.
    {"box_n32_serpentine_side_exact", Shape::Box, 32, Medium::Grey, Density::Serpentine, false, kSide},
    {"bunny_n16_core_rgb_side", Shape::Bunny, 16, Medium::Rgb, Density::Core, true, kSide},
    {"bunny_n32_grey_back", Shape::Bunny, 32, Medium::Grey, Density::None, true, kBack},
    {"bunny_n64_veins_oblique", Shape::Bunny, 64, Medium::Grey, Density::Veins, true, kOblique},
    {"dragon_n32_veins_oblique", Shape::Dragon, 32, Medium::Grey, Density::Veins, true, kOblique},
    {"dragon_n32_grey_side_exact", Shape::Dragon, 32, Medium::Grey, Density::None, false, kSide},
    {"buddha_n32_rgb_front_exact", Shape::Buddha, 32, Medium::Rgb, Density::None, false, kFront},
    {"buddha_n32_random_back", Shape::Buddha, 32, Medium::Grey, Density::Random, true, kBack},
    // Propagation with one sweep pair per brick visit: bricks that have not settled go back on the
    // work list (the re-queue path), and the result must not change.
    {"sphere_n32_veins_one_sweep_pair_exact", Shape::Sphere, 32, Medium::Grey, Density::Veins, false, kOblique, {}, 1},
    {"box_n32_serpentine_one_sweep_pair_exact", Shape::Box, 32, Medium::Rgb, Density::Serpentine, false, kSide, {}, 1},
    // A skin over flesh (distance to the surface) and the committed .npy volume of the references.
    {"bunny_n32_shell_back", Shape::Bunny, 32, Medium::Grey, Density::Shell, true, kBack},
    {"sphere_n32_npy_rgb_oblique_exact", Shape::Sphere, 32, Medium::Rgb, Density::Npy, false, kOblique},
    {"dragon_n32_npy_side", Shape::Dragon, 32, Medium::Grey, Density::Npy, true, kSide},
    // N = 128 (bricks over a large grid, many rounds): one procedural RGB heterogeneous case and one scan.
    {"torus_n128_rgb_core_oblique", Shape::Torus, 128, Medium::Rgb, Density::Core, true, kOblique},
    {"bunny_n128_grey_side_exact", Shape::Bunny, 128, Medium::Grey, Density::None, false, kSide},
};

// GoogleTest prints a failing case's parameter with this, not as bytes.
void PrintTo(const StageCase& c, std::ostream* out) {
    *out << c.name;
}

const char* assetOf(Shape shape) {
    switch (shape) {
    case Shape::Bunny:
        return "bunny_lo.glb";
    case Shape::Dragon:
        return "dragon_lo.glb";
    case Shape::Buddha:
        return "buddha_lo.glb";
    case Shape::BunnyOpen:
        return "bunny_open.glb";
    default:
        return nullptr;
    }
}

Expected<Mesh> meshOf(Shape shape) {
    switch (shape) {
    case Shape::Sphere:
        return makeSphere();
    case Shape::FineSphere: // 64k triangles, far finer than the grids it is tested on
        return makeSphere(0.5f, 256, 128);
    case Shape::Torus:
        return makeTorus();
    case Shape::Plate:
        return makePlate();
    case Shape::Box:
        return makeBox();
    case Shape::HoledSphere:
        return makeHoledSphere();
    default:
        break;
    }
    Expected<Mesh> mesh = loadGltf(test::assetPath(assetOf(shape)));
    if (mesh) normaliseMesh(*mesh);
    return mesh;
}

// A field of our own: a small non-cubic lattice (so its sampling is not the grid's) a little
// larger than the mesh, uniform in [0.25, 3] with about one sample in eight set to 0 (a voxel
// that costs nothing to enter).
DensityField randomDensity(const Bounds& bounds, uint32_t seed) {
    DensityField field;
    field.dims = {9, 7, 5};
    glm::vec3 margin = bounds.extent() * 0.05f;
    field.boxMin = bounds.min - margin;
    field.boxMax = bounds.max + margin;
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> value(0.25f, 3.0f);
    std::uniform_int_distribution<int> oneIn(0, 7);
    field.values.resize(size_t(field.dims.x) * field.dims.y * field.dims.z);
    for (float& v : field.values)
        v = oneIn(random) == 0 ? 0.0f : value(random);
    return field;
}

// A serpentine: one sample per voxel centre of the grid the renderer will fit, walls of density
// 1000 one voxel thick across x every second voxel, each with a gap at alternate ends of y. Lit
// from -x, the cheap way to the far end winds through every gap, and the bricks along it are
// visited again and again, so propagation needs more rounds than the renderer's first submit
// records (the continuation path).
DensityField serpentineDensity(const Bounds& bounds, int resolution) {
    const GridSpec grid = fitGrid(bounds, resolution);
    DensityField field;
    field.dims = grid.dims;
    field.boxMin = grid.center(0, 0, 0);
    field.boxMax = grid.center(grid.dims.x - 1, grid.dims.y - 1, grid.dims.z - 1);
    field.values.resize(grid.voxelCount());
    for (int z = 0; z < grid.dims.z; ++z)
        for (int y = 0; y < grid.dims.y; ++y)
            for (int x = 0; x < grid.dims.x; ++x) {
                bool wall = x >= 3 && x % 2 == 1;
                bool gap = (x / 2) % 2 == 0 ? y <= 2 : y >= grid.dims.y - 3;
                field.values[grid.index(x, y, z)] = wall && !gap ? 1000.0f : 1.0f;
            }
    return field;
}

Scene sceneOf(const StageCase& c, Mesh mesh) {
    Material material = defaultScene().material;
    if (c.medium == Medium::Rgb) {
        material.sigmaS = {150.0f, 80.0f, 40.0f};
        material.sigmaA = {5.0f, 10.0f, 20.0f};
    }
    const Bounds bounds = mesh.bounds();
    switch (c.density) {
    case Density::None:
        break;
    case Density::Core:
        material.density = bakeCoreDensity(bounds, 17, CoreDensity{});
        break;
    case Density::Veins:
        material.density = bakeVeinDensity(bounds, 24, VeinDensity{});
        break;
    case Density::Random:
        material.density = randomDensity(bounds, 12345u);
        break;
    case Density::Serpentine:
        material.density = serpentineDensity(bounds, c.resolution);
        break;
    case Density::Shell:
        material.density = bakeShellDensity(mesh, 48, ShellDensity{0.06f, 4.0f, 0.5f, 0.02f});
        break;
    case Density::Npy: {
        Expected<NpyVolume> v = readNpyVolume(test::sourceDir() / "tests/data/references/fields/strata_32.npy");
        EXPECT_TRUE(v.ok()) << v.error().message;
        if (v) material.density = densityFromVolume(bounds, std::move(v).value(), 1.0f);
        break;
    }
    }
    PropagationSettings propagation;
    if (!c.cutoff) propagation.cutoffRadiance = 0.0f;
    Scene scene = makeTestScene(std::move(mesh), c.resolution, material, c.light, propagation);
    scene.transform = c.transform;
    return scene;
}

// --- Comparison ----------------------------------------------------------------------------

// The largest errors seen per field over the whole run, printed by the last test: relative
// (over the values the relative tolerance applies to) and absolute.
struct LargestError {
    double relative = 0.0, absolute = 0.0;
    void merge(const LargestError& o) {
        relative = std::max(relative, o.relative);
        absolute = std::max(absolute, o.absolute);
    }
};
struct FieldErrors {
    LargestError lightSums, a, cost, w, voxelRadiance, vertexRadiance;
    size_t cases = 0;
};
FieldErrors& runErrors() {
    static FieldErrors errors;
    return errors;
}

// Counts the voxels (or vertices) of one field that break its tolerance, keeps the largest error,
// and reports the first few offenders.
class FieldCheck {
  public:
    FieldCheck(const char* field, const GridSpec* spec) : field_(field), spec_(spec) {}
    void error(double relative, double absolute) {
        largest_.relative = std::max(largest_.relative, relative);
        largest_.absolute = std::max(largest_.absolute, absolute);
    }
    void fail(size_t index, const std::string& what) {
        if (failures_++ >= 5) return;
        std::ostringstream s;
        s << "  " << field_ << " at ";
        if (spec_) {
            size_t count = spec_->voxelCount();
            size_t v = index % count;
            int x = int(v % spec_->dims.x), y = int((v / spec_->dims.x) % spec_->dims.y),
                z = int(v / (size_t(spec_->dims.x) * spec_->dims.y));
            s << "voxel (" << x << ", " << y << ", " << z << ")";
            if (index >= count) s << " channel " << index / count;
        } else {
            s << "value " << index;
        }
        s << ": " << what << "\n";
        report_ += s.str();
    }
    const LargestError& largest() const { return largest_; }
    // Expect no failures; on failure one message with the count and the first offenders.
    void expectPass() const {
        EXPECT_EQ(failures_, 0u) << field_ << ": " << failures_
                                 << " value(s) out of tolerance (largest error " << largest_.relative
                                 << " relative, " << largest_.absolute << " absolute), first ones:\n"
                                 << report_;
    }

  private:
    const char* field_;
    const GridSpec* spec_;
    LargestError largest_;
    size_t failures_ = 0;
    std::string report_;
};

std::string pair(double gpu, double cpu) {
    std::ostringstream s;
    s.precision(9);
    s << "gpu " << gpu << " cpu " << cpu;
    return s.str();
}

double relative(double gpu, double cpu) {
    double d = std::fabs(gpu - cpu);
    return d == 0.0 ? 0.0 : d / std::fabs(cpu);
}

// `gpu` within `rel` of `cpu`, or within `abs` absolutely (abs = 0: relative only). +inf only
// matches +inf.
void checkClose(FieldCheck& check, size_t i, double gpu, double cpu, double rel, double abs = 0.0) {
    if (!std::isfinite(cpu) || !std::isfinite(gpu)) {
        if (!(gpu == cpu)) check.fail(i, pair(gpu, cpu));
        return;
    }
    double d = std::fabs(gpu - cpu);
    check.error(rel * std::fabs(cpu) >= abs ? relative(gpu, cpu) : 0.0, d);
    if (!(d <= rel * std::fabs(cpu) || d <= abs)) check.fail(i, pair(gpu, cpu));
}

template <class T> bool anyNaN(const std::vector<T>& v) {
    return std::any_of(v.begin(), v.end(), [](T x) { return std::isnan(double(x)); });
}

void compareGrids(const reference::VoxelGrid& gpu, const reference::VoxelGrid& cpu, float cutoffDepth) {
    ASSERT_EQ(gpu.spec.dims, cpu.spec.dims);
    ASSERT_EQ(gpu.channels, cpu.channels);
    const size_t count = cpu.spec.voxelCount();
    const size_t perChannel = count * size_t(cpu.channels);
    ASSERT_EQ(gpu.solid.size(), count);
    ASSERT_EQ(cpu.solid.size(), count);
    for (const std::vector<float>* v : {&gpu.w, &cpu.w, &gpu.cost, &cpu.cost, &gpu.radiance, &cpu.radiance})
        ASSERT_EQ(v->size(), perChannel);
    for (const auto* g : {&gpu, &cpu}) {
        EXPECT_FALSE(anyNaN(g->a) || anyNaN(g->w) || anyNaN(g->cost) || anyNaN(g->radiance) ||
                     anyNaN(g->lambertSum) || anyNaN(g->areaSum))
            << (g == &gpu ? "GPU" : "CPU") << " grid holds NaN";
    }

    FieldCheck solid("solid", &cpu.spec), surface("surface", &cpu.spec), lambert("lambertSum", &cpu.spec),
        area("areaSum", &cpu.spec), a("a", &cpu.spec), cost("cost", &cpu.spec), w("w", &cpu.spec),
        radiance("radiance", &cpu.spec);
    for (size_t v = 0; v < count; ++v) {
        if (gpu.solid[v] != cpu.solid[v]) solid.fail(v, pair(gpu.solid[v], cpu.solid[v]));
        if (gpu.surface[v] != cpu.surface[v]) surface.fail(v, pair(gpu.surface[v], cpu.surface[v]));
        checkClose(lambert, v, gpu.lambertSum[v], cpu.lambertSum[v], 1e-5);
        checkClose(area, v, gpu.areaSum[v], cpu.areaSum[v], 1e-5);
        // a: absolute, so the check is its own.
        if (std::isinf(cpu.a[v]) || std::isinf(gpu.a[v]) || std::isnan(gpu.a[v])) {
            if (!(gpu.a[v] == cpu.a[v])) a.fail(v, pair(gpu.a[v], cpu.a[v]));
        } else {
            double d = std::fabs(double(gpu.a[v]) - double(cpu.a[v]));
            a.error(0.0, d);
            if (!(d <= 1e-5)) a.fail(v, pair(gpu.a[v], cpu.a[v]));
        }
    }
    for (size_t i = 0; i < perChannel; ++i) {
        checkClose(cost, i, gpu.cost[i], cpu.cost[i], 1e-6);
        if (cpu.w[i] < cutoffDepth) {
            checkClose(w, i, gpu.w[i], cpu.w[i], 1e-4);
        } else if (!(gpu.w[i] >= cutoffDepth)) { // also catches NaN
            w.fail(i, pair(gpu.w[i], cpu.w[i]) + " (the CPU's is at or past the cutoff, the GPU's is not)");
        }
        checkClose(radiance, i, gpu.radiance[i], cpu.radiance[i], 1e-4, 1e-6);
    }
    for (const FieldCheck* c : {&solid, &surface, &lambert, &area, &a, &cost, &w, &radiance})
        c->expectPass();

    FieldErrors& e = runErrors();
    e.lightSums.merge(lambert.largest());
    e.lightSums.merge(area.largest());
    e.a.merge(a.largest());
    e.cost.merge(cost.largest());
    e.w.merge(w.largest());
    e.voxelRadiance.merge(radiance.largest());
}

void compareVertexRadiance(const std::vector<float>& gpu, const std::vector<float>& cpu) {
    ASSERT_EQ(gpu.size(), cpu.size());
    FieldCheck check("vertex radiance", nullptr);
    size_t nonFinite = 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
        if (!std::isfinite(gpu[i]) || !std::isfinite(cpu[i])) ++nonFinite;
        checkClose(check, i, gpu[i], cpu[i], 1e-4, 1e-6);
    }
    EXPECT_EQ(nonFinite, 0u) << "vertex radiance that is not finite";
    check.expectPass();
    runErrors().vertexRadiance.merge(check.largest());
}

size_t countFinite(const std::vector<float>& v) {
    return size_t(std::count_if(v.begin(), v.end(), [](float x) { return std::isfinite(x); }));
}

// --- The tests -----------------------------------------------------------------------------

class GpuStages : public GpuParamTest<StageCase> {};

TEST_P(GpuStages, MatchTheCpuReference) {
    const StageCase& c = GetParam();
    if (const char* asset = assetOf(c.shape)) {
        STEPMAP_REQUIRE_ASSET(asset);
    }
    Expected<Mesh> mesh = meshOf(c.shape);
    ASSERT_TRUE(mesh) << mesh.error().message;
    const Scene scene = sceneOf(c, std::move(mesh).value());

    auto both = renderBoth(ctx(), scene, RenderOptions{.propagationSweepPairs = c.sweepPairs, .litMesh = c.litMesh});
    ASSERT_TRUE(both) << both.error().message;
    Renderer& gpuRenderer = *both->gpu;
    Renderer& cpuRenderer = *both->cpu;

    auto gpuGrid = gpuRenderer.readGrid();
    ASSERT_TRUE(gpuGrid) << gpuGrid.error().message;
    auto cpuGrid = cpuRenderer.readGrid();
    ASSERT_TRUE(cpuGrid) << cpuGrid.error().message;
    auto gpuVertices = gpuRenderer.readVertexRadiance();
    ASSERT_TRUE(gpuVertices) << gpuVertices.error().message;
    auto cpuVertices = cpuRenderer.readVertexRadiance();
    ASSERT_TRUE(cpuVertices) << cpuVertices.error().message;

    // The case is what it says it is.
    const GridSpec& spec = gpuGrid->spec;
    const int channels = c.medium == Medium::Rgb ? 3 : 1;
    EXPECT_EQ(gpuGrid->channels, channels);
    EXPECT_EQ(gpuRenderer.channels(), channels);
    EXPECT_EQ(std::max({spec.dims.x, spec.dims.y, spec.dims.z}), c.resolution + 2);
    if (c.shape == Shape::Plate || c.shape == Shape::Box) {
        EXPECT_FALSE(spec.dims.x == spec.dims.y && spec.dims.y == spec.dims.z) << "expected a non-cubic grid";
    }
    EXPECT_EQ(std::isinf(scene.propagation.cutoffDepth()), !c.cutoff);
    // A simplified lit mesh (passes/lit_mesh.h) has far fewer triangles, and both paths read the same one.
    EXPECT_EQ(gpuRenderer.stats().litTriangles, cpuRenderer.stats().litTriangles);
    if (c.litMesh == 1) {
        EXPECT_LT(2 * gpuRenderer.stats().litTriangles, gpuRenderer.stats().triangles) << "expected a simplified lit mesh";
    } else {
        EXPECT_EQ(gpuRenderer.stats().litTriangles, gpuRenderer.stats().triangles);
    }

    // Sanity: there is something to compare.
    const FrameStats& stats = gpuRenderer.stats();
    EXPECT_GT(stats.solidVoxels, 0u);
    EXPECT_GT(stats.surfaceVoxels, 0u);
    EXPECT_GT(stats.sourceVoxels, 0u);
    EXPECT_GT(countFinite(cpuGrid->w), 0u);
    EXPECT_EQ(stats.solidVoxels, cpuRenderer.stats().solidVoxels);
    EXPECT_EQ(stats.surfaceVoxels, cpuRenderer.stats().surfaceVoxels);
    EXPECT_EQ(stats.sourceVoxels, cpuRenderer.stats().sourceVoxels);
    uint32_t unshaded = 0;
    (void)reference::shade(scene.mesh.weldedPositions, *cpuGrid, &unshaded);
    EXPECT_EQ(stats.unshadedVertices, unshaded);

    std::printf(
        "  grid %dx%dx%d, %u solid, %u surface, %u sources, %u propagation round(s), %u brick visits, %u submit(s)\n",
        spec.dims.x, spec.dims.y, spec.dims.z, stats.solidVoxels, stats.surfaceVoxels, stats.sourceVoxels,
        stats.propagationRounds, stats.propagationBrickVisits, stats.submits);
    EXPECT_GT(stats.propagationRounds, 0u);
    EXPECT_GT(stats.propagationBrickVisits, 0u);
    // The winding paths need more rounds than a first frame records: the continuation over
    // further submits is exercised, and the result must not change.
    if (c.density == Density::Serpentine) {
        EXPECT_GT(stats.submits, 1u);
    }
    compareGrids(*gpuGrid, *cpuGrid, scene.propagation.cutoffDepth());
    compareVertexRadiance(*gpuVertices, *cpuVertices);
    ++runErrors().cases;
}

std::string caseName(const ::testing::TestParamInfo<StageCase>& test) {
    return test.param.name;
}

INSTANTIATE_TEST_SUITE_P(Cases, GpuStages, ::testing::ValuesIn(kCases), caseName);

// Open meshes, voxelized by the vote over rays along x, y and z. The open (scanned) bunny: voxels
// lit by a single small, grazing triangle test the precision of the light pass's fixed-point sums
// (at 2^-32 voxel faces per unit, voxel (25, 2, 19) at N = 32 missed 1e-5 relative; the sums now
// use 2^-40 and round to nearest). The holed sphere has holes facing +x, -y and +z; at N = 48 its
// rays span two words of bits.
const StageCase kOpenMeshCases[] = {
    {"bunny_open_n32_grey_back", Shape::BunnyOpen, 32, Medium::Grey, Density::None, true, kBack},
    {"bunny_open_n64_veins_oblique", Shape::BunnyOpen, 64, Medium::Grey, Density::Veins, true, kOblique},
    {"holed_sphere_n32_grey_side", Shape::HoledSphere, 32, Medium::Grey, Density::None, true, kSide},
    {"holed_sphere_n48_rgb_oblique_exact", Shape::HoledSphere, 48, Medium::Rgb, Density::None, false, kOblique},
};

INSTANTIATE_TEST_SUITE_P(OpenMesh, GpuStages, ::testing::ValuesIn(kOpenMeshCases), caseName);

// The grid built and lit from a simplified copy of the mesh (RenderOptions::litMesh 1): the GPU
// passes read the same triangles as the CPU reference and agree with it as closely as with the
// whole mesh. A closed procedural sphere of 64k triangles (no assets needed), the scanned bunny,
// and an open mesh whose borders the simplification keeps.
const StageCase kLitMeshCases[] = {
    {"fine_sphere_n16_grey_oblique_simplified", Shape::FineSphere, 16, Medium::Grey, Density::None, true, kOblique, {}, 0, 1},
    {"fine_sphere_n32_rgb_back_exact_simplified", Shape::FineSphere, 32, Medium::Rgb, Density::None, false, kBack, {}, 0, 1},
    {"bunny_n16_veins_side_simplified", Shape::Bunny, 16, Medium::Grey, Density::Veins, true, kSide, {}, 0, 1},
    {"bunny_open_n16_grey_back_simplified", Shape::BunnyOpen, 16, Medium::Grey, Density::None, true, kBack, {}, 0, 1},
};

INSTANTIATE_TEST_SUITE_P(LitMesh, GpuStages, ::testing::ValuesIn(kLitMeshCases), caseName);

// A live light change re-runs light, propagate, radiance and shade; the result must equal a fresh
// renderer's, on the GPU as on the CPU.
class GpuStagesLive : public GpuParamTest<bool> {};

TEST_P(GpuStagesLive, LightChangeMatchesAFreshRender) {
    const bool cpuReference = GetParam();
    Scene scene = makeTestScene(makeTorus(), 24, defaultScene().material, kBack);
    auto live = Renderer::create(ctx(), scene, RenderOptions{.cpuReference = cpuReference});
    ASSERT_TRUE(live) << live.error().message;
    Status s = (*live)->renderFrame();
    ASSERT_TRUE(s) << s.error().message;
    DirectionalLight side = scene.light;
    side.direction = kSide;
    (*live)->setLight(side);
    s = (*live)->renderFrame();
    ASSERT_TRUE(s) << s.error().message;

    scene.light = side;
    auto fresh = Renderer::create(ctx(), scene, RenderOptions{.cpuReference = cpuReference});
    ASSERT_TRUE(fresh) << fresh.error().message;
    s = (*fresh)->renderFrame();
    ASSERT_TRUE(s) << s.error().message;

    auto liveGrid = (*live)->readGrid(), freshGrid = (*fresh)->readGrid();
    ASSERT_TRUE(liveGrid && freshGrid);
    EXPECT_EQ(liveGrid->a, freshGrid->a);
    EXPECT_EQ(liveGrid->w, freshGrid->w);
    EXPECT_EQ(liveGrid->radiance, freshGrid->radiance);
    auto liveVertices = (*live)->readVertexRadiance(), freshVertices = (*fresh)->readVertexRadiance();
    ASSERT_TRUE(liveVertices && freshVertices);
    EXPECT_EQ(*liveVertices, *freshVertices);
}

INSTANTIATE_TEST_SUITE_P(Paths, GpuStagesLive, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& test) {
                             return test.param ? "cpu" : "gpu";
                         });

// Last (a parameterised suite, because GoogleTest runs those after every plain TEST, in the order
// they are defined): no validation message since the context was created, which also covers
// instance and device creation that the per-test check cannot see. Run alone (as CTest does, one
// process per test) it renders a frame on each path itself, so it still checks something.
class GpuRun : public GpuParamTest<int> {};

TEST_P(GpuRun, NoValidationMessagesOverTheRun) {
    const FieldErrors& e = runErrors();
    if (e.cases == 0) {
        Scene scene = makeTestScene(makeSphere(), 16, defaultScene().material, kOblique);
        for (bool cpuReference : {false, true}) {
            auto renderer = Renderer::create(ctx(), scene, RenderOptions{.cpuReference = cpuReference});
            ASSERT_TRUE(renderer) << renderer.error().message;
            Status s = (*renderer)->renderFrame();
            ASSERT_TRUE(s) << s.error().message;
        }
    } else {
        std::printf("GPU vs CPU over %zu case(s), largest errors (relative / absolute):\n", e.cases);
        auto line = [](const char* field, const LargestError& l) {
            std::printf("  %-16s %.3g / %.3g\n", field, l.relative, l.absolute);
        };
        line("light sums", e.lightSums);
        line("a", e.a);
        line("cost", e.cost);
        line("w", e.w);
        line("voxel radiance", e.voxelRadiance);
        line("vertex radiance", e.vertexRadiance);
    }
    EXPECT_EQ(gpu::validationMessageCount(), 0u) << gpu::validationMessages();
}

INSTANTIATE_TEST_SUITE_P(Summary, GpuRun, ::testing::Values(0));

} // namespace
} // namespace stepmap
