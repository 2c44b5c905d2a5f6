// Shared helpers for GPU tests: one Vulkan context per test binary (validation on), a fixture
// that fails a test whose run added validation messages, and small scene builders.
// Include from exactly the test sources that need a GPU; the context is created on first use and
// destroyed when the test program ends (a GoogleTest environment).
#pragma once

#include <string>
#include <utility>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "core/error.h"
#include "gpu/context.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"

namespace stepmap::test {

namespace detail {

struct SharedContext {
    gpu::Context* context = nullptr;
    std::string error; // why there is no context (set once creation was tried and failed)
    bool tried = false;
};

inline SharedContext& sharedContext() {
    static SharedContext shared;
    return shared;
}

// Destroys the shared context after the last test, while the Vulkan loader is still alive.
class GpuEnvironment : public ::testing::Environment {
  public:
    void TearDown() override {
        SharedContext& shared = sharedContext();
        if (shared.context) gpu::destroyContext(shared.context);
        shared.context = nullptr;
    }
};

inline ::testing::Environment* const kGpuEnvironment =
    ::testing::AddGlobalTestEnvironment(new GpuEnvironment);

} // namespace detail

// The test binary's Vulkan context, created with validation on the first time it is asked for;
// nullptr when it could not be created, with the reason in `*why`.
inline gpu::Context* sharedGpuContext(std::string* why = nullptr) {
    detail::SharedContext& shared = detail::sharedContext();
    if (!shared.tried) {
        shared.tried = true;
        Expected<gpu::Context*> created = gpu::createContext(gpu::ContextOptions{.validation = true});
        if (created)
            shared.context = *created;
        else
            shared.error = created.error().message;
    }
    if (why) *why = shared.error;
    return shared.context;
}

// Base fixture of every GPU test. SetUp skips when this machine has no Vulkan device at all (any
// other failure to create the context, such as a missing validation layer, is a test failure);
// TearDown fails the test if validation reported anything while it ran, and prints what.
class GpuTest : public ::testing::Test {
  protected:
    void SetUp() override {
        std::string why;
        ctx_ = sharedGpuContext(&why);
        if (!ctx_) {
            if (why.find("no Vulkan") != std::string::npos) GTEST_SKIP() << "no Vulkan device: " << why;
            FAIL() << "could not create the Vulkan context: " << why;
        }
        messagesBefore_ = gpu::validationMessageCount();
    }
    void TearDown() override {
        if (!ctx_) return;
        uint32_t added = gpu::validationMessageCount() - messagesBefore_;
        EXPECT_EQ(added, 0u) << "validation reported " << added
                             << " message(s) during this test; the last ones:\n"
                             << gpu::validationMessages();
    }
    gpu::Context& ctx() { return *ctx_; }

  private:
    gpu::Context* ctx_ = nullptr;
    uint32_t messagesBefore_ = 0;
};

// The same for value-parameterised tests (TEST_P).
template <class Param> class GpuParamTest : public GpuTest, public ::testing::WithParamInterface<Param> {};

// A scene around `mesh` (already finalised, e.g. makeSphere() or a normalised glTF mesh) with
// resolution N, `material` and a light travelling along `lightDirection` (normalised here). The
// rest (camera, image size) is the default scene's, with a small image so the draw pass is cheap.
inline Scene makeTestScene(Mesh mesh, int resolution, const Material& material, glm::vec3 lightDirection,
                           const PropagationSettings& propagation = {}) {
    Scene scene = defaultScene();
    scene.meshSource = mesh.name;
    scene.mesh = std::move(mesh);
    scene.resolution = resolution;
    scene.material = material;
    scene.light.direction = glm::normalize(lightDirection);
    scene.propagation = propagation;
    scene.imageSize = {64, 64};
    return scene;
}

// The default scene's marble, or with `rgb` a coloured medium (red scatters most, blue absorbs
// most), as the lights, soft-min and several-step-maps tests use it.
inline Material testMaterial(bool rgb) {
    Material material = defaultScene().material;
    if (rgb) {
        material.sigmaS = {150.0f, 80.0f, 40.0f};
        material.sigmaA = {5.0f, 10.0f, 20.0f};
    }
    return material;
}

// The procedural mesh a test case's name starts with: "sphere...", "box...", else the torus.
inline Mesh meshForCaseName(const std::string& name) {
    if (name.rfind("sphere", 0) == 0) return makeSphere();
    if (name.rfind("box", 0) == 0) return makeBox();
    return makeTorus();
}

} // namespace stepmap::test
