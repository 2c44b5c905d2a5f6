// Settings changed by name (controls.h: parseCommand / applyCommand): what a --script runs for the
// controls that have no single key, checked when the script is read.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

#include "cli.h"
#include "controls.h"

namespace stepmap::viewer {

namespace {

struct Range {
    float lo, hi;
    bool openLo = false; // lo itself is not allowed
};

std::string rangeText(const Range& r) {
    std::ostringstream o;
    o << (r.openLo ? "> " : ">= ") << r.lo << " and <= " << r.hi;
    return o.str();
}

bool inRange(float v, const Range& r) {
    return std::isfinite(v) && (r.openLo ? v > r.lo : v >= r.lo) && v <= r.hi;
}

// The density command's keys and ranges, as in the scene format (docs/scene-format.md,
// material.density); kind "" is every kind with a sample lattice (core, veins, shell).
struct DensityKey {
    const char* name;
    const char* kind;
    Range range;
    bool integer;
};
const DensityKey kDensityKeys[] = {{"inner_radius", "core", {0.0f, 1e3f, true}, false},
                                   {"inner_density", "core", {0.0f, 1e4f}, false},
                                   {"outer_density", "core", {0.0f, 1e4f}, false},
                                   {"frequency", "veins", {0.0f, 1e3f, true}, false},
                                   {"contrast", "veins", {0.0f, 1e4f}, false},
                                   {"seed", "veins", {0.0f, 1e9f}, true},
                                   {"thickness", "shell", {0.0f, 1e3f, true}, false},
                                   {"outer_density", "shell", {0.0f, 1e4f}, false},
                                   {"inner_density", "shell", {0.0f, 1e4f}, false},
                                   {"transition", "shell", {0.0f, 1e3f}, false},
                                   {"scale", "npy", {0.0f, 1e4f}, false},
                                   {"samples", "", {2.0f, 256.0f}, true}};

// A command's words after the verb, read into its Command, with the errors worded alike.
struct CommandWords {
    Command& c;
    std::vector<std::string> args;

    Error bad(const std::string& why) const { return makeError(c.verb + ": " + why); }
    std::string name() const { return c.verb + (c.word.empty() ? "" : " " + c.word); }
    // `count` numbers from args[first], each in `range`.
    Status numbers(size_t first, size_t count, Range range, const std::string& what) {
        if (args.size() != first + count)
            return makeError(name() + " takes " + std::to_string(count) + " " + what);
        for (size_t i = first; i < args.size(); ++i) {
            float v = 0.0f;
            if (!cli::parseFloat(args[i], v) || !inRange(v, range))
                return makeError(name() + ": \"" + args[i] + "\": must be a number " + rangeText(range));
            c.numbers.push_back(v);
        }
        return {};
    }
    Status onOff(size_t at) {
        if (args.size() != at + 1 || (args[at] != "on" && args[at] != "off"))
            return makeError(name() + " takes on or off");
        c.numbers.push_back(args[at] == "on" ? 1.0f : 0.0f);
        return {};
    }
};

Status parseLightAngles(CommandWords& w) {
    const std::vector<std::string>& args = w.args;
    if (args.size() != 3) return w.bad("angles takes two numbers (azimuth and elevation, degrees)");
    float az = 0.0f, el = 0.0f;
    if (!cli::parseFloat(args[1], az) || !inRange(az, {-360.0f, 360.0f}))
        return w.bad("angles: azimuth \"" + args[1] + "\": must be in [-360, 360] degrees");
    if (!cli::parseFloat(args[2], el) || !inRange(el, {-89.0f, 89.0f}))
        return w.bad("angles: elevation \"" + args[2] + "\": must be in [-89, 89] degrees");
    w.c.numbers = {az, el};
    return {};
}

Status parseLight(CommandWords& w) {
    Command& c = w.c;
    const std::vector<std::string>& args = w.args;
    if (args.empty()) return w.bad("what of the light? (add, remove, select, type, intensity, colour, ...)");
    c.word = args[0];
    LightType t;
    if (c.word == "add" || c.word == "type") {
        if (args.size() != 2 || !parseLightType(args[1], t))
            return w.bad(c.word + " takes a light type: directional, point or spot");
        c.numbers.push_back(float(int(t)));
        return {};
    }
    if (c.word == "remove")
        return args.size() == 1 ? Status()
                                : Status(w.bad("remove takes nothing (it removes the selected light)"));
    if (c.word == "select") return w.numbers(1, 1, {1.0f, float(kMaxSceneLights)}, "light number (1-based)");
    if (c.word == "intensity") return w.numbers(1, 1, {0.0f, 1e4f}, "number");
    if (c.word == "colour") return w.numbers(1, 3, {0.0f, 1e3f}, "numbers (red, green, blue)");
    if (c.word == "angles") return parseLightAngles(w);
    if (c.word == "direction" || c.word == "position") {
        Status st = w.numbers(1, 3, {-1e3f, 1e3f}, "numbers (x, y, z)");
        if (st && std::fabs(c.numbers[0]) + std::fabs(c.numbers[1]) + std::fabs(c.numbers[2]) < 1e-6f)
            return w.bad(c.word + ": must not be zero");
        return st;
    }
    if (c.word == "distance")
        return w.numbers(1, 1, {0.05f, 100.0f}, "number (world units from the object's centre)");
    if (c.word == "cone") {
        Status st = w.numbers(1, 2, {0.0f, 90.0f}, "numbers (half-angle and soft edge, degrees)");
        if (st && !(c.numbers[0] > 0.0f)) return w.bad("cone: the half-angle must be > 0");
        if (st && c.numbers[1] > c.numbers[0])
            return w.bad("cone: the soft edge must not exceed the half-angle");
        return st;
    }
    if (c.word == "orbit") return w.onOff(1);
    return w.bad(
        "unknown \"" + c.word +
        "\" (add, remove, select, type, intensity, colour, angles, direction, position, distance, cone, "
        "orbit)");
}

Status parsePropagation(CommandWords& w) {
    Command& c = w.c;
    const std::vector<std::string>& args = w.args;
    if (args.size() == 1 && (args[0] == "exact" || args[0] == "fluence")) {
        c.word = args[0];
        return {};
    }
    if (!args.empty() && args[0] == "softmin") {
        c.word = "softmin";
        return w.numbers(1, 1, {0.0f, float(kMaxSoftminTemperature), true}, "number (the temperature tau)");
    }
    if (!args.empty() && args[0] == "multi") {
        c.word = "multi";
        Status st = w.numbers(1, 1, {1.0f, float(kMaxSourceClusters)}, "number (the cluster count)");
        if (st && c.numbers[0] != std::floor(c.numbers[0]))
            return w.bad("multi \"" + args[1] + "\": the cluster count must be an integer from 1 to " +
                         std::to_string(kMaxSourceClusters));
        return st;
    }
    return w.bad("takes exact, fluence, softmin and a temperature, or multi and a cluster count");
}

Status parseDensity(CommandWords& w) {
    Command& c = w.c;
    std::vector<std::string>& args = w.args;
    static const char* kinds[] = {"uniform", "core", "veins", "shell", "npy"};
    if (args.empty() || std::find_if(std::begin(kinds), std::end(kinds),
                                     [&](const char* k) { return args[0] == k; }) == std::end(kinds))
        return w.bad("takes uniform, core, veins or shell, then KEY VALUE pairs, or npy PATH [[scale] S]");
    c.word = args[0];
    size_t first = 1; // the first key
    if (c.word == "npy" && args.size() > 1 && args[1] != "scale") {
        // Read now, so that a missing or bad file is refused before anything runs.
        c.path = args[1];
        Expected<NpyVolume> volume = readNpyVolume(c.path);
        if (!volume) return w.bad("npy: " + volume.error().message);
        c.volume = std::make_shared<const NpyVolume>(std::move(volume).value());
        first = 2;
        if (args.size() == 3) args.insert(args.begin() + 2, "scale"); // "npy PATH S" is "npy PATH scale S"
    }
    if ((args.size() - first) % 2 != 0)
        return w.bad(c.word + ": expected KEY VALUE pairs after the " + (first == 2 ? "path" : "kind"));
    // numbers: pairs of (key index, value)
    for (size_t i = first; i + 1 < args.size(); i += 2) {
        const DensityKey* key = nullptr;
        for (const DensityKey& k : kDensityKeys)
            if (args[i] == k.name && (*k.kind ? c.word == k.kind : c.word != "npy")) key = &k;
        if (!key || c.word == "uniform") return w.bad(c.word + ": unknown key \"" + args[i] + "\"");
        float v = 0.0f;
        if (!cli::parseFloat(args[i + 1], v) || !inRange(v, key->range) ||
            (key->integer && v != std::floor(v)))
            return w.bad(c.word + " " + args[i] + ": \"" + args[i + 1] + "\": must be " +
                         (key->integer ? "an integer " : "a number ") + rangeText(key->range));
        c.numbers.push_back(float(key - kDensityKeys));
        c.numbers.push_back(v);
    }
    return {};
}

// The material's and the grid's settings: rgb, sigma_s, sigma_a, transmittance, colour, res.
Status parseMaterialOrRes(CommandWords& w) {
    Command& c = w.c;
    const std::vector<std::string>& args = w.args;
    if (c.verb == "rgb") return w.onOff(0);
    if (c.verb == "sigma_s" || c.verb == "sigma_a") {
        if (args.size() != 1 && args.size() != 3)
            return w.bad("takes one number (grey) or three (red, green, blue)");
        return w.numbers(0, args.size(), {0.0f, 1e5f}, "numbers");
    }
    if (c.verb == "transmittance") return w.numbers(0, 1, {0.0f, 1.0f}, "number");
    if (c.verb == "colour") return w.numbers(0, 3, {0.0f, 1e3f}, "numbers (red, green, blue)");
    // res
    if (args.size() == 1 && args[0] == "auto") {
        c.word = "auto";
        return {};
    }
    int n = 0;
    if (args.size() != 1 || !cli::parseInt(args[0], n) || n < 2 || n > 1024)
        return w.bad("takes auto or an integer N in 2..1024");
    c.numbers.push_back(float(n));
    return {};
}

// The display's look: exposure EV | auto, tonemap none | neutral | aces.
Status parseLook(CommandWords& w) {
    Command& c = w.c;
    const std::vector<std::string>& args = w.args;
    if (c.verb == "exposure") {
        if (args.size() == 1 && args[0] == "auto") {
            c.word = "auto";
            return {};
        }
        return w.numbers(0, 1, {-kMaxExposureEv, kMaxExposureEv}, "number (EV) or auto");
    }
    Tonemap t;
    if (args.size() != 1 || !parseTonemap(args[0], t)) return w.bad("takes none, neutral or aces");
    c.word = args[0];
    return {};
}

} // namespace

Expected<Command> parseCommand(const std::string& text) {
    std::stringstream words(text);
    Command c;
    words >> c.verb;
    CommandWords w{c, {}};
    for (std::string word; words >> word;)
        w.args.push_back(word);
    Status st;
    if (c.verb == "light")
        st = parseLight(w);
    else if (c.verb == "orbit-speed")
        st = w.numbers(0, 1, {-720.0f, 720.0f}, "number (degrees per second)");
    else if (c.verb == "propagation")
        st = parsePropagation(w);
    else if (c.verb == "calibration") {
        Calibration k;
        if (w.args.size() != 1 || !parseCalibration(w.args[0], k))
            return w.bad("takes paper, paper_scaled or diffusion");
        c.word = w.args[0];
    } else if (c.verb == "density")
        st = parseDensity(w);
    else if (c.verb == "rgb" || c.verb == "sigma_s" || c.verb == "sigma_a" || c.verb == "transmittance" ||
             c.verb == "colour" || c.verb == "res")
        st = parseMaterialOrRes(w);
    else if (c.verb == "exposure" || c.verb == "tonemap")
        st = parseLook(w);
    else if (c.verb == "devices") {
        st = w.numbers(0, 1, {1.0f, 8.0f}, "number (devices, 1 to 8)");
        if (st && c.numbers[0] != float(int(c.numbers[0])))
            return w.bad("the number of devices is a whole number");
    } else
        return makeError(
            "unknown action \"" + c.verb +
            "\" (drag, lightdrag, scroll, key, resize, minimise, light, orbit-speed, propagation, "
            "calibration, density, rgb, sigma_s, sigma_a, transmittance, colour, res, exposure, tonemap, "
            "devices)");
    if (!st) return st.error();
    return c;
}

namespace {

// The light commands on the selected light (or the list of lights).
Status applyLight(Settings& s, const Command& c) {
    const std::vector<float>& n = c.numbers;
    LightEdit& l = selectedLight(s);
    if (c.word == "add") {
        if (s.lights.size() >= kMaxSceneLights)
            return makeError("light add: there are " + std::to_string(s.lights.size()) +
                             " lights already, the most a scene may have");
        LightEdit e;
        e.setType(LightType(int(n[0])));
        e.angles.azimuthDegrees =
            std::fmod(l.angles.azimuthDegrees + 90.0f, 360.0f); // beside the selected one
        e.angles.elevationDegrees = 20.0f;
        s.lights.push_back(e);
        s.selectedLight = int(s.lights.size()) - 1;
    } else if (c.word == "remove") {
        if (s.lights.size() <= 1) return makeError("light remove: the last light cannot be removed");
        s.lights.erase(s.lights.begin() + s.selectedLight);
        s.selectedLight = std::min(s.selectedLight, int(s.lights.size()) - 1);
    } else if (c.word == "select") {
        int i = int(n[0]) - 1;
        if (i >= int(s.lights.size()))
            return makeError("light select " + std::to_string(i + 1) + ": there " +
                             (s.lights.size() == 1 ? std::string("is 1 light")
                                                   : "are " + std::to_string(s.lights.size()) + " lights"));
        s.selectedLight = i;
    } else if (c.word == "type") {
        l.setType(LightType(int(n[0])));
    } else if (c.word == "intensity") {
        l.intensity = n[0];
    } else if (c.word == "colour") {
        l.colour = {n[0], n[1], n[2]};
    } else if (c.word == "angles") {
        l.angles.azimuthDegrees = n[0];
        l.angles.elevationDegrees = n[1];
    } else if (c.word == "direction") {
        l.angles = LightControl::fromDirection({n[0], n[1], n[2]});
        l.angles.elevationDegrees = std::clamp(l.angles.elevationDegrees, -89.0f, 89.0f);
    } else if (c.word == "position") {
        glm::vec3 p{n[0], n[1], n[2]};
        l.angles = LightControl::fromDirection(-p);
        l.angles.elevationDegrees = std::clamp(l.angles.elevationDegrees, -89.0f, 89.0f);
        l.distance = std::clamp(glm::length(p), 0.05f, 100.0f);
    } else if (c.word == "distance") {
        l.distance = n[0];
    } else if (c.word == "cone") {
        l.spotAngleDegrees = n[0];
        l.spotSoftDegrees = n[1];
    } else if (c.word == "orbit") {
        l.orbit = n[0] != 0.0f;
    }
    return {};
}

// A density command: the kind and its keys, applied only once the whole command is good.
Status applyDensity(Settings& s, const Command& c) {
    const std::vector<float>& n = c.numbers;
    DensityEdit d = s.density; // applied only once the whole command is good
    if (c.word == "npy") {
        if (c.volume) {
            d.npy = c.volume;
            d.npyPath = c.path;
        } else if (!c.path.empty()) {
            if (Status st = loadNpyDensity(d, c.path); !st) return st; // it names the file
        } else if (!d.npy) {
            return makeError("density npy: no .npy file loaded yet (give its path: density npy PATH)");
        }
    }
    d.kind = c.word == "core"    ? DensityKind::Core
             : c.word == "veins" ? DensityKind::Veins
             : c.word == "shell" ? DensityKind::Shell
             : c.word == "npy"   ? DensityKind::Npy
                                 : DensityKind::Uniform;
    for (size_t i = 0; i + 1 < n.size(); i += 2) {
        const DensityKey& key = kDensityKeys[size_t(n[i])];
        const std::string name = key.name, kind = key.kind;
        float v = n[i + 1];
        if (name == "samples")
            (d.kind == DensityKind::Shell ? d.shellSamples : d.samples) = int(v);
        else if (name == "inner_radius")
            d.core.innerRadius = v;
        else if (kind == "core" && name == "inner_density")
            d.core.innerDensity = v;
        else if (kind == "core" && name == "outer_density")
            d.core.outerDensity = v;
        else if (name == "frequency")
            d.veins.frequency = v;
        else if (name == "contrast")
            d.veins.contrast = v;
        else if (name == "seed")
            d.veins.seed = uint32_t(v);
        else if (name == "thickness")
            d.shell.thickness = v;
        else if (kind == "shell" && name == "outer_density")
            d.shell.outerDensity = v;
        else if (kind == "shell" && name == "inner_density")
            d.shell.innerDensity = v;
        else if (name == "transition")
            d.shell.transition = v;
        else if (name == "scale")
            d.npyScale = v;
    }
    s.density = std::move(d);
    return {};
}

} // namespace

Status applyCommand(ViewerState& state, const Command& c) {
    Settings& s = state.settings;
    const std::vector<float>& n = c.numbers;
    if (c.verb == "light") {
        if (Status st = applyLight(s, c); !st) return st;
    } else if (c.verb == "orbit-speed") {
        s.orbitDegreesPerSecond = n[0];
    } else if (c.verb == "propagation") {
        s.propagation = c.word == "softmin"   ? PropagationMethod::Softmin
                        : c.word == "multi"   ? PropagationMethod::Multi
                        : c.word == "fluence" ? PropagationMethod::Fluence
                                              : PropagationMethod::Exact;
        if (c.word == "softmin") s.temperature = n[0];
        if (c.word == "multi") s.clusters = int(n[0]);
    } else if (c.verb == "calibration") {
        parseCalibration(c.word, s.calibration);
    } else if (c.verb == "density") {
        if (Status st = applyDensity(s, c); !st) return st;
    } else if (c.verb == "rgb") {
        s.rgb = n[0] != 0.0f;
    } else if (c.verb == "sigma_s" || c.verb == "sigma_a") {
        glm::vec3 v = n.size() == 3 ? glm::vec3(n[0], n[1], n[2]) : glm::vec3(n[0]);
        (c.verb == "sigma_s" ? s.sigmaS : s.sigmaA) = v;
    } else if (c.verb == "transmittance") {
        s.transmittance = n[0];
    } else if (c.verb == "colour") {
        s.colour = {n[0], n[1], n[2]};
    } else if (c.verb == "exposure") {
        s.autoExposure = c.word == "auto";
        if (s.autoExposure)
            state.measureExposure = true;
        else
            s.exposureEv = n[0];
    } else if (c.verb == "tonemap") {
        parseTonemap(c.word, s.tonemap);
        if (s.autoExposure) state.measureExposure = true;
    } else if (c.verb == "devices") {
        state.devices = int(c.numbers[0]);
    } else if (c.verb == "res") {
        if (c.word == "auto")
            state.chooseResolution = true;
        else
            s.resolution = int(n[0]);
    }
    return {};
}

} // namespace stepmap::viewer
