// The deform pass against its CPU reference, and whole animated frames at the Renderer level
// (headless animation). Tolerances:
//   deformed positions     exact: the pass and the reference run the same IEEE adds and
//                          multiplies (shaders/shared/deform_shared.h, PRECISE), no library math
//   grid origin            exact (same bounds, same fit)
//   normals                1e-5 in cos(angle): the GPU's normalize and the CPU's divide by sqrt
//                          differ by a few ulp, and so may the Jacobian's products (not PRECISE)
//   voxel flags            exact; vertex radiance 1e-4 relative or 1e-6 absolute (as for every stage)
#include <algorithm>
#include <bit>
#include <cmath>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "passes/deform.h"
#include "render/deform_frame.h"
#include "render/renderer.h"
#include "render_both.h"
#include "scene/density.h"
#include "scene/mesh_io.h"
#include "test_assets.h"

namespace stepmap {
namespace {

using test::GpuTest;

DeformSettings deformer(DeformKind kind, float amplitude, float speed) {
    DeformSettings d;
    d.kind = kind;
    d.amplitude = amplitude;
    d.speed = speed;
    return d;
}

Scene deformScene(Mesh mesh, int N, const DeformSettings& d, double t = 0.0) {
    Material m;
    m.sigmaS = glm::vec3(60.0f);
    m.sigmaA = glm::vec3(3.0f);
    Scene s = test::makeTestScene(std::move(mesh), N, m, glm::vec3(0.3f, -0.2f, 1.0f));
    s.deform = d;
    s.time = t;
    return s;
}

Expected<Mesh> asset(const char* name) {
    Expected<Mesh> m = loadGltf(test::assetPath(name));
    if (m) normaliseMesh(*m);
    return m;
}

bool ranPass(const Renderer& r, const std::string& name) { return test::passRan(r.stats(), name); }
bool hasPass(const Renderer& r, const std::string& name) { return test::hasPass(r.stats(), name); }

// The draw's radiance per render vertex is exactly its welded vertex's vertex radiance, whether
// shade_draw.comp (or the CPU path) copied it or the draw reads the vertex radiance itself.
void expectDrawRadianceIsWelded(const Renderer& r, const Mesh& mesh) {
    auto welded = r.readVertexRadiance();
    auto drawn = r.readDrawRadiance();
    ASSERT_TRUE(welded.ok() && drawn.ok());
    const size_t c = size_t(r.channels());
    ASSERT_EQ(drawn->size(), mesh.weldIndex.size() * c);
    size_t mismatches = 0;
    for (size_t v = 0; v < mesh.weldIndex.size(); ++v)
        for (size_t ch = 0; ch < c; ++ch) mismatches += (*drawn)[v * c + ch] != (*welded)[mesh.weldIndex[v] * c + ch];
    EXPECT_EQ(mismatches, 0u) << "of " << drawn->size() << " render vertex values";
}

class DeformGpu : public GpuTest {
  protected:
    // Renders `scene` at each time and compares the deform pass with the CPU reference.
    void compareWithReference(const Scene& scene, std::initializer_list<double> times) {
        auto created = Renderer::create(ctx(), scene, RenderOptions{});
        ASSERT_TRUE(created.ok()) << created.error().message;
        Renderer& r = **created;
        ASSERT_TRUE(r.animated());
        Expected<DeformFrame> frame = makeDeformFrame(scene.mesh, scene.deform, scene.resolution, RenderOptions{}.deformMarginVoxels);
        ASSERT_TRUE(frame.ok()) << frame.error().message;
        EXPECT_EQ(r.grid().dims, frame->window.dims);
        for (double t : times) {
            SCOPED_TRACE("t = " + std::to_string(t));
            r.setTime(t);
            Status s = r.renderFrame();
            ASSERT_TRUE(s.ok()) << s.error().message;
            EXPECT_FALSE(r.stats().gridGrew);
            reference::DeformedMesh cpu = deformOnCpu(*frame, scene.mesh, t);
            auto positions = r.readDeformedPositions();
            auto normals = r.readDeformedNormals();
            ASSERT_TRUE(positions.ok() && normals.ok());
            ASSERT_EQ(positions->size(), cpu.weldedPositions.size());
            size_t positionMismatches = 0;
            for (size_t i = 0; i < cpu.weldedPositions.size(); ++i) positionMismatches += (*positions)[i] != cpu.weldedPositions[i];
            EXPECT_EQ(positionMismatches, 0u) << "of " << cpu.weldedPositions.size() << " welded vertices";
            // The draw's positions: each render vertex at its welded vertex, whether deform_draw.comp
            // copied them or deform.comp wrote them itself (passes::weldIsIdentity meshes).
            auto drawn = r.readDrawPositions();
            ASSERT_TRUE(drawn.ok()) << drawn.error().message;
            ASSERT_EQ(drawn->size(), scene.mesh.weldIndex.size());
            size_t drawMismatches = 0;
            for (size_t v = 0; v < drawn->size(); ++v) drawMismatches += (*drawn)[v] != cpu.weldedPositions[scene.mesh.weldIndex[v]];
            EXPECT_EQ(drawMismatches, 0u) << "of " << drawn->size() << " render vertices";
            expectDrawRadianceIsWelded(r, scene.mesh);
            ASSERT_EQ(normals->size(), cpu.normals.size());
            double worst = 0.0;
            for (size_t v = 0; v < cpu.normals.size(); ++v) worst = std::max(worst, 1.0 - double(glm::dot((*normals)[v], cpu.normals[v])));
            EXPECT_LT(worst, 1e-5);
            Pose pose;
            bool fits = false;
            GridSpec g = reference::followGrid(reference::pointBounds(cpu.weldedPositions), deformParamsAt(*frame, scene.mesh, t, &pose), &fits);
            EXPECT_TRUE(fits);
            EXPECT_EQ(r.grid().origin, g.origin);
            EXPECT_EQ(r.stats().grid.origin, g.origin);
        }
    }
};

TEST_F(DeformGpu, ProceduralDeformersMatchTheCpuReference) {
    // Both ways of filling the draw's buffers: the torus's render vertices are its welded vertices
    // (deform.comp writes them), the box's faces split its corners
    // (deform_draw.comp copies them per render vertex).
    EXPECT_TRUE(passes::weldIsIdentity(makeTorus()));
    EXPECT_FALSE(passes::weldIsIdentity(makeBox()));
    for (DeformKind kind : {DeformKind::Twist, DeformKind::Bend, DeformKind::Breathe}) {
        SCOPED_TRACE(deformKindName(kind));
        float amplitude = kind == DeformKind::Breathe ? 0.15f : 1.3f;
        compareWithReference(deformScene(makeTorus(), 24, deformer(kind, amplitude, 0.4f)), {0.0, 0.4, 1.1, 2.0});
        compareWithReference(deformScene(makeBox(), 16, deformer(kind, amplitude, 0.4f)), {0.7});
    }
}

TEST_F(DeformGpu, ProceduralDeformersOnTheBunnyMatchTheCpuReference) {
    STEPMAP_REQUIRE_ASSET("bunny_lo.glb");
    Expected<Mesh> bunny = asset("bunny_lo.glb");
    ASSERT_TRUE(bunny.ok()) << bunny.error().message;
    compareWithReference(deformScene(*bunny, 32, deformer(DeformKind::Twist, 1.0f, 0.5f)), {0.3, 0.9});
    compareWithReference(deformScene(*bunny, 32, deformer(DeformKind::Bend, 0.8f, 0.5f)), {0.6});
}

TEST_F(DeformGpu, SkinnedCesiumManMatchesTheCpuReference) {
    STEPMAP_REQUIRE_ASSET("deforming/CesiumMan.glb");
    Expected<Mesh> man = asset("deforming/CesiumMan.glb");
    ASSERT_TRUE(man.ok()) << man.error().message;
    compareWithReference(deformScene(*man, 32, deformer(DeformKind::Animation, 0.0f, 1.0f)), {0.0, 0.37, 1.25});
}

TEST_F(DeformGpu, MorphSphereMatchesTheCpuReference) {
    STEPMAP_REQUIRE_ASSET("deforming/AnimatedMorphSphere.glb");
    Expected<Mesh> sphere = asset("deforming/AnimatedMorphSphere.glb");
    ASSERT_TRUE(sphere.ok()) << sphere.error().message;
    compareWithReference(deformScene(*sphere, 24, deformer(DeformKind::Animation, 0.0f, 1.0f)), {0.5, 2.0, 4.5});
}

TEST_F(DeformGpu, TheDrawGetsEachVertexsWeldedRadianceOnBothPaths) {
    // The torus's render vertices are its welded vertices (the draw reads the vertex radiance);
    // the box's corners are split (shade_draw.comp, or the CPU path, copies it per render vertex).
    for (const Mesh& mesh : {makeTorus(), makeBox()}) {
        SCOPED_TRACE(passes::weldIsIdentity(mesh) ? "torus" : "box");
        auto both = test::renderBoth(ctx(), deformScene(mesh, 16, DeformSettings{}));
        ASSERT_TRUE(both.ok()) << both.error().message;
        expectDrawRadianceIsWelded(*both->gpu, mesh);
        expectDrawRadianceIsWelded(*both->cpu, mesh);
        auto lit = both->gpu->readDrawRadiance();
        ASSERT_TRUE(lit.ok());
        EXPECT_GT(std::count_if(lit->begin(), lit->end(), [](float v) { return v > 0.0f; }), 0) << "some vertices are lit";
    }
}

// A frame's radiance pass writes I at the surface voxels only and -0.0 everywhere else (shade
// reads nothing more); readGrid's run over the whole grid gives the same value at every surface
// voxel. Frames of a twisting torus move the surface from voxel to voxel, and readGrid in between
// leaves other values in the buffer, so a frame that skipped its fill or a surface voxel fails.
TEST_F(DeformGpu, TheFramesRadianceHoldsTheSurfaceVoxelsAlone) {
    for (bool rgb : {false, true}) {
        SCOPED_TRACE(rgb ? "RGB" : "grey");
        Scene scene = deformScene(makeTorus(0.35f, 0.15f, 48, 24), 24, deformer(DeformKind::Twist, 0.9f, 0.5f));
        if (rgb) scene.material.sigmaA = glm::vec3(2.0f, 3.0f, 5.0f);
        auto created = Renderer::create(ctx(), scene, RenderOptions{});
        ASSERT_TRUE(created.ok()) << created.error().message;
        Renderer& r = **created;
        ASSERT_EQ(r.channels(), rgb ? 3 : 1);
        for (double t : {0.0, 0.4, 0.8, 1.2}) {
            SCOPED_TRACE("t = " + std::to_string(t));
            r.setTime(t);
            ASSERT_TRUE(r.renderFrame().ok());
            auto frame = r.readFrameRadiance();
            ASSERT_TRUE(frame.ok()) << frame.error().message;
            auto grid = r.readGrid();
            ASSERT_TRUE(grid.ok()) << grid.error().message;
            const size_t voxels = grid->spec.voxelCount();
            ASSERT_EQ(frame->size(), voxels * size_t(r.channels()));
            ASSERT_EQ(grid->radiance.size(), frame->size());
            size_t surface = 0, lit = 0, wrongSurface = 0, wrongElsewhere = 0;
            for (size_t i = 0; i < frame->size(); ++i) {
                const uint32_t bits = std::bit_cast<uint32_t>((*frame)[i]);
                if (grid->surface[i % voxels]) {
                    ++surface;
                    lit += (*frame)[i] > 0.0f;
                    wrongSurface += bits != std::bit_cast<uint32_t>(grid->radiance[i]);
                } else {
                    wrongElsewhere += bits != STEPMAP_RADIANCE_NOT_SURFACE;
                }
            }
            EXPECT_GT(lit, surface / 4) << "of " << surface << " surface voxel values";
            EXPECT_EQ(wrongSurface, 0u) << "of " << surface << " surface voxel values";
            EXPECT_EQ(wrongElsewhere, 0u) << "of " << frame->size() - surface << " other values";
        }
    }
}

TEST_F(DeformGpu, AStaticMeshHasNoDeformPass) {
    auto created = Renderer::create(ctx(), deformScene(makeTorus(), 16, DeformSettings{}), RenderOptions{});
    ASSERT_TRUE(created.ok()) << created.error().message;
    Renderer& r = **created;
    EXPECT_FALSE(r.animated());
    ASSERT_TRUE(r.renderFrame().ok());
    EXPECT_FALSE(hasPass(r, "deform"));
    r.setTime(3.0); // nothing moves: the next frame re-runs nothing but the readback
    ASSERT_TRUE(r.renderFrame().ok());
    EXPECT_FALSE(ranPass(r, "voxelize"));
    EXPECT_EQ(r.period(), 0.0);
}

TEST_F(DeformGpu, TheDeformPassRunsOnlyWhenTheTimeChanges) {
    auto created = Renderer::create(ctx(), deformScene(makeTorus(), 16, deformer(DeformKind::Twist, 1.0f, 0.5f)), RenderOptions{});
    ASSERT_TRUE(created.ok()) << created.error().message;
    Renderer& r = **created;
    ASSERT_TRUE(r.renderFrame().ok());
    EXPECT_TRUE(ranPass(r, "deform"));
    ASSERT_TRUE(r.renderFrame().ok());
    EXPECT_FALSE(ranPass(r, "deform"));
    EXPECT_FALSE(ranPass(r, "voxelize"));
    r.setTime(0.25);
    ASSERT_TRUE(r.renderFrame().ok());
    for (const char* pass : {"deform", "voxelize", "light", "propagate", "shade", "draw"}) EXPECT_TRUE(ranPass(r, pass)) << pass;
    EXPECT_DOUBLE_EQ(r.stats().time, 0.25);
    EXPECT_DOUBLE_EQ(r.period(), 2.0);
}

TEST_F(DeformGpu, SetDeformSwitchesLive) {
    auto created = Renderer::create(ctx(), deformScene(makeTorus(), 16, DeformSettings{}), RenderOptions{});
    ASSERT_TRUE(created.ok()) << created.error().message;
    Renderer& r = **created;
    ASSERT_TRUE(r.renderFrame().ok());
    ASSERT_TRUE(r.setDeform(deformer(DeformKind::Bend, 1.0f, 0.5f)).ok());
    EXPECT_TRUE(r.animated());
    r.setTime(0.5);
    ASSERT_TRUE(r.renderFrame().ok());
    EXPECT_TRUE(ranPass(r, "deform"));
    glm::ivec3 dims = r.grid().dims;
    ASSERT_TRUE(r.setDeform(deformer(DeformKind::Bend, 1.0f, 2.0f)).ok()); // speed only: same grid
    EXPECT_EQ(r.grid().dims, dims);
    ASSERT_TRUE(r.renderFrame().ok());
    // A smaller amplitude fits the grid buffers already made: the grid changes in place, and the
    // frame is the one a renderer made for the new deformer shows.
    DeformSettings gentler = deformer(DeformKind::Bend, 0.5f, 2.0f);
    ASSERT_TRUE(r.setDeform(gentler).ok());
    r.setTime(0.3);
    ASSERT_TRUE(r.renderFrame().ok());
    Scene fresh = deformScene(makeTorus(), 16, gentler, 0.3);
    auto other = Renderer::create(ctx(), fresh, RenderOptions{});
    ASSERT_TRUE(other.ok()) << other.error().message;
    ASSERT_TRUE((*other)->renderFrame().ok());
    EXPECT_EQ(r.grid().dims, (*other)->grid().dims);
    EXPECT_EQ(r.grid().voxelSize, (*other)->grid().voxelSize);
    EXPECT_EQ(r.grid().origin, (*other)->grid().origin);
    auto mine = r.readVertexRadiance(), theirs = (*other)->readVertexRadiance();
    ASSERT_TRUE(mine.ok() && theirs.ok());
    EXPECT_EQ(*mine, *theirs);
    Status bad = r.setDeform(deformer(DeformKind::Animation, 0.0f, 1.0f));
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("no glTF animation"), std::string::npos) << bad.error().message;
    EXPECT_EQ(r.deform(), gentler) << "a refused switch keeps the deformer";
    ASSERT_TRUE(r.setDeform(DeformSettings{}).ok());
    EXPECT_FALSE(r.animated());
    ASSERT_TRUE(r.renderFrame().ok());
    EXPECT_FALSE(hasPass(r, "deform"));
}

// Headless animation: frames at several times differ where the mesh moves, every vertex radiance
// is finite, and a frame at time t equals the CPU reference path's frame at time t.
void checkAnimation(gpu::Context& ctx, const Scene& scene, std::initializer_list<double> times, double referenceTime) {
    auto created = Renderer::create(ctx, scene, RenderOptions{});
    ASSERT_TRUE(created.ok()) << created.error().message;
    Renderer& r = **created;
    std::vector<float> previousImage;
    std::vector<glm::vec3> previousPositions;
    for (double t : times) {
        SCOPED_TRACE("t = " + std::to_string(t));
        r.setTime(t);
        ASSERT_TRUE(r.renderFrame().ok());
        auto radiance = r.readVertexRadiance();
        ASSERT_TRUE(radiance.ok());
        size_t finite = 0, lit = 0;
        for (float v : *radiance) {
            finite += std::isfinite(v);
            lit += v > 0.0f;
        }
        EXPECT_EQ(finite, radiance->size());
        EXPECT_GT(lit, radiance->size() / 20) << "some vertices receive light";
        std::vector<float> image;
        ASSERT_TRUE(r.readImage(image).ok());
        auto positions = r.readDeformedPositions();
        ASSERT_TRUE(positions.ok());
        if (!previousImage.empty()) {
            float moved = 0.0f;
            for (size_t i = 0; i < positions->size(); ++i) moved = std::max(moved, glm::length((*positions)[i] - previousPositions[i]));
            size_t changed = 0;
            for (size_t i = 0; i < image.size(); i += 4)
                changed += std::fabs(image[i] - previousImage[i]) + std::fabs(image[i + 1] - previousImage[i + 1]) > 1e-3f;
            EXPECT_GT(moved, 0.01f) << "the mesh moved";
            EXPECT_GT(changed, image.size() / 4 / 100) << "and so did the image (pixels changed)";
        }
        previousImage = image;
        previousPositions = *positions;
    }

    RenderOptions cpu;
    cpu.cpuReference = true;
    auto reference = Renderer::create(ctx, scene, cpu);
    ASSERT_TRUE(reference.ok()) << reference.error().message;
    r.setTime(referenceTime);
    (*reference)->setTime(referenceTime);
    ASSERT_TRUE(r.renderFrame().ok());
    ASSERT_TRUE((*reference)->renderFrame().ok());
    EXPECT_EQ(r.grid().origin, (*reference)->grid().origin);
    auto gpuGrid = r.readGrid();
    auto cpuGrid = (*reference)->readGrid();
    ASSERT_TRUE(gpuGrid.ok() && cpuGrid.ok());
    EXPECT_EQ(gpuGrid->solid, cpuGrid->solid);
    EXPECT_EQ(gpuGrid->surface, cpuGrid->surface);
    auto gpuRadiance = r.readVertexRadiance();
    auto cpuRadiance = (*reference)->readVertexRadiance();
    ASSERT_TRUE(gpuRadiance.ok() && cpuRadiance.ok());
    ASSERT_EQ(gpuRadiance->size(), cpuRadiance->size());
    size_t bad = 0;
    for (size_t i = 0; i < cpuRadiance->size(); ++i) {
        double g = (*gpuRadiance)[i], c = (*cpuRadiance)[i];
        bad += std::fabs(g - c) > std::max(1e-4 * std::fabs(c), 1e-6);
    }
    EXPECT_EQ(bad, 0u) << "vertex radiance differs from the CPU reference path at t = " << referenceTime;
}

TEST_F(DeformGpu, HeadlessAnimationOfATwistingTorus) {
    checkAnimation(ctx(), deformScene(makeTorus(), 24, deformer(DeformKind::Twist, 1.2f, 0.25f)), {0.0, 0.5, 1.0, 1.5}, 0.8);
}

TEST_F(DeformGpu, HeadlessAnimationOfTheWalkingCesiumMan) {
    STEPMAP_REQUIRE_ASSET("deforming/CesiumMan.glb");
    Expected<Mesh> man = asset("deforming/CesiumMan.glb");
    ASSERT_TRUE(man.ok()) << man.error().message;
    checkAnimation(ctx(), deformScene(*man, 32, deformer(DeformKind::Animation, 0.0f, 1.0f)), {0.0, 0.3, 0.6, 0.9}, 0.45);
}

TEST_F(DeformGpu, HeadlessAnimationOfTheMorphSphere) {
    STEPMAP_REQUIRE_ASSET("deforming/AnimatedMorphSphere.glb");
    Expected<Mesh> sphere = asset("deforming/AnimatedMorphSphere.glb");
    ASSERT_TRUE(sphere.ok()) << sphere.error().message;
    checkAnimation(ctx(), deformScene(*sphere, 24, deformer(DeformKind::Animation, 0.0f, 1.0f)), {0.5, 1.5, 2.5}, 2.0);
}

} // namespace
} // namespace stepmap

namespace stepmap {
namespace {

// A heterogeneous medium on a deforming mesh: the GPU's step costs (the density looked up back in
// the rest pose, density_shared.h) equal the CPU reference path's exactly (the warp is IEEE adds,
// multiplies, divides and a square root, PRECISE, with its own atan2), and the whole frame matches.
// Then the costs really follow the mesh: they differ from looking the field up where the voxel is
// (not asked of a skin, whose warp is only its mean motion).
void checkDensityFollows(gpu::Context& ctx, Scene scene, double t, bool expectMoved = true) {
    scene.material.density = bakeVeinDensity(scene.mesh.bounds(), 24, VeinDensity{5.0f, 3.0f, 2});
    scene.time = t;
    auto both = test::renderBoth(ctx, scene);
    ASSERT_TRUE(both) << both.error().message;
    Renderer& gpuRenderer = *both->gpu;
    Renderer& cpuRenderer = *both->cpu;
    auto g = gpuRenderer.readGrid();
    auto c = cpuRenderer.readGrid();
    ASSERT_TRUE(g.ok() && c.ok());
    ASSERT_EQ(g->solid, c->solid);
    ASSERT_EQ(g->cost.size(), c->cost.size());
    size_t bad = 0, solid = 0, moved = 0;
    reference::VoxelGrid unwarped = *c;
    reference::cost(scene.material, glm::mat4(1.0f), unwarped);
    for (size_t v = 0; v < c->cost.size(); ++v) {
        bad += g->cost[v] != c->cost[v];
        if (!c->solid[v % c->solid.size()]) continue;
        ++solid;
        moved += std::fabs(c->cost[v] - unwarped.cost[v]) > 1e-3f * c->cost[v];
    }
    EXPECT_EQ(bad, 0u) << "of " << c->cost.size() << " step costs differ between the GPU and the CPU reference";
    if (expectMoved) {
        EXPECT_GT(moved, solid / 10) << "the field follows the mesh: the costs are not those where the voxels are now";
    }
    auto gr = gpuRenderer.readVertexRadiance();
    auto cr = cpuRenderer.readVertexRadiance();
    ASSERT_TRUE(gr.ok() && cr.ok());
    size_t radianceBad = 0;
    for (size_t i = 0; i < cr->size(); ++i)
        radianceBad += std::fabs((*gr)[i] - (*cr)[i]) > std::max(1e-4 * std::fabs((*cr)[i]), 1e-6);
    EXPECT_EQ(radianceBad, 0u);
}

TEST_F(DeformGpu, TheDensityFieldFollowsProceduralDeformers) {
    for (DeformKind kind : {DeformKind::Twist, DeformKind::Bend, DeformKind::Breathe}) {
        SCOPED_TRACE(deformKindName(kind));
        float amplitude = kind == DeformKind::Breathe ? 0.3f : 1.3f;
        checkDensityFollows(ctx(), deformScene(makeTorus(), 24, deformer(kind, amplitude, 0.25f)), 0.9);
    }
}

TEST_F(DeformGpu, TheDensityFieldFollowsTheWalkingCesiumMan) {
    STEPMAP_REQUIRE_ASSET("deforming/CesiumMan.glb");
    Expected<Mesh> man = asset("deforming/CesiumMan.glb");
    ASSERT_TRUE(man.ok()) << man.error().message;
    checkDensityFollows(ctx(), deformScene(*man, 32, deformer(DeformKind::Animation, 0.0f, 1.0f)), 0.45, false);
}

} // namespace
} // namespace stepmap
