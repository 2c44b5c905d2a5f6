// Camera and transform matrices, the default scene, and the scene file (docs/scene-format.md).
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "scene/density.h"
#include "scene/file_access.h"
#include "scene/limits.h"
#include "scene/material_presets.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"

namespace stepmap {

glm::mat4 Camera::view() const {
    return glm::lookAt(position, target, up);
}

glm::mat4 Camera::projection(float aspect) const {
    glm::mat4 p = glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
    p[1][1] *= -1.0f; // Vulkan's clip space has y pointing down
    // x_ndc += shift.x, y_ndc += shift.y: clip x and y gain shift times clip w.
    glm::mat4 shift(1.0f);
    shift[3][0] = imageShift.x;
    shift[3][1] = imageShift.y;
    return imageShift == glm::vec2(0.0f) ? p : shift * p;
}

glm::mat4 Transform::matrix() const {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), translation);
    m = glm::rotate(m, glm::radians(rotationDegrees.z), glm::vec3(0.0f, 0.0f, 1.0f));
    m = glm::rotate(m, glm::radians(rotationDegrees.y), glm::vec3(0.0f, 1.0f, 0.0f));
    m = glm::rotate(m, glm::radians(rotationDegrees.x), glm::vec3(1.0f, 0.0f, 0.0f));
    return glm::scale(m, glm::vec3(scale));
}

std::vector<Light> Scene::lights() const {
    std::vector<Light> all{light};
    all.insert(all.end(), moreLights.begin(), moreLights.end());
    return all;
}

Scene sceneFileDefaults() {
    Scene scene;
    scene.meshSource = "procedural:torus";
    scene.mesh = makeTorus();
    // Marble-like: strongly scattering, weakly absorbing, slightly warm.
    scene.material.colour = {0.95f, 0.93f, 0.88f};
    scene.material.sigmaS = glm::vec3(100.0f);
    scene.material.sigmaA = glm::vec3(5.0f);
    scene.material.transmittance = 0.5f;
    // Back-lit: the light travels towards the camera (on +z), so the camera sees the side away
    // from the light and only light that went through the body.
    scene.light.direction = glm::normalize(glm::vec3(0.3f, -0.2f, 1.0f));
    scene.camera.position = {0.0f, 0.0f, 2.2f};
    scene.camera.target = glm::vec3(0.0f);
    scene.resolution = 32;
    scene.imageSize = {256, 256};
    return scene;
}

Scene defaultScene() {
    Scene scene = sceneFileDefaults();
    // Tilted towards the camera, so the view crosses the ring at every angle: short paths through
    // the rim glow, long ones through the body stay dark.
    scene.transform.rotationDegrees = {-55.0f, 0.0f, 20.0f};
    scene.material.colour = {1.0f, 0.9f, 0.75f};
    scene.material.sigmaS = glm::vec3(140.0f);
    scene.material.sigmaA = glm::vec3(4.0f);
    scene.light.direction = glm::normalize(glm::vec3(-0.5f, -0.3f, 1.0f));
    scene.light.intensity = 3.0f;
    scene.camera.position = {0.0f, 0.0f, 2.0f};
    return scene;
}

std::filesystem::path resolveMeshPath(const std::string& source, const std::filesystem::path& baseDir) {
    std::filesystem::path path(source);
    if (path.is_relative() && !baseDir.empty()) path = baseDir / path;
    return path.lexically_normal();
}

Expected<Mesh> loadMeshSource(const std::string& source, const std::filesystem::path& baseDir) {
    const std::string prefix = "procedural:";
    if (source.rfind(prefix, 0) == 0) {
        const std::string name = source.substr(prefix.size());
        if (name == "sphere") return makeSphere();
        if (name == "torus") return makeTorus();
        if (name == "box") return makeBox();
        if (name == "plate") return makePlate();
        return makeError(excerpt(source) + ": unknown procedural mesh (known: sphere, torus, box, plate)");
    }
    if (source.empty()) return makeError("mesh source is empty");
    return loadGltf(resolveMeshPath(source, baseDir));
}

Status checkObjectInView(const Scene& scene) {
    const Bounds b = scene.mesh.bounds();
    const glm::mat4 model = scene.transform.matrix();
    const Camera& c = scene.camera;
    const glm::vec3 forward = glm::normalize(c.target - c.position);
    float nearest = INFINITY, farthest = -INFINITY;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p(corner & 1 ? b.max.x : b.min.x, corner & 2 ? b.max.y : b.min.y, corner & 4 ? b.max.z : b.min.z);
        const float depth = glm::dot(glm::vec3(model * glm::vec4(p, 1.0f)) - c.position, forward);
        nearest = std::fmin(nearest, depth);
        farthest = std::fmax(farthest, depth);
    }
    if (!std::isfinite(nearest) || !std::isfinite(farthest))
        return makeError("the object's position in view is not finite (transform.scale or translation too large)");
    if (farthest < c.nearPlane || nearest > c.farPlane) {
        std::ostringstream m;
        m << "the object (depth " << nearest << " to " << farthest << " along the view) lies outside camera.near " << c.nearPlane
          << " to camera.far " << c.farPlane << ": the image would be empty";
        return makeError(m.str());
    }
    return {};
}

namespace {

using nlohmann::json;

// Thrown while reading the JSON, turned into an Error at parseScene's boundary.
struct SceneFailure {
    std::string message;
};

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
    throw SceneFailure{path + ": " + problem};
}

std::string child(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}
std::string element(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
}

std::string show(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

const json* find(const json& object, const char* key) {
    auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
}

void checkKeys(const json& object, const std::string& path, std::initializer_list<const char*> known) {
    if (!object.is_object())
        fail(path.empty() ? std::string("scene") : path,
             std::string("expected an object, got ") + object.type_name());
    for (auto it = object.begin(); it != object.end(); ++it) {
        bool isKnown = false;
        for (const char* k : known)
            isKnown = isKnown || it.key() == k;
        if (isKnown) continue;
        std::string list;
        for (const char* k : known)
            list += (list.empty() ? "" : ", ") + std::string(k);
        fail(child(path, it.key().size() <= limits::kExcerptBytes ? it.key() : excerpt(it.key())),
             "unknown key (expected one of: " + list + ")");
    }
}

double number(const json& v, const std::string& path) {
    if (!v.is_number()) fail(path, std::string("expected a number, got ") + v.type_name());
    double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, "must be finite");
    return d;
}

int integer(const json& v, const std::string& path) {
    if (!v.is_number()) fail(path, std::string("expected an integer, got ") + v.type_name());
    double d = number(v, path);
    if (d != std::floor(d) || std::fabs(d) > 2147483647.0) fail(path, "expected an integer, got " + show(d));
    return int(d);
}

bool boolean(const json& v, const std::string& path) {
    if (!v.is_boolean()) fail(path, std::string("expected true or false, got ") + v.type_name());
    return v.get<bool>();
}

std::string stringValue(const json& v, const std::string& path) {
    if (!v.is_string()) fail(path, std::string("expected a string, got ") + v.type_name());
    return v.get<std::string>();
}

glm::vec3 vec3(const json& v, const std::string& path) {
    if (!v.is_array()) fail(path, std::string("expected an array of 3 numbers, got ") + v.type_name());
    if (v.size() != 3)
        fail(path, "expected an array of 3 numbers, got " + std::to_string(v.size()) +
                       (v.size() == 1 ? " element" : " elements"));
    return {float(number(v[0], element(path, 0))), float(number(v[1], element(path, 1))),
            float(number(v[2], element(path, 2)))};
}

// Range checks. Messages say the allowed range and what was given.
float atLeast(double v, double min, const std::string& path) {
    if (v < min) fail(path, "must be >= " + show(min) + ", got " + show(v));
    return float(v);
}
float above(double v, double min, const std::string& path) {
    if (!(v > min)) fail(path, "must be > " + show(min) + ", got " + show(v));
    return float(v);
}

// A non-negative colour-like value: one number for all three channels, or [r, g, b].
glm::vec3 nonNegativeRgb(const json& v, const std::string& path) {
    if (v.is_number()) {
        float x = atLeast(number(v, path), 0.0, path);
        return glm::vec3(x);
    }
    if (!v.is_array())
        fail(path, std::string("expected a number or an array of 3 numbers, got ") + v.type_name());
    glm::vec3 c = vec3(v, path);
    for (size_t i = 0; i < 3; ++i)
        atLeast(c[int(i)], 0.0, element(path, i));
    return c;
}

glm::vec3 nonNegativeVec3(const json& v, const std::string& path) {
    glm::vec3 c = vec3(v, path);
    for (size_t i = 0; i < 3; ++i)
        atLeast(c[int(i)], 0.0, element(path, i));
    return c;
}

// What the "density" object asks for; baked once the mesh (and so its bounds) is known.
struct DensityRequest {
    enum class Kind { Uniform, Core, Veins, Shell, Npy } kind = Kind::Uniform;
    int samples = 32;
    CoreDensity core;
    VeinDensity veins;
    ShellDensity shell;
    std::string file; // npy: as written in the scene file
    float scale = 1.0f; // npy
};

int densitySamples(const json& d, const std::string& path, int fallback = 32) {
    const json* v = find(d, "samples");
    if (!v) return fallback;
    int n = integer(*v, child(path, "samples"));
    if (n < 2 || n > 256) fail(child(path, "samples"), "must be in [2, 256], got " + std::to_string(n));
    return n;
}

DensityRequest readDensity(const json& d, const std::string& path) {
    if (!d.is_object()) fail(path, std::string("expected an object, got ") + d.type_name());
    const json* kindValue = find(d, "kind");
    if (!kindValue) fail(child(path, "kind"), "required key is missing (\"uniform\", \"core\", \"veins\", \"shell\" or \"npy\")");
    const std::string kind = stringValue(*kindValue, child(path, "kind"));
    DensityRequest r;
    if (kind == "uniform") {
        checkKeys(d, path, {"kind"});
        r.kind = DensityRequest::Kind::Uniform;
    } else if (kind == "core") {
        checkKeys(d, path, {"kind", "inner_radius", "inner_density", "outer_density", "samples"});
        r.kind = DensityRequest::Kind::Core;
        if (const json* v = find(d, "inner_radius"))
            r.core.innerRadius =
                above(number(*v, child(path, "inner_radius")), 0.0, child(path, "inner_radius"));
        if (const json* v = find(d, "inner_density"))
            r.core.innerDensity =
                atLeast(number(*v, child(path, "inner_density")), 0.0, child(path, "inner_density"));
        if (const json* v = find(d, "outer_density"))
            r.core.outerDensity =
                atLeast(number(*v, child(path, "outer_density")), 0.0, child(path, "outer_density"));
        r.samples = densitySamples(d, path);
    } else if (kind == "veins") {
        checkKeys(d, path, {"kind", "frequency", "contrast", "seed", "samples"});
        r.kind = DensityRequest::Kind::Veins;
        if (const json* v = find(d, "frequency"))
            r.veins.frequency = above(number(*v, child(path, "frequency")), 0.0, child(path, "frequency"));
        if (const json* v = find(d, "contrast"))
            r.veins.contrast = atLeast(number(*v, child(path, "contrast")), 0.0, child(path, "contrast"));
        if (const json* v = find(d, "seed")) {
            int seed = integer(*v, child(path, "seed"));
            if (seed < 0) fail(child(path, "seed"), "must be >= 0, got " + std::to_string(seed));
            r.veins.seed = uint32_t(seed);
        }
        r.samples = densitySamples(d, path);
    } else if (kind == "shell") {
        checkKeys(d, path, {"kind", "thickness", "outer_density", "inner_density", "transition", "samples"});
        r.kind = DensityRequest::Kind::Shell;
        if (const json* v = find(d, "thickness"))
            r.shell.thickness = above(number(*v, child(path, "thickness")), 0.0, child(path, "thickness"));
        if (const json* v = find(d, "outer_density"))
            r.shell.outerDensity = atLeast(number(*v, child(path, "outer_density")), 0.0, child(path, "outer_density"));
        if (const json* v = find(d, "inner_density"))
            r.shell.innerDensity = atLeast(number(*v, child(path, "inner_density")), 0.0, child(path, "inner_density"));
        if (const json* v = find(d, "transition"))
            r.shell.transition = atLeast(number(*v, child(path, "transition")), 0.0, child(path, "transition"));
        r.samples = densitySamples(d, path, 64);
    } else if (kind == "npy") {
        checkKeys(d, path, {"kind", "file", "scale"});
        r.kind = DensityRequest::Kind::Npy;
        const json* file = find(d, "file");
        if (!file) fail(child(path, "file"), "required key is missing (a .npy file, relative to the scene file)");
        r.file = stringValue(*file, child(path, "file"));
        if (r.file.empty()) fail(child(path, "file"), "must not be empty");
        if (const json* v = find(d, "scale"))
            r.scale = float(atLeast(number(*v, child(path, "scale")), 0.0, child(path, "scale")));
    } else {
        fail(child(path, "kind"),
             "unknown density kind " + excerpt(kind) + " (expected uniform, core, veins, shell or npy)");
    }
    return r;
}

// What "preset" / "size_mm" ask for; applied once the mesh (and so its size) is known.
struct PresetRequest {
    const MaterialPreset* preset = nullptr;
    double sizeMm = kDefaultPresetSizeMm;
};

void readMaterial(const json& m, Material& material, DensityRequest& density, PresetRequest& preset) {
    const std::string path = "material";
    checkKeys(m, path,
              {"sigma_s", "sigma_a", "transmittance", "g", "ior", "colour", "specular", "shininess", "density", "calibration",
               "radiance_scale", "preset", "size_mm"});
    if (const json* v = find(m, "preset")) {
        const std::string name = stringValue(*v, "material.preset");
        preset.preset = findMaterialPreset(name);
        if (!preset.preset)
            fail("material.preset", "unknown preset " + excerpt(name) + " (known: " + materialPresetNames() + ")");
        for (const char* key : {"sigma_s", "sigma_a", "g"})
            if (find(m, key)) fail(child(path, key), "cannot be combined with material.preset (the preset sets it)");
    }
    if (const json* v = find(m, "size_mm")) {
        if (!preset.preset) fail("material.size_mm", "only with material.preset");
        double size = number(*v, "material.size_mm");
        if (!(size >= kMinPresetSizeMm && size <= kMaxPresetSizeMm))
            fail("material.size_mm", "must be in [0.01, 1e6] millimetres, got " + show(size));
        preset.sizeMm = size;
    }
    if (const json* v = find(m, "sigma_s")) material.sigmaS = nonNegativeRgb(*v, "material.sigma_s");
    if (const json* v = find(m, "sigma_a")) material.sigmaA = nonNegativeRgb(*v, "material.sigma_a");
    if (const json* v = find(m, "transmittance")) {
        double t = number(*v, "material.transmittance");
        if (t < 0.0 || t > 1.0) fail("material.transmittance", "must be in [0, 1], got " + show(t));
        material.transmittance = float(t);
    }
    if (const json* v = find(m, "g")) {
        double g = number(*v, "material.g");
        if (g < -1.0 || g > 1.0) fail("material.g", "must be in [-1, 1], got " + show(g));
        if (g != 0.0)
            fail("material.g",
                 "only g = 0 (isotropic scattering, as in the paper) is implemented, got " + show(g));
        material.g = 0.0f;
    }
    if (const json* v = find(m, "ior")) {
        double eta = number(*v, "material.ior");
        if (!(eta >= 1.0 && eta <= 3.0)) fail("material.ior", "must be in [1, 3] (1 = index matched), got " + show(eta));
        material.ior = float(eta);
    }
    if (const json* v = find(m, "colour")) material.colour = nonNegativeVec3(*v, "material.colour");
    if (const json* v = find(m, "specular"))
        material.specular = atLeast(number(*v, "material.specular"), 0.0, "material.specular");
    if (const json* v = find(m, "shininess"))
        material.shininess = above(number(*v, "material.shininess"), 0.0, "material.shininess");
    if (const json* v = find(m, "density")) density = readDensity(*v, "material.density");
    if (const json* v = find(m, "calibration")) {
        std::string c = stringValue(*v, "material.calibration");
        if (c == "paper") material.calibration = Calibration::Paper;
        else if (c == "paper_scaled") material.calibration = Calibration::PaperScaled;
        else if (c == "diffusion") material.calibration = Calibration::Diffusion;
        else fail("material.calibration", "unknown calibration " + excerpt(c) + " (expected paper, paper_scaled or diffusion)");
    }
    if (const json* v = find(m, "radiance_scale")) {
        double k = number(*v, "material.radiance_scale");
        if (!(k > 0.0) || k > 1e6)
            fail("material.radiance_scale", "must be in (0, 1e6] (it replaces the calibration's radiance scale), got " + show(k));
        material.radianceScaleOverride = float(k);
    }
}

// One light object at `path` ("light" or "lights[i]"), starting from `light`'s values.
void readLight(const json& l, const std::string& path, Light& light) {
    checkKeys(l, path, {"type", "direction", "position", "colour", "intensity", "angle_degrees", "soft_degrees"});
    if (const json* v = find(l, "type")) {
        std::string type = stringValue(*v, child(path, "type"));
        if (type == "directional") light.type = LightType::Directional;
        else if (type == "point") light.type = LightType::Point;
        else if (type == "spot") light.type = LightType::Spot;
        else fail(child(path, "type"), "unknown light type " + excerpt(type) + " (expected directional, point or spot)");
    }
    const bool directional = light.type == LightType::Directional;
    if (const json* v = find(l, "direction")) {
        glm::vec3 d = vec3(*v, child(path, "direction"));
        float len = glm::length(d);
        if (!(len > 0.0f) || !std::isfinite(len))
            fail(child(path, "direction"), directional ? "must be nonzero (the way the light travels)" : "must be nonzero (the way the spot points)");
        light.direction = d / len;
    }
    if (const json* v = find(l, "position")) {
        if (directional) fail(child(path, "position"), "a directional light has no position (use \"type\": \"point\" or \"spot\")");
        light.position = vec3(*v, child(path, "position"));
    } else if (!directional) {
        fail(child(path, "position"), std::string("required for a ") + lightTypeName(light.type) + " light");
    }
    if (light.type == LightType::Point && find(l, "direction"))
        fail(child(path, "direction"), "a point light shines every way (use \"type\": \"spot\" for a cone)");
    if (light.type != LightType::Spot)
        for (const char* key : {"angle_degrees", "soft_degrees"})
            if (find(l, key)) fail(child(path, key), "only a spot light has a cone");
    if (light.type == LightType::Spot) {
        if (!find(l, "direction")) fail(child(path, "direction"), "required for a spot light (the way it points)");
        if (const json* v = find(l, "angle_degrees")) {
            double a = number(*v, child(path, "angle_degrees"));
            if (!(a > 0.0 && a <= 90.0)) fail(child(path, "angle_degrees"), "must be in (0, 90], got " + show(a));
            light.spotAngleDegrees = float(a);
        }
        if (const json* v = find(l, "soft_degrees")) {
            double soft = number(*v, child(path, "soft_degrees"));
            if (!(soft >= 0.0 && soft <= light.spotAngleDegrees))
                fail(child(path, "soft_degrees"), "must be in [0, angle_degrees = " + show(light.spotAngleDegrees) + "], got " + show(soft));
            light.spotSoftDegrees = float(soft);
        } else {
            light.spotSoftDegrees = std::min(light.spotSoftDegrees, light.spotAngleDegrees);
        }
    }
    if (const json* v = find(l, "colour")) light.colour = nonNegativeVec3(*v, child(path, "colour"));
    if (const json* v = find(l, "intensity"))
        light.intensity = atLeast(number(*v, child(path, "intensity")), 0.0, child(path, "intensity"));
}

// "propagation": which step map (docs/scene-format.md).
void readPropagation(const json& p, PropagationSettings& settings) {
    checkKeys(p, "propagation", {"method", "temperature", "clusters", "tolerance", "max_cycles", "unscattered", "single_scattering",
                                 "directional_exit"});
    if (const json* v = find(p, "method")) {
        std::string method = stringValue(*v, "propagation.method");
        if (method == "exact") settings.method = PropagationMethod::Exact;
        else if (method == "softmin") settings.method = PropagationMethod::Softmin;
        else if (method == "multi") settings.method = PropagationMethod::Multi;
        else if (method == "fluence") settings.method = PropagationMethod::Fluence;
        else fail("propagation.method", "unknown method " + excerpt(method) + " (expected exact, softmin, multi or fluence)");
    }
    if (const json* c = find(p, "clusters")) {
        if (settings.method != PropagationMethod::Multi) fail("propagation.clusters", "only for method \"multi\"");
        int k = integer(*c, "propagation.clusters");
        if (k < 1 || k > kMaxSourceClusters)
            fail("propagation.clusters", "must be in [1, " + std::to_string(kMaxSourceClusters) + "], got " + std::to_string(k));
        settings.clusters = k;
    }
    if (const json* v = find(p, "tolerance")) {
        if (settings.method != PropagationMethod::Fluence) fail("propagation.tolerance", "only for method \"fluence\"");
        double tol = number(*v, "propagation.tolerance");
        if (!(tol >= 1e-7 && tol <= 0.5)) fail("propagation.tolerance", "must be in [1e-7, 0.5], got " + show(tol));
        settings.tolerance = float(tol);
    }
    if (const json* v = find(p, "max_cycles")) {
        if (settings.method != PropagationMethod::Fluence) fail("propagation.max_cycles", "only for method \"fluence\"");
        int k = integer(*v, "propagation.max_cycles");
        if (k < 1 || k > 1000) fail("propagation.max_cycles", "must be in [1, 1000], got " + std::to_string(k));
        settings.maxCycles = k;
    }
    const std::pair<const char*, bool*> terms[] = {{"unscattered", &settings.unscattered},
                                                   {"single_scattering", &settings.singleScattering},
                                                   {"directional_exit", &settings.directionalExit}};
    for (const auto& [key, flag] : terms)
        if (const json* v = find(p, key)) {
            const std::string path = std::string("propagation.") + key;
            if (settings.method != PropagationMethod::Fluence) fail(path, "only for method \"fluence\"");
            *flag = boolean(*v, path);
        }
    const json* t = find(p, "temperature");
    if (settings.method == PropagationMethod::Softmin && !t)
        fail("propagation.temperature", "required for method \"softmin\" (0 is the exact method)");
    if (t) {
        if (settings.method != PropagationMethod::Softmin)
            fail("propagation.temperature", "only for method \"softmin\"");
        double tau = number(*t, "propagation.temperature");
        if (!(tau >= 0.0 && tau <= kMaxSoftminTemperature))
            fail("propagation.temperature", "must be in [0, " + show(kMaxSoftminTemperature) + "], got " + show(tau));
        settings.temperature = float(tau);
    }
}

// "technique": a name, or an object with the name and the technique's options (docs/scene-format.md).
void readTechnique(const json& v, TechniqueSettings& settings) {
    const json* name = &v;
    if (v.is_object()) {
        checkKeys(v, "technique", {"name", "map_size", "taps", "transmittance"});
        name = find(v, "name");
        if (!name) fail("technique.name", std::string("required key is missing (") + kTechniqueNames + ")");
    }
    const std::string path = v.is_object() ? "technique.name" : "technique";
    const std::string s = stringValue(*name, path);
    if (!parseTechnique(s, settings.kind))
        fail(path, "unknown technique " + excerpt(s) + " (expected " + kTechniqueNames + ")");
    if (const json* m = v.is_object() ? find(v, "map_size") : nullptr) {
        if (settings.voxel()) fail("technique.map_size", "only for technique \"thickness\" or \"screen-space\"");
        const int size = integer(*m, "technique.map_size");
        if (size < kMinThicknessMap || size > kMaxThicknessMap)
            fail("technique.map_size", "must be in [" + std::to_string(kMinThicknessMap) + ", " + std::to_string(kMaxThicknessMap) +
                                           "], got " + std::to_string(size));
        settings.mapSize = size;
    }
    if (const json* t = v.is_object() ? find(v, "taps") : nullptr) {
        if (!settings.screenSpace()) fail("technique.taps", "only for technique \"screen-space\"");
        const int taps = integer(*t, "technique.taps");
        if (taps < kMinScreenSpaceTaps || taps > kMaxScreenSpaceTaps || taps % 2 == 0)
            fail("technique.taps", "must be odd and in [" + std::to_string(kMinScreenSpaceTaps) + ", " +
                                       std::to_string(kMaxScreenSpaceTaps) + "], got " + std::to_string(taps));
        settings.taps = taps;
    }
    if (const json* t = v.is_object() ? find(v, "transmittance") : nullptr) {
        if (!settings.screenSpace()) fail("technique.transmittance", "only for technique \"screen-space\"");
        settings.transmittance = boolean(*t, "technique.transmittance");
    }
}

// "lights": a list of 1 to STEPMAP_MAX_LIGHTS light objects, each starting from the defaults.
void readLights(const json& list, Scene& scene) {
    if (!list.is_array()) fail("lights", std::string("expected a list of lights, got ") + list.type_name());
    if (list.empty()) fail("lights", "must hold at least one light");
    if (list.size() > kMaxSceneLights)
        fail("lights", "at most " + std::to_string(kMaxSceneLights) + " lights, got " + std::to_string(list.size()));
    std::vector<Light> lights;
    for (size_t i = 0; i < list.size(); ++i) {
        Light light = sceneFileDefaults().light;
        readLight(list[i], element("lights", i), light);
        lights.push_back(light);
    }
    scene.light = lights[0];
    scene.moreLights.assign(lights.begin() + 1, lights.end());
}

void readCamera(const json& c, Camera& camera) {
    checkKeys(c, "camera", {"position", "target", "up", "fov_y_degrees", "near", "far"});
    if (const json* v = find(c, "position")) camera.position = vec3(*v, "camera.position");
    if (const json* v = find(c, "target")) camera.target = vec3(*v, "camera.target");
    if (const json* v = find(c, "up")) camera.up = vec3(*v, "camera.up");
    if (const json* v = find(c, "fov_y_degrees")) {
        double fov = number(*v, "camera.fov_y_degrees");
        if (!(fov > 0.0 && fov < 180.0))
            fail("camera.fov_y_degrees", "must be in (0, 180), got " + show(fov));
        camera.fovYDegrees = float(fov);
    }
    if (const json* v = find(c, "near"))
        camera.nearPlane = above(number(*v, "camera.near"), 0.0, "camera.near");
    if (const json* v = find(c, "far")) camera.farPlane = float(number(*v, "camera.far"));
    if (!(camera.farPlane > camera.nearPlane))
        fail("camera.far", "must be greater than camera.near (" + show(camera.nearPlane) + "), got " +
                               show(camera.farPlane));
    // A float depth buffer keeps no precision past this ratio: the whole object would sit at one depth.
    if (!(double(camera.farPlane) <= double(camera.nearPlane) * kMaxFarOverNear))
        fail("camera.far", "must be at most camera.near x " + show(kMaxFarOverNear) + " (" + show(double(camera.nearPlane) * kMaxFarOverNear) +
                               "), got " + show(camera.farPlane));

    const glm::vec3 forward = camera.target - camera.position;
    if (glm::length(forward) <= 0.0f) fail("camera.target", "must differ from camera.position");
    if (glm::length(camera.up) <= 0.0f) fail("camera.up", "must be nonzero");
    if (glm::length(glm::cross(glm::normalize(forward), glm::normalize(camera.up))) < 1e-4f)
        fail("camera.up", "is parallel to the view direction (target - position)");
}

void readTransform(const json& t, Transform& transform) {
    checkKeys(t, "transform", {"translation", "rotation_degrees", "scale"});
    if (const json* v = find(t, "translation")) transform.translation = vec3(*v, "transform.translation");
    if (const json* v = find(t, "rotation_degrees"))
        transform.rotationDegrees = vec3(*v, "transform.rotation_degrees");
    if (const json* v = find(t, "scale")) {
        double scale = number(*v, "transform.scale");
        if (!(scale >= kMinScale && scale <= kMaxScale))
            fail("transform.scale", "must be in [" + show(kMinScale) + ", " + show(kMaxScale) + "], got " + show(scale));
        transform.scale = float(scale);
    }
}

// What the "deform" object asks for; an animation given by name is looked up once the mesh is loaded.
struct DeformRequest {
    DeformSettings settings;
    std::string animationName; // non-empty: "animation" was a name
    bool speedGiven = false;
};

DeformRequest readDeform(const json& d) {
    const std::string path = "deform";
    if (!d.is_object()) fail(path, std::string("expected an object, got ") + d.type_name());
    const json* kindValue = find(d, "kind");
    if (!kindValue)
        fail(child(path, "kind"), "required key is missing (\"none\", \"twist\", \"bend\", \"breathe\" or \"animation\")");
    DeformRequest r;
    const std::string kind = stringValue(*kindValue, child(path, "kind"));
    if (!parseDeformKind(kind, r.settings.kind))
        fail(child(path, "kind"), "unknown deformer " + excerpt(kind) + " (expected none, twist, bend, breathe or animation)");
    if (r.settings.kind == DeformKind::Animation)
        checkKeys(d, path, {"kind", "animation", "speed"});
    else
        checkKeys(d, path, {"kind", "amplitude", "speed", "axis"});
    if (const json* v = find(d, "amplitude")) {
        double a = number(*v, child(path, "amplitude"));
        r.settings.amplitude = std::fabs(a) <= 1e30 ? float(a) : std::copysign(1e30f, float(a)); // checkDeformRanges says it is too large
    } else if (r.settings.kind == DeformKind::Breathe) {
        r.settings.amplitude = 0.05f;
    }
    if (const json* v = find(d, "speed")) {
        double sp = number(*v, child(path, "speed"));
        r.settings.speed = std::fabs(sp) <= 1e30 ? float(sp) : std::copysign(1e30f, float(sp));
        r.speedGiven = true;
    }
    if (r.settings.kind == DeformKind::Animation && !r.speedGiven) r.settings.speed = 1.0f;
    if (const json* v = find(d, "axis")) {
        std::string axis = stringValue(*v, child(path, "axis"));
        if (axis == "x") r.settings.axis = 0;
        else if (axis == "y") r.settings.axis = 1;
        else if (axis == "z") r.settings.axis = 2;
        else fail(child(path, "axis"), "expected \"x\", \"y\" or \"z\", got " + excerpt(axis));
    }
    if (const json* v = find(d, "animation")) {
        if (v->is_string() && v->get<std::string>() == "all") {
            r.settings.animation = kAllAnimations;
        } else if (v->is_string()) {
            r.animationName = v->get<std::string>();
            if (r.animationName.empty()) fail(child(path, "animation"), "must not be empty");
        } else {
            int index = integer(*v, child(path, "animation"));
            if (index < 0) fail(child(path, "animation"), "must be >= 0, got " + std::to_string(index));
            r.settings.animation = index;
        }
    }
    // The ranges the command line checks too, with the same messages.
    if (Status ok = checkDeformRanges(r.settings); !ok) throw SceneFailure{"deform." + ok.error().message};
    return r;
}

// nlohmann keeps the last of two equal keys; a scene with both is almost surely a mistake, so a
// parser callback records the first duplicate with its path.
struct DuplicateKeyFinder {
    struct Frame {
        std::set<std::string> keys;
        std::string current;
    };
    std::vector<Frame> frames;
    std::string duplicate; // path of the first duplicate key

    bool operator()(int, json::parse_event_t event, json& parsed) {
        switch (event) {
        case json::parse_event_t::object_start:
            frames.emplace_back();
            break;
        case json::parse_event_t::object_end:
            if (!frames.empty()) frames.pop_back();
            break;
        case json::parse_event_t::key:
            if (!frames.empty() && parsed.is_string()) {
                Frame& f = frames.back();
                f.current = parsed.get<std::string>();
                if (!f.keys.insert(f.current).second && duplicate.empty()) {
                    for (const Frame& outer : frames)
                        duplicate = child(duplicate, outer.current.size() <= limits::kExcerptBytes ? outer.current : excerpt(outer.current));
                }
            }
            break;
        default:
            break;
        }
        return true;
    }
};

Scene readScene(const json& root, const std::filesystem::path& baseDir) {
    checkKeys(root, "",
              {"mesh", "normalise", "transform", "material", "light", "lights", "propagation", "camera", "resolution", "image",
               "cutoff", "background", "deform", "time", "technique"});
    const json* meshValue = find(root, "mesh");
    if (!meshValue)
        fail("mesh", "required key is missing (\"procedural:torus\" or a path to a .glb/.gltf file)");
    const std::string source = stringValue(*meshValue, "mesh");
    if (source.empty()) fail("mesh", "must not be empty");
    const bool procedural = source.rfind("procedural:", 0) == 0;
    std::optional<bool> normalise;
    if (const json* v = find(root, "normalise")) normalise = boolean(*v, "normalise");

    // Every key not given keeps the built-in default scene's value.
    Scene scene = sceneFileDefaults();
    DensityRequest density;
    if (const json* v = find(root, "transform")) readTransform(*v, scene.transform);
    PresetRequest preset;
    if (const json* v = find(root, "material")) readMaterial(*v, scene.material, density, preset);
    if (find(root, "light") && find(root, "lights"))
        fail("lights", "give either \"light\" (one light) or \"lights\" (a list), not both");
    if (const json* v = find(root, "light")) readLight(*v, "light", scene.light);
    if (const json* v = find(root, "lights")) readLights(*v, scene);
    if (const json* v = find(root, "camera")) readCamera(*v, scene.camera);
    if (const json* v = find(root, "resolution")) {
        int n = integer(*v, "resolution");
        if (n < 2 || n > 1024) fail("resolution", "must be in [2, 1024], got " + std::to_string(n));
        scene.resolution = n;
    }
    if (const json* v = find(root, "image")) {
        checkKeys(*v, "image", {"width", "height"});
        for (int axis = 0; axis < 2; ++axis) {
            const char* key = axis == 0 ? "width" : "height";
            if (const json* s = find(*v, key)) {
                int size = integer(*s, child("image", key));
                if (size <= 0 || size > 16384)
                    fail(child("image", key), "must be in [1, 16384], got " + std::to_string(size));
                scene.imageSize[axis] = size;
            }
        }
    }
    if (const json* v = find(root, "cutoff")) {
        double c = number(*v, "cutoff");
        if (c < 0.0 || c >= 1.0) fail("cutoff", "must be in [0, 1) (0 turns the cutoff off), got " + show(c));
        scene.propagation.cutoffRadiance = float(c);
    }
    if (const json* v = find(root, "propagation")) readPropagation(*v, scene.propagation);
    if (const json* v = find(root, "technique")) readTechnique(*v, scene.technique);
    if (const json* v = find(root, "background")) scene.background = nonNegativeVec3(*v, "background");
    DeformRequest deform;
    if (const json* v = find(root, "deform")) deform = readDeform(*v);
    if (const json* v = find(root, "time")) scene.time = number(*v, "time");

    // The mesh last: everything cheap to check has been checked.
    Expected<Mesh> mesh = loadMeshSource(source, baseDir);
    if (!mesh) fail("mesh", mesh.error().message);
    scene.mesh = std::move(mesh).value();
    if (normalise.value_or(!procedural)) normaliseMesh(scene.mesh);
    if (preset.preset)
        if (Status ok = applyMaterialPreset(*preset.preset, preset.sizeMm, scene.mesh, scene.transform.scale, scene.material); !ok)
            fail("material.preset", ok.error().message);
    if (procedural) {
        scene.meshSource = source;
    } else {
        scene.meshSource = resolveMeshPath(source, baseDir).string();
    }

    if (!deform.animationName.empty()) {
        const MeshAnimation* anim = scene.mesh.animation.get();
        std::string known;
        bool found = false;
        for (size_t i = 0; anim && i < anim->animations.size(); ++i) {
            known += (known.empty() ? "" : ", ") + excerpt(anim->animations[i].name);
            if (!found && anim->animations[i].name == deform.animationName) {
                deform.settings.animation = int(i);
                found = true;
            }
        }
        if (!found)
            fail("deform.animation", "the mesh has no animation named " + excerpt(deform.animationName) + " (it has: " +
                                         (known.empty() ? std::string("none") : known) + ")");
    }
    if (Status ok = checkObjectInView(scene); !ok) fail("camera", ok.error().message);
    if (Status ok = checkDeform(deform.settings, scene.mesh); !ok)
        fail(deform.settings.kind == DeformKind::Animation ? "deform.animation" : "deform", ok.error().message);
    scene.deform = deform.settings;

    const Bounds box = scene.mesh.bounds();
    switch (density.kind) {
    case DensityRequest::Kind::Uniform:
        scene.material.density = {};
        break;
    case DensityRequest::Kind::Core:
        scene.material.density = bakeCoreDensity(box, density.samples, density.core);
        break;
    case DensityRequest::Kind::Veins:
        scene.material.density = bakeVeinDensity(box, density.samples, density.veins);
        break;
    case DensityRequest::Kind::Shell:
        scene.material.density = bakeShellDensity(scene.mesh, density.samples, density.shell);
        break;
    case DensityRequest::Kind::Npy: {
        Expected<NpyVolume> volume = readNpyVolume(resolveMeshPath(density.file, baseDir));
        if (!volume) fail("material.density.file", volume.error().message);
        scene.material.density = densityFromVolume(box, std::move(volume).value(), density.scale);
        break;
    }
    }
    return scene;
}

} // namespace

Expected<Scene> parseScene(const std::string& jsonText, const std::string& sourceName,
                           const std::filesystem::path& baseDir) {
    if (Status s = checkJsonNesting(jsonText, limits::kJsonDepth); !s) return makeError(sourceName + ": " + s.error().message);
    DuplicateKeyFinder duplicates;
    json root;
    try {
        root =
            json::parse(jsonText, std::ref(duplicates), /*allow_exceptions=*/true, /*ignore_comments=*/true);
    } catch (const json::exception& e) {
        // parse_error, or out_of_range.406 for a number that overflows a double (1e999).
        // Drop nlohmann's "[json.exception.parse_error.101] " prefix; keep "line L, column C: ...".
        std::string what = e.what();
        size_t bracket = what.find("] ");
        if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
            what = what.substr(bracket + 2);
        return makeError(sourceName + ": not valid JSON: " + what);
    }
    if (!duplicates.duplicate.empty())
        return makeError(sourceName + ": " + duplicates.duplicate + ": duplicate key");
    try {
        return readScene(root, baseDir);
    } catch (const SceneFailure& failure) {
        return makeError(sourceName + ": " + failure.message);
    }
}

Expected<Scene> loadSceneFile(const std::filesystem::path& path) {
    const std::string name = path.native().size() <= 256 ? path.string() : excerpt(path.string(), 256);
    Expected<std::vector<unsigned char>> bytes = readRegularFile(path, limits::kSceneFileBytes, "scene file");
    if (!bytes) {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) return makeError(name + ": is a folder, not a scene file");
        return bytes.error();
    }
    return parseScene(std::string(bytes->begin(), bytes->end()), name, path.parent_path());
}

} // namespace stepmap
