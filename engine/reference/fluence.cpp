// The fluence method's CPU reference (fluence.h): source deposition, the diffusion system of
// shaders/shared/fluence_shared.h solved with Eigen's conjugate gradient (Jacobi preconditioner),
// power balance, exitance.
#include "reference/fluence.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include "fluence_shared.h"
#include "geometry.h"

namespace stepmap::reference {
namespace {

constexpr double kSolveTolerance = 1e-10;

// The voxel holding q when it lies in the grid: the float arithmetic of fluenceVoxelOf, with the
// range checked before the conversion to int (a point far outside, or NaN, would overflow it).
bool voxelIn(glm::vec3 q, const GridSpec& spec, float invH, glm::ivec3& ijk) {
    glm::vec3 f = (q - spec.origin) * invH;
    for (int axis = 0; axis < 3; ++axis)
        if (!(f[axis] >= 0.0f && f[axis] < float(spec.dims[axis]))) return false;
    ijk = shader::fluenceVoxelOf(q, spec.origin, invH);
    return spec.contains(ijk.x, ijk.y, ijk.z); // always true here; guards the float edge cases
}

int channelCount(const VoxelGrid& grid) {
    if (grid.channels != 1 && grid.channels != 3)
        throw std::invalid_argument("fluence: grid.channels must be 1 or 3, not " +
                                    std::to_string(grid.channels));
    return grid.channels;
}

void checkDensity(const std::vector<float>& density, const VoxelGrid& grid) {
    if (density.size() < grid.spec.voxelCount())
        throw std::invalid_argument("fluence: the density array has fewer entries than the grid has voxels");
}

// The per-voxel coefficients of one channel, as fluence_shared.h's top comment defines them.
// sigma_t'_i and D_i in float, the way the shaders compute them; the matrix is assembled in double.
struct VoxelCoefficients {
    float reducedExtinction; // sigma_t'_i
    float absorption;        // sigma_a_i
    float diffusion;         // D_i = 1 / (3 sigma_t'_i)
    float openConductance;   // h / (2 A + h / (2 D_i)), per open face
};

VoxelCoefficients coefficientsOf(const FluenceMedium& medium, int c, float density, float h) {
    VoxelCoefficients k;
    k.reducedExtinction = medium.reducedExtinction[c] * density;
    k.absorption = medium.absorption[c] * density;
    k.diffusion = 1.0f / (3.0f * k.reducedExtinction);
    k.openConductance = shader::fluenceOpenConductance(h, k.diffusion, medium.robinA);
    return k;
}

// The harmonic-mean face coefficient 2 D_i D_j / (D_i + D_j), written as 2 / (1/D_i + 1/D_j) =
// 2 / (3 sigma_t'_i + 3 sigma_t'_j) so that it is symmetric in i and j bit for bit.
double faceCoefficient(const VoxelCoefficients& i, const VoxelCoefficients& j) {
    return 2.0 / (3.0 * double(i.reducedExtinction) + 3.0 * double(j.reducedExtinction));
}

constexpr int kNeighbours[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};

bool solidAt(const VoxelGrid& grid, int x, int y, int z) {
    return grid.spec.contains(x, y, z) && grid.solid[grid.spec.index(x, y, z)] != 0;
}

} // namespace

FluenceMedium fluenceMedium(const Material& material) {
    FluenceMedium m;
    m.reducedExtinction = material.sigmaS * (1.0f - material.g) + material.sigmaA;
    m.absorption = material.sigmaA;
    m.extinction = material.sigmaS + material.sigmaA;
    m.robinA = shader::fluenceRobinA(material.ior);
    m.transmittance = material.transmittance;
    m.phaseG = material.g;
    return m;
}

FluenceMedium fluenceMedium(const Material& material, const PropagationSettings& settings) {
    FluenceMedium m = fluenceMedium(material);
    m.unscattered = settings.unscattered;
    return m;
}

std::vector<float> fluenceDensity(const Material& material, const VoxelGrid& grid) {
    const size_t count = grid.spec.voxelCount();
    std::vector<float> density(count, 1.0f);
    if (!material.isHeterogeneous()) return density;
    if (grid.cost.size() < count)
        throw std::invalid_argument(
            "fluenceDensity: a heterogeneous material needs grid.cost (reference::cost)");
    // The paper calibration's cost at density 1, stepCostPerUnit(Paper, 0, 1).
    const float unit = (material.sigmaS[0] + material.sigmaA[0]) * kIsotropicPhase;
    for (size_t v = 0; v < count; ++v)
        density[v] = grid.solid[v] && unit > 0.0f ? std::max(grid.cost[v] / unit, float(STEPMAP_FLUENCE_MIN_DENSITY))
                                                  : (grid.solid[v] ? 1.0f : 0.0f);
    return density;
}

void fluenceSource(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                   const shader::LightList& lights, const FluenceMedium& medium,
                   const std::vector<float>& density, const VoxelGrid& grid, FluenceGrid& out) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const int channels = channelCount(grid);
    checkDensity(density, grid);
    out.source.assign(size_t(channels) * count, 0.0);
    out.lostPower = 0.0;
    out.unscatteredPower = 0.0;

    const float h = spec.voxelSize;
    const float invH = 1.0f / h;
    const int lightCount = std::clamp(lights.count.x, 0, STEPMAP_MAX_LIGHTS);
    float extinctionMin = medium.extinction[0];
    for (int c = 1; c < channels; ++c) extinctionMin = std::min(extinctionMin, medium.extinction[c]);
    // No march with a unit direction stays in the grid longer than its diagonal; the cap only
    // matters for a light whose direction is not a unit vector (zero).
    const int maxSteps = spec.dims.x + spec.dims.y + spec.dims.z + 2;

    auto solidIndex = [&](glm::vec3 q, size_t& v) {
        glm::ivec3 ijk;
        if (!voxelIn(q, spec, invH, ijk)) return false;
        v = spec.index(ijk.x, ijk.y, ijk.z);
        return grid.solid[v] != 0;
    };

    // The density-weighted length of solid voxels between p and the light (the march of fluence.h).
    auto shadowLength = [&](glm::vec3 p, const shader::LightParams& light) {
        float distance = 0.0f;
        glm::vec3 toLight = shader::fluenceTowardLight(light.place, p, distance);
        float len = 0.0f;
        // The solid surface voxels before the march first leaves the object are the staircase around
        // p; an interior voxel among them past the first sample means p is buried.
        bool leftObject = false;
        float staircase = 0.0f;
        for (int k = 0; k < maxSteps; ++k) {
            if (h * float(k + 1) >= distance) break; // at or beyond the light
            glm::vec3 q = shader::fluenceMarchPoint(p, toLight, h, k);
            glm::ivec3 ijk;
            if (!voxelIn(q, spec, invH, ijk)) break; // left the grid
            size_t v = spec.index(ijk.x, ijk.y, ijk.z);
            if (!grid.solid[v]) {
                leftObject = true;
                continue;
            }
            if (!leftObject) {
                staircase += density[v] * h;
                if (grid.surface[v] || k == 0) continue;
                leftObject = true; // buried: the staircase's samples count too
                len = staircase;
                continue;
            }
            len += density[v] * h;
            if (double(extinctionMin * len) > STEPMAP_FLUENCE_SHADOW_LIMIT) break;
        }
        return len;
    };

    if (grid.surface.size() != count) throw std::invalid_argument("fluenceSource: grid.surface must hold every voxel's flag");
    // The chord from surface voxel v's centre along the way the light travels (fluence_shared.h).
    auto chordLength = [&](size_t v0, glm::vec3 centre, glm::vec3 travel) {
        float len = density[v0] * h;
        int gap = 0;
        for (int k = 0; k < maxSteps; ++k) {
            glm::ivec3 ijk;
            if (!voxelIn(shader::fluenceMarchPoint(centre, travel, h, k), spec, invH, ijk)) break;
            const size_t v = spec.index(ijk.x, ijk.y, ijk.z);
            if (!grid.solid[v]) {
                if (++gap == 2) break;
                continue;
            }
            gap = 0;
            len += density[v] * h;
            if (double(extinctionMin * len) > STEPMAP_FLUENCE_SHADOW_LIMIT) break;
        }
        return len;
    };

    // The march from every surface voxel's centre, per light: the shadow of the samples near it,
    // and its chord.
    std::vector<float> surfaceShadow(size_t(lightCount) * count, 0.0f);
    std::vector<float> surfaceChord(medium.unscattered ? size_t(lightCount) * count : 0, 0.0f);
    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x) {
                const size_t v = spec.index(x, y, z);
                if (!grid.surface[v]) continue;
                for (int l = 0; l < lightCount; ++l) {
                    const glm::vec3 centre = spec.center(x, y, z);
                    surfaceShadow[size_t(l) * count + v] = shadowLength(centre, lights.lights[l]);
                    if (!medium.unscattered) continue;
                    float distance = 0.0f;
                    const glm::vec3 toLight = shader::fluenceTowardLight(lights.lights[l].place, centre, distance);
                    surfaceChord[size_t(l) * count + v] = chordLength(v, centre, -toLight);
                }
            }
    // A sample's shadow voxel: the first surface voxel among fluenceShadowPoint's three candidates.
    auto shadowVoxel = [&](glm::vec3 p, glm::vec3 unitNormal, size_t& found) {
        for (int k = 0; k < 3; ++k) {
            glm::ivec3 ijk;
            if (!voxelIn(shader::fluenceShadowPoint(p, unitNormal, h, k), spec, invH, ijk)) continue;
            const size_t v = spec.index(ijk.x, ijk.y, ijk.z);
            if (grid.surface[v]) {
                found = v;
                return true;
            }
        }
        return false;
    };

    float facing[STEPMAP_MAX_LIGHTS] = {};
    float shadow[STEPMAP_MAX_LIGHTS] = {};
    float chord[STEPMAP_MAX_LIGHTS] = {};
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const glm::vec3 a = positions[indices[t]], b = positions[indices[t + 1]],
                        c = positions[indices[t + 2]];
        const glm::vec3 n = shader::crossPrecise(b - a, c - a);
        bool lit = false;
        for (int l = 0; l < lightCount; ++l) {
            facing[l] = shader::litFacing(lights.lights[l], a, b, c, n);
            lit = lit || facing[l] > 0.0f;
        }
        if (!lit) continue;
        const glm::vec3 unitNormal = glm::normalize(n);
        const int m = shader::fluenceSubdivisions(a, b, c, h);
        const double perSample = double(medium.transmittance) / (double(m) * double(m));

        auto deposit = [&](glm::vec3 p) {
            size_t sv = 0;
            const bool nearSurface = shadowVoxel(p, unitNormal, sv);
            for (int l = 0; l < lightCount; ++l)
                shadow[l] = !(facing[l] > 0.0f) ? 0.0f
                            : nearSurface       ? surfaceShadow[size_t(l) * count + sv]
                                                : shadowLength(p, lights.lights[l]);
            for (int l = 0; l < lightCount; ++l)
                chord[l] = medium.unscattered && nearSurface && facing[l] > 0.0f ? surfaceChord[size_t(l) * count + sv] : -1.0f;
            size_t pv = 0;
            const bool pSolid = solidIndex(p, pv);
            const float dp = pSolid ? density[pv] : 1.0f;
            for (int ch = 0; ch < channels; ++ch) {
                double power = 0.0, crossing = 0.0;
                for (int l = 0; l < lightCount; ++l) {
                    if (!(facing[l] > 0.0f)) continue;
                    const float attenuation = std::exp(-medium.extinction[ch] * shadow[l]);
                    float share = attenuation;
                    if (chord[l] >= 0.0f) share = attenuation * (1.0f - std::exp(-medium.extinction[ch] * chord[l]));
                    power += double(facing[l]) / 2.0 * double(share);
                    crossing += double(facing[l]) / 2.0 * (double(attenuation) - double(share));
                }
                power *= perSample;
                out.unscatteredPower += crossing * perSample;
                if (!(power > 0.0)) continue;

                const float depth = 1.0f / (medium.reducedExtinction[ch] * dp);
                size_t target = 0;
                bool found = false;
                for (int candidate = 0; candidate < 3 && !found; ++candidate) {
                    const glm::vec3 q = shader::fluenceDepositPoint(p, unitNormal, depth, h, candidate);
                    found = solidIndex(q, target);
                }
                if (!found) {
                    // The solid voxel of the 3x3x3 block around p's voxel whose centre is nearest p.
                    const glm::vec3 f = (p - spec.origin) * invH;
                    bool near = true;
                    for (int axis = 0; axis < 3; ++axis)
                        near = near && f[axis] >= -2.0f && f[axis] < float(spec.dims[axis] + 2);
                    if (near) {
                        const glm::ivec3 base = shader::fluenceVoxelOf(p, spec.origin, invH);
                        float best = 0.0f;
                        for (int dz = -1; dz <= 1; ++dz)
                            for (int dy = -1; dy <= 1; ++dy)
                                for (int dx = -1; dx <= 1; ++dx) {
                                    const int x = base.x + dx, y = base.y + dy, z = base.z + dz;
                                    if (!solidAt(grid, x, y, z)) continue;
                                    const glm::vec3 d = spec.center(x, y, z) - p;
                                    const float d2 = (d.x * d.x + d.y * d.y) + d.z * d.z;
                                    if (!found || d2 < best) {
                                        best = d2;
                                        target = spec.index(x, y, z);
                                        found = true;
                                    }
                                }
                    }
                }
                if (found)
                    out.source[size_t(ch) * count + target] += power;
                else
                    out.lostPower += power;
            }
        };

        for (int i = 0; i < m; ++i)
            for (int j = 0; i + j <= m - 1; ++j) {
                deposit(shader::fluenceSamplePoint(a, b, c, m, i, j, true));
                if (i + j <= m - 2) deposit(shader::fluenceSamplePoint(a, b, c, m, i, j, false));
            }
    }
}

void fluenceSolve(const FluenceMedium& medium, const std::vector<float>& density, const VoxelGrid& grid,
                  FluenceGrid& out) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const int channels = channelCount(grid);
    checkDensity(density, grid);
    if (out.source.size() < size_t(channels) * count)
        throw std::invalid_argument("fluenceSolve: the source has fewer entries than channels * voxels");
    out.phi.assign(size_t(channels) * count, 0.0);

    // Unknowns: the solid voxels, in index order.
    std::vector<int> unknown(count, -1);
    std::vector<size_t> voxelOf;
    for (size_t v = 0; v < count; ++v)
        if (grid.solid[v]) {
            unknown[v] = int(voxelOf.size());
            voxelOf.push_back(v);
        }
    const int n = int(voxelOf.size());
    if (n == 0) return;
    const float h = spec.voxelSize;
    const double h2 = double(h) * double(h);

    using Matrix = Eigen::SparseMatrix<double>;
    for (int c = 0; c < channels; ++c) {
        std::vector<VoxelCoefficients> k(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i) {
            const size_t v = voxelOf[size_t(i)];
            k[size_t(i)] = coefficientsOf(medium, c, density[v], h);
            if (!(k[size_t(i)].reducedExtinction > 0.0f) || !std::isfinite(k[size_t(i)].reducedExtinction))
                throw std::invalid_argument(
                    "fluenceSolve: every solid voxel needs sigma_t' > 0 (density > 0)");
        }

        std::vector<Eigen::Triplet<double>> entries;
        entries.reserve(size_t(n) * 7);
        Eigen::VectorXd rhs(n);
        for (int i = 0; i < n; ++i) {
            const size_t v = voxelOf[size_t(i)];
            const int x = int(v % size_t(spec.dims.x));
            const int y = int((v / size_t(spec.dims.x)) % size_t(spec.dims.y));
            const int z = int(v / (size_t(spec.dims.x) * size_t(spec.dims.y)));
            const VoxelCoefficients& ki = k[size_t(i)];
            double diag = double(ki.absorption) * h2;
            int open = 0;
            for (const auto& d : kNeighbours) {
                const int nx = x + d[0], ny = y + d[1], nz = z + d[2];
                if (!solidAt(grid, nx, ny, nz)) {
                    ++open;
                    continue;
                }
                const int j = unknown[spec.index(nx, ny, nz)];
                const double off = faceCoefficient(ki, k[size_t(j)]);
                entries.emplace_back(i, j, -off);
                diag += off;
            }
            diag += double(open) * double(ki.openConductance);
            entries.emplace_back(i, i, diag);
            rhs[i] = out.source[size_t(c) * count + v] / double(h);
        }
        if (rhs.squaredNorm() == 0.0) continue; // phi = 0

        Matrix A(n, n);
        A.setFromTriplets(entries.begin(), entries.end());
        // A diagonal preconditioner: Eigen's IncompleteCholesky needed about half the iterations but
        // took 4 to 25 times as long at N = 64 (its factorization alone 0.4 s, then 10 ms an iteration
        // against 2 ms), so the plain Jacobi scaling is the faster of the two for this well-scaled
        // system. The stopping test is the same either way: |b - A phi| / |b| <= 1e-10.
        using Preconditioner = Eigen::DiagonalPreconditioner<double>;
        Eigen::ConjugateGradient<Matrix, Eigen::Lower | Eigen::Upper, Preconditioner> cg;
        cg.setTolerance(kSolveTolerance);
        cg.setMaxIterations(std::max(1000, 4 * n));
        cg.compute(A);
        Eigen::VectorXd phi = cg.solve(rhs);
        if (cg.info() != Eigen::Success)
            throw std::runtime_error("fluenceSolve: conjugate gradient did not converge (relative residual " +
                                     std::to_string(cg.error()) + " after " +
                                     std::to_string(cg.iterations()) + " iterations)");
        for (int i = 0; i < n; ++i) out.phi[size_t(c) * count + voxelOf[size_t(i)]] = phi[i];
    }
}

FluenceBalance fluenceBalance(const FluenceMedium& medium, const std::vector<float>& density,
                              const VoxelGrid& grid, const FluenceGrid& f) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const int channels = channelCount(grid);
    checkDensity(density, grid);
    const float h = spec.voxelSize;
    const double h2 = double(h) * double(h);
    const double h3 = h2 * double(h);
    FluenceBalance balance;
    for (int c = 0; c < channels; ++c)
        for (int z = 0; z < spec.dims.z; ++z)
            for (int y = 0; y < spec.dims.y; ++y)
                for (int x = 0; x < spec.dims.x; ++x) {
                    const size_t v = spec.index(x, y, z);
                    const size_t at = size_t(c) * count + v;
                    if (at < f.source.size()) balance.injected += f.source[at];
                    if (!grid.solid[v] || at >= f.phi.size()) continue;
                    const VoxelCoefficients k = coefficientsOf(medium, c, density[v], h);
                    const double phi = f.phi[at];
                    balance.absorbed += double(k.absorption) * h3 * phi;
                    int open = 0;
                    for (const auto& d : kNeighbours)
                        open += solidAt(grid, x + d[0], y + d[1], z + d[2]) ? 0 : 1;
                    // J_i h^2 per open face, J_i = phi_i / (2 A + h / (2 D_i)) = phi_i * conductance / h.
                    balance.escaped += double(open) * double(k.openConductance) * double(h) * phi;
                }
    return balance;
}

FluenceGrid fluence(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                    const shader::LightList& lights, const Material& material, VoxelGrid& grid) {
    PropagationSettings diffusionAlone;
    diffusionAlone.method = PropagationMethod::Fluence;
    diffusionAlone.unscattered = diffusionAlone.singleScattering = diffusionAlone.directionalExit = false;
    return fluence(positions, indices, lights, material, diffusionAlone, grid);
}

FluenceGrid fluence(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                    const shader::LightList& lights, const Material& material, const PropagationSettings& settings,
                    VoxelGrid& grid) {
    const int channels = channelCount(grid);
    const FluenceMedium medium = fluenceMedium(material, settings);
    const std::vector<float> density = fluenceDensity(material, grid);
    FluenceGrid f;
    fluenceSource(positions, indices, lights, medium, density, grid, f);
    fluenceSolve(medium, density, grid, f);

    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const float h = spec.voxelSize;
    grid.radiance.assign(size_t(channels) * count, 0.0f);
    for (int c = 0; c < channels; ++c)
        for (size_t v = 0; v < count; ++v) {
            if (!grid.surface[v]) continue;
            const VoxelCoefficients k = coefficientsOf(medium, c, density[v], h);
            const size_t at = size_t(c) * count + v;
            grid.radiance[at] = shader::fluenceExitance(float(f.phi[at]), h, k.diffusion, medium.robinA);
        }
    if (settings.singleScattering) f.lightDepth = fluenceLightDepth(lights, medium, density, grid);
    return f;
}

std::vector<float> fluenceLightDepth(const shader::LightList& lights, const FluenceMedium& medium, const std::vector<float>& density,
                                     const VoxelGrid& grid) {
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const int channels = channelCount(grid);
    checkDensity(density, grid);
    const float h = spec.voxelSize;
    const float invH = 1.0f / h;
    const int lightCount = std::clamp(lights.count.x, 0, STEPMAP_MAX_LIGHTS);
    float extinctionMin = medium.extinction[0];
    for (int c = 1; c < channels; ++c) extinctionMin = std::min(extinctionMin, medium.extinction[c]);
    const int maxSteps = spec.dims.x + spec.dims.y + spec.dims.z + 2;
    std::vector<float> depth(size_t(lightCount) * count, 0.0f);
    for (int l = 0; l < lightCount; ++l)
        for (int z = 0; z < spec.dims.z; ++z)
            for (int y = 0; y < spec.dims.y; ++y)
                for (int x = 0; x < spec.dims.x; ++x) {
                    const size_t v0 = spec.index(x, y, z);
                    if (!grid.solid[v0]) continue;
                    const glm::vec3 centre = spec.center(x, y, z);
                    float distance = 0.0f;
                    const glm::vec3 toLight = shader::fluenceTowardLight(lights.lights[l].place, centre, distance);
                    float len = 0.5f * density[v0] * h;
                    for (int k = 0; k < maxSteps; ++k) {
                        if (h * float(k + 1) >= distance) break;
                        glm::ivec3 ijk;
                        if (!voxelIn(shader::fluenceMarchPoint(centre, toLight, h, k), spec, invH, ijk)) break;
                        const size_t v = spec.index(ijk.x, ijk.y, ijk.z);
                        if (!grid.solid[v]) continue;
                        len += density[v] * h;
                        if (double(extinctionMin * len) > STEPMAP_FLUENCE_SHADOW_LIMIT) break;
                    }
                    depth[size_t(l) * count + v0] = len;
                }
    return depth;
}

std::vector<glm::vec3> weldedNormalSums(const std::vector<uint32_t>& weldIndex, size_t weldedCount,
                                        const std::vector<glm::vec3>& renderNormals) {
    std::vector<glm::vec3> sums(weldedCount, glm::vec3(0.0f));
    for (size_t r = 0; r < weldIndex.size() && r < renderNormals.size(); ++r)
        if (weldIndex[r] < weldedCount) sums[weldIndex[r]] += renderNormals[r];
    return sums;
}

std::vector<float> fluenceShade(const std::vector<glm::vec3>& vertices, const std::vector<glm::vec3>& normals, glm::vec3 eye,
                                const shader::LightList& lights, const FluenceMedium& medium, const PropagationSettings& settings,
                                const std::vector<float>& density, const VoxelGrid& grid, const std::vector<float>& lightDepth,
                                uint32_t* unshaded) {
    const int channels = channelCount(grid);
    checkDensity(density, grid);
    if (normals.size() != vertices.size()) throw std::invalid_argument("fluenceShade: one normal per vertex");
    const GridSpec& spec = grid.spec;
    const size_t count = spec.voxelCount();
    const int lightCount = std::clamp(lights.count.x, 0, STEPMAP_MAX_LIGHTS);
    if (settings.singleScattering && lightDepth.size() < size_t(lightCount) * count)
        throw std::invalid_argument("fluenceShade: the light-depth volume has fewer entries than lights * voxels");
    const float h = spec.voxelSize;
    const float invH = 1.0f / h;
    std::vector<uint8_t> shadedMask;
    std::vector<float> out = shade(vertices, grid, unshaded, &shadedMask);
    // Light l's depth at y: trilinear over the solid voxels among the 8 centres around y.
    auto depthAt = [&](int l, glm::vec3 y, float& result) {
        const glm::vec3 f = (y - spec.origin) * invH - 0.5f;
        const glm::ivec3 base(int(std::floor(f.x)), int(std::floor(f.y)), int(std::floor(f.z)));
        const glm::vec3 t = f - glm::vec3(base);
        float sum = 0.0f, weight = 0.0f;
        for (int corner = 0; corner < 8; ++corner) {
            const glm::ivec3 o(corner & 1, (corner >> 1) & 1, corner >> 2);
            const glm::ivec3 q = base + o;
            if (!solidAt(grid, q.x, q.y, q.z)) continue;
            const float w = (o.x ? t.x : 1.0f - t.x) * (o.y ? t.y : 1.0f - t.y) * (o.z ? t.z : 1.0f - t.z);
            sum += w * lightDepth[size_t(l) * count + spec.index(q.x, q.y, q.z)];
            weight += w;
        }
        result = weight > 0.0f ? sum / weight : 0.0f;
        return weight > 0.0f;
    };
    auto solidPoint = [&](glm::vec3 q, size_t& v) {
        glm::ivec3 ijk;
        if (!voxelIn(q, spec, invH, ijk)) return false;
        v = spec.index(ijk.x, ijk.y, ijk.z);
        return grid.solid[v] != 0;
    };
    for (size_t i = 0; i < vertices.size(); ++i) {
        if (!shadedMask[i]) continue; // unshaded: 0, as on the GPU
        float* L = &out[i * size_t(channels)];
        const glm::vec3 x = vertices[i];
        const glm::vec3 toEye = glm::normalize(eye - x);
        const float nLength = glm::length(normals[i]);
        const float cosO = nLength > 0.0f ? glm::dot(normals[i] / nLength, toEye) : 1.0f;
        if (settings.directionalExit)
            for (int c = 0; c < channels; ++c) L[c] *= shader::fluenceExitFactor(cosO);
        if (!settings.singleScattering || !(cosO > 0.0f)) continue;
        size_t home = 0;
        const float dx = solidPoint(x, home) ? density[home] : 1.0f;
        float single[3] = {0.0f, 0.0f, 0.0f};
        for (int l = 0; l < lightCount; ++l) {
            glm::vec3 travel;
            const float weight = shader::fluenceLightWeight(lights.lights[l], x, travel);
            if (!(weight > 0.0f)) continue;
            const float phase = shader::fluencePhase(medium.phaseG, glm::dot(travel, toEye));
            for (int c = 0; c < channels; ++c) {
                const float sigmaT = medium.extinction[c] * dx;
                float sum = 0.0f;
                for (int k = 0; k < STEPMAP_FLUENCE_SINGLE_SAMPLES; ++k) {
                    const float s = shader::fluenceSingleDistance(k, sigmaT);
                    const glm::vec3 y = x - toEye * s;
                    size_t v = 0;
                    if (!solidPoint(y, v) && s * cosO >= h) break;
                    float depth = 0.0f;
                    if (depthAt(l, y, depth)) sum += std::exp(-medium.extinction[c] * depth);
                }
                single[c] += weight * phase * sum / float(STEPMAP_FLUENCE_SINGLE_SAMPLES);
            }
        }
        for (int c = 0; c < channels; ++c) {
            const float albedo = (medium.extinction[c] - medium.absorption[c]) / medium.extinction[c];
            L[c] += single[c] * albedo * medium.transmittance;
        }
    }
    return out;
}

} // namespace stepmap::reference
