// Alternate-frame rendering (render/alternate_frames.h): renderers on two Vulkan devices taking the
// frames of a deforming object in turn, on threads of their own, give exactly the images one
// renderer gives frame by frame; frames queued far ahead come back in order with their own
// statistics, a failed frame says why, and bad arguments are an error.
// Validation is on for both devices (the fixture fails on any message from either).
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "render/alternate_frames.h"
#include "render/renderer.h"

namespace stepmap {
namespace {

using test::GpuTest;

// A twisting torus, small enough for a few frames on lavapipe.
Scene twistingTorus() {
    Scene scene = test::makeTestScene(makeTorus(), 16, defaultScene().material, glm::vec3(0.3f, -0.2f, 1.0f));
    scene.imageSize = {96, 72};
    scene.deform.kind = DeformKind::Twist;
    scene.deform.amplitude = 0.8f;
    scene.deform.speed = 0.5f;
    return scene;
}

class AlternateFramesGpu : public GpuTest {
  protected:
    void SetUp() override {
        GpuTest::SetUp();
        if (IsSkipped() || HasFatalFailure()) return;
        auto second = gpu::createContext(gpu::ContextOptions{.validation = true});
        ASSERT_TRUE(second.ok()) << second.error().message;
        second_ = *second;
    }
    void TearDown() override {
        renderers_.clear();
        if (second_) gpu::destroyContext(second_);
        second_ = nullptr;
        GpuTest::TearDown();
    }
    // A renderer of `scene` on `on`, kept until TearDown; null (with a failure) if it cannot be made.
    Renderer* make(gpu::Context& on, const Scene& scene) {
        auto created = Renderer::create(on, scene, RenderOptions{});
        EXPECT_TRUE(created.ok()) << (created.ok() ? "" : created.error().message);
        if (!created.ok()) return nullptr;
        renderers_.push_back(std::move(*created));
        return renderers_.back().get();
    }
    gpu::Context* second_ = nullptr;
    std::vector<std::unique_ptr<Renderer>> renderers_;
};

std::vector<float> imageOf(const Renderer& r) {
    std::vector<float> rgba;
    Status s = r.readImage(rgba);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    return rgba;
}

TEST_F(AlternateFramesGpu, TwoDevicesInTurnDrawTheFramesOneRendererDraws) {
    const Scene scene = twistingTorus();
    Renderer* alonePtr = make(ctx(), scene);
    Renderer* firstPtr = make(ctx(), scene);
    Renderer* secondPtr = make(*second_, scene);
    ASSERT_TRUE(alonePtr && firstPtr && secondPtr);
    Renderer &alone = *alonePtr, &first = *firstPtr, &second = *secondPtr;
    auto frames = AlternateFrames::create({&first, &second});
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    ASSERT_EQ((*frames)->size(), 2u);

    constexpr int kFrames = 6;
    auto timeOf = [](int k) { return 0.1 + 0.15 * k; };
    // One renderer's frames first: `alone` shares the first device's context, whose queue and
    // command pool must not be used from two threads at once.
    std::vector<std::vector<float>> expected;
    for (int k = 0; k < kFrames; ++k) {
        alone.setTime(timeOf(k));
        ASSERT_TRUE(alone.renderFrame().ok());
        expected.push_back(imageOf(alone));
    }
    int submitted = 0;
    auto submitNext = [&] {
        const double t = timeOf(submitted++);
        (*frames)->submit([t](Renderer& r) {
            r.setTime(t);
            return Status{};
        });
    };
    // Two frames ahead (one per renderer), so that each renderer's image is still its frame's
    // when wait() hands the frame back.
    submitNext();
    submitNext();
    std::vector<float> previous;
    for (int k = 0; k < kFrames; ++k) {
        auto frame = (*frames)->wait();
        ASSERT_TRUE(frame.ok()) << frame.error().message;
        ASSERT_TRUE(frame->status.ok()) << frame->status.error().message;
        EXPECT_EQ(frame->index, uint64_t(k)) << "frames come back in the order they were submitted";
        EXPECT_EQ(frame->renderer, k % 2 == 0 ? &first : &second) << "frame " << k;
        EXPECT_DOUBLE_EQ(frame->renderer->time(), timeOf(k));
        for (const PassTiming& p : frame->stats.passes)
            EXPECT_TRUE(p.ran) << "pass " << p.name << " of frame " << k << " (every pass runs for a new pose)";
        const std::vector<float> image = imageOf(*frame->renderer);

        ASSERT_EQ(image.size(), expected[k].size());
        size_t differing = 0;
        for (size_t i = 0; i < image.size(); ++i) differing += image[i] != expected[k][i];
        EXPECT_EQ(differing, 0u) << "frame " << k << ": values that differ from one renderer's frame, of " << image.size();
        if (k > 0) {
            EXPECT_NE(image, previous) << "frame " << k << " should show a new pose";
        }
        previous = image;
        if (submitted < kFrames) submitNext();
    }
    EXPECT_EQ((*frames)->inFlight(), 0u);
}

TEST_F(AlternateFramesGpu, FramesQueuedFarAheadComeBackInOrderAndAFailedFrameSaysWhy) {
    const Scene scene = twistingTorus();
    Renderer* firstPtr = make(ctx(), scene);
    Renderer* secondPtr = make(*second_, scene);
    ASSERT_TRUE(firstPtr && secondPtr);
    Renderer &first = *firstPtr, &second = *secondPtr;

    EXPECT_FALSE(AlternateFrames::create({}).ok());
    EXPECT_FALSE(AlternateFrames::create({&first, nullptr}).ok());
    auto twice = AlternateFrames::create({&first, &first});
    ASSERT_FALSE(twice.ok());
    EXPECT_NE(twice.error().message.find("twice"), std::string::npos) << twice.error().message;

    auto frames = AlternateFrames::create({&first, &second});
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    EXPECT_FALSE((*frames)->wait().ok()) << "nothing is in flight";
    // Six frames queued at once, three per renderer; frame 3's change fails. Every frame comes
    // back, in order, with the statistics of its own renderFrame (the time it showed).
    for (int k = 0; k < 6; ++k)
        (*frames)->submit([k](Renderer& r) {
            if (k == 3) return Status(makeError("frame 3's change failed"));
            r.setTime(0.2 * k);
            return Status{};
        });
    EXPECT_EQ((*frames)->inFlight(), 6u);
    for (int k = 0; k < 6; ++k) {
        auto frame = (*frames)->wait();
        ASSERT_TRUE(frame.ok()) << frame.error().message;
        EXPECT_EQ(frame->index, uint64_t(k));
        EXPECT_EQ(frame->renderer, k % 2 == 0 ? &first : &second);
        if (k == 3) {
            ASSERT_FALSE(frame->status.ok());
            EXPECT_NE(frame->status.error().message.find("change failed"), std::string::npos) << frame->status.error().message;
            continue;
        }
        ASSERT_TRUE(frame->status.ok()) << frame->status.error().message;
        EXPECT_FALSE(frame->stats.passes.empty());
        for (const PassTiming& p : frame->stats.passes)
            EXPECT_TRUE(p.ran) << "pass " << p.name << " of frame " << k;
    }
    EXPECT_EQ((*frames)->inFlight(), 0u);
    // Frames still queued when the object goes are rendered to their end first.
    (*frames)->submit([](Renderer& r) {
        r.setTime(2.0);
        return Status{};
    });
    frames->reset();
    EXPECT_DOUBLE_EQ(first.time(), 2.0);
}

} // namespace
} // namespace stepmap
