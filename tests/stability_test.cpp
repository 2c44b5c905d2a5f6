// Temporal stability: the frame-to-frame flicker of per-vertex radiance for a slow deformation and
// for a slow rigid rotation, per resolution N. Voxel popping (radiance that jumps when a voxel
// changes state although the surface barely moved) is the failure users of real-time SSS notice
// first. Two figures per run, over F frames:
//   pop share     the share of (vertex, frame) pairs whose radiance changes by more than 10 % of
//                 the frame's 95th-percentile radiance while the vertex moved less than a tenth of
//                 a voxel;
//   toggle share  the share of still (vertex, frame) triples whose radiance goes up and then down
//                 (or down and then up) by more than 2 % of that radiance each time: flicker in the
//                 strict sense, a voxel switching on and off;
//   jerk ratio    mean |I(t) - (I(t-1) + I(t+1)) / 2| / mean |I(t+1) - I(t-1)| / 2: the part of
//                 the change that a smooth motion does not explain, over the change itself. For a
//                 smooth response to a slow motion it tends to 0 (the second difference shrinks
//                 with the square of the step); for changes made only of monotone steps it is 1;
//                 above 1 the radiance goes back and forth;
//   mean |dI|     relative to the 95th-percentile radiance.
// The figures are printed (and listed per N in docs/deformation.md); the bounds below guard them.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "render/renderer.h"
#include "scene/mesh_io.h"
#include "test_assets.h"

namespace stepmap {
namespace {

using test::GpuTest;

struct Flicker {
    double popShare = 0.0;
    double jerkRatio = 0.0;
    double toggleShare = 0.0;
    double meanChange = 0.0; // mean |I(t+1) - I(t)| / 95th-percentile radiance
    double movedShare = 0.0; // share of (vertex, frame) pairs that moved a tenth of a voxel or more
};

enum class Motion { Deform, Rotate };

// F frames of `scene` at 30 frames per second: the deformation advances (Deform), or the object
// turns about its vertical axis by `degreesPerFrame` (Rotate).
Expected<Flicker> measureFlicker(gpu::Context& ctx, Scene scene, Motion motion, int frames, float degreesPerFrame) {
    auto created = Renderer::create(ctx, scene, RenderOptions{});
    if (!created) return created.error();
    Renderer& r = **created;
    const double dt = 1.0 / 30.0;
    std::vector<std::vector<float>> radiance;
    std::vector<std::vector<glm::vec3>> positions;
    for (int f = 0; f < frames; ++f) {
        if (motion == Motion::Deform) {
            r.setTime(f * dt);
        } else {
            Transform t = scene.transform;
            t.rotationDegrees.y += degreesPerFrame * float(f);
            r.setTransform(t);
        }
        Status s = r.renderFrame();
        if (!s) return s.error();
        auto v = r.readVertexRadiance();
        auto p = r.readDeformedPositions();
        if (!v) return v.error();
        if (!p) return p.error();
        radiance.push_back(std::move(*v));
        positions.push_back(std::move(*p));
    }
    const float h = r.grid().voxelSize;
    const size_t n = radiance[0].size(); // grey material: one value per vertex
    Flicker out;
    auto still = [&](int f, size_t i) { return glm::length(positions[size_t(f) + 1][i] - positions[size_t(f)][i]) < 0.1f * h; };
    double pops = 0, moved = 0, pairs = 0, change = 0;
    for (int f = 0; f + 1 < frames; ++f) {
        std::vector<float> sorted = radiance[size_t(f)];
        std::sort(sorted.begin(), sorted.end());
        const float bright = sorted[size_t(0.95 * double(n - 1))];
        for (size_t i = 0; i < n; ++i) {
            float dI = std::fabs(radiance[size_t(f) + 1][i] - radiance[size_t(f)][i]);
            pops += still(f, i) && dI > 0.1f * bright;
            moved += !still(f, i);
            change += bright > 0.0f ? dI / bright : 0.0f;
            pairs += 1;
        }
    }
    double jerk = 0, span = 0, toggles = 0, triples = 0;
    for (int f = 1; f + 1 < frames; ++f)
        for (size_t i = 0; i < n; ++i) {
            float a = radiance[size_t(f) - 1][i], b = radiance[size_t(f)][i], c = radiance[size_t(f) + 1][i];
            jerk += std::fabs(b - 0.5f * (a + c));
            span += 0.5f * std::fabs(c - a);
            float up = b - a, down = c - b, small = 0.02f * std::max(std::fabs(b), 1e-6f);
            toggles += still(f - 1, i) && still(f, i) && up * down < 0.0f && std::fabs(up) > small && std::fabs(down) > small;
            triples += 1;
        }
    out.popShare = pops / pairs;
    out.toggleShare = toggles / triples;
    out.movedShare = moved / pairs;
    out.meanChange = change / pairs;
    out.jerkRatio = span > 0 ? jerk / span : 0.0;
    return out;
}

Scene stabilityScene(Mesh mesh, int N) {
    Material m;
    m.sigmaS = glm::vec3(60.0f);
    m.sigmaA = glm::vec3(3.0f);
    Scene s = test::makeTestScene(std::move(mesh), N, m, glm::vec3(0.3f, -0.2f, 1.0f));
    s.transform.rotationDegrees = {-30.0f, 0.0f, 0.0f};
    return s;
}

void report(const char* what, int N, const Flicker& f) {
    std::printf("[ flicker  ] %-20s N=%-3d pop share %.5f  toggle share %.5f  jerk ratio %.3f  mean |dI| %.2e  moved >= h/10: %.3f\n",
                what, N, f.popShare, f.toggleShare, f.jerkRatio, f.meanChange, f.movedShare);
}

class Stability : public GpuTest {};

// A slow twist (0.6 rad end to end at 0.1 cycles per second, 30 frames per second) and a slow
// rigid rotation (1 degree per frame) of the torus, N = 16, 32, 64.
//
// The bounds. A rigid rotation leaves the object-space mesh, the grid (object frame) and so every
// voxel unchanged; only the light's direction in the object frame turns, and every term it enters
// (eq. 2's Lambert sums, a = -ln(e T), the step map) is continuous in it. So nothing may pop or
// toggle at all (shares exactly 0), and the jerk ratio must be that of a smooth signal: < 0.25
// (measured about 0.03; the margin covers the kinks of max(0, -L.N) in eq. 2).
// A deformation changes voxels, and each change is a small step in the radiance of the vertices
// nearby; as the motion slows the smooth part shrinks and the jerk ratio tends to 1 whatever the
// method, so it is reported, not bounded. What we bound is what a viewer sees: a pop (a jump of
// 10 % of the bright radiance) or a toggle may happen at most once per vertex per second of
// animation at 30 frames per second, i.e. in fewer than 1/30 of the still vertex-frames.
constexpr double kEventBudget = 1.0 / 30.0;

TEST_F(Stability, SlowTwistAndSlowRotationOfTheTorus) {
    for (int N : {16, 32, 64}) {
        Scene twist = stabilityScene(makeTorus(), N);
        twist.deform.kind = DeformKind::Twist;
        twist.deform.amplitude = 0.6f;
        twist.deform.speed = 0.1f;
        auto deformed = measureFlicker(ctx(), twist, Motion::Deform, 24, 0.0f);
        ASSERT_TRUE(deformed.ok()) << deformed.error().message;
        report("torus slow twist", N, *deformed);
        EXPECT_LT(deformed->popShare, kEventBudget) << "N = " << N;
        EXPECT_LT(deformed->toggleShare, kEventBudget) << "N = " << N;

        auto rotated = measureFlicker(ctx(), stabilityScene(makeTorus(), N), Motion::Rotate, 24, 1.0f);
        ASSERT_TRUE(rotated.ok()) << rotated.error().message;
        report("torus slow rotation", N, *rotated);
        EXPECT_EQ(rotated->popShare, 0.0) << "N = " << N;
        EXPECT_EQ(rotated->toggleShare, 0.0) << "N = " << N;
        EXPECT_LT(rotated->jerkRatio, 0.25) << "N = " << N;
    }
}

// The same on the bunny (assets/bunny_lo.glb), for the figures in docs/deformation.md.
TEST_F(Stability, SlowTwistAndSlowRotationOfTheBunny) {
    STEPMAP_REQUIRE_ASSET("bunny_lo.glb");
    Expected<Mesh> bunny = loadGltf(test::assetPath("bunny_lo.glb"));
    ASSERT_TRUE(bunny.ok()) << bunny.error().message;
    normaliseMesh(*bunny);
    for (int N : {16, 32, 64}) {
        Scene twist = stabilityScene(*bunny, N);
        twist.deform.kind = DeformKind::Twist;
        twist.deform.amplitude = 0.6f;
        twist.deform.speed = 0.1f;
        auto deformed = measureFlicker(ctx(), twist, Motion::Deform, 24, 0.0f);
        ASSERT_TRUE(deformed.ok()) << deformed.error().message;
        report("bunny slow twist", N, *deformed);
        EXPECT_LT(deformed->popShare, kEventBudget) << "N = " << N;
        EXPECT_LT(deformed->toggleShare, kEventBudget) << "N = " << N;
        auto rotated = measureFlicker(ctx(), stabilityScene(*bunny, N), Motion::Rotate, 24, 1.0f);
        ASSERT_TRUE(rotated.ok()) << rotated.error().message;
        report("bunny slow rotation", N, *rotated);
        EXPECT_EQ(rotated->popShare, 0.0) << "N = " << N;
        EXPECT_EQ(rotated->toggleShare, 0.0) << "N = " << N;
        EXPECT_LT(rotated->jerkRatio, 0.25) << "N = " << N;
    }
}

} // namespace
} // namespace stepmap
