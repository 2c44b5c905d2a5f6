#include "render/scene_dump.h"

#include <cstring>

#include "scene/atomic_write.h"
#include "scene/json_output.h"
#include "scene/npy.h"

namespace stepmap {

namespace {

template <typename T> void append(std::string& out, const T& value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.append(bytes, sizeof(T));
}

} // namespace

Status dumpScene(const std::filesystem::path& folder, const Scene& scene) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) return makeError(folder.string() + ": cannot create the folder: " + ec.message());

    const glm::mat4 model = scene.transform.matrix();
    const Mesh& mesh = scene.mesh;
    std::string ply = "ply\nformat binary_little_endian 1.0\ncomment stepmap --dump-scene: world space\nelement vertex " +
                      std::to_string(mesh.positions.size()) + "\nproperty float x\nproperty float y\nproperty float z\n" +
                      "element face " + std::to_string(mesh.triangleCount()) +
                      "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const glm::vec3& p : mesh.positions) {
        glm::vec3 w = glm::vec3(model * glm::vec4(p, 1.0f));
        append(ply, w.x);
        append(ply, w.y);
        append(ply, w.z);
    }
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
        append(ply, uint8_t(3));
        for (int k = 0; k < 3; ++k) append(ply, int32_t(mesh.indices[3 * t + k]));
    }
    Status s = writeFileAtomically(folder / "mesh.ply", ply.data(), ply.size());
    if (!s) return s;

    const Material& m = scene.material;
    nlohmann::ordered_json objectToWorld = nlohmann::ordered_json::array();
    for (int r = 0; r < 4; ++r)
        objectToWorld.push_back({jsonNumber(model[0][r]), jsonNumber(model[1][r]), jsonNumber(model[2][r]), jsonNumber(model[3][r])});
    // Every light (the first is "light" too), as the scene file writes them.
    nlohmann::ordered_json lights = nlohmann::ordered_json::array();
    for (const Light& l : scene.lights())
        lights.push_back({{"type", lightTypeName(l.type)}, {"direction", jsonNumbers(l.direction)},
                          {"position", jsonNumbers(l.position)}, {"colour", jsonNumbers(l.colour)},
                          {"intensity", jsonNumber(l.intensity)}, {"angle_degrees", jsonNumber(l.spotAngleDegrees)},
                          {"soft_degrees", jsonNumber(l.spotSoftDegrees)}});
    nlohmann::ordered_json density = nullptr;
    if (m.isHeterogeneous()) {
        const DensityField& d = m.density;
        s = writeNpy(folder / "density.npy", d.values, d.dims);
        if (!s) return s;
        density = {{"file", "density.npy"},
                   {"dims", {d.dims.x, d.dims.y, d.dims.z}},
                   {"box_min", jsonNumbers(d.boxMin)},
                   {"box_max", jsonNumbers(d.boxMax)},
                   {"note", "object space; array [z, y, x]; sample i at box_min + i * (box_max - box_min) / (dims - 1); "
                            "trilinear; sigma_t = (sigma_s + sigma_a) * density"}};
    }
    const nlohmann::ordered_json doc = {
        {"mesh", "mesh.ply"},
        {"mesh_source", scene.meshSource},
        {"triangles", mesh.triangleCount()},
        {"object_to_world", objectToWorld},
        {"sigma_s", jsonNumbers(m.sigmaS)},
        {"sigma_a", jsonNumbers(m.sigmaA)},
        {"g", jsonNumber(m.g)},
        {"transmittance", jsonNumber(m.transmittance)},
        {"colour", jsonNumbers(m.colour)},
        {"specular", jsonNumber(m.specular)},
        {"calibration", calibrationName(m.calibration)},
        {"radiance_scale", jsonNumber(radianceScale(m))},
        {"light", {{"direction", jsonNumbers(scene.light.direction)}, {"colour", jsonNumbers(scene.light.colour)},
                   {"intensity", jsonNumber(scene.light.intensity)}}},
        {"lights", lights},
        {"camera", {{"position", jsonNumbers(scene.camera.position)}, {"target", jsonNumbers(scene.camera.target)},
                    {"up", jsonNumbers(scene.camera.up)}, {"fov_y_degrees", jsonNumber(scene.camera.fovYDegrees)}}},
        {"image", {{"width", scene.imageSize.x}, {"height", scene.imageSize.y}}},
        {"background", jsonNumbers(scene.background)},
        {"density", density}};
    return writeJsonFile(folder / "scene.json", doc);
}

} // namespace stepmap
