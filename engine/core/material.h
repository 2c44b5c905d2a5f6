// What the step map needs to know about the object's medium and the light.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "core/calibration_fit.h"

namespace stepmap {

// A per-voxel density multiplier for heterogeneous media: a dense 3D array over a box in the
// object's own (undeformed) frame, sampled trilinearly at each voxel centre; outside the box the
// nearest edge value is used. sigma_t(voxel) = (sigma_s + sigma_a) * density(voxel centre).
struct DensityField {
    glm::ivec3 dims{0};          // samples along x, y, z; empty (0) means homogeneous
    glm::vec3 boxMin{0.0f};      // the box the samples span (sample i sits at boxMin + i * step)
    glm::vec3 boxMax{0.0f};
    std::vector<float> values;   // x fastest, then y, then z; all >= 0
    bool empty() const { return values.empty(); }
};

// How physical parameters become the step map's cost, and exp(-w) becomes displayed radiance
// (docs/accuracy.md, "Calibration"). Displayed subsurface radiance = radianceScale * exp(-w) *
// colour * light colour * intensity, where w is the shortest-path sum of R * stepCostPerUnit.
enum class Calibration {
    Paper,       // the paper, literally: cost = (sigma_s + sigma_a) * p(theta), p = 1/(4 pi) (eq. 3); scale 1
    PaperScaled, // the paper's cost, with a radiance scale fitted to path-traced references
    Diffusion,   // diffusion theory: cost = sigma_tr = sqrt(3 sigma_a (sigma_a + (1 - g) sigma_s)); fitted scale
};

struct Material {
    glm::vec3 sigmaS{100.0f};     // scattering coefficient per world unit (grey: all three equal)
    glm::vec3 sigmaA{5.0f};       // absorption coefficient per world unit
    float transmittance = 0.5f;   // T of eq. (1): share of incident light that enters
    float g = 0.0f;               // Henyey-Greenstein asymmetry; the paper (and this engine) use 0
    float ior = 1.0f;             // relative index of refraction at the surface (fluence method; 1 = index matched)
    glm::vec3 colour{1.0f};       // albedo colour the subsurface radiance is multiplied by
    float specular = 0.25f;       // strength of the plain surface reflection term in the draw pass
    float shininess = 48.0f;
    DensityField density;         // heterogeneous medium; empty = homogeneous
    Calibration calibration = Calibration::Paper;
    // The scene file's material.radiance_scale: when > 0 it replaces the calibration's radiance scale
    // (a scale fitted for one propagation variant, tools/accuracy/fit_calibration.py); 0 keeps it.
    float radianceScaleOverride = 0.0f;

    bool isGrey() const { return sigmaS.x == sigmaS.y && sigmaS.y == sigmaS.z && sigmaA.x == sigmaA.y && sigmaA.y == sigmaA.z; }
    bool isHeterogeneous() const { return !density.empty(); }
};

// eq. (4) with g = 0: the Henyey-Greenstein phase function is the constant 1 / (4 pi).
inline constexpr float kIsotropicPhase = 0.0795774715459476678f;

// kPaperScaledRadianceScale and kDiffusionRadianceScale (core/calibration_fit.h): the radiance
// scales of the fitted calibrations, fitted once on the training references and held fixed for
// every other scene.

// Step cost per world unit of entering a voxel whose density multiplier is `density`, channel `c`.
// The step length R multiplies this. Paper, eq. (3): (sigma_s + sigma_a) * p(theta).
// Diffusion: the effective transport coefficient sqrt(3 sigma_a sigma_t'), sigma_t' = sigma_a +
// (1 - g) sigma_s; it scales linearly with density like sigma_t does.
inline float stepCostPerUnit(const Material& m, int c, float density = 1.0f) {
    if (m.calibration == Calibration::Diffusion) {
        float sa = m.sigmaA[c];
        float reducedT = sa + (1.0f - m.g) * m.sigmaS[c];
        return std::sqrt(3.0f * sa * reducedT) * density;
    }
    return (m.sigmaS[c] + m.sigmaA[c]) * kIsotropicPhase * density;
}

// What exp(-w) is multiplied by to become displayed radiance (per unit light intensity and colour).
// A scene's material.radiance_scale (radianceScaleOverride > 0) replaces the calibration's.
inline float radianceScale(const Material& m) {
    if (m.radianceScaleOverride > 0.0f) return m.radianceScaleOverride;
    switch (m.calibration) {
    case Calibration::PaperScaled: return kPaperScaledRadianceScale;
    case Calibration::Diffusion: return kDiffusionRadianceScale;
    default: return 1.0f;
    }
}

inline const char* calibrationName(Calibration c) {
    switch (c) {
    case Calibration::PaperScaled: return "paper_scaled";
    case Calibration::Diffusion: return "diffusion";
    default: return "paper";
    }
}

enum class LightType { Directional, Point, Spot };

// One light (docs/scene-format.md, "light" and "lights"). A directional light's intensity is the
// irradiance it gives; a point or spot light's is its radiant intensity, so the irradiance at
// distance d is intensity / d^2 (world units). A spot light is a point light whose output falls to
// 0 outside a cone about `direction`: full up to spotAngleDegrees - spotSoftDegrees from the axis,
// a smoothstep to 0 at spotAngleDegrees.
struct Light {
    LightType type = LightType::Directional;
    glm::vec3 direction{0.0f, 0.0f, -1.0f}; // directional: the way the light travels; spot: its axis. Unit length
    glm::vec3 position{0.0f, 0.0f, 3.0f};   // point and spot: where the light is (world)
    glm::vec3 colour{1.0f};
    float intensity = 1.0f;
    float spotAngleDegrees = 30.0f; // spot: half-angle of the cone, (0, 90]
    float spotSoftDegrees = 5.0f;   // spot: width of the soft edge inside the cone, [0, spotAngleDegrees]
};
using DirectionalLight = Light; // the name from before point and spot lights existed

inline const char* lightTypeName(LightType t) {
    switch (t) {
    case LightType::Point: return "point";
    case LightType::Spot: return "spot";
    default: return "directional";
    }
}

// Optical-depth cutoff: propagation stops where exp(-w) < cutoffRadiance. Default 1/1024.
// A cutoff of 0 means "off": every reachable voxel gets its exact value.
// How the step map is computed: the paper's exact shortest path, the soft-min variant
// (reference.h: softminPropagate) run after it with temperature > 0, or several exact step maps
// summed in radiance (reference/multi.h, multi_shared.h): one per light, or `clusters` clusters
// of a single light's sources.
// The fluence method (reference/fluence.h, passes/fluence.h) replaces the step map by a diffusion
// solve on the same grid, in absolute units.
enum class PropagationMethod { Exact, Softmin, Multi, Fluence };
inline constexpr double kMaxSoftminTemperature = 10.0; // tau beyond this makes every path count alike
inline constexpr int kMaxSourceClusters = 8;           // STEPMAP_MAX_STEP_MAPS (multi_shared.h)

struct PropagationSettings {
    float cutoffRadiance = 1.0f / 1024.0f;
    PropagationMethod method = PropagationMethod::Exact;
    float temperature = 0.0f; // softmin: tau (optical depth); 0 is the exact method
    int clusters = 4;         // multi with one light: source clusters, 1 to kMaxSourceClusters (1 is the paper's map)
    float tolerance = 1e-3f;  // fluence: the solve stops at this relative residual |b - A phi| / |b|
    int maxCycles = 40;       // fluence: hard cap on multigrid V-cycles per frame
    // fluence: the near-surface terms (shaders/shared/fluence_shared.h), each on by default.
    bool unscattered = true;      // the light that crosses a part unscattered does not feed the diffusion
    bool singleScattering = true; // single scattering marched along the view ray below each vertex
    bool directionalExit = true;  // the diffusion's exitance leaves as (2 + 3 cos_o) / 4, not evenly
    // fluence with single scattering or the directional exit: the vertices' radiance depends on the camera.
    bool viewDependent() const { return fluence() && (singleScattering || directionalExit); }
    bool fluence() const { return method == PropagationMethod::Fluence; }
    bool softmin() const { return method == PropagationMethod::Softmin && temperature > 0.0f; }
    bool multi() const { return method == PropagationMethod::Multi; }
    float cutoffDepth() const {
        return cutoffRadiance > 0.0f ? -std::log(cutoffRadiance) : std::numeric_limits<float>::infinity();
    }
};

// The fluence method's near-surface terms by name: "all", "none", or the comma-separated list of
// those that are on, in the order "unscattered,single,exit" (stepmap-render --fluence-terms, the
// accuracy table's methods).
inline std::string fluenceTermsName(const PropagationSettings& p) {
    if (p.unscattered && p.singleScattering && p.directionalExit) return "all";
    if (!p.unscattered && !p.singleScattering && !p.directionalExit) return "none";
    std::string name;
    for (const auto& [on, term] : {std::pair{p.unscattered, "unscattered"}, std::pair{p.singleScattering, "single"},
                                   std::pair{p.directionalExit, "exit"}})
        if (on) name += (name.empty() ? "" : ",") + std::string(term);
    return name;
}
// Parses "all", "none" or a comma-separated list of unscattered, single and exit (any order) into
// p's three flags; false (p unchanged) for anything else.
inline bool parseFluenceTerms(const std::string& s, PropagationSettings& p) {
    bool on[3] = {s == "all", s == "all", s == "all"};
    if (s != "all" && s != "none") {
        size_t start = 0;
        for (;;) {
            const size_t comma = s.find(',', start);
            const std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
            if (item == "unscattered") on[0] = true;
            else if (item == "single") on[1] = true;
            else if (item == "exit") on[2] = true;
            else return false;
            if (comma == std::string::npos) break;
            start = comma + 1;
        }
    }
    p.unscattered = on[0];
    p.singleScattering = on[1];
    p.directionalExit = on[2];
    return true;
}

// What the draw multiplies the voxel radiance by (with the material's colour and the lights'):
// the calibration's radiance scale for a step map, 1 for the fluence method, whose exitance is
// already in absolute units (per unit irradiance).
inline float displayRadianceScale(const Material& m, const PropagationSettings& p) {
    return p.fluence() ? 1.0f : radianceScale(m);
}

} // namespace stepmap
