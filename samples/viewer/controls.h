// What the user controls, independent of the window system: the orbit camera, the light, the panel's
// settings, and the keyboard and mouse actions that change them. The GLFW callbacks and --script
// replays both go through handleKey / handleDrag / handleScroll, so scripted runs test the same code.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "motion.h"
#include "render/auto_res.h"
#include "render/image_look.h"
#include "scene/density.h"
#include "scene/scene.h"

namespace stepmap::viewer {

struct OrbitCamera {
    glm::vec3 target{0.0f};
    float yawDegrees = 0.0f;   // about the vertical axis; 0 = camera on +z
    float pitchDegrees = 0.0f; // up from the horizontal, within (-89, 89)
    float distance = 2.0f;
    float fovYDegrees = 40.0f;
    static OrbitCamera fromCamera(const Camera& camera);
    Camera camera() const;
    void orbit(float dxPixels, float dyPixels);
    void zoom(float steps); // positive: closer
};

// The light's direction as the angles of the way towards the light (azimuth about the vertical axis,
// elevation above the horizontal), so a drag moves the light like a lamp on a sphere.
struct LightControl {
    float azimuthDegrees = 0.0f;
    float elevationDegrees = 0.0f;
    static LightControl fromDirection(glm::vec3 travel);
    glm::vec3 direction() const; // the way the light travels, unit length
    void drag(float dxPixels, float dyPixels);
};

// One light as the viewer edits it. Its place is given as the way towards it from the object's
// centre (angles, what a drag moves) and, for a point or spot light, its distance; a spot light is
// aimed at the centre. orbit: the moving light, turning about the vertical axis while the motion runs.
struct LightEdit {
    LightType type = LightType::Directional;
    LightControl angles;
    float distance = 2.5f; // point and spot, world units from the object's centre
    glm::vec3 colour{1.0f};
    float intensity = 1.0f;
    float spotAngleDegrees = 30.0f;
    float spotSoftDegrees = 5.0f;
    bool orbit = false;
    static LightEdit fromLight(const Light& light, glm::vec3 centre);
    Light light(glm::vec3 centre) const;
    // Changes the type keeping the irradiance at the centre (a point light's intensity is per d^2).
    void setType(LightType type);
    bool operator==(const LightEdit&) const = default;
};
bool parseLightType(const std::string& name, LightType& type);

// The medium's density field as the viewer edits it; SceneFile keeps the scene file's own field.
// Shell is skin over flesh by depth below the rest-pose surface; Npy a volume read from a .npy file
// (loaded when chosen, by the script command or the panel, so a bad file is refused there).
enum class DensityKind { Uniform, Core, Veins, Shell, Npy, SceneFile };
const char* densityKindName(DensityKind kind);
struct DensityEdit {
    DensityKind kind = DensityKind::Uniform;
    CoreDensity core;
    VeinDensity veins;
    ShellDensity shell;
    int samples = 32;      // core and veins (the scene format's default)
    int shellSamples = 64; // shell (the scene format's default for it)
    std::string npyPath;   // the file the volume came from ("" until one is loaded)
    std::shared_ptr<const NpyVolume> npy; // the loaded volume (a new load is a new pointer)
    float npyScale = 1.0f; // every value multiplied by this (>= 0)
    bool operator==(const DensityEdit& o) const;
};
// Reads the .npy file at `path` into `edit` (npyPath, npy) without changing its kind; an error
// starts with the file's name and says what is wrong, and leaves `edit` as it was.
Status loadNpyDensity(DensityEdit& edit, const std::string& path);
// The field for `mesh` (its bounds, and its rest-pose surface for a shell); SceneFile gives
// `sceneField`, Uniform (and Npy with no volume loaded) an empty field.
DensityField bakeDensity(const DensityEdit& edit, const Mesh& mesh, const DensityField& sceneField);

// The propagation variants the viewer offers, in the order the panel and the T key show them (a new
// variant is one more entry here).
struct PropagationChoice {
    PropagationMethod method;
    const char* label;
};
const std::vector<PropagationChoice>& propagationChoices();
bool parseCalibration(const std::string& name, Calibration& calibration);

enum class DebugView { None, VoxelPoints, VoxelBoxes, StepMapSlice, SurfaceVoxels };
const char* debugViewName(DebugView view);

struct Settings {
    int model = 0;
    int resolution = 32;
    bool rgb = false; // per-channel sigma_s / sigma_a; else grey (the .x values)
    glm::vec3 sigmaS{140.0f};
    glm::vec3 sigmaA{4.0f};
    float transmittance = 0.5f;
    glm::vec3 colour{1.0f, 0.9f, 0.75f};
    Calibration calibration = Calibration::Paper;
    DensityEdit density;
    PropagationMethod propagation = PropagationMethod::Exact;
    Technique technique = Technique::Voxel; // --technique, or the scene file's (a baseline runs no voxel pass)
    float temperature = 0.05f; // soft-min tau
    int clusters = 4;          // several step maps: source clusters of one light (1 to kMaxSourceClusters)
    std::vector<LightEdit> lights = {LightEdit{}};
    int selectedLight = 0; // what a light drag, L and the panel's light controls change
    float orbitDegreesPerSecond = 45.0f;
    MotionSettings motion;
    bool paused = false;
    bool cpuReference = false;
    int vertexLighting = 0; // RenderOptions::vertexLighting: 0 per pixel, 1 per vertex, -1 chosen
    int litMesh = 0;        // RenderOptions::litMesh: 0 the mesh's triangles, 1 simplified, -1 chosen
    int drawMesh = 0;       // RenderOptions::drawMesh: 0 the mesh's triangles, 1 simplified levels, -1 chosen
    DebugView debugView = DebugView::None;
    bool radianceOnly = false;
    int sliceAxis = 2;          // step map slice: 0 x, 1 y, 2 z
    float slicePosition = 0.5f; // 0..1 across the grid
    bool vsync = true;
    bool showPanel = true;
    // The display look the draw applies (Renderer::setDisplayLook): exposure in EV and the tone map.
    float exposureEv = 0.0f;
    Tonemap tonemap = Tonemap::None;
    // Auto exposure: exposureEv is chosen from the object's pixels at the start and whenever the
    // model changes (and when the panel asks again).
    bool autoExposure = false;
};

struct ViewerState {
    Settings settings;
    int modelCount = 1; // for the M key
    OrbitCamera camera;
    OrbitCamera homeCamera; // what R resets to
    std::vector<LightEdit> homeLights;
    // --res auto / --budget-ms: what the A key (and the start) asks for, and why the last choice chose.
    ResolutionRequest autoRequest;
    bool chooseResolution = false; // one-shot: choose N before the next frame
    std::string resolutionReason;
    // One-shot requests, cleared by whoever serves them.
    bool quit = false;
    bool screenshot = false;
    bool step = false;
    bool measureExposure = false; // choose settings.exposureEv from the next frame (auto exposure)
    glm::ivec2 resize{0}; // a scripted window resize (windowed mode), 0 = none
    int minimiseMs = 0;   // a scripted minimise (windowed mode): for this many milliseconds, 0 = none
    int devices = 0;      // a device count asked for (script, panel): this many from now on, 0 = as they are
    // The panel's .npy path field and the last load's error ("" when it loaded).
    std::string npyInput, npyError;
    // Camera::imageShift of the frames shown: the window sets it from where the panel is
    // (framingShift), so the object is centred in the part of the window the panel leaves free.
    // Headless runs have no panel and keep 0.
    glm::vec2 imageShift{0.0f};
};

// The camera the frames are drawn with: the orbit camera, its image shifted by state.imageShift.
Camera shownCamera(const ViewerState& state);

// The x of Camera::imageShift that moves the image's centre (where the camera looks: the object)
// to the middle of the wider of the two parts of the view beside a panel spanning panelLeft to
// panelRight, all in window pixels (the view is the image's place in the window: viewLeft,
// viewWidth). 0 when the panel is hidden (right <= left) or beside the view.
float framingShift(float panelLeft, float panelRight, float viewLeft, float viewWidth);

// Keys are upper-case ASCII, ' ' (space), '\t' (tab), 27 (escape).
void handleKey(ViewerState& state, int key);
void handleDrag(ViewerState& state, float dxPixels, float dyPixels, bool moveLight);
void handleScroll(ViewerState& state, float steps);
LightEdit& selectedLight(Settings& settings);

// A setting changed by name, as a script's "light intensity 2" or "calibration diffusion": the
// verb, a word and numbers, checked when the script is read (bad values are refused there).
struct Command {
    std::string verb, word;     // "light", "intensity"
    std::vector<float> numbers; // its values
    std::string path;           // density npy: the file, as written
    std::shared_ptr<const NpyVolume> volume; // density npy: the file's volume, read by parseCommand
};
// Reads "VERB ARGS..." (controls.h lists them); an error says what is wrong with it.
Expected<Command> parseCommand(const std::string& text);
// Applies a command read by parseCommand (or made by hand: a density npy with a path and no
// volume reads the file). Refuses what depends on the state: removing the last light, selecting
// one that does not exist, an eighth-plus-one light, "density npy" with no path when no volume was
// loaded, a .npy file that cannot be read as a density volume.
Status applyCommand(ViewerState& state, const Command& command);

struct ScriptAction {
    enum class Kind { Drag, LightDrag, Scroll, Key, Resize, Minimise, Command };
    int frame = 0;
    Kind kind = Kind::Key;
    float x = 0.0f, y = 0.0f;
    int key = 0;
    Command command;
    std::string text; // the command as written, for messages
};

// "FRAME:ACTION;..." with actions "drag DX DY", "lightdrag DX DY", "scroll STEPS", "key K" (K one
// character, or space, tab, esc, period), "resize W H" (the window; ignored headless), "minimise
// MS" (the window minimised for MS milliseconds, then restored; ignored headless), and the
// commands of parseCommand:
//   light add directional|point|spot, light remove, light select I (1-based), light type T,
//   light intensity X, light colour R G B, light angles AZIMUTH ELEVATION (degrees, the way towards
//   the light), light direction X Y Z (the way it travels), light position X Y Z (from the object's
//   centre), light distance D, light cone ANGLE SOFT, light orbit on|off, orbit-speed DEG_PER_S,
//   propagation exact | propagation softmin TAU, calibration paper|paper_scaled|diffusion,
//   density uniform|core|veins|shell [KEY VALUE]... (the scene format's keys), density npy [PATH]
//   [[scale] S] (PATH: one word, read when the script is read; without it the volume loaded
//   last), rgb on|off,
//   sigma_s X [Y Z], sigma_a X [Y Z], transmittance T, colour R G B, res N | res auto, devices N
//   (the frames from now on rendered on N devices in turn, as --devices N: new devices and
//   renderers for the same scene).
// Errors name the part that is wrong.
Expected<std::vector<ScriptAction>> parseScript(const std::string& text);
// Apply the actions scheduled for `frame`. A command the state refuses is an error naming it.
Status applyScript(const std::vector<ScriptAction>& actions, int frame, ViewerState& state);

} // namespace stepmap::viewer
