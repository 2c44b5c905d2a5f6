// Live changes the viewer makes to a running Renderer: a material change through setMaterial must
// give exactly the frame a Renderer created with that material gives, rerunning only the passes
// that depend on what changed; the radiance-only view draws vertex radiance alone.
#include <gtest/gtest.h>

#include <glm/gtc/packing.hpp>

#include "gpu_fixture.h"
#include "render/renderer.h"
#include "scene/density.h"
#include "scene/mesh_io.h"

namespace stepmap {
namespace {

class RendererLive : public test::GpuTest {
  protected:
    Scene scene(const Material& m) { return test::makeTestScene(makeSphere(), 16, m, {-0.4f, -0.3f, 1.0f}); }

    std::vector<float> frame(Renderer& r) {
        EXPECT_TRUE(r.renderFrame().ok());
        std::vector<float> rgba;
        EXPECT_TRUE(r.readImage(rgba).ok());
        return rgba;
    }

    static std::vector<std::string> ran(const Renderer& r) {
        std::vector<std::string> names;
        for (const PassTiming& p : r.stats().passes)
            if (p.ran && p.name != "readback") names.push_back(p.name);
        return names;
    }

    // On the GPU and on the CPU reference path: a renderer made with `before` and then given
    // `after` through setMaterial draws what a renderer made with `after` draws, and not its first
    // frame; on the GPU path the passes that ran again are `reruns`, in order. `what` names the change.
    void expectLiveMaterialChange(const Material& before, const Material& after,
                                  const std::vector<std::string>& reruns, const std::string& what) {
        for (bool cpu : {false, true}) {
            SCOPED_TRACE(cpu ? "CPU reference path" : "GPU path");
            RenderOptions options;
            options.cpuReference = cpu;
            auto live = Renderer::create(ctx(), scene(before), options);
            auto fresh = Renderer::create(ctx(), scene(after), options);
            ASSERT_TRUE(live && fresh);
            std::vector<float> first = frame(**live);
            Status s = (*live)->setMaterial(after);
            ASSERT_TRUE(s.ok()) << what << ": " << s.error().message;
            std::vector<float> changed = frame(**live);
            std::vector<float> expected = frame(**fresh);
            EXPECT_EQ(changed, expected) << what << ": setMaterial differs from a renderer made with the material";
            EXPECT_NE(changed, first) << what << ": the change did not show";
            if (!cpu) {
                EXPECT_EQ(ran(**live), reruns) << what;
            }
        }
    }
};

struct MaterialCase {
    const char* name;
    void (*change)(Material&);
    std::vector<std::string> reruns; // the passes that must run after the change, in order
};

void PrintTo(const MaterialCase& c, std::ostream* os) {
    *os << c.name;
}

class RendererLiveMaterial : public RendererLive, public ::testing::WithParamInterface<MaterialCase> {};

TEST_P(RendererLiveMaterial, MatchesAFreshRendererAndRerunsOnlyWhatDepends) {
    const MaterialCase& c = GetParam();
    Material before = defaultScene().material;
    Material after = before;
    c.change(after);
    expectLiveMaterialChange(before, after, c.reruns, c.name);
}

INSTANTIATE_TEST_SUITE_P(
    Changes, RendererLiveMaterial,
    ::testing::Values(MaterialCase{"sigma_s",
                                   [](Material& m) { m.sigmaS = glm::vec3(40.0f); },
                                   {"voxelize", "light", "propagate", "radiance", "shade", "draw"}},
                      MaterialCase{"sigma_a",
                                   [](Material& m) { m.sigmaA = glm::vec3(30.0f); },
                                   {"voxelize", "light", "propagate", "radiance", "shade", "draw"}},
                      MaterialCase{"calibration",
                                   [](Material& m) { m.calibration = Calibration::Diffusion; },
                                   {"voxelize", "light", "propagate", "radiance", "shade", "draw"}},
                      MaterialCase{"transmittance",
                                   [](Material& m) { m.transmittance = 0.9f; },
                                   {"light", "propagate", "radiance", "shade", "draw"}},
                      MaterialCase{"radiance_scale", // material.radiance_scale: only the display scale
                                   [](Material& m) { m.radianceScaleOverride = 0.3f; },
                                   {"draw"}},
                      MaterialCase{"colour",
                                   [](Material& m) {
                                       m.colour = {0.2f, 0.6f, 1.0f};
                                   },
                                   {"draw"}}),
    [](const ::testing::TestParamInfo<MaterialCase>& param) { return std::string(param.param.name); });

// A device without timestamp queries (some drivers lack them) renders the same frame; its passes
// run and report 0 ms. The bench crashed here once, indexing pass times that were never read.
TEST_F(RendererLive, ADeviceWithoutTimestampsDrawsTheSameFrameWithNoPassTimes) {
    Scene s = scene(defaultScene().material);
    auto timed = Renderer::create(ctx(), s, {});
    ASSERT_TRUE(timed);
    std::vector<float> expected = frame(**timed);
    gpu::Context& c = ctx();
    const bool had = c.hasTimestamps;
    c.hasTimestamps = false;
    auto untimed = Renderer::create(c, s, {});
    std::vector<float> image;
    std::vector<PassTiming> passes;
    if (untimed) {
        image = frame(**untimed);
        passes = (*untimed)->stats().passes;
    }
    c.hasTimestamps = had;
    ASSERT_TRUE(untimed) << untimed.error().message;
    EXPECT_EQ(image, expected);
    int ran = 0;
    for (const PassTiming& p : passes) {
        ran += p.ran ? 1 : 0;
        EXPECT_EQ(p.gpuMs, 0.0) << p.name;
    }
    EXPECT_GE(ran, 5);
}

// setPassTiming(false) (what the bench's frame times and most of the viewer's frames use) draws
// the same frame with no pass times; switched on again, the passes are timed.
TEST_F(RendererLive, FramesWithoutPassTimingDrawTheSameImage) {
    if (!ctx().hasTimestamps) GTEST_SKIP() << "this device has no timestamps";
    auto r = Renderer::create(ctx(), scene(defaultScene().material), {});
    ASSERT_TRUE(r);
    Renderer& renderer = **r;
    std::vector<float> timed = frame(renderer);
    EXPECT_TRUE(renderer.stats().passesTimed);
    double total = 0.0;
    for (const PassTiming& p : renderer.stats().passes) total += p.gpuMs;
    EXPECT_GT(total, 0.0);

    renderer.setPassTiming(false);
    renderer.setTransform(scene(defaultScene().material).transform); // every pass runs again
    std::vector<float> untimed = frame(renderer);
    EXPECT_FALSE(renderer.stats().passesTimed);
    EXPECT_EQ(untimed, timed);
    EXPECT_EQ(ran(renderer), (std::vector<std::string>{"voxelize", "light", "propagate", "radiance", "shade", "draw"}));
    for (const PassTiming& p : renderer.stats().passes) EXPECT_EQ(p.gpuMs, 0.0) << p.name;

    renderer.setPassTiming(true);
    renderer.setTransform(scene(defaultScene().material).transform);
    EXPECT_EQ(frame(renderer), timed);
    EXPECT_TRUE(renderer.stats().passesTimed);
}

// readImageHalf (how the viewer hands a second device's frame to the window's) holds the half
// floats that readImage widens, and refuses a buffer of another size.
TEST_F(RendererLive, ReadImageHalfHoldsTheImagesHalfFloats) {
    auto r = Renderer::create(ctx(), scene(defaultScene().material), {});
    ASSERT_TRUE(r);
    std::vector<float> rgba = frame(**r);
    std::vector<uint16_t> half(rgba.size());
    ASSERT_TRUE((*r)->readImageHalf(half.data(), half.size()).ok());
    size_t differ = 0, lit = 0;
    for (size_t i = 0; i < rgba.size(); ++i) {
        differ += glm::unpackHalf1x16(half[i]) != rgba[i] ? 1 : 0;
        lit += (i % 4 != 3 && rgba[i] > 0.0f) ? 1 : 0;
    }
    EXPECT_EQ(differ, 0u);
    EXPECT_GT(lit, rgba.size() / 20) << "the image shows the object";
    Status s = (*r)->readImageHalf(half.data(), half.size() - 1);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("the image has"), std::string::npos) << s.error().message;
}

TEST_F(RendererLive, SetMaterialRefusesAChannelCountChange) {
    auto r = Renderer::create(ctx(), scene(defaultScene().material), {});
    ASSERT_TRUE(r);
    Material rgb = defaultScene().material;
    rgb.sigmaS = {100.0f, 140.0f, 200.0f};
    Status s = (*r)->setMaterial(rgb);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("grey and RGB"), std::string::npos) << s.error().message;
}

TEST_F(RendererLive, RadianceOnlyDrawsVertexRadianceAlone) {
    Material m = defaultScene().material;
    m.colour = {1.0f, 0.3f, 0.1f}; // a strong tint that the radiance-only view must drop
    auto r = Renderer::create(ctx(), scene(m), {});
    ASSERT_TRUE(r);
    std::vector<float> normal = frame(**r);
    (*r)->setRadianceOnly(true);
    std::vector<float> plain = frame(**r);
    EXPECT_EQ(ran(**r), std::vector<std::string>{"draw"});
    // Grey medium and no tint: every object pixel is grey (r = g = b), unlike the tinted frame.
    size_t object = 0, grey = 0, lit = 0, tinted = 0;
    glm::vec3 bg = defaultScene().background;
    float brightest = 0.0f;
    for (size_t i = 0; i < plain.size(); i += 4)
        brightest = std::max(brightest, plain[i]);
    for (size_t i = 0; i < plain.size(); i += 4) {
        if (std::abs(plain[i] - bg.x) < 1e-3f && std::abs(plain[i + 1] - bg.y) < 1e-3f) continue;
        ++object;
        grey += std::abs(plain[i] - plain[i + 1]) < 1e-3f && std::abs(plain[i + 1] - plain[i + 2]) < 1e-3f;
        if (plain[i] > 0.2f * brightest) { // where subsurface light shows, the tinted frame is red over green
            ++lit;
            tinted += normal[i] > 1.5f * normal[i + 1];
        }
    }
    EXPECT_GT(object, 200u);
    EXPECT_EQ(grey, object);
    EXPECT_GT(lit, 20u); // the glowing rim of a 64x64 image: enough pixels for the share below
    EXPECT_GT(tinted, lit * 8 / 10) << lit << " lit pixels"; // not where the (white) specular highlight is
    (*r)->setRadianceOnly(false);
    EXPECT_EQ(frame(**r), normal);
}

} // namespace
} // namespace stepmap

namespace stepmap {
namespace {

// The density field changes live when it keeps its sample count: the frame is the one a renderer
// made with the new field gives, on both paths, and the step cost reruns with all after it.
TEST_F(RendererLive, SetMaterialTakesANewDensityFieldOfTheSameSize) {
    const Bounds box = makeSphere().bounds();
    Material before = defaultScene().material;
    before.density = bakeVeinDensity(box, 16, VeinDensity{});
    Material after = before;
    after.density = bakeShellDensity(makeSphere(), 16, ShellDensity{0.1f, 3.0f, 0.3f, 0.05f});
    ASSERT_EQ(after.density.values.size(), before.density.values.size());
    expectLiveMaterialChange(before, after, {"voxelize", "light", "propagate", "radiance", "shade", "draw"},
                             "a new density field");
}

TEST_F(RendererLive, SetMaterialRefusesADensityFieldOfAnotherSize) {
    Material veins = defaultScene().material;
    veins.density = bakeVeinDensity(makeSphere().bounds(), 16, VeinDensity{});
    auto r = Renderer::create(ctx(), scene(veins), {});
    ASSERT_TRUE(r);
    Material bigger = veins;
    bigger.density = bakeVeinDensity(makeSphere().bounds(), 17, VeinDensity{});
    Status s = (*r)->setMaterial(bigger);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("a density field of 4913 samples (the renderer holds 4096) needs a new Renderer"),
              std::string::npos)
        << s.error().message;
    Material homogeneous = veins;
    homogeneous.density = {};
    s = (*r)->setMaterial(homogeneous);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("between a homogeneous and a heterogeneous medium"), std::string::npos) << s.error().message;
}

// The draw clears and rasterizes only up to the rectangle the object can cover (with last frame's): as
// the camera comes close, moves away and swings the object across the image, and the mesh deforms,
// every frame is the whole-image draw's, value for value, with or without MSAA; and the area
// follows a deformer changed live.
// Camera::imageShift (the viewer centres the object beside its panel with it): a shift of whole
// pixels moves the frame by those pixels and changes nothing else, and the draw's area follows it.
TEST_F(RendererLive, AnImageShiftMovesTheFrameByWholePixels) {
    const int width = 160, height = 120, dx = 16, dy = 8;
    Scene s = test::makeTestScene(makeTorus(), 16, defaultScene().material, {-0.4f, -0.3f, 1.0f});
    s.imageSize = {width, height};
    RenderOptions wholeOptions;
    wholeOptions.drawWholeImage = true;
    auto area = Renderer::create(ctx(), s, {});
    auto whole = Renderer::create(ctx(), s, wholeOptions);
    ASSERT_TRUE(area && whole);
    const std::vector<float> centred = frame(**area);
    Camera c = s.camera;
    c.imageShift = {2.0f * dx / width, 2.0f * dy / height}; // right and down
    for (Renderer* r : {area->get(), whole->get()}) r->setCamera(c);
    const std::vector<float> shifted = frame(**area);
    EXPECT_TRUE(shifted == frame(**whole)) << "the draw's area did not follow the shift";
    EXPECT_EQ(ran(**area), std::vector<std::string>{"draw"}) << "a shift is a camera change";
    // Pixel (x, y) of the centred frame is pixel (x + dx, y + dy) of the shifted one. Rounding in
    // the projection can move an edge by a sub-pixel step, so a few silhouette pixels may differ.
    size_t object = 0, differ = 0;
    for (int y = 0; y + dy < height; ++y)
        for (int x = 0; x + dx < width; ++x) {
            const float* a = &centred[4 * size_t(y * width + x)];
            const float* b = &shifted[4 * size_t((y + dy) * width + x + dx)];
            float d = 0.0f;
            for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a[k] - b[k]));
            object += a[0] != centred[0] || a[1] != centred[1]; // unlike the corner's background
            differ += d > 1e-3f;
        }
    EXPECT_GT(object, size_t(width * height / 10)) << "the torus should fill a good part of the frame";
    EXPECT_LE(differ, object / 100) << differ << " of " << object << " object pixels moved by other than the shift";
}

TEST_F(RendererLive, TheDrawsAreaGivesTheWholeImagesFrames) {
    for (int samples : {1, 4}) {
        for (bool deforming : {false, true}) {
            SCOPED_TRACE(std::string(deforming ? "twisting" : "static") + ", MSAA " + std::to_string(samples));
            Scene s = test::makeTestScene(makeTorus(), 16, defaultScene().material, {-0.4f, -0.3f, 1.0f});
            s.imageSize = {160, 120};
            if (deforming) s.deform = DeformSettings{DeformKind::Twist, 1.2f, 0.5f, 1};
            RenderOptions areaOptions, wholeOptions;
            areaOptions.msaaSamples = wholeOptions.msaaSamples = samples;
            wholeOptions.drawWholeImage = true;
            auto area = Renderer::create(ctx(), s, areaOptions);
            auto whole = Renderer::create(ctx(), s, wholeOptions);
            ASSERT_TRUE(area && whole);
            const uint64_t pixels = 160u * 120u;
            // The area is where the object is and where it was last frame: `small` frames have the
            // object far away where it was the frame before, `whole` frames are or follow one
            // where it fills the image.
            enum class Area { Any, Small, Whole };
            struct Step { glm::vec3 eye, target; Area area; };
            const glm::vec3 centre(0.0f), corner(1.6f, 0.9f, 0.0f), near(0.0f, 0.0f, 0.9f), far(0.0f, 0.0f, 6.0f);
            const Step steps[] = {
                {{0.0f, 0.0f, 2.2f}, centre, Area::Whole}, // the first frame clears the whole image
                {far, centre, Area::Any},
                {far, centre, Area::Small},
                {far, corner, Area::Any},   // the middle must be background again
                {far, -corner, Area::Any},  // across to the other corner
                {far, -corner, Area::Small},
                {near, centre, Area::Whole}, // larger than the image
                {far, centre, Area::Whole},  // clears what the close frame drew
                {far, centre, Area::Small},
            };
            int frame = 0;
            for (const Step& step : steps) {
                SCOPED_TRACE("frame " + std::to_string(frame));
                Camera c = s.camera;
                c.position = step.eye;
                c.target = step.target;
                for (Renderer* r : {area->get(), whole->get()}) {
                    r->setCamera(c);
                    r->setTime(0.1 * frame);
                }
                std::vector<float> a = this->frame(**area), w = this->frame(**whole);
                ASSERT_EQ(a.size(), w.size());
                EXPECT_TRUE(a == w) << "the draw's area changed the image";
                EXPECT_EQ((*whole)->stats().drawPixels, pixels);
                const uint64_t drawn = (*area)->stats().drawPixels;
                EXPECT_GT(drawn, 0u);
                if (step.area == Area::Whole) {
                    EXPECT_EQ(drawn, pixels);
                } else if (step.area == Area::Small) {
                    EXPECT_LT(drawn, pixels / 2); // the far torus in the middle: about a third
                }
                ++frame;
            }
            // A frame where the draw does not run: no area.
            EXPECT_TRUE((*area)->renderFrame().ok());
            EXPECT_EQ((*area)->stats().drawPixels, 0u);
            if (deforming) {
                // The viewer's deformer controls (Renderer::setDeform): a small breath and a large
                // one reach differently far, and the area follows the deformer: the large breath,
                // which makes the grid buffers large enough that the small one and the large one
                // again after it change only the parameters, covers more pixels than the small.
                Camera c = s.camera;
                c.position = far;
                c.target = corner;
                for (Renderer* r : {area->get(), whole->get()}) r->setCamera(c);
                const DeformSettings large{DeformKind::Breathe, 0.5f, 0.5f, 1}, small{DeformKind::Breathe, 0.02f, 0.5f, 1};
                std::vector<uint64_t> settled; // each deformer's area once it has left the last one's
                for (const DeformSettings& d : {large, small, large}) {
                    SCOPED_TRACE("breathing by " + std::to_string(d.amplitude));
                    for (double t : {0.25, 0.5, 1.0}) {
                        for (Renderer* r : {area->get(), whole->get()}) {
                            ASSERT_TRUE(r->setDeform(d).ok());
                            r->setTime(t);
                        }
                        std::vector<float> a = this->frame(**area), w = this->frame(**whole);
                        EXPECT_TRUE(a == w) << "the draw's area changed the image at t = " << t;
                        EXPECT_LT((*area)->stats().drawPixels, pixels);
                    }
                    settled.push_back((*area)->stats().drawPixels);
                }
                ASSERT_EQ(settled.size(), 3u);
                EXPECT_LT(settled[1], settled[0]);
                EXPECT_EQ(settled[2], settled[0]);
            }
        }
    }
}

} // namespace
} // namespace stepmap
