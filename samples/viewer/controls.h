// What the user controls, independent of the window system: the orbit camera, the light, the panel's
// settings, and the keyboard and mouse actions that change them. The GLFW callbacks and --script
// replays both go through handleKey / handleDrag / handleScroll, so scripted runs test the same code.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "motion.h"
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
    MotionSettings motion;
    bool paused = false;
    bool cpuReference = false;
    DebugView debugView = DebugView::None;
    bool radianceOnly = false;
    int sliceAxis = 2;          // step map slice: 0 x, 1 y, 2 z
    float slicePosition = 0.5f; // 0..1 across the grid
    bool vsync = true;
    bool showPanel = true;
};

struct ViewerState {
    Settings settings;
    int modelCount = 1; // for the M key
    OrbitCamera camera;
    LightControl light;
    OrbitCamera homeCamera; // what R resets to
    LightControl homeLight;
    // One-shot requests, cleared by whoever serves them.
    bool quit = false;
    bool screenshot = false;
    bool step = false;
    glm::ivec2 resize{0}; // a scripted window resize (windowed mode), 0 = none
};

// Keys are upper-case ASCII, ' ' (space), '\t' (tab), 27 (escape).
void handleKey(ViewerState& state, int key);
void handleDrag(ViewerState& state, float dxPixels, float dyPixels, bool moveLight);
void handleScroll(ViewerState& state, float steps);

struct ScriptAction {
    enum class Kind { Drag, LightDrag, Scroll, Key, Resize };
    int frame = 0;
    Kind kind = Kind::Key;
    float x = 0.0f, y = 0.0f;
    int key = 0;
};

// "FRAME:ACTION;..." with actions "drag DX DY", "lightdrag DX DY", "scroll STEPS", "key K" (K one
// character, or space, tab, esc, period) and "resize W H" (the window; ignored headless). Errors
// name the part that is wrong.
Expected<std::vector<ScriptAction>> parseScript(const std::string& text);
// Apply the actions scheduled for `frame`.
void applyScript(const std::vector<ScriptAction>& actions, int frame, ViewerState& state);

} // namespace stepmap::viewer
