// CPU reference implementations of every GPU stage, written plainly so tests can trust them.
// The GPU passes must reproduce these results: voxel occupancy and surface flags exactly, `a` to
// 1e-5, `w` to 1e-4 relative, vertex radiance to 1e-4 relative.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/grid.h"
#include "core/material.h"
#include "core/mesh.h"
#include "density_shared.h"
#include "light_shared.h"

namespace stepmap::reference {

// Everything the stages compute on the voxel grid. Arrays are indexed by GridSpec::index.
// Per-channel arrays (cost, w, radiance) hold `channels` blocks of voxelCount() values, channel
// c at offset c * voxelCount(). channels is 1 for a grey material, 3 for RGB.
struct VoxelGrid {
    GridSpec spec;
    int channels = 1;
    std::vector<uint8_t> solid;    // 1 where the voxel centre is inside the mesh
    std::vector<uint8_t> surface;  // 1 where solid and fewer than 6 face neighbours are solid
    std::vector<double> lambertSum; // eq. (2) numerator:   sum_t s(t) * max(0, -L.N(t))
    std::vector<double> areaSum;    // eq. (2) denominator: sum_t s(t)
    std::vector<float> a;          // eq. (1): -ln(e * T); +inf where not a source
    std::vector<float> cost;       // eq. (3) cost per world unit of entering the voxel; 0 if not solid
    std::vector<float> w;          // the step map (optical depth); +inf where unreached
    std::vector<float> radiance;   // eq. (5): exp(-w) where w < cutoff depth, else 0
    std::vector<float> exactW;     // soft-min propagation only: the exact step map w* it started from (else empty)
    // Several step maps (reference/multi.h) only: `maps` step maps, w then holds maps * channels
    // blocks (map k, channel c at (k * channels + c) * voxelCount()), each started from its own
    // sources mapSources (block k); radiance keeps `channels` blocks, the weighted sum over the maps.
    int maps = 1;
    std::vector<float> mapSources; // a per map and voxel (empty: one map, from a)
    std::vector<float> mapWeights; // weight_k of each map's exp(-w_k) in the radiance
    // The fluence method (reference/fluence.h) only: the light power deposited per voxel and
    // channel (per unit irradiance) and the fluence solving the diffusion system; radiance then
    // holds the surface voxels' exitance. Empty for the step map.
    std::vector<double> fluenceSource;
    std::vector<float> fluence;
    // With single scattering on: the light-depth volume, per light in use and voxel (solid voxels).
    std::vector<float> fluenceLightDepth;
};

// Solid voxelization by ray parity along +z. For each column (x, y) the ray runs through the
// voxel centres at (cx, cy); a voxel is solid when an odd number of triangles cross the column
// strictly below its centre (shaders/shared/geometry.h: columnCrossing + crossingBelow, with the
// top-left rule for points on shared edges). `positions`/`indices` are in the grid's frame.
// Surface: solid with at least one of the 6 face neighbours not solid (outside the grid counts as
// not solid). Fills spec, solid and surface; resizes the other arrays to match.
// `robust` (for open meshes, Mesh::boundaryEdges > 0): the same parity test also along x (rays
// through (cy, cz), coordinates seen as (y, z, x)) and along y ((z, x, y)); a voxel is solid when
// at least two of the three directions say so, so a ray through a hole cannot leak on its own.
VoxelGrid voxelize(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                   const GridSpec& spec, bool robust = false);

// Light initialisation, eq. (1)-(2), for a directional light travelling along `lightDir` (unit,
// grid frame). A triangle t contributes to every *surface* voxel whose box grown to twice its
// edge (centre +- voxelSize on each axis) touches t (geometry.h: triangleOverlapsBox): so every
// surface voxel of a closed mesh receives at least the triangles crossing it or its face
// neighbours. With n = cross(b - a, c - a): s(t) = |n| / 2, s(t) * max(0, -L.N(t)) =
// max(0, -dot(L, n)) / 2. e = lambertSum / areaSum; a = -ln(e * T) where areaSum > 0 and
// e * T > 0, else +inf.
void light(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
           glm::vec3 lightDir, float transmittance, VoxelGrid& grid);

// The same for any list of lights (light_shared.h; engine/render/light_list.h makes one from a
// scene's lights): a triangle's Lambert term is the sum over the lights of litFacing (share x
// inverse-square falloff x spot cone x max(0, -L.n), L from the light to the triangle's centroid
// for point and spot lights), summed in float in list order as the shader does. The lights' e add
// before the step map, eq. (2) summed over lights.
void light(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
           const shader::LightList& lights, float transmittance, VoxelGrid& grid);

// The list holding one directional light of share 1 along `lightDir` (grid frame).
shader::LightList singleDirectionalLight(glm::vec3 lightDir);

// Step cost per world unit of entering each voxel, eq. (3) with p = 1 / (4 pi) (g = 0):
// (sigma_s + sigma_a) * p * density(voxel centre), per channel; 0 for voxels that are not solid.
// `objectFromGrid` maps grid-frame voxel centres into the frame the density field is defined in
// (identity for a static mesh). Density is sampled trilinearly (sampleDensity).
// Sets channels from the material (1 when isGrey(), else 3) and resizes cost, w and radiance to match.
void cost(const Material& material, const glm::mat4& objectFromGrid, VoxelGrid& grid);
// The same with the density looked up at densityRestPosition(voxel centre, warp)
// (density_shared.h): the renderer's path, where the field follows a deforming mesh.
void cost(const Material& material, const shader::DensityWarp& warp, VoxelGrid& grid);

// Trilinear sample of a density field at point p (its frame), clamped to the box edges.
float sampleDensity(const DensityField& field, glm::vec3 p);

// The step map, eq. (3): multi-source shortest path by Dijkstra with a binary heap, per channel.
// Sources: voxels with finite a, starting at w = a. Moving from u into a solid neighbour v (26-
// neighbourhood) costs fl(cost(v) * R), R = the centre distance in world units, taken as the
// float values voxelSize, voxelSize * 1.41421356f, voxelSize * 1.73205081f (stepLengths()).
// w(v) = fl(w(u) + fl(cost(v) * R)). Voxels whose w reaches the cutoff depth are not expanded, so
// every voxel with w < cutoff is exact and every other holds a value >= cutoff, or +inf.
// Several step maps (mapSources set): maps * channels step maps, map k's from mapSources block k,
// channel c's with cost block c.
void propagate(const PropagationSettings& settings, VoxelGrid& grid);

// Soft-min propagation (issue 6, docs/method.md, "Soft-min propagation"): replaces the
// exact step map grid.w (from propagate) by its smooth minimum at temperature `temperature` (tau,
// world-independent optical depth units), per channel. Every voxel v with w*(v) below the cutoff
// depth gets s(v) = -tau ln(exp(-a(v)/tau) + sum_{u in F(v)} exp(-(s(u) + fl(cost(v) R)) / tau)),
// F(v) = the 26-neighbours with w*(u) < w*(v) - fl(cost(v) h) / 2 (a DAG, so s is unique), the source term only where
// a(v) is finite, each term accumulated with softminAdd (softmin_shared.h) over the neighbours in
// z, y, x order; s(v) is held at most w*(v). Voxels at or past the cutoff keep w*. Solved in
// increasing order of w*. Keeps w* in grid.exactW. tau = 0 leaves grid.w untouched: the paper's
// method exactly. Note F(v) depends on comparisons of w*: a w* that differs in its last bits (the
// GPU's, within reference.h's 1e-4) can change F(v), so the GPU test runs this on the GPU's w*.
void softminPropagate(float temperature, const PropagationSettings& settings, VoxelGrid& grid);

// The three step lengths of the 26-neighbourhood, in world units, as floats (face, edge, corner).
glm::vec3 stepLengths(float voxelSize);

// eq. (5): radiance = exp(-w) where w < cutoff depth, else 0. With several step maps (maps > 1 or
// mapSources set), per channel the sum over the maps k of mapWeights[k] * that, in float, in order.
void radiance(const PropagationSettings& settings, VoxelGrid& grid);

// Per-vertex shading, eq. (6) in its normalised reading (docs/method.md): for a vertex x (grid frame),
// take the voxel containing it, ijk = floor((x - origin) * invVoxelSize) clamped into the grid,
// where invVoxelSize = 1.0f / voxelSize. A(x) = the surface voxels in the 3x3x3 block around ijk;
// if none, the 5x5x5 block; if still none, the vertex gets 0 and is counted in `unshaded`.
// I(x) = sum_u L(u) k(u, x) / sum_u k(u, x), k = exp(-2 |centre(u) - x| / (sqrt(3) * voxelSize)).
// Returns `channels` values per vertex (vertex-major: vertex i channel c at i * channels + c).
// shadedMask (if given): 1 for each vertex that found a surface voxel, 0 for the unshaded ones.
std::vector<float> shade(const std::vector<glm::vec3>& vertices, const VoxelGrid& grid, uint32_t* unshaded = nullptr,
                         std::vector<uint8_t>* shadedMask = nullptr);

} // namespace stepmap::reference
