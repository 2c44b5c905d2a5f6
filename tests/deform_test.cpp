// Deformation on the CPU: the shared per-vertex arithmetic, the procedural deformers against
// independent constructions, animation sampling, the glTF assets' skins and morph targets, the
// grid that follows the object, and the scene file's deform keys.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "reference/deform.h"
#include "render/deform_frame.h"
#include "scene/animation.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"
#include "test_assets.h"

namespace stepmap {
namespace {

Bounds unitBox() { return Bounds{glm::vec3(-0.5f), glm::vec3(0.5f)}; }

shader::DeformParams paramsFor(DeformKind kind, float amplitude, int axis, const Bounds& rest) {
    ProceduralDeform d;
    d.kind = kind;
    d.axis = axis;
    d.amplitude = amplitude;
    d.phase = 1.0f;
    d.rest = rest;
    return reference::proceduralParams(d);
}

TEST(DeformMath, SinCosMatchesTheLibraryOverTheRangeUsed) {
    double worst = 0.0;
    for (int i = -20000; i <= 20000; ++i) {
        float x = float(i) * 0.0025f; // [-50, 50]
        glm::vec2 sc = shader::deformSinCos(x);
        worst = std::max(worst, std::fabs(double(sc.x) - std::sin(double(x))));
        worst = std::max(worst, std::fabs(double(sc.y) - std::cos(double(x))));
    }
    // Float rounding of the reduced argument at |x| = 50 is about 4e-6 * 2^-1; the polynomials add 2e-9.
    EXPECT_LT(worst, 4e-6);
}

TEST(DeformMath, TwistIsARotationAboutTheAxisByAngleProportionalToHeight) {
    const Bounds rest = unitBox();
    const float amplitude = 1.2f;
    shader::DeformParams d = paramsFor(DeformKind::Twist, amplitude, 1, rest);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    for (int i = 0; i < 200; ++i) {
        glm::vec3 p(u(rng), u(rng), u(rng));
        float angle = amplitude * p.y; // h = y for the unit box
        // Independent construction: glm's right-handed rotation about +y by that angle.
        glm::vec3 expected = glm::vec3(glm::rotate(glm::mat4(1.0f), angle, glm::vec3(0, 1, 0)) * glm::vec4(p, 1.0f));
        glm::vec3 got = shader::deformTwist(p, d);
        EXPECT_NEAR(got.x, expected.x, 2e-6f);
        EXPECT_NEAR(got.y, expected.y, 0.0f);
        EXPECT_NEAR(got.z, expected.z, 2e-6f);
    }
}

TEST(DeformMath, BendKeepsTheAxisLengthAndIsSmoothThroughZero) {
    const Bounds rest = unitBox();
    for (float amplitude : {0.0f, 1e-6f, 0.3f, 1.0f, 2.5f}) {
        shader::DeformParams d = paramsFor(DeformKind::Bend, amplitude, 1, rest);
        // Points on the axis (x = z = 0) lie on an arc; its length stays 1.
        double length = 0.0;
        glm::vec3 previous = shader::deformBend(glm::vec3(0.0f, -0.5f, 0.0f), d);
        for (int i = 1; i <= 1000; ++i) {
            glm::vec3 q = shader::deformBend(glm::vec3(0.0f, -0.5f + float(i) / 1000.0f, 0.0f), d);
            length += glm::length(q - previous);
            previous = q;
        }
        EXPECT_NEAR(length, 1.0, 1e-4) << "amplitude " << amplitude;
        // The centre does not move; the end tangent turns by the amplitude.
        glm::vec3 c = shader::deformBend(glm::vec3(0.0f), d);
        EXPECT_NEAR(glm::length(c), 0.0f, 1e-7f);
        glm::vec3 a = shader::deformBend(glm::vec3(0.0f, 0.499f, 0.0f), d), b = shader::deformBend(glm::vec3(0.0f, 0.5f, 0.0f), d);
        glm::vec3 tangent = glm::normalize(b - a);
        EXPECT_NEAR(std::atan2(tangent.x, tangent.y), amplitude / 2.0f, 2e-3f) << "amplitude " << amplitude;
    }
    // Through the switch between the series and the closed form (|theta| = 0.25) there is no jump.
    shader::DeformParams d = paramsFor(DeformKind::Bend, 1.0f, 1, rest); // theta = y
    glm::vec3 below = shader::deformBend(glm::vec3(0.1f, 0.2499999f, 0.0f), d);
    glm::vec3 above = shader::deformBend(glm::vec3(0.1f, 0.2500001f, 0.0f), d);
    EXPECT_LT(glm::length(above - below), 1e-6f);
}

TEST(DeformMath, BreatheSwellsTheMiddleAndKeepsTheEnds) {
    const Bounds rest = unitBox();
    shader::DeformParams d = paramsFor(DeformKind::Breathe, 0.1f, 1, rest);
    glm::vec3 middle = shader::deformBreathe(glm::vec3(0.4f, 0.0f, -0.2f), d);
    EXPECT_NEAR(middle.x, 0.44f, 1e-6f);
    EXPECT_NEAR(middle.z, -0.22f, 1e-6f);
    glm::vec3 end = shader::deformBreathe(glm::vec3(0.4f, 0.5f, -0.2f), d);
    EXPECT_EQ(end, glm::vec3(0.4f, 0.5f, -0.2f));
}

// The area-weighted normal of each welded vertex of the deformed mesh, from its triangles: an
// independent estimate of the deformed surface's normal, to check the Jacobian normals against.
std::vector<glm::vec3> recomputedNormals(const Mesh& mesh, const std::vector<glm::vec3>& welded) {
    std::vector<glm::dvec3> sum(welded.size(), glm::dvec3(0.0));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        uint32_t a = mesh.weldIndex[mesh.indices[t]], b = mesh.weldIndex[mesh.indices[t + 1]], c = mesh.weldIndex[mesh.indices[t + 2]];
        glm::dvec3 n = glm::cross(glm::dvec3(welded[b] - welded[a]), glm::dvec3(welded[c] - welded[a]));
        sum[a] += n;
        sum[b] += n;
        sum[c] += n;
    }
    std::vector<glm::vec3> out(welded.size());
    for (size_t i = 0; i < welded.size(); ++i) out[i] = glm::vec3(glm::normalize(sum[i]));
    return out;
}

TEST(DeformReference, NormalsTurnWithTheSurface) {
    // A fine sphere, strongly deformed along each axis: each vertex's rest normal through the
    // deformer's Jacobian agrees with the normal recomputed from the deformed triangles.
    Mesh sphere = makeSphere(0.5f, 128, 96);
    for (DeformKind kind : {DeformKind::Twist, DeformKind::Bend, DeformKind::Breathe}) {
        for (int axis = 0; axis < 3; ++axis) {
            SCOPED_TRACE(std::string(deformKindName(kind)) + " along axis " + std::to_string(axis));
            float amplitude = kind == DeformKind::Breathe ? 0.3f : 1.5f;
            shader::DeformParams d = paramsFor(kind, amplitude, axis, sphere.bounds());
            reference::DeformedMesh out = reference::deformProcedural(sphere, d);
            std::vector<glm::vec3> estimate = recomputedNormals(sphere, out.weldedPositions);
            ASSERT_EQ(out.normals.size(), sphere.positions.size());
            double worst = 1.0, mean = 0.0;
            for (size_t v = 0; v < sphere.positions.size(); ++v) {
                ASSERT_NEAR(glm::length(out.normals[v]), 1.0f, 1e-5f);
                double c = glm::dot(out.normals[v], estimate[sphere.weldIndex[v]]);
                worst = std::min(worst, c);
                mean += c;
            }
            mean /= double(sphere.positions.size());
            EXPECT_GT(worst, 0.9998) << "worst cos(angle) against the triangles' normal (about 1 degree)";
            EXPECT_GT(mean, 0.999995);
            // And they did turn: against the rest normals, the deformed ones differ.
            double meanRest = 0.0;
            for (size_t v = 0; v < sphere.positions.size(); ++v) meanRest += glm::dot(out.normals[v], sphere.normals[v]);
            EXPECT_LT(meanRest / double(sphere.positions.size()), 0.999);
        }
    }
}

TEST(DeformReference, ZeroStrengthKeepsTheMeshNormalsAndHardEdgesStay) {
    Mesh box = makeBox(); // flat faces: every edge vertex is split, more render than welded vertices
    ASSERT_GT(box.positions.size(), box.weldedPositions.size());
    reference::DeformedMesh still = reference::deformProcedural(box, paramsFor(DeformKind::Twist, 0.0f, 1, box.bounds()));
    for (size_t v = 0; v < box.positions.size(); ++v) EXPECT_NEAR(glm::dot(still.normals[v], box.normals[v]), 1.0f, 1e-6f);
    // Twisted, a corner's render vertices keep one normal per face (the edges stay sharp), each
    // close to its face's deformed triangles.
    reference::DeformedMesh out = reference::deformProcedural(box, paramsFor(DeformKind::Twist, 0.6f, 1, box.bounds()));
    for (size_t t = 0; t + 2 < box.indices.size(); t += 3) {
        glm::vec3 a = out.weldedPositions[box.weldIndex[box.indices[t]]], b = out.weldedPositions[box.weldIndex[box.indices[t + 1]]],
                  c = out.weldedPositions[box.weldIndex[box.indices[t + 2]]];
        glm::vec3 face = glm::normalize(glm::cross(b - a, c - a));
        for (int k = 0; k < 3; ++k) EXPECT_GT(glm::dot(out.normals[box.indices[t + k]], face), 0.9f) << "triangle " << t / 3;
    }
    size_t split = 0;
    for (size_t v = 0; v < box.positions.size(); ++v)
        for (size_t u = v + 1; u < box.positions.size(); ++u)
            if (box.weldIndex[u] == box.weldIndex[v] && glm::dot(out.normals[u], out.normals[v]) < 0.5f) ++split;
    EXPECT_GT(split, 0u);
}

// ---------------------------------------------------------------------------------------------
// Animation sampling on hand-made channels.

MeshAnimation oneNodeAnimation(AnimationSampler::Interpolation interpolation, AnimationChannel::Path path,
                               std::vector<float> times, std::vector<float> values, int components) {
    MeshAnimation a;
    a.nodes.resize(1);
    a.jointNodes = {0};
    a.inverseBind = {glm::mat4(1.0f)};
    Animation anim;
    anim.samplers.push_back({interpolation, std::move(times), std::move(values), components});
    anim.channels.push_back({path, 0, 0});
    anim.duration = anim.samplers[0].times.back();
    a.animations.push_back(anim);
    return a;
}

glm::vec3 translationAt(const MeshAnimation& a, double t) { return glm::vec3(samplePose(a, 0, t).jointMatrices[0][3]); }

TEST(AnimationSampling, LinearStepAndLooping) {
    MeshAnimation lin = oneNodeAnimation(AnimationSampler::Interpolation::Linear, AnimationChannel::Path::Translation,
                                         {0.0f, 1.0f, 2.0f}, {0, 0, 0, 1, 0, 0, 1, 2, 0}, 3);
    EXPECT_NEAR(translationAt(lin, 0.5).x, 0.5f, 1e-6f);
    EXPECT_NEAR(translationAt(lin, 1.5).y, 1.0f, 1e-6f);
    EXPECT_NEAR(translationAt(lin, 2.5).x, 0.5f, 1e-6f) << "loops over the duration";
    EXPECT_NEAR(translationAt(lin, -0.5).y, 1.0f, 1e-6f) << "negative times loop too";
    MeshAnimation step = oneNodeAnimation(AnimationSampler::Interpolation::Step, AnimationChannel::Path::Translation,
                                          {0.0f, 1.0f, 2.0f}, {0, 0, 0, 1, 0, 0, 1, 2, 0}, 3);
    EXPECT_EQ(translationAt(step, 0.99).x, 0.0f);
    EXPECT_EQ(translationAt(step, 1.01).x, 1.0f);
}

TEST(AnimationSampling, CubicSplineUsesTheTangents) {
    // Keys (in, value, out): value 0 -> 1 over [0, 2] with zero tangents: smoothstep.
    MeshAnimation cubic = oneNodeAnimation(AnimationSampler::Interpolation::CubicSpline, AnimationChannel::Path::Translation,
                                           {0.0f, 2.0f}, {0, 0, 0, 0, 0, 0, 0, 0, 0, /**/ 0, 0, 0, 1, 0, 0, 0, 0, 0}, 3);
    EXPECT_NEAR(translationAt(cubic, 1.0).x, 0.5f, 1e-6f);
    EXPECT_NEAR(translationAt(cubic, 0.5).x, 0.15625f, 1e-6f); // 3u^2 - 2u^3 at u = 1/4
    // A tangent of 1 per second at both keys on a value that stays 0: p(u) = dt (h10 + h11).
    MeshAnimation tangent = oneNodeAnimation(AnimationSampler::Interpolation::CubicSpline, AnimationChannel::Path::Translation,
                                             {0.0f, 2.0f}, {0, 0, 0, 0, 0, 0, 1, 0, 0, /**/ 1, 0, 0, 0, 0, 0, 0, 0, 0}, 3);
    float u = 0.25f;
    EXPECT_NEAR(translationAt(tangent, 0.5).x, 2.0f * ((u * u * u - 2 * u * u + u) + (u * u * u - u * u)), 1e-6f);
}

TEST(AnimationSampling, RotationsInterpolateOnTheSphere) {
    // 0 to 90 degrees about z; halfway is 45 degrees, a unit quaternion.
    float s = std::sqrt(0.5f);
    MeshAnimation rot = oneNodeAnimation(AnimationSampler::Interpolation::Linear, AnimationChannel::Path::Rotation,
                                         {0.0f, 1.0f}, {0, 0, 0, 1, 0, 0, s, s}, 4);
    glm::mat4 m = samplePose(rot, 0, 0.5).jointMatrices[0];
    glm::vec3 x = glm::vec3(m * glm::vec4(1, 0, 0, 0));
    EXPECT_NEAR(x.x, std::cos(glm::radians(45.0f)), 1e-5f);
    EXPECT_NEAR(x.y, std::sin(glm::radians(45.0f)), 1e-5f);
    EXPECT_NEAR(glm::length(x), 1.0f, 1e-6f);
}

// ---------------------------------------------------------------------------------------------
// The glTF assets (assets/deforming/).

TEST(DeformAssets, CesiumManIsSkinnedAndWalks) {
    STEPMAP_REQUIRE_ASSET("deforming/CesiumMan.glb");
    Expected<Mesh> mesh = loadGltf(test::assetPath("deforming/CesiumMan.glb"));
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    ASSERT_TRUE(mesh->animation);
    const MeshAnimation& a = *mesh->animation;
    EXPECT_EQ(a.jointNodes.size(), 19u);
    EXPECT_EQ(a.morphTargets, 0);
    ASSERT_FALSE(a.animations.empty());
    for (const glm::vec4& w : a.weights) EXPECT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-5f);
    std::vector<glm::vec3> previous;
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
        reference::DeformedMesh d = reference::deformAnimated(*mesh, a, samplePose(a, kAllAnimations, t));
        for (const glm::vec3& p : d.weldedPositions) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z));
        for (const glm::vec3& n : d.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f);
        if (!previous.empty()) {
            float moved = 0.0f;
            for (size_t i = 0; i < previous.size(); ++i) moved = std::max(moved, glm::length(d.weldedPositions[i] - previous[i]));
            EXPECT_GT(moved, 0.02f) << "t = " << t << ": the walk moves the legs";
        }
        previous = d.weldedPositions;
    }
    // The static mesh is the rest pose of the same arithmetic.
    reference::DeformedMesh rest = reference::deformAnimated(*mesh, a, samplePose(a, kRestPose, 0.0));
    EXPECT_EQ(rest.weldedPositions, mesh->weldedPositions);
}

TEST(DeformAssets, MorphSphereBlendsItsTargets) {
    STEPMAP_REQUIRE_ASSET("deforming/AnimatedMorphSphere.glb");
    Expected<Mesh> mesh = loadGltf(test::assetPath("deforming/AnimatedMorphSphere.glb"));
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    ASSERT_TRUE(mesh->animation);
    const MeshAnimation& a = *mesh->animation;
    EXPECT_EQ(a.morphTargets, 2);
    ASSERT_EQ(a.animations.size(), 1u);
    bool someWeightMoves = false;
    Bounds restBounds = mesh->bounds();
    float widest = 0.0f;
    for (int i = 0; i < 16; ++i) {
        double t = a.animations[0].duration * i / 16.0;
        Pose pose = samplePose(a, 0, t);
        for (float w : pose.morphWeights) {
            EXPECT_GE(w, -1e-6f);
            EXPECT_LE(w, 1.0f + 1e-6f);
            someWeightMoves |= w > 0.1f;
        }
        reference::DeformedMesh d = reference::deformAnimated(*mesh, a, pose);
        widest = std::max(widest, reference::pointBounds(d.weldedPositions).extent().x);
    }
    EXPECT_TRUE(someWeightMoves);
    EXPECT_GT(widest, restBounds.extent().x * 1.1f) << "the morph stretches the sphere";
}

// ---------------------------------------------------------------------------------------------
// The grid that follows the object.

TEST(FollowGrid, CapacityHoldsEveryPoseAndTheOriginStaysOnTheLattice) {
    Mesh torus = makeTorus();
    DeformSettings s;
    s.kind = DeformKind::Bend;
    s.amplitude = 2.0f;
    s.speed = 0.3f;
    Expected<DeformFrame> frame = makeDeformFrame(torus, s, 32, 1);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    const GridSpec& w = frame->window;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> time(0.0, 10.0);
    for (int i = 0; i < 100; ++i) {
        double t = time(rng);
        reference::DeformedMesh d = deformOnCpu(*frame, torus, t, false);
        bool fits = false;
        Pose pose;
        GridSpec g = reference::followGrid(reference::pointBounds(d.weldedPositions), deformParamsAt(*frame, torus, t, &pose), &fits);
        EXPECT_TRUE(fits) << "t = " << t;
        EXPECT_EQ(g.dims, w.dims);
        glm::vec3 steps = (g.origin - w.origin) / w.voxelSize;
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(steps[a], std::round(steps[a]), 1e-3f) << "t = " << t;
    }
}

TEST(FollowGrid, ARigidTranslationOnlyMovesTheOriginByWholeVoxels) {
    // A bend is symmetric in time: the poses at t and -t are mirror images, the same bounds size.
    Mesh box = makeBox();
    DeformSettings s;
    s.kind = DeformKind::Twist;
    s.amplitude = 0.5f;
    Expected<DeformFrame> frame = makeDeformFrame(box, s, 24, 1);
    ASSERT_TRUE(frame.ok());
    shader::DeformParams p = deformParamsAt(*frame, box, 0.0, nullptr);
    Bounds b = box.bounds();
    GridSpec g0 = reference::followGrid(b, p);
    Bounds moved{b.min + glm::vec3(3.0f * p.window.w, 0, 0), b.max + glm::vec3(3.0f * p.window.w, 0, 0)};
    GridSpec g1 = reference::followGrid(moved, p);
    EXPECT_NEAR((g1.origin.x - g0.origin.x) / p.window.w, 3.0f, 1e-4f);
    EXPECT_EQ(g1.origin.y, g0.origin.y);
}

// ---------------------------------------------------------------------------------------------
// Scene files.

Expected<Scene> parse(const std::string& json) {
    return parseScene(json, "scene.json", test::sourceDir() / "tests" / "data" / "scenes");
}

TEST(DeformScene, ReadsTheDeformKeys) {
    Expected<Scene> s = parse(R"({"mesh": "procedural:torus", "deform": {"kind": "bend", "amplitude": 0.7, "speed": 2, "axis": "x"}, "time": 1.5})");
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->deform.kind, DeformKind::Bend);
    EXPECT_FLOAT_EQ(s->deform.amplitude, 0.7f);
    EXPECT_FLOAT_EQ(s->deform.speed, 2.0f);
    EXPECT_EQ(s->deform.axis, 0);
    EXPECT_DOUBLE_EQ(s->time, 1.5);
    Expected<Scene> none = parse(R"({"mesh": "procedural:torus"})");
    ASSERT_TRUE(none.ok());
    EXPECT_EQ(none->deform.kind, DeformKind::None);
}

TEST(DeformScene, AnimationByIndexNameOrAll) {
    STEPMAP_REQUIRE_ASSET("deforming/AnimatedMorphSphere.glb");
    const std::string mesh = (test::assetPath("deforming/AnimatedMorphSphere.glb")).string();
    Expected<Scene> byName = parse(R"({"mesh": ")" + mesh + R"(", "deform": {"kind": "animation", "animation": "Globe"}})");
    ASSERT_TRUE(byName.ok()) << byName.error().message;
    EXPECT_EQ(byName->deform.animation, 0);
    EXPECT_FLOAT_EQ(byName->deform.speed, 1.0f);
    Expected<Scene> all = parse(R"({"mesh": ")" + mesh + R"(", "deform": {"kind": "animation", "animation": "all"}})");
    ASSERT_TRUE(all.ok());
    EXPECT_EQ(all->deform.animation, kAllAnimations);
    Expected<Scene> missing = parse(R"({"mesh": ")" + mesh + R"(", "deform": {"kind": "animation", "animation": "Walk"}})");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("deform.animation: the mesh has no animation named \"Walk\" (it has: \"Globe\")"),
              std::string::npos)
        << missing.error().message;
    Expected<Scene> outOfRange = parse(R"({"mesh": ")" + mesh + R"(", "deform": {"kind": "animation", "animation": 3}})");
    ASSERT_FALSE(outOfRange.ok());
    EXPECT_NE(outOfRange.error().message.find("animation 3 does not exist (the mesh has 1 animation)"), std::string::npos)
        << outOfRange.error().message;
}

TEST(DeformScene, MistakesNameTheKey) {
    struct Case {
        const char* json;
        const char* message;
    } cases[] = {
        {R"({"mesh": "procedural:torus", "deform": {"kind": "wobble"}})", "scene.json: deform.kind: unknown deformer \"wobble\""},
        {R"({"mesh": "procedural:torus", "deform": {"amplitude": 1}})", "scene.json: deform.kind: required key is missing"},
        {R"({"mesh": "procedural:torus", "deform": {"kind": "twist", "animation": 0}})", "scene.json: deform.animation: unknown key"},
        {R"({"mesh": "procedural:torus", "deform": {"kind": "breathe", "amplitude": 1.5}})", "scene.json: deform.amplitude: a breathing pulse must stay in (-1, 1)"},
        {R"({"mesh": "procedural:torus", "deform": {"kind": "twist", "axis": "w"}})", "scene.json: deform.axis: expected \"x\", \"y\" or \"z\", got \"w\""},
        {R"({"mesh": "procedural:torus", "deform": {"kind": "animation"}})", "scene.json: deform.animation: the mesh has no glTF animation"},
        {R"({"mesh": "procedural:torus", "time": "now"})", "scene.json: time: expected a number, got string"},
    };
    for (const Case& c : cases) {
        Expected<Scene> s = parse(c.json);
        ASSERT_FALSE(s.ok()) << c.json;
        EXPECT_NE(s.error().message.find(c.message), std::string::npos) << s.error().message;
    }
}

} // namespace
} // namespace stepmap

namespace stepmap {
namespace {

// The unbroken model of tests/data/make_bad_deform.py: vertex 0 follows joint 0 (the root),
// vertex 1 is half on joint 1 (a child whose translation is animated from y 0 to 0.2 and back),
// vertex 2 is on joint 0. Inverse bind matrices are identities.
TEST(DeformGltf, SkinnedTriangleFollowsItsJoints) {
    Expected<Mesh> mesh = loadGltf(test::sourceDir() / "tests" / "data" / "scenes" / "skinned_triangle.gltf");
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    ASSERT_TRUE(mesh->animation);
    const MeshAnimation& a = *mesh->animation;
    ASSERT_EQ(a.jointNodes.size(), 2u);
    ASSERT_EQ(a.animations.size(), 1u);
    EXPECT_FLOAT_EQ(a.animations[0].duration, 1.0f);
    // Rest pose: joint 1 sits at its default translation (0, 1, 0).
    EXPECT_NEAR(mesh->positions[1].y, 0.5f, 1e-6f);
    for (auto [t, y] : {std::pair{0.0, 0.0f}, std::pair{0.5, 0.1f}, std::pair{0.25, 0.05f}, std::pair{1.5, 0.1f}}) {
        reference::DeformedMesh d = reference::deformAnimated(*mesh, a, samplePose(a, 0, t));
        EXPECT_NEAR(d.weldedPositions[mesh->weldIndex[1]].y, y, 1e-6f) << "t = " << t;
        EXPECT_EQ(d.weldedPositions[mesh->weldIndex[0]], glm::vec3(0.0f)) << "t = " << t;
    }
}

} // namespace
} // namespace stepmap
