#include "render/scene_dump.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include "scene/npy.h"

namespace stepmap {

namespace {

std::string num(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}

std::string vec(glm::vec3 v) { return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]"; }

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
    std::ostringstream j;
    std::string source;
    for (char c : scene.meshSource) {
        if (c == '"' || c == '\\') source += '\\';
        if (static_cast<unsigned char>(c) >= 0x20) source += c;
    }
    j << "{\n  \"mesh\": \"mesh.ply\",\n  \"mesh_source\": \"" << source << "\",\n"
      << "  \"triangles\": " << mesh.triangleCount() << ",\n"
      << "  \"object_to_world\": [";
    for (int r = 0; r < 4; ++r)
        j << (r ? ", " : "") << "[" << num(model[0][r]) << ", " << num(model[1][r]) << ", " << num(model[2][r]) << ", "
          << num(model[3][r]) << "]";
    j << "],\n  \"sigma_s\": " << vec(m.sigmaS) << ",\n  \"sigma_a\": " << vec(m.sigmaA) << ",\n"
      << "  \"g\": " << num(m.g) << ",\n  \"transmittance\": " << num(m.transmittance) << ",\n"
      << "  \"colour\": " << vec(m.colour) << ",\n  \"specular\": " << num(m.specular) << ",\n"
      << "  \"calibration\": \"" << calibrationName(m.calibration) << "\",\n"
      << "  \"radiance_scale\": " << num(radianceScale(m)) << ",\n"
      << "  \"light\": {\"direction\": " << vec(scene.light.direction) << ", \"colour\": " << vec(scene.light.colour)
      << ", \"intensity\": " << num(scene.light.intensity) << "},\n"
      << "  \"lights\": [";
    // Every light (the first is "light" above), as the scene file writes them.
    const std::vector<Light> lights = scene.lights();
    for (size_t i = 0; i < lights.size(); ++i) {
        const Light& l = lights[i];
        j << (i ? ", " : "") << "{\"type\": \"" << lightTypeName(l.type) << "\", \"direction\": " << vec(l.direction)
          << ", \"position\": " << vec(l.position) << ", \"colour\": " << vec(l.colour) << ", \"intensity\": " << num(l.intensity)
          << ", \"angle_degrees\": " << num(l.spotAngleDegrees) << ", \"soft_degrees\": " << num(l.spotSoftDegrees) << "}";
    }
    j << "],\n"
      << "  \"camera\": {\"position\": " << vec(scene.camera.position) << ", \"target\": " << vec(scene.camera.target)
      << ", \"up\": " << vec(scene.camera.up) << ", \"fov_y_degrees\": " << num(scene.camera.fovYDegrees) << "},\n"
      << "  \"image\": {\"width\": " << scene.imageSize.x << ", \"height\": " << scene.imageSize.y << "},\n"
      << "  \"background\": " << vec(scene.background) << ",\n";
    if (m.isHeterogeneous()) {
        const DensityField& d = m.density;
        s = writeNpy(folder / "density.npy", d.values, d.dims);
        if (!s) return s;
        j << "  \"density\": {\"file\": \"density.npy\", \"dims\": [" << d.dims.x << ", " << d.dims.y << ", " << d.dims.z
          << "], \"box_min\": " << vec(d.boxMin) << ", \"box_max\": " << vec(d.boxMax)
          << ", \"note\": \"object space; array [z, y, x]; sample i at box_min + i * (box_max - box_min) / (dims - 1); "
             "trilinear; sigma_t = (sigma_s + sigma_a) * density\"}\n";
    } else {
        j << "  \"density\": null\n";
    }
    j << "}\n";
    std::string text = j.str();
    return writeFileAtomically(folder / "scene.json", text.data(), text.size());
}

} // namespace stepmap
