// The thickness technique's CPU reference (engine/reference/thickness.h, shaders/shared/
// thickness_shared.h): the slab's diffusion-theory transmittance and reflectance against their
// limits, and the light depth map and vertex radiance of a box, whose thickness along the light is
// known. CPU only.
#include <bit>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "reference/thickness.h"
#include "scene/mesh_io.h"
#include "thickness_shared.h"

namespace stepmap::reference {
namespace {

constexpr float kPi = 3.14159265358979f;

TEST(ThicknessSlab, FallsAsExpOfMinusSigmaTrForThickSlabs) {
    const float sa = 1.0f, st = 21.0f; // the references' medium: sigma_s = 20, sigma_a = 1
    const float sigmaTr = std::sqrt(3.0f * sa * st);
    for (float d : {0.3f, 0.6f, 1.0f}) {
        const float ratio = shader::slabTransmittance(d + 0.1f, sa, st, 1.0f) / shader::slabTransmittance(d, sa, st, 1.0f);
        EXPECT_NEAR(ratio, std::exp(-sigmaTr * 0.1f), 1e-3f) << "d = " << d;
    }
    EXPECT_EQ(shader::slabTransmittance(0.0f, sa, st, 1.0f), 0.0f);
    EXPECT_GT(shader::slabTransmittance(0.01f, sa, st, 1.0f), 0.0f);
    // Thicker lets less diffuse light through once the slab is a few mean free paths thick (thinner,
    // most of the light crosses it unscattered, which is not diffuse light).
    float last = shader::slabTransmittance(0.1f, sa, st, 1.0f);
    for (float d = 0.12f; d < 2.0f; d += 0.02f) {
        const float t = shader::slabTransmittance(d, sa, st, 1.0f);
        EXPECT_LE(t, last) << "d = " << d;
        last = t;
    }
}

TEST(ThicknessSlab, ReflectanceIsTheDipolesWithinAFewPercent) {
    // Jensen et al. 2001's total diffuse reflectance of the dipole, A = 1.
    for (float albedo : {0.5f, 0.9f, 0.95f, 0.99f}) {
        const float st = 21.0f, sa = st * (1.0f - albedo);
        const float root = std::sqrt(3.0f * (1.0f - albedo));
        const float dipole = 0.5f * albedo * (1.0f + std::exp(-4.0f / 3.0f * root)) * std::exp(-root);
        EXPECT_NEAR(shader::slabReflectance(sa, st, 1.0f), dipole, 0.05f * dipole) << "albedo " << albedo;
    }
    // No absorption: everything that scatters comes back out of a thick body.
    EXPECT_NEAR(shader::slabReflectance(0.0f, 21.0f, 1.0f), 1.0f, 1e-6f);
    // A thick slab transmits far less than it reflects; a thin one more than a thick one.
    EXPECT_LT(shader::slabTransmittance(1.0f, 1.0f, 21.0f, 1.0f), 0.01f * shader::slabReflectance(1.0f, 21.0f, 1.0f));
}

TEST(ThicknessMaps, ABoxLitAlongZHasItsDepthAndThickness) {
    const Mesh box = makeBox({0.5f, 0.3f, 0.2f});
    Material material;
    material.sigmaS = glm::vec3(20.0f);
    material.sigmaA = glm::vec3(1.0f);
    material.transmittance = 0.5f;
    shader::LightList lights{};
    lights.count.x = 1;
    lights.lights[0].place = glm::vec4(0.0f, 0.0f, -1.0f, float(STEPMAP_LIGHT_DIRECTIONAL)); // travels -z: the +z face is lit
    lights.lights[0].weights = glm::vec4(1.0f, 0.0f, 64.0f, 0.0f);
    const shader::ThicknessParams params =
        thicknessParams(material, lights, box.bounds(), 64, uint32_t(box.indices.size() / 3), uint32_t(box.positions.size()));
    std::vector<glm::vec3> welded(box.weldedPositions.begin(), box.weldedPositions.end());
    std::vector<uint32_t> indices(box.indices.size());
    for (size_t i = 0; i < indices.size(); ++i) indices[i] = box.weldIndex[box.indices[i]];
    const std::vector<uint32_t> maps = thicknessMaps(welded, indices, params);
    ASSERT_EQ(maps.size(), 64u * 64u);
    // The centre texel holds the lit face: depth = radius - 0.2 (the map's plane is a radius before the centre).
    const float radius = params.mapW[0].w;
    const uint32_t centre = maps[32 * 64 + 32];
    ASSERT_NE(centre, STEPMAP_THICKNESS_EMPTY);
    EXPECT_NEAR(std::bit_cast<float>(centre), radius - 0.2f, 1e-5f);
    size_t covered = 0;
    for (uint32_t t : maps) covered += t != STEPMAP_THICKNESS_EMPTY;
    // The 1.0 x 0.6 face over a map 2 x radius across.
    const float expected = 1.0f * 0.6f / (2.0f * radius * 2.0f * radius) * 64.0f * 64.0f;
    EXPECT_NEAR(double(covered), expected, 0.05 * expected);

    const std::vector<glm::vec4> shaded = thicknessShade(box.positions, box.normals, maps, params, lights);
    const float transmitted = 0.5f / kPi * shader::slabTransmittance(0.4f, 1.0f, 21.0f, 1.0f);
    const float reflected = 0.5f / kPi * shader::slabReflectance(1.0f, 21.0f, 1.0f);
    int back = 0, front = 0;
    for (size_t i = 0; i < box.positions.size(); ++i) {
        const glm::vec3 n = box.normals[i];
        if (n.z < -0.5f) { // the back face, 0.4 behind the lit one
            EXPECT_NEAR(shaded[i].x, transmitted, 1e-3f * transmitted) << "vertex " << i;
            ++back;
        } else if (n.z > 0.5f) { // the lit face, facing the light
            EXPECT_NEAR(shaded[i].x, reflected, 1e-5f) << "vertex " << i;
            ++front;
        }
        EXPECT_EQ(shaded[i].x, shaded[i].y);
        EXPECT_EQ(shaded[i].w, 1.0f);
    }
    EXPECT_GE(back, 4);
    EXPECT_GE(front, 4);
}

TEST(ThicknessMaps, APointLightBehindTheObjectSeesNothing) {
    const Mesh sphere = makeSphere();
    Material material;
    shader::LightList lights{};
    lights.count.x = 1;
    lights.lights[0].place = glm::vec4(0.0f, 0.0f, 2.0f, float(STEPMAP_LIGHT_POINT));
    lights.lights[0].weights = glm::vec4(1.0f, 4.0f, 64.0f, 0.0f);
    const shader::ThicknessParams params = thicknessParams(material, lights, sphere.bounds(), 32, 0, 0);
    // The light looks at the centre: the axis points from the light to it.
    EXPECT_NEAR(params.mapW[0].z, -1.0f, 1e-6f);
    // A point on the axis in front of the light lands at the map's centre, at its distance.
    const glm::vec4 m = shader::thicknessMapPoint(params.mapOrigin[0], params.mapU[0], params.mapV[0], params.mapW[0], 32.0f,
                                                  glm::vec3(0.0f, 0.0f, 0.5f));
    EXPECT_EQ(m.w, 1.0f);
    EXPECT_NEAR(m.x, 16.0f, 1e-4f);
    EXPECT_NEAR(m.y, 16.0f, 1e-4f);
    EXPECT_NEAR(m.z, 1.5f, 1e-6f);
    // Behind the light: outside its map.
    EXPECT_EQ(shader::thicknessMapPoint(params.mapOrigin[0], params.mapU[0], params.mapV[0], params.mapW[0], 32.0f,
                                        glm::vec3(0.0f, 0.0f, 3.0f)).w, 0.0f);
}

} // namespace
} // namespace stepmap::reference
