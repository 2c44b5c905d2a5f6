// CPU reference of the fluence method: the light's power deposited in the solid voxels, the
// diffusion system of shaders/shared/fluence_shared.h solved with Eigen, and the exitance of the
// surface voxels. The GPU passes (engine/passes/fluence.h) must agree with it: source power to
// 1e-4 relative, fluence and exitance to the solver's tolerance (tests/fluence_test.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "core/material.h"
#include "light_shared.h"
#include "reference/reference.h"

namespace stepmap::reference {

// What the fluence method computes on the grid. Arrays per voxel and channel, channel c of voxel v
// at c * voxelCount() + v.
struct FluenceGrid {
    std::vector<double> source; // P_i: light power deposited in voxel i per unit irradiance (0 where not solid)
    std::vector<double> phi;    // the fluence rate solving the system (0 where not solid)
    std::vector<float> lightDepth; // fluenceLightDepth, when single scattering is on (else empty)
    double lostPower = 0.0;     // power of samples no solid voxel near them could take (all channels)
    double unscatteredPower = 0.0; // power of the lit samples that crosses the object unscattered (all channels; FluenceMedium::unscattered)
};

// The medium's coefficients at density 1 in the form the system takes them.
struct FluenceMedium {
    glm::vec3 reducedExtinction{0.0f}; // sigma_s (1 - g) + sigma_a
    glm::vec3 absorption{0.0f};        // sigma_a
    glm::vec3 extinction{0.0f};        // sigma_s + sigma_a
    float robinA = 1.0f;               // fluenceRobinA(material.ior)
    float transmittance = 1.0f;        // T
    float phaseG = 0.0f;               // g, for the single-scattering phase function
    bool unscattered = false;          // the source leaves out the share that crosses the object unscattered
};
// The diffusion alone (unscattered false).
FluenceMedium fluenceMedium(const Material& material);
// With the near-surface terms `settings` asks for (unscattered = settings.unscattered).
FluenceMedium fluenceMedium(const Material& material, const PropagationSettings& settings);

// Density multiplier per voxel: 1 for a homogeneous material, else grid.cost (channel 0) divided by
// the paper calibration's cost at density 1, (sigma_s + sigma_a) / (4 pi) (grid.cost must have been
// filled by reference::cost with material.calibration = Paper, as the renderer does for fluence;
// std::invalid_argument if it is not). One value per voxel; a heterogeneous material's is 0 where
// the voxel is not solid (its cost is 0 there), and at least STEPMAP_FLUENCE_MIN_DENSITY where it is.
std::vector<float> fluenceDensity(const Material& material, const VoxelGrid& grid);

// The source: every triangle (positions/indices in the grid's frame) split into m x m sub-triangles
// (fluenceSubdivisions), each sub-triangle's centroid p (fluenceSamplePoint) carrying, per channel c,
//   P = T / m^2 * sum_l (litFacing_l(a, b, c, n) / 2) * exp(-extinction_c * len_l),
// len_l the self-shadow of the sample's shadow voxel: the first surface voxel among the voxels of
// fluenceShadowPoint(p, N, h, 0..2) (p, then half a voxel and a voxel inside along the inward
// normal N); len_l = march(centre of that voxel), or march(p) if there is none.
// march(x) is the density-weighted length of solid voxels between x and light l: the sum of
// density(v) * h over the samples fluenceMarchPoint(x, toward light l, h, k), k = 0, 1, ..., whose
// voxel (fluenceVoxelOf) is in the grid and solid, after the first sample that is not (the solid
// samples before it are the voxel staircase around x, not a shadow) as long as they are surface
// voxels or the first sample; a solid sample past the first that is not a surface voxel, before the
// march has left the object, means x is buried (a gap thinner than a voxel between it and the light, filled by the voxelization), and
// every solid sample counts from the first; the march stops at the first
// sample outside the grid, at the first sample at or beyond the light's distance (point and spot
// lights), or once extinction_c * len passes STEPMAP_FLUENCE_SHADOW_LIMIT for every channel. The
// power goes to the first
// solid voxel among fluenceDepositPoint(p, N, 1 / (reducedExtinction_c * d_p), h, 0..2) (N the
// triangle's unit normal, d_p the density of p's voxel if solid, else 1), else the solid voxel of
// the 3x3x3 block around p's voxel whose centre is nearest p (loop z, y, x from -1 to 1; the first of
// equal distances), else it is lost (lostPower).
// With medium.unscattered, light l's term is also multiplied by 1 - exp(-extinction_c * chord_l) of
// the sample's shadow voxel (fluence_shared.h; a sample with no shadow voxel keeps its power), and
// what that takes off is added to out.unscatteredPower.
void fluenceSource(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                   const shader::LightList& lights, const FluenceMedium& medium, const std::vector<float>& density,
                   const VoxelGrid& grid, FluenceGrid& out);

// Solves the system of fluence_shared.h for out.source (Eigen: conjugate gradient with a diagonal
// preconditioner, in double, to a relative residual |b - A phi| / |b| of 1e-10, one solve per
// channel, the solid voxels the unknowns) into out.phi. Throws std::invalid_argument if a solid
// voxel has sigma_t' <= 0 (density 0: D would be infinite) and std::runtime_error if the solve does
// not converge. Where the true phi is below what the tolerance resolves (optically very thick
// media, far from the light) phi may come out exactly 0.
void fluenceSolve(const FluenceMedium& medium, const std::vector<float>& density, const VoxelGrid& grid, FluenceGrid& out);

// Power balance of a solution: injected = sum of the source, absorbed = sum of sigma_a_i h^3 phi_i,
// escaped = sum over open faces of J_i h^2 (all channels together).
struct FluenceBalance {
    double injected = 0.0, absorbed = 0.0, escaped = 0.0;
};
FluenceBalance fluenceBalance(const FluenceMedium& medium, const std::vector<float>& density, const VoxelGrid& grid,
                              const FluenceGrid& f);

// The light-depth volume (fluence_shared.h), per light in use and voxel (light l's voxel v at
// l * voxelCount() + v), at the solid voxels; 0 elsewhere.
std::vector<float> fluenceLightDepth(const shader::LightList& lights, const FluenceMedium& medium, const std::vector<float>& density,
                                     const VoxelGrid& grid);

// Per welded vertex, the sum of its render vertices' normals (what shade_fluence.comp sums).
std::vector<glm::vec3> weldedNormalSums(const std::vector<uint32_t>& weldIndex, size_t weldedCount,
                                        const std::vector<glm::vec3>& renderNormals);

// shade_fluence.comp on the CPU: per welded vertex (grid.channels floats each) the metaball gather
// of grid.radiance (reference::shade), times fluenceExitFactor(cos_o) if settings.directionalExit,
// plus, if settings.singleScattering, the marched single scattering of fluence_shared.h with
// `lightDepth` (fluenceLightDepth). normals: weldedNormalSums; eye: the camera in the grid's frame.
std::vector<float> fluenceShade(const std::vector<glm::vec3>& vertices, const std::vector<glm::vec3>& normals, glm::vec3 eye,
                                const shader::LightList& lights, const FluenceMedium& medium, const PropagationSettings& settings,
                                const std::vector<float>& density, const VoxelGrid& grid, const std::vector<float>& lightDepth,
                                uint32_t* unshaded = nullptr);

// The whole method: density, source, solve, then grid.radiance = the exitance fluenceExitance at the
// surface voxels (0 elsewhere), per channel. grid.channels must be set (1 or 3; else
// std::invalid_argument, as for the other functions here).
// With `settings`, the source leaves out the unscattered share if settings.unscattered and
// FluenceGrid::lightDepth is filled if settings.singleScattering; without, the diffusion alone.
FluenceGrid fluence(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                    const shader::LightList& lights, const Material& material, VoxelGrid& grid);
FluenceGrid fluence(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                    const shader::LightList& lights, const Material& material, const PropagationSettings& settings,
                    VoxelGrid& grid);

} // namespace stepmap::reference
