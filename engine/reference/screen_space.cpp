#include "reference/screen_space.h"

#include <algorithm>
#include <cmath>

#include "thickness_shared.h"
#include "tonemap_shared.h"
#include "fluence_shared.h"

namespace stepmap::reference {

glm::vec3 burleyDistance(const Material& m) {
    glm::vec3 d(0.0f);
    const float robinA = shader::fluenceRobinA(m.ior);
    for (int c = 0; c < 3; ++c) {
        const float reduced = m.sigmaA[c] + (1.0f - m.g) * m.sigmaS[c];
        if (!(reduced > 0.0f)) continue;
        const float albedo = shader::slabReflectance(m.sigmaA[c], reduced, robinA);
        const float s = 1.85f - albedo + 7.0f * std::pow(std::fabs(albedo - 0.8f), 3.0f);
        d[c] = 1.0f / (reduced * s);
    }
    return d;
}

namespace {

// The marginal of the normalized profile, integrated over [a, b] (midpoint rule on 256 pieces; the
// logarithmic peak at 0 is integrable and no piece is centred on it).
double marginalMass(double a, double b, double d) {
    if (!(d > 0.0)) return a <= 0.0 && b >= 0.0 ? 1.0 : 0.0;
    const int pieces = 256;
    const double h = (b - a) / pieces;
    double sum = 0.0;
    for (int k = 0; k < pieces; ++k) {
        const double x = std::fabs(a + (k + 0.5) * h);
        if (x == 0.0) continue;
        sum += (std::cyl_bessel_k(0.0, x / d) + std::cyl_bessel_k(0.0, x / (3.0 * d))) / (4.0 * M_PI * d);
    }
    return sum * h;
}

} // namespace

void screenSpaceKernel(const Material& worldMaterial, int taps, shader::ScreenSpaceParams& params) {
    taps = std::clamp(taps | 1, STEPMAP_SS_MIN_TAPS, STEPMAP_SS_MAX_TAPS);
    const glm::vec3 d = burleyDistance(worldMaterial);
    const float radius = std::max(12.0f * std::max({d.x, d.y, d.z}), 1e-6f);
    std::vector<double> offsets(static_cast<size_t>(taps));
    for (int i = 0; i < taps; ++i) {
        const double t = 2.0 * i / (taps - 1) - 1.0;
        offsets[size_t(i)] = radius * t * std::fabs(t);
    }
    glm::dvec3 total(0.0);
    std::vector<glm::dvec3> weights(static_cast<size_t>(taps));
    for (int i = 0; i < taps; ++i) {
        const double lo = i == 0 ? -double(radius) : 0.5 * (offsets[size_t(i) - 1] + offsets[size_t(i)]);
        const double hi = i == taps - 1 ? double(radius) : 0.5 * (offsets[size_t(i)] + offsets[size_t(i) + 1]);
        for (int c = 0; c < 3; ++c) weights[size_t(i)][c] = marginalMass(lo, hi, d[c]);
        total += weights[size_t(i)];
    }
    for (int i = 0; i < taps; ++i) {
        const glm::dvec3 w = weights[size_t(i)] / glm::max(total, glm::dvec3(1e-30));
        params.taps[i] = glm::vec4(glm::vec3(w), float(offsets[size_t(i)]));
    }
    params.size.z = taps;
    params.projection.y = radius;
}

std::vector<glm::vec4> screenSpaceBlur(const std::vector<glm::vec4>& image, const shader::ScreenSpaceParams& p) {
    const int w = p.size.x, h = p.size.y;
    std::vector<glm::vec4> horizontal(image.size()), out(image.size());
    for (int pass = 0; pass < 2; ++pass) {
        const std::vector<glm::vec4>& in = pass == 0 ? image : horizontal;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const glm::vec4 centre = in[size_t(y) * w + x];
                glm::vec3 sum(centre);
                if (centre.w > 0.0f) {
                    sum = glm::vec3(0.0f);
                    const float pixelsPerUnit = p.projection.x / centre.w;
                    for (int i = 0; i < p.size.z; ++i) {
                        const glm::vec4 tap = p.taps[i];
                        const int offset = int(std::floor(tap.w * pixelsPerUnit + 0.5f));
                        const int qx = pass == 0 ? x + offset : x, qy = pass == 0 ? y : y + offset;
                        glm::vec4 s(0.0f);
                        if (qx >= 0 && qy >= 0 && qx < w && qy < h) s = in[size_t(qy) * w + qx];
                        sum += glm::vec3(tap) * shader::screenSpaceTap(glm::vec3(s), s.w, glm::vec3(centre), centre.w, p.projection.y);
                    }
                }
                if (pass == 0) {
                    horizontal[size_t(y) * w + x] = glm::vec4(sum, centre.w);
                } else {
                    const glm::vec3 shown = centre.w > 0.0f ? shader::displayColour(sum, p.projection.z, int(p.projection.w)) : sum;
                    out[size_t(y) * w + x] = glm::vec4(shown, 1.0f);
                }
            }
    }
    return out;
}

} // namespace stepmap::reference
