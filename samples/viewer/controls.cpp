#include "controls.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glm/gtc/constants.hpp>

#include "cli.h"

namespace stepmap::viewer {

namespace {

constexpr float kDegreesPerPixel = 0.3f;

glm::vec3 fromAngles(float azimuthDegrees, float elevationDegrees) {
    float az = glm::radians(azimuthDegrees), el = glm::radians(elevationDegrees);
    return {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
}

void anglesOf(glm::vec3 d, float& azimuthDegrees, float& elevationDegrees) {
    d = glm::normalize(d);
    elevationDegrees = glm::degrees(std::asin(std::clamp(d.y, -1.0f, 1.0f)));
    azimuthDegrees = glm::degrees(std::atan2(d.x, d.z));
}

} // namespace

OrbitCamera OrbitCamera::fromCamera(const Camera& camera) {
    OrbitCamera o;
    o.target = camera.target;
    glm::vec3 offset = camera.position - camera.target;
    o.distance = glm::length(offset);
    anglesOf(offset, o.yawDegrees, o.pitchDegrees);
    o.fovYDegrees = camera.fovYDegrees;
    return o;
}

Camera OrbitCamera::camera() const {
    Camera c;
    c.target = target;
    c.position = target + distance * fromAngles(yawDegrees, pitchDegrees);
    c.fovYDegrees = fovYDegrees;
    return c;
}

Camera shownCamera(const ViewerState& state) {
    Camera c = state.camera.camera();
    c.imageShift = state.imageShift;
    return c;
}

float framingShift(float panelLeft, float panelRight, float viewLeft, float viewWidth) {
    if (viewWidth <= 0.0f || panelRight <= panelLeft) return 0.0f;
    const float viewRight = viewLeft + viewWidth;
    const float left = std::max(panelLeft, viewLeft), right = std::min(panelRight, viewRight);
    if (right <= left) return 0.0f; // the panel is beside the view
    // Whole pixels, so that a panel that stays put keeps the camera (and the frame graph) still.
    const float centre = std::round(viewRight - right >= left - viewLeft ? (right + viewRight) * 0.5f : (viewLeft + left) * 0.5f);
    return 2.0f * (centre - viewLeft) / viewWidth - 1.0f;
}

void OrbitCamera::orbit(float dx, float dy) {
    yawDegrees = std::fmod(yawDegrees - dx * kDegreesPerPixel, 360.0f);
    pitchDegrees = std::clamp(pitchDegrees + dy * kDegreesPerPixel, -89.0f, 89.0f);
}

void OrbitCamera::zoom(float steps) {
    distance = std::clamp(distance * std::pow(0.9f, steps), 0.3f, 20.0f);
}

LightControl LightControl::fromDirection(glm::vec3 travel) {
    LightControl l;
    anglesOf(-travel, l.azimuthDegrees, l.elevationDegrees);
    return l;
}

glm::vec3 LightControl::direction() const {
    return -fromAngles(azimuthDegrees, elevationDegrees);
}

void LightControl::drag(float dx, float dy) {
    azimuthDegrees = std::fmod(azimuthDegrees - dx * kDegreesPerPixel, 360.0f);
    elevationDegrees = std::clamp(elevationDegrees + dy * kDegreesPerPixel, -89.0f, 89.0f);
}

LightEdit LightEdit::fromLight(const Light& light, glm::vec3 centre) {
    LightEdit e;
    e.type = light.type;
    e.colour = light.colour;
    e.intensity = light.intensity;
    e.spotAngleDegrees = light.spotAngleDegrees;
    e.spotSoftDegrees = light.spotSoftDegrees;
    if (light.type == LightType::Directional) {
        e.angles = LightControl::fromDirection(light.direction);
    } else {
        glm::vec3 offset = light.position - centre;
        e.distance = std::max(glm::length(offset), 0.05f);
        e.angles = LightControl::fromDirection(-offset);
    }
    return e;
}

Light LightEdit::light(glm::vec3 centre) const {
    Light l;
    l.type = type;
    l.colour = colour;
    l.intensity = intensity;
    l.spotAngleDegrees = spotAngleDegrees;
    l.spotSoftDegrees = std::min(spotSoftDegrees, spotAngleDegrees);
    l.direction = angles.direction();
    l.position = centre - distance * l.direction; // where the light comes from, a spot aimed at the centre
    return l;
}

void LightEdit::setType(LightType t) {
    bool wasPoint = type != LightType::Directional, isPoint = t != LightType::Directional;
    if (wasPoint && !isPoint) intensity /= distance * distance;
    if (!wasPoint && isPoint) intensity *= distance * distance;
    type = t;
}

bool parseLightType(const std::string& name, LightType& type) {
    for (LightType t : {LightType::Directional, LightType::Point, LightType::Spot})
        if (name == lightTypeName(t)) {
            type = t;
            return true;
        }
    return false;
}

const char* densityKindName(DensityKind kind) {
    switch (kind) {
    case DensityKind::Core: return "core";
    case DensityKind::Veins: return "veins";
    case DensityKind::Shell: return "shell";
    case DensityKind::Npy: return "npy volume";
    case DensityKind::SceneFile: return "the scene file's";
    default: return "uniform";
    }
}

bool DensityEdit::operator==(const DensityEdit& o) const {
    if (kind != o.kind) return false;
    switch (kind) {
    case DensityKind::Core:
        return samples == o.samples && core.innerRadius == o.core.innerRadius &&
               core.innerDensity == o.core.innerDensity && core.outerDensity == o.core.outerDensity;
    case DensityKind::Veins:
        return samples == o.samples && veins.frequency == o.veins.frequency && veins.contrast == o.veins.contrast &&
               veins.seed == o.veins.seed;
    case DensityKind::Shell:
        return shellSamples == o.shellSamples && shell.thickness == o.shell.thickness &&
               shell.outerDensity == o.shell.outerDensity && shell.innerDensity == o.shell.innerDensity &&
               shell.transition == o.shell.transition;
    case DensityKind::Npy:
        return npy == o.npy && npyScale == o.npyScale;
    default:
        return true;
    }
}

Status loadNpyDensity(DensityEdit& edit, const std::string& path) {
    if (path.empty()) return makeError("no .npy file given");
    Expected<NpyVolume> volume = readNpyVolume(path);
    if (!volume) return volume.error();
    edit.npy = std::make_shared<const NpyVolume>(std::move(volume).value());
    edit.npyPath = path;
    return {};
}

DensityField bakeDensity(const DensityEdit& e, const Mesh& mesh, const DensityField& sceneField) {
    switch (e.kind) {
    case DensityKind::Core: return bakeCoreDensity(mesh.bounds(), e.samples, e.core);
    case DensityKind::Veins: return bakeVeinDensity(mesh.bounds(), e.samples, e.veins);
    case DensityKind::Shell: return bakeShellDensity(mesh, e.shellSamples, e.shell);
    case DensityKind::Npy: return e.npy ? densityFromVolume(mesh.bounds(), *e.npy, e.npyScale) : DensityField{};
    case DensityKind::SceneFile: return sceneField;
    default: return {};
    }
}

const std::vector<PropagationChoice>& propagationChoices() {
    static const std::vector<PropagationChoice> choices = {
        {PropagationMethod::Exact, "exact (paper)"},
        {PropagationMethod::Softmin, "soft-min"},
        {PropagationMethod::Multi, "several step maps"},
        {PropagationMethod::Fluence, "fluence (diffusion solve)"},
    };
    return choices;
}

bool parseCalibration(const std::string& name, Calibration& c) {
    for (Calibration k : {Calibration::Paper, Calibration::PaperScaled, Calibration::Diffusion})
        if (name == calibrationName(k)) {
            c = k;
            return true;
        }
    return false;
}

LightEdit& selectedLight(Settings& s) {
    s.selectedLight = std::clamp(s.selectedLight, 0, int(s.lights.size()) - 1);
    return s.lights[size_t(s.selectedLight)];
}

const char* debugViewName(DebugView view) {
    switch (view) {
    case DebugView::None:
        return "none";
    case DebugView::VoxelPoints:
        return "voxel grid (points)";
    case DebugView::VoxelBoxes:
        return "voxel grid (boxes)";
    case DebugView::StepMapSlice:
        return "step map slice";
    case DebugView::SurfaceVoxels:
        return "surface voxels";
    }
    return "?";
}

void handleKey(ViewerState& s, int key) {
    Settings& st = s.settings;
    switch (key) {
    case ' ':
        st.paused = !st.paused;
        break;
    case '.':
        s.step = true;
        break;
    case '[':
        st.resolution = std::max(2, st.resolution - 8);
        break;
    case ']':
        st.resolution = st.resolution + 8;
        break;
    case 'C':
        st.cpuReference = !st.cpuReference;
        break;
    case 'M':
        st.model = (st.model + 1) % std::max(1, s.modelCount);
        break;
    case 'D': // the next deformer; Session::sync skips the glTF animation on a mesh without one
        st.motion.deform.kind =
            DeformKind((int(st.motion.deform.kind) + 1) % (int(DeformKind::Animation) + 1));
        break;
    case 'L': {
        LightControl& a = selectedLight(st).angles;
        a.azimuthDegrees = std::fmod(a.azimuthDegrees + 45.0f, 360.0f);
        break;
    }
    case 'A':
        s.chooseResolution = true;
        break;
    case 'O':
        selectedLight(st).orbit = !selectedLight(st).orbit;
        break;
    case 'K':
        st.calibration = Calibration((int(st.calibration) + 1) % 3);
        break;
    case 'T': {
        const auto& choices = propagationChoices();
        size_t i = 0;
        while (i < choices.size() && choices[i].method != st.propagation)
            ++i;
        st.propagation = choices[(i + 1) % choices.size()].method;
        break;
    }
    case 'H': { // uniform, core, veins, shell, the .npy volume once one is loaded, uniform again
        DensityKind& k = st.density.kind;
        k = k == DensityKind::Uniform ? DensityKind::Core
            : k == DensityKind::Core  ? DensityKind::Veins
            : k == DensityKind::Veins ? DensityKind::Shell
            : k == DensityKind::Shell && st.density.npy ? DensityKind::Npy
                                                        : DensityKind::Uniform;
        break;
    }
    case 'G':
        st.rgb = !st.rgb;
        break;
    case '0':
    case '1':
    case '2':
    case '3':
    case '4':
        st.debugView = DebugView(key - '0');
        break;
    case '5':
        st.radianceOnly = !st.radianceOnly;
        break;
    case 'R':
        s.camera = s.homeCamera;
        if (!s.homeLights.empty()) st.lights = s.homeLights;
        st.selectedLight = std::clamp(st.selectedLight, 0, int(st.lights.size()) - 1);
        break;
    case 'V':
        st.vsync = !st.vsync;
        break;
    case '\t':
        st.showPanel = !st.showPanel;
        break;
    case 'P':
        s.screenshot = true;
        break;
    case 27:
    case 'Q':
        s.quit = true;
        break;
    default:
        break;
    }
}

void handleDrag(ViewerState& s, float dx, float dy, bool moveLight) {
    if (moveLight)
        selectedLight(s.settings).angles.drag(dx, dy);
    else
        s.camera.orbit(dx, dy);
}

void handleScroll(ViewerState& s, float steps) {
    s.camera.zoom(steps);
}

Expected<std::vector<ScriptAction>> parseScript(const std::string& text) {
    std::vector<ScriptAction> actions;
    std::stringstream items(text);
    std::string item;
    while (std::getline(items, item, ';')) {
        if (item.find_first_not_of(' ') == std::string::npos) continue;
        auto bad = [&](const std::string& why) { return makeError("--script: \"" + item + "\": " + why); };
        size_t colon = item.find(':');
        if (colon == std::string::npos) return bad("expected FRAME:ACTION");
        ScriptAction a;
        std::string frame = item.substr(0, colon);
        frame.erase(0, frame.find_first_not_of(' '));
        if (!cli::parseInt(frame, a.frame) || a.frame < 0) return bad("the frame must be an integer >= 0");
        std::stringstream words(item.substr(colon + 1));
        std::string verb;
        words >> verb;
        std::vector<std::string> args;
        for (std::string w; words >> w;)
            args.push_back(w);
        auto numbers = [&](size_t n) {
            if (args.size() != n) return false;
            float v[2] = {0.0f, 0.0f};
            for (size_t i = 0; i < n; ++i)
                if (!cli::parseFloat(args[i], v[i]) || !std::isfinite(v[i])) return false;
            a.x = v[0];
            a.y = v[1];
            return true;
        };
        if (verb == "drag" || verb == "lightdrag") {
            a.kind = verb == "drag" ? ScriptAction::Kind::Drag : ScriptAction::Kind::LightDrag;
            if (!numbers(2)) return bad(verb + " takes two numbers (pixels in x and y)");
        } else if (verb == "scroll") {
            a.kind = ScriptAction::Kind::Scroll;
            if (!numbers(1)) return bad("scroll takes one number (wheel steps)");
        } else if (verb == "resize") {
            a.kind = ScriptAction::Kind::Resize;
            if (!numbers(2) || a.x < 16 || a.y < 16 || a.x > 16384 || a.y > 16384)
                return bad("resize takes a width and a height in 16..16384");
        } else if (verb == "minimise") {
            a.kind = ScriptAction::Kind::Minimise;
            if (!numbers(1) || a.x < 1 || a.x > 60000)
                return bad("minimise takes a time in milliseconds in 1..60000");
        } else if (verb == "key") {
            a.kind = ScriptAction::Kind::Key;
            if (args.size() != 1) return bad("key takes one key");
            const std::string& k = args[0];
            if (k == "space")
                a.key = ' ';
            else if (k == "tab")
                a.key = '\t';
            else if (k == "esc")
                a.key = 27;
            else if (k == "period")
                a.key = '.';
            else if (k.size() == 1)
                a.key = std::toupper(static_cast<unsigned char>(k[0]));
            else
                return bad("unknown key \"" + k + "\" (one character, space, tab, esc or period)");
        } else {
            auto command = parseCommand(item.substr(colon + 1));
            if (!command) return bad(command.error().message);
            a.kind = ScriptAction::Kind::Command;
            a.command = std::move(*command);
            a.text = item.substr(colon + 1);
            a.text.erase(0, a.text.find_first_not_of(' '));
        }
        actions.push_back(a);
    }
    return actions;
}

Status applyScript(const std::vector<ScriptAction>& actions, int frame, ViewerState& state) {
    for (const ScriptAction& a : actions) {
        if (a.frame != frame) continue;
        switch (a.kind) {
        case ScriptAction::Kind::Drag:
            handleDrag(state, a.x, a.y, false);
            break;
        case ScriptAction::Kind::LightDrag:
            handleDrag(state, a.x, a.y, true);
            break;
        case ScriptAction::Kind::Scroll:
            handleScroll(state, a.x);
            break;
        case ScriptAction::Kind::Key:
            handleKey(state, a.key);
            break;
        case ScriptAction::Kind::Resize:
            state.resize = glm::ivec2(int(a.x), int(a.y));
            break;
        case ScriptAction::Kind::Minimise:
            state.minimiseMs = int(a.x);
            break;
        case ScriptAction::Kind::Command:
            if (Status s = applyCommand(state, a.command); !s)
                return makeError("--script: frame " + std::to_string(frame) + ": \"" + a.text + "\": " + s.error().message);
            break;
        }
    }
    return {};
}

} // namespace stepmap::viewer
