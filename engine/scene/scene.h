// A scene: one mesh, its transform, material, light, camera and render settings.
// The JSON format is documented in docs/scene-format.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "core/material.h"
#include "core/mesh.h"
#include "core/technique.h"
#include "scene/animation.h"

namespace stepmap {

struct Camera {
    glm::vec3 position{0.0f, 0.0f, 2.2f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovYDegrees = 40.0f;
    float nearPlane = 0.01f;
    float farPlane = 100.0f;
    // Where the image's centre moves, in normalised device units (x right, y down; 1 = half the
    // image): a shift of the lens, so the view is the same, framed off-centre. The viewer sets it
    // to centre the object in the part of the window its panel leaves free; scenes keep 0.
    glm::vec2 imageShift{0.0f};
    glm::mat4 view() const;
    glm::mat4 projection(float aspect) const; // Vulkan clip space (y down, depth 0..1), imageShift applied
    bool operator==(const Camera&) const = default;
};

// Object-to-world: scale, then rotate (degrees about x, then y, then z), then translate.
struct Transform {
    glm::vec3 translation{0.0f};
    glm::vec3 rotationDegrees{0.0f};
    float scale = 1.0f;
    glm::mat4 matrix() const;
};

// The most lights a scene may have (shaders/shared/light_shared.h: STEPMAP_MAX_LIGHTS).
inline constexpr size_t kMaxSceneLights = 8;

struct Scene {
    std::string meshSource = "procedural:torus"; // "procedural:<name>" or a glTF path
    Mesh mesh;                                   // loaded, validated, welded
    Transform transform;
    Material material;
    Light light;                   // the first light (world space); the app moves this one
    std::vector<Light> moreLights; // the second and later lights of a "lights" list
    std::vector<Light> lights() const; // light, then moreLights: every light of the scene
    Camera camera;
    int resolution = 32; // N: voxels across the object's longest side
    glm::ivec2 imageSize{256, 256};
    PropagationSettings propagation;
    TechniqueSettings technique; // "technique": the voxel methods (default) or a baseline
    glm::vec3 background{0.02f, 0.02f, 0.025f};
    DeformSettings deform; // "deform" / "animation" keys: what moves the mesh (none: static)
    double time = 0.0;     // "time": seconds into the deformation of the frame rendered first
};

// Ranges shared by the scene file and the programs' options (docs/scene-format.md).
inline constexpr double kMaxFarOverNear = 1e7; // camera.far / camera.near
inline constexpr double kMinScale = 1e-6;      // transform.scale
inline constexpr double kMaxScale = 1e6;

// Whether some of the object's (transformed) bounding box lies between the camera's near and far
// planes along the view direction, and every corner's depth is finite: otherwise the image would
// be empty. The error says where the object lies.
Status checkObjectInView(const Scene& scene);

// The built-in default scene: a tilted, back-lit translucent torus whose rim glows where the
// light's path through it is short. Needs no files.
Scene defaultScene();

// What a scene file starts from before its keys are applied (docs/scene-format.md): an
// untransformed torus, marble-like material, light from behind, camera on +z.
Scene sceneFileDefaults();

// Parse a scene file. Unknown keys, wrong types, missing required fields and out-of-range values
// are errors naming the file and the key ("scene.json: material.sigma_s[1]: must be >= 0").
// Relative mesh paths are resolved against the scene file's folder. Loads the mesh.
Expected<Scene> loadSceneFile(const std::filesystem::path& path);
Expected<Scene> parseScene(const std::string& jsonText, const std::string& sourceName,
                           const std::filesystem::path& baseDir);

// A mesh by source string: "procedural:sphere|torus|plate|box" or a .glb/.gltf path.
Expected<Mesh> loadMeshSource(const std::string& source, const std::filesystem::path& baseDir);

// The file a (non-procedural) mesh source names: a relative path is taken from baseDir, and the
// result is lexically normalised. parseScene stores this in Scene::meshSource for glTF meshes.
std::filesystem::path resolveMeshPath(const std::string& source, const std::filesystem::path& baseDir);

} // namespace stepmap
