// Tests of the CPU reference stages (engine/reference/reference.h) on small procedural meshes.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/grid.h"
#include "geometry.h"
#include "reference/reference.h"

namespace stepmap::reference {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = 3.14159265358979323846;

// --- Test meshes ---------------------------------------------------------------------------

struct TestMesh {
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;
};

// Flip every triangle whose normal points towards `inside` (valid for shapes star-shaped about it).
void orientOutward(TestMesh& m, glm::vec3 inside) {
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                  c = m.positions[m.indices[t + 2]];
        glm::vec3 n = glm::cross(b - a, c - a);
        if (glm::dot(n, (a + b + c) / 3.0f - inside) < 0.0f) std::swap(m.indices[t + 1], m.indices[t + 2]);
    }
}

// Icosahedron subdivided `levels` times and pushed onto the sphere: 20 * 4^levels triangles.
TestMesh icosphere(float radius, int levels, glm::vec3 centre = glm::vec3(0.0f)) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<glm::vec3> unit = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                   {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    for (glm::vec3& p : unit)
        p = glm::normalize(p);
    std::vector<uint32_t> faces = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                                   4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                                   6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
        auto midpoint = [&](uint32_t i, uint32_t j) {
            auto key = std::minmax(i, j);
            auto found = midpoints.find(key);
            if (found != midpoints.end()) return found->second;
            uint32_t index = uint32_t(unit.size());
            unit.push_back(glm::normalize(unit[i] + unit[j]));
            midpoints[key] = index;
            return index;
        };
        std::vector<uint32_t> next;
        for (size_t f = 0; f < faces.size(); f += 3) {
            uint32_t a = faces[f], b = faces[f + 1], c = faces[f + 2];
            uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        faces = std::move(next);
    }
    TestMesh m;
    for (glm::vec3 p : unit)
        m.positions.push_back(centre + radius * p);
    m.indices = faces;
    orientOutward(m, centre);
    return m;
}

// An axis-aligned box of 12 triangles.
TestMesh box(glm::vec3 lo, glm::vec3 hi) {
    TestMesh m;
    for (int i = 0; i < 8; ++i)
        m.positions.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
    m.indices = {0, 2, 1, 1, 2, 3,  // z = lo
                 4, 5, 6, 5, 7, 6,  // z = hi
                 0, 1, 4, 1, 5, 4,  // y = lo
                 2, 6, 3, 3, 6, 7,  // y = hi
                 0, 4, 2, 2, 4, 6,  // x = lo
                 1, 3, 5, 3, 7, 5}; // x = hi
    orientOutward(m, (lo + hi) * 0.5f);
    return m;
}

// A box whose top face is a fan of four triangles around its centre, so that a column through
// the top centre passes through a vertex shared by four triangles.
TestMesh boxWithFanTop(glm::vec3 lo, glm::vec3 hi) {
    TestMesh m = box(lo, hi);
    std::vector<uint32_t> kept;
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        bool top = true;
        for (int k = 0; k < 3; ++k)
            top = top && m.positions[m.indices[t + k]].z == hi.z;
        if (!top) kept.insert(kept.end(), m.indices.begin() + long(t), m.indices.begin() + long(t) + 3);
    }
    uint32_t centre = uint32_t(m.positions.size());
    m.positions.push_back({(lo.x + hi.x) * 0.5f, (lo.y + hi.y) * 0.5f, hi.z});
    kept.insert(kept.end(), {4, 5, centre, 5, 7, centre, 7, 6, centre, 6, 4, centre});
    m.indices = kept;
    orientOutward(m, (lo + hi) * 0.5f);
    return m;
}

TestMesh transformed(const TestMesh& m, const glm::mat4& matrix) {
    TestMesh r = m;
    for (glm::vec3& p : r.positions)
        p = glm::vec3(matrix * glm::vec4(p, 1.0f));
    return r;
}

Bounds boundsOf(const TestMesh& m) {
    Bounds b{m.positions[0], m.positions[0]};
    for (glm::vec3 p : m.positions) {
        b.min = glm::min(b.min, p);
        b.max = glm::max(b.max, p);
    }
    return b;
}

// Enclosed volume by the divergence theorem.
double meshVolume(const TestMesh& m) {
    double v = 0.0;
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        glm::dvec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                   c = m.positions[m.indices[t + 2]];
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

// Largest signed distance of p from the face planes of a convex mesh: < 0 inside, > 0 outside.
double convexSignedDistance(const TestMesh& m, glm::dvec3 p) {
    double worst = -std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        glm::dvec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                   c = m.positions[m.indices[t + 2]];
        glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
        worst = std::max(worst, glm::dot(n, p - a));
    }
    return worst;
}

size_t solidCount(const VoxelGrid& g) {
    return size_t(std::count(g.solid.begin(), g.solid.end(), uint8_t(1)));
}

bool onPadding(const GridSpec& s, int x, int y, int z) {
    return x == 0 || y == 0 || z == 0 || x == s.dims.x - 1 || y == s.dims.y - 1 || z == s.dims.z - 1;
}

// The whole CPU pipeline for a mesh in its own frame, fitted with N voxels.
VoxelGrid runPipeline(const TestMesh& m, int N, glm::vec3 lightDir, const Material& material,
                      const PropagationSettings& settings) {
    VoxelGrid g = voxelize(m.positions, m.indices, fitGrid(boundsOf(m), N));
    light(m.positions, m.indices, lightDir, material.transmittance, g);
    cost(material, glm::mat4(1.0f), g);
    propagate(settings, g);
    radiance(settings, g);
    return g;
}

PropagationSettings cutoffOff() {
    PropagationSettings s;
    s.cutoffRadiance = 0.0f;
    return s;
}

// --- Voxelization ----------------------------------------------------------------------------

TEST(ReferenceVoxelize, SphereVolumeIsCloseToAnalytic) {
    TestMesh sphere = icosphere(1.0f, 4);
    const double analytic = 4.0 / 3.0 * kPi;
    const double polyhedron = meshVolume(sphere);
    for (int N : {32, 64}) {
        VoxelGrid g = voxelize(sphere.positions, sphere.indices, fitGrid(boundsOf(sphere), N));
        double h = g.spec.voxelSize;
        double volume = double(solidCount(g)) * h * h * h;
        EXPECT_NEAR(volume / analytic, 1.0, 0.03) << "N = " << N;
        EXPECT_NEAR(volume / polyhedron, 1.0, N == 32 ? 0.02 : 0.01) << "N = " << N;
    }
}

TEST(ReferenceVoxelize, AxisAlignedBoxGivesExactVoxels) {
    GridSpec spec;
    spec.dims = {8, 6, 9};
    spec.origin = {0.0f, 0.0f, 0.0f};
    spec.voxelSize = 1.0f;
    // Centres at i + 0.5: x in (1.2, 5.6) -> 1..5, y in (0.7, 3.3) -> 1..2, z in (2.1, 6.4) -> 2..5.
    TestMesh m = box({1.2f, 0.7f, 2.1f}, {5.6f, 3.3f, 6.4f});
    VoxelGrid g = voxelize(m.positions, m.indices, spec);
    EXPECT_EQ(solidCount(g), 5u * 2u * 4u);
    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x) {
                bool inside = x >= 1 && x <= 5 && y >= 1 && y <= 2 && z >= 2 && z <= 5;
                EXPECT_EQ(g.solid[spec.index(x, y, z)], inside ? 1 : 0) << x << " " << y << " " << z;
            }
    // Every array the later stages fill is sized for the grid.
    EXPECT_EQ(g.channels, 1);
    EXPECT_EQ(g.lambertSum.size(), spec.voxelCount());
    EXPECT_EQ(g.areaSum.size(), spec.voxelCount());
    EXPECT_EQ(g.a.size(), spec.voxelCount());
    EXPECT_EQ(g.cost.size(), spec.voxelCount());
    EXPECT_EQ(g.w.size(), spec.voxelCount());
    EXPECT_EQ(g.radiance.size(), spec.voxelCount());
}

TEST(ReferenceVoxelize, FittedUnitCubeFillsAllButPadding) {
    TestMesh cube = box({0, 0, 0}, {1, 1, 1});
    const int N = 16;
    VoxelGrid g = voxelize(cube.positions, cube.indices, fitGrid(boundsOf(cube), N));
    ASSERT_EQ(g.spec.dims, glm::ivec3(N + 2));
    EXPECT_EQ(solidCount(g), size_t(N * N * N));
    for (int z = 0; z < N + 2; ++z)
        for (int y = 0; y < N + 2; ++y)
            for (int x = 0; x < N + 2; ++x)
                EXPECT_EQ(g.solid[g.spec.index(x, y, z)], onPadding(g.spec, x, y, z) ? 0 : 1);
}

// Columns exactly through shared edges, a vertex shared by four triangles, and the outline of the
// projection: the top-left rule must count each crossing once, so no column leaks.
TEST(ReferenceVoxelize, ColumnsThroughEdgesAndVerticesDoNotLeak) {
    GridSpec spec;
    spec.dims = {7, 7, 7};
    spec.origin = {-1.5f, -1.5f, -1.0f};
    spec.voxelSize = 1.0f; // column centres at integer x, y: on the box's edges and diagonals
    for (const TestMesh& m : {box({0, 0, 0}, {4, 4, 4}), boxWithFanTop({0, 0, 0}, {4, 4, 4})}) {
        VoxelGrid g = voxelize(m.positions, m.indices, spec);
        for (int y = 0; y < 7; ++y)
            for (int x = 0; x < 7; ++x) {
                // Centre z of layer k is k - 0.5: layers 1..4 lie inside the box.
                int solidLayers = 0;
                for (int z = 0; z < 7; ++z)
                    solidLayers += g.solid[spec.index(x, y, z)];
                bool full = true, empty = true;
                for (int z = 1; z <= 4; ++z) {
                    full = full && g.solid[spec.index(x, y, z)];
                    empty = empty && !g.solid[spec.index(x, y, z)];
                }
                EXPECT_TRUE((full && solidLayers == 4) || (empty && solidLayers == 0))
                    << "column " << x << " " << y;
                // Columns strictly inside the projection (x, y in 1..3 at centres 0..4 minus the outline).
                bool strictlyInside = x >= 2 && x <= 4 && y >= 2 && y <= 4;
                if (strictlyInside) {
                    EXPECT_TRUE(full) << "column " << x << " " << y;
                }
                bool outside = x < 1 || x > 5 || y < 1 || y > 5;
                if (outside) {
                    EXPECT_TRUE(empty) << "column " << x << " " << y;
                }
            }
    }
}

TEST(ReferenceVoxelize, MatchesPointInConvexMeshAwayFromTheSurface) {
    glm::mat4 rotation = glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(0.3f, -0.8f, 0.5f)));
    glm::mat4 placement = glm::translate(glm::mat4(1.0f), glm::vec3(0.31f, -1.7f, 2.2f)) * rotation;
    const TestMesh shapes[] = {transformed(box({-0.6f, -0.3f, -0.45f}, {0.6f, 0.3f, 0.45f}), placement),
                               transformed(icosphere(0.8f, 2), placement)};
    for (const TestMesh& m : shapes) {
        VoxelGrid g = voxelize(m.positions, m.indices, fitGrid(boundsOf(m), 24));
        const GridSpec& s = g.spec;
        size_t checked = 0;
        for (int z = 0; z < s.dims.z; ++z)
            for (int y = 0; y < s.dims.y; ++y)
                for (int x = 0; x < s.dims.x; ++x) {
                    double d = convexSignedDistance(m, glm::dvec3(s.center(x, y, z)));
                    if (std::abs(d) < 1e-3 * s.voxelSize) continue;
                    ++checked;
                    ASSERT_EQ(g.solid[s.index(x, y, z)], d < 0.0 ? 1 : 0)
                        << x << " " << y << " " << z << " d " << d;
                }
        EXPECT_GT(checked, s.voxelCount() * 99 / 100);
    }
}

TEST(ReferenceVoxelize, PaddingLayerIsNeverSolid) {
    glm::mat4 tilt = glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(1.0f, 1.0f, 0.0f));
    const TestMesh shapes[] = {icosphere(1.0f, 4), box({0, 0, 0}, {1, 0.5f, 0.25f}),
                               box({0, 0, 0}, {1, 1, 0.05f}), transformed(icosphere(1.0f, 3), tilt),
                               transformed(box({0, 0, 0}, {1, 2, 3}), tilt)};
    for (const TestMesh& m : shapes)
        for (int N : {16, 32, 64}) {
            VoxelGrid g = voxelize(m.positions, m.indices, fitGrid(boundsOf(m), N));
            const GridSpec& s = g.spec;
            for (int z = 0; z < s.dims.z; ++z)
                for (int y = 0; y < s.dims.y; ++y)
                    for (int x = 0; x < s.dims.x; ++x)
                        if (onPadding(s, x, y, z)) {
                            ASSERT_EQ(g.solid[s.index(x, y, z)], 0) << N;
                        }
            EXPECT_GT(solidCount(g), 0u);
        }
}

TEST(ReferenceVoxelize, SurfaceIsSolidWithAMissingFaceNeighbour) {
    TestMesh sphere = icosphere(1.0f, 4);
    VoxelGrid g = voxelize(sphere.positions, sphere.indices, fitGrid(boundsOf(sphere), 32));
    const GridSpec& s = g.spec;
    auto solidAt = [&](int x, int y, int z) { return s.contains(x, y, z) && g.solid[s.index(x, y, z)]; };
    size_t surfaceCount = 0;
    for (int z = 0; z < s.dims.z; ++z)
        for (int y = 0; y < s.dims.y; ++y)
            for (int x = 0; x < s.dims.x; ++x) {
                bool missing = !solidAt(x - 1, y, z) || !solidAt(x + 1, y, z) || !solidAt(x, y - 1, z) ||
                               !solidAt(x, y + 1, z) || !solidAt(x, y, z - 1) || !solidAt(x, y, z + 1);
                bool expected = solidAt(x, y, z) && missing;
                ASSERT_EQ(g.surface[s.index(x, y, z)], expected ? 1 : 0) << x << " " << y << " " << z;
                surfaceCount += expected;
            }
    // Samples: the centre is interior; the top of the middle column is surface; outside is neither.
    int mid = s.dims.x / 2;
    EXPECT_TRUE(g.solid[s.index(mid, mid, mid)]);
    EXPECT_FALSE(g.surface[s.index(mid, mid, mid)]);
    int top = s.dims.z - 1;
    while (!g.solid[s.index(mid, mid, top)])
        --top;
    EXPECT_TRUE(g.surface[s.index(mid, mid, top)]);
    EXPECT_FALSE(g.surface[s.index(0, 0, 0)]);
    // The 6-neighbour shell holds max(|n.x|, |n.y|, |n.z|) / h^2 voxels per unit area, which
    // averages 0.83 over a sphere: about 0.83 * 4 pi r^2 / h^2 voxels.
    double shell = 0.83 * 4.0 * kPi / (double(s.voxelSize) * s.voxelSize);
    EXPECT_NEAR(double(surfaceCount) / shell, 1.0, 0.1);
}

// --- Light -----------------------------------------------------------------------------------

TEST(ReferenceLight, EverySurfaceVoxelOfAClosedMeshGetsArea) {
    glm::mat4 tilt = glm::rotate(glm::mat4(1.0f), 0.9f, glm::normalize(glm::vec3(1.0f, -2.0f, 0.5f)));
    const TestMesh shapes[] = {icosphere(1.0f, 4), box({0, 0, 0}, {1, 1, 1}), box({0, 0, 0}, {1, 1, 0.05f}),
                               transformed(box({0, 0, 0}, {1, 0.6f, 0.3f}), tilt),
                               transformed(icosphere(0.5f, 3), tilt)};
    for (const TestMesh& m : shapes)
        for (int N : {32, 64}) {
            VoxelGrid g = voxelize(m.positions, m.indices, fitGrid(boundsOf(m), N));
            light(m.positions, m.indices, glm::normalize(glm::vec3(0.2f, -0.3f, -1.0f)), 0.5f, g);
            size_t surfaceCount = 0;
            for (size_t v = 0; v < g.spec.voxelCount(); ++v) {
                if (g.surface[v]) {
                    ++surfaceCount;
                    ASSERT_GT(g.areaSum[v], 0.0) << "N = " << N << " voxel " << v;
                    ASSERT_GE(g.lambertSum[v], 0.0);
                    ASSERT_LE(g.lambertSum[v], g.areaSum[v] * (1.0 + 1e-12));
                } else {
                    ASSERT_EQ(g.areaSum[v], 0.0);
                    ASSERT_EQ(g.a[v], kInf);
                }
            }
            EXPECT_GT(surfaceCount, 0u);
        }
}

TEST(ReferenceLight, CubeLitFromAboveLightsOnlyItsTopFace) {
    TestMesh cube = box({0, 0, 0}, {1, 1, 1});
    const int N = 8;
    const float T = 0.5f;
    VoxelGrid g = voxelize(cube.positions, cube.indices, fitGrid(boundsOf(cube), N));
    light(cube.positions, cube.indices, glm::vec3(0.0f, 0.0f, -1.0f), T, g);
    const GridSpec& s = g.spec;
    const float topA = float(-std::log(double(T)));
    int top = 0, rim = 0, dark = 0;
    for (int z = 1; z <= N; ++z)
        for (int y = 1; y <= N; ++y)
            for (int x = 1; x <= N; ++x) {
                size_t v = s.index(x, y, z);
                if (!g.surface[v]) continue;
                double e = g.lambertSum[v] / g.areaSum[v];
                bool touchesSide = x <= 1 || y <= 1 || x >= N || y >= N;
                if (z == N && !touchesSide) { // touches the top face only
                    ++top;
                    EXPECT_EQ(e, 1.0);
                    EXPECT_EQ(g.a[v], topA);
                } else if (z == N) { // top face and one or two side faces
                    ++rim;
                    EXPECT_GT(e, 0.0);
                    EXPECT_LT(e, 1.0);
                    EXPECT_GT(g.a[v], topA);
                    EXPECT_LT(g.a[v], kInf);
                } else { // side and bottom faces face away from, or along, the light
                    ++dark;
                    EXPECT_EQ(g.lambertSum[v], 0.0);
                    EXPECT_EQ(g.a[v], kInf);
                }
            }
    EXPECT_EQ(top, (N - 2) * (N - 2));
    EXPECT_EQ(rim, 4 * (N - 1));
    EXPECT_EQ(dark, N * N * N - (N - 2) * (N - 2) * (N - 2) - N * N);
}

// The contract's grown box: a triangle reaches the voxels within one voxel edge of it, no further.
TEST(ReferenceLight, TriangleReachesVoxelsWithinTheGrownBox) {
    VoxelGrid g;
    g.spec.dims = {4, 4, 4};
    g.spec.voxelSize = 1.0f;
    g.solid.assign(g.spec.voxelCount(), 1);
    g.surface.assign(g.spec.voxelCount(), 1);
    // One large triangle at z = 2.25, covering every column; centres sit at z = k + 0.5.
    std::vector<glm::vec3> positions = {{-10, -10, 2.25f}, {30, -10, 2.25f}, {-10, 30, 2.25f}};
    light(positions, {0, 1, 2}, glm::vec3(0.0f, 0.0f, -1.0f), 0.5f, g);
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                size_t v = g.spec.index(x, y, z);
                bool reached = z == 1 || z == 2; // 0.75 and 0.25 away; layers 0 and 3 are 1.75 and 1.25
                EXPECT_EQ(g.areaSum[v], reached ? 800.0 : 0.0) << x << " " << y << " " << z;
                EXPECT_EQ(g.lambertSum[v], reached ? 800.0 : 0.0);
                EXPECT_EQ(g.a[v], reached ? float(-std::log(0.5)) : kInf);
            }
}

// The exact triangle / box overlap in double (separating axis theorem over the 13 axes): the
// smallest gap between the box's and the triangle's projections, > 0 where they overlap.
double overlapMargin(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 centre, double h) {
    const glm::dvec3 e[3] = {b - a, c - b, a - c};
    std::vector<glm::dvec3> axes = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, glm::cross(e[0], e[1])};
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 3; ++i) axes.push_back(glm::cross(glm::dvec3(i == 0, i == 1, i == 2), e[k]));
    double margin = std::numeric_limits<double>::infinity();
    for (glm::dvec3 axis : axes) {
        double length = glm::length(axis);
        if (length < 1e-12) continue;
        axis /= length;
        double pa = glm::dot(axis, a), pb = glm::dot(axis, b), pc = glm::dot(axis, c), p = glm::dot(axis, centre);
        double r = h * (std::fabs(axis.x) + std::fabs(axis.y) + std::fabs(axis.z));
        margin = std::min({margin, p + r - std::min({pa, pb, pc}), std::max({pa, pb, pc}) - (p - r)});
    }
    return margin;
}

// The light pass's touch test (geometry.h slabsContain: the bounds, the two-axes cover rule the
// GPU takes from bit masks, the other eleven slabs) against the exact overlap, for small
// triangles around voxels of a grid away from the origin, wherever the exact margin is clear of
// rounding. Both outcomes and the cover rule must occur.
TEST(ReferenceLight, TouchTestAgreesWithTheExactOverlap) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const float h = 0.03125f;
    const glm::vec3 origin(-1.7f, 0.3f, 2.9f);
    int touching = 0, separate = 0, byCover = 0, checked = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        glm::vec3 centre = origin + (glm::vec3(5.0f) + glm::floor(glm::vec3(unit(rng), unit(rng), unit(rng)) * 4.0f) + 0.5f) * h;
        float size = h * (0.05f + 1.5f * unit(rng) * unit(rng));
        glm::vec3 base = centre + (glm::vec3(unit(rng), unit(rng), unit(rng)) * 4.0f - 2.0f) * h;
        glm::vec3 a = base + (glm::vec3(unit(rng), unit(rng), unit(rng)) - 0.5f) * size;
        glm::vec3 b = base + (glm::vec3(unit(rng), unit(rng), unit(rng)) - 0.5f) * size;
        glm::vec3 c = base + (glm::vec3(unit(rng), unit(rng), unit(rng)) - 0.5f) * size;
        shader::TriangleSlabs slabs = shader::setupTriangleSlabs(a, b, c, glm::vec3(h));
        double margin = overlapMargin(a, b, c, centre, h);
        if (std::fabs(margin) < 1e-5 * h) continue;
        ++checked;
        bool touches = shader::slabsContain(slabs, centre);
        ASSERT_EQ(touches, margin > 0.0) << "trial " << trial << ", exact margin " << margin;
        (touches ? touching : separate) += 1;
        glm::bvec3 covers = shader::slabCovers(slabs, centre);
        if (touches && int(covers.x) + int(covers.y) + int(covers.z) >= 2 && !shader::slabAxesContain(slabs, centre))
            ADD_FAILURE() << "trial " << trial << ": covered on two axes but separated by an edge or normal axis";
        if (touches && int(covers.x) + int(covers.y) + int(covers.z) >= 2) ++byCover;
    }
    EXPECT_GT(checked, 19000);
    EXPECT_GT(touching, 2000);
    EXPECT_GT(separate, 2000);
    EXPECT_GT(byCover, 1000);
}

TEST(ReferenceLight, SphereBrightnessFollowsTheNormal) {
    TestMesh sphere = icosphere(1.0f, 4);
    VoxelGrid g = voxelize(sphere.positions, sphere.indices, fitGrid(boundsOf(sphere), 64));
    glm::vec3 L = glm::normalize(glm::vec3(0.3f, 0.2f, -1.0f));
    light(sphere.positions, sphere.indices, L, 0.5f, g);
    const GridSpec& s = g.spec;
    for (int z = 0; z < s.dims.z; ++z)
        for (int y = 0; y < s.dims.y; ++y)
            for (int x = 0; x < s.dims.x; ++x) {
                size_t v = s.index(x, y, z);
                if (!g.surface[v]) continue;
                glm::vec3 normal = glm::normalize(s.center(x, y, z));
                double expected = std::max(0.0f, -glm::dot(L, normal));
                ASSERT_NEAR(g.lambertSum[v] / g.areaSum[v], expected, 0.15) << x << " " << y << " " << z;
            }
}

// --- Medium ----------------------------------------------------------------------------------

DensityField linearField() {
    // Values = 2 + x + 10 y + 100 z over the box [0,2]x[0,1]x[0,3] with unit sample spacing.
    DensityField f;
    f.dims = {3, 2, 4};
    f.boxMin = {0, 0, 0};
    f.boxMax = {2, 1, 3};
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 3; ++x)
                f.values.push_back(2.0f + float(x) + 10.0f * float(y) + 100.0f * float(z));
    return f;
}

TEST(ReferenceMedium, SampleDensityIsTrilinearAndClamped) {
    DensityField f = linearField();
    auto linear = [](glm::vec3 p) { return 2.0f + p.x + 10.0f * p.y + 100.0f * p.z; };
    EXPECT_EQ(sampleDensity(f, {1, 1, 2}), linear({1, 1, 2}));
    EXPECT_EQ(sampleDensity(f, {2, 1, 3}), linear({2, 1, 3}));
    EXPECT_NEAR(sampleDensity(f, {0.25f, 0.5f, 1.75f}), linear({0.25f, 0.5f, 1.75f}), 1e-4);
    EXPECT_NEAR(sampleDensity(f, {1.9f, 0.1f, 2.6f}), linear({1.9f, 0.1f, 2.6f}), 1e-4);
    // Outside the box: the nearest edge value.
    EXPECT_EQ(sampleDensity(f, {-5, -1, -2}), linear({0, 0, 0}));
    EXPECT_EQ(sampleDensity(f, {9, 9, 9}), linear({2, 1, 3}));
    EXPECT_NEAR(sampleDensity(f, {0.5f, 7, -1}), linear({0.5f, 1, 0}), 1e-5);
    EXPECT_EQ(sampleDensity(DensityField{}, {0, 0, 0}), 1.0f);
}

TEST(ReferenceMedium, CostIsSigmaTimesPhaseTimesDensityOnSolidVoxels) {
    TestMesh cube = box({0, 0, 0}, {2, 1, 3});
    VoxelGrid g = voxelize(cube.positions, cube.indices, fitGrid(boundsOf(cube), 12));
    const GridSpec& s = g.spec;
    const size_t n = s.voxelCount();

    Material grey;
    cost(grey, glm::mat4(1.0f), g);
    ASSERT_EQ(g.channels, 1);
    ASSERT_EQ(g.cost.size(), n);
    for (size_t v = 0; v < n; ++v)
        ASSERT_EQ(g.cost[v], g.solid[v] ? stepCostPerUnit(grey, 0) : 0.0f);

    Material rgb;
    rgb.sigmaS = {60.0f, 100.0f, 140.0f};
    rgb.sigmaA = {1.0f, 2.0f, 3.0f};
    rgb.density = linearField();
    glm::mat4 objectFromGrid = glm::translate(glm::mat4(1.0f), glm::vec3(0.1f, 0.0f, -0.2f));
    cost(rgb, objectFromGrid, g);
    ASSERT_EQ(g.channels, 3);
    ASSERT_EQ(g.cost.size(), 3 * n);
    ASSERT_EQ(g.w.size(), 3 * n);
    ASSERT_EQ(g.radiance.size(), 3 * n);
    for (int z = 0; z < s.dims.z; ++z)
        for (int y = 0; y < s.dims.y; ++y)
            for (int x = 0; x < s.dims.x; ++x) {
                size_t v = s.index(x, y, z);
                glm::vec3 p = glm::vec3(objectFromGrid * glm::vec4(s.center(x, y, z), 1.0f));
                float density = sampleDensity(rgb.density, p);
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(g.cost[size_t(c) * n + v],
                              g.solid[v] ? stepCostPerUnit(rgb, c, density) : 0.0f);
            }
}

// --- Propagation -----------------------------------------------------------------------------

// Relax every edge of the whole grid until nothing changes, with the same float operations as
// the contract: an independent check of the Dijkstra.
std::vector<float> bellmanFord(const VoxelGrid& g) {
    const GridSpec& s = g.spec;
    const size_t n = s.voxelCount();
    const glm::vec3 lengths = stepLengths(s.voxelSize);
    std::vector<float> w(size_t(g.channels) * n, kInf);
    for (int c = 0; c < g.channels; ++c) {
        float* wc = w.data() + size_t(c) * n;
        const float* costc = g.cost.data() + size_t(c) * n;
        for (size_t v = 0; v < n; ++v)
            wc[v] = g.a[v];
        for (bool changed = true; changed;) {
            changed = false;
            for (int z = 0; z < s.dims.z; ++z)
                for (int y = 0; y < s.dims.y; ++y)
                    for (int x = 0; x < s.dims.x; ++x) {
                        float from = wc[s.index(x, y, z)];
                        if (from == kInf) continue;
                        for (int dz = -1; dz <= 1; ++dz)
                            for (int dy = -1; dy <= 1; ++dy)
                                for (int dx = -1; dx <= 1; ++dx) {
                                    int moved = std::abs(dx) + std::abs(dy) + std::abs(dz);
                                    if (moved == 0 || !s.contains(x + dx, y + dy, z + dz)) continue;
                                    size_t v = s.index(x + dx, y + dy, z + dz);
                                    if (!g.solid[v]) continue;
                                    float step = costc[v] * lengths[moved - 1];
                                    float candidate = from + step;
                                    if (candidate < wc[v]) {
                                        wc[v] = candidate;
                                        changed = true;
                                    }
                                }
                    }
        }
    }
    return w;
}

// A small grid with holes, per-channel random costs and random sources.
VoxelGrid randomGrid(uint32_t seed, int channels, float sourceShare = 0.04f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    VoxelGrid g;
    g.spec.dims = {11, 9, 7};
    g.spec.origin = {-0.3f, 0.2f, 0.1f};
    g.spec.voxelSize = 0.07f;
    g.channels = channels;
    const size_t n = g.spec.voxelCount();
    g.solid.resize(n);
    g.surface.assign(n, 0);
    g.a.assign(n, kInf);
    g.cost.assign(size_t(channels) * n, 0.0f);
    for (size_t v = 0; v < n; ++v) {
        g.solid[v] = unit(rng) < 0.85f;
        if (g.solid[v] && unit(rng) < sourceShare) g.a[v] = 2.0f * unit(rng);
        for (int c = 0; c < channels; ++c)
            if (g.solid[v]) g.cost[size_t(c) * n + v] = 0.2f + 40.0f * unit(rng) * unit(rng);
    }
    return g;
}

void expectBitEqual(const std::vector<float>& x, const std::vector<float>& y) {
    ASSERT_EQ(x.size(), y.size());
    for (size_t i = 0; i < x.size(); ++i)
        ASSERT_EQ(std::memcmp(&x[i], &y[i], sizeof(float)), 0) << i << ": " << x[i] << " vs " << y[i];
}

TEST(ReferencePropagate, DijkstraMatchesBellmanFordBitForBit) {
    for (uint32_t seed : {1u, 2u, 3u}) {
        VoxelGrid g = randomGrid(seed, 3);
        propagate(cutoffOff(), g);
        expectBitEqual(g.w, bellmanFord(g));
        size_t reached = 0;
        for (float w : g.w)
            reached += w < kInf;
        EXPECT_GT(reached, g.w.size() / 2);
    }
    // And on a voxelized, lit, heterogeneous sphere.
    TestMesh sphere = icosphere(1.0f, 3);
    Material marble;
    marble.sigmaS = {20.0f, 35.0f, 50.0f};
    marble.density.dims = {4, 4, 4};
    marble.density.boxMin = glm::vec3(-1.0f);
    marble.density.boxMax = glm::vec3(1.0f);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> density(0.1f, 3.0f);
    for (int i = 0; i < 64; ++i)
        marble.density.values.push_back(density(rng));
    VoxelGrid g = runPipeline(sphere, 16, glm::normalize(glm::vec3(1.0f, 0.5f, -0.3f)), marble, cutoffOff());
    ASSERT_EQ(g.channels, 3);
    expectBitEqual(g.w, bellmanFord(g));
}

TEST(ReferencePropagate, CutoffKeepsEveryValueBelowItExact) {
    PropagationSettings on; // default: 1/1024
    const float depth = on.cutoffDepth();
    auto check = [&](VoxelGrid g) {
        VoxelGrid exact = g;
        propagate(cutoffOff(), exact);
        propagate(on, g);
        size_t below = 0, above = 0, leftUnreached = 0;
        for (size_t i = 0; i < g.w.size(); ++i) {
            if (g.w[i] < depth) {
                ++below;
                ASSERT_EQ(g.w[i], exact.w[i]) << i;
            } else {
                ++above;
                ASSERT_GE(exact.w[i], depth) << i;
                ASSERT_GE(g.w[i], exact.w[i]) << i;
                leftUnreached += g.w[i] == kInf && exact.w[i] < kInf;
            }
        }
        EXPECT_GT(below, 0u);
        EXPECT_GT(above, 0u);
        EXPECT_GT(leftUnreached, 0u); // the cutoff did stop the expansion
    };
    VoxelGrid sparse = randomGrid(11, 1, 0.003f); // few sources, dense medium: deep voxels exist
    for (float& c : sparse.cost)
        c *= 5.0f;
    check(sparse);
    TestMesh sphere = icosphere(1.0f, 4);
    VoxelGrid g = voxelize(sphere.positions, sphere.indices, fitGrid(boundsOf(sphere), 32));
    light(sphere.positions, sphere.indices, glm::vec3(0.0f, 0.0f, -1.0f), 0.5f, g);
    cost(Material{}, glm::mat4(1.0f), g);
    check(g);
}

// A homogeneous slab, everything solid, one source.
VoxelGrid slab(glm::ivec3 dims, float voxelSize, float costPerUnit, glm::ivec3 source, float sourceA) {
    VoxelGrid g;
    g.spec.dims = dims;
    g.spec.voxelSize = voxelSize;
    const size_t n = g.spec.voxelCount();
    g.solid.assign(n, 1);
    g.surface.assign(n, 0);
    g.a.assign(n, kInf);
    g.a[g.spec.index(source.x, source.y, source.z)] = sourceA;
    g.cost.assign(n, costPerUnit);
    return g;
}

TEST(ReferencePropagate, SingleSourceInAHomogeneousSlab) {
    const float h = 0.05f, c = 7.3f, a0 = 0.25f;
    VoxelGrid g = slab({24, 12, 12}, h, c, {1, 1, 1}, a0);
    propagate(cutoffOff(), g);
    const glm::vec3 lengths = stepLengths(h);
    EXPECT_EQ(lengths, glm::vec3(h, h * 1.41421356f, h * 1.73205081f));
    for (int axisCount = 1; axisCount <= 3; ++axisCount) {
        float step = c * lengths[axisCount - 1];
        float w = a0;
        for (int n = 0; n <= 10; ++n) {
            glm::ivec3 p(1 + n, axisCount >= 2 ? 1 + n : 1, axisCount >= 3 ? 1 + n : 1);
            float got = g.w[g.spec.index(p.x, p.y, p.z)];
            ASSERT_EQ(got, w) << "axes " << axisCount << " steps " << n; // the float sums, step by step
            double ideal = a0 + double(c) * h * std::sqrt(double(axisCount)) * n;
            ASSERT_NEAR(got, ideal, 1e-5 * ideal);
            w = w + step;
        }
    }
    // Every voxel is reached; nothing is below the source.
    for (float w : g.w) {
        ASSERT_LT(w, kInf);
        ASSERT_GE(w, a0);
    }
}

TEST(ReferencePropagate, NeverEntersEmptyVoxels) {
    // Two solid slabs separated by an empty layer: the far one stays unreached.
    VoxelGrid g = slab({6, 6, 7}, 0.1f, 5.0f, {2, 2, 1}, 0.0f);
    for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 6; ++x) {
            g.solid[g.spec.index(x, y, 3)] = 0;
            g.cost[g.spec.index(x, y, 3)] = 0.0f;
        }
    propagate(cutoffOff(), g);
    for (int z = 0; z < 7; ++z)
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 6; ++x) {
                float w = g.w[g.spec.index(x, y, z)];
                if (z < 3) {
                    EXPECT_LT(w, kInf);
                } else {
                    EXPECT_EQ(w, kInf);
                }
            }
}

TEST(ReferencePropagate, RadianceIsExpOfMinusDepthBelowTheCutoff) {
    VoxelGrid g = randomGrid(5, 3);
    PropagationSettings on;
    propagate(on, g);
    radiance(on, g);
    ASSERT_EQ(g.radiance.size(), g.w.size());
    size_t lit = 0;
    for (size_t i = 0; i < g.w.size(); ++i) {
        if (g.w[i] < on.cutoffDepth()) {
            ++lit;
            ASSERT_EQ(g.radiance[i], std::exp(-g.w[i]));
            ASSERT_GE(g.radiance[i], on.cutoffRadiance * 0.999f);
        } else {
            ASSERT_EQ(g.radiance[i], 0.0f);
        }
    }
    EXPECT_GT(lit, 0u);
    // Cutoff off: every reached voxel is lit, however deep.
    propagate(cutoffOff(), g);
    radiance(cutoffOff(), g);
    for (size_t i = 0; i < g.w.size(); ++i)
        ASSERT_EQ(g.radiance[i], std::exp(-g.w[i]));
}

TEST(ReferencePropagate, TimingOnASolidSphere) {
    TestMesh sphere = icosphere(1.0f, 4);
    Material m;
    for (int N : {32, 64}) {
        VoxelGrid g = voxelize(sphere.positions, sphere.indices, fitGrid(boundsOf(sphere), N));
        light(sphere.positions, sphere.indices, glm::vec3(0.0f, 0.0f, -1.0f), m.transmittance, g);
        cost(m, glm::mat4(1.0f), g);
        for (const PropagationSettings& settings : {PropagationSettings{}, cutoffOff()}) {
            auto start = std::chrono::steady_clock::now();
            propagate(settings, g);
            double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
            std::cout << "[ timing ] Dijkstra N=" << N << " (" << solidCount(g) << " solid voxels), cutoff "
                      << (settings.cutoffRadiance > 0.0f ? "1/1024" : "off") << ": " << ms << " ms\n";
        }
    }
}

// --- Shading ---------------------------------------------------------------------------------

TEST(ReferenceShade, ConstantRadianceGivesThatRadiance) {
    TestMesh sphere = icosphere(1.0f, 4);
    VoxelGrid g = voxelize(sphere.positions, sphere.indices, fitGrid(boundsOf(sphere), 32));
    std::fill(g.radiance.begin(), g.radiance.end(), 0.37f);
    const GridSpec& s = g.spec;
    std::vector<glm::vec3> atCentres;
    for (int z = 0; z < s.dims.z; ++z)
        for (int y = 0; y < s.dims.y; ++y)
            for (int x = 0; x < s.dims.x; ++x)
                if (g.surface[s.index(x, y, z)]) atCentres.push_back(s.center(x, y, z));
    uint32_t unshaded = 99;
    std::vector<float> at = shade(atCentres, g, &unshaded);
    EXPECT_EQ(unshaded, 0u);
    for (float v : at)
        ASSERT_NEAR(v, 0.37f, 1e-6f);
    std::vector<float> onMesh = shade(sphere.positions, g, &unshaded);
    EXPECT_EQ(unshaded, 0u);
    for (float v : onMesh)
        ASSERT_NEAR(v, 0.37f, 1e-6f);
}

TEST(ReferenceShade, KernelWeightsTheNearbySurfaceVoxels) {
    VoxelGrid g;
    g.spec.dims = {9, 9, 9};
    g.spec.origin = {-1.0f, 0.5f, 2.0f};
    g.spec.voxelSize = 0.25f;
    const GridSpec& s = g.spec;
    g.solid.assign(s.voxelCount(), 0);
    g.surface.assign(s.voxelCount(), 0);
    g.radiance.assign(s.voxelCount(), 0.0f);
    auto setSurface = [&](int x, int y, int z, float L) {
        g.solid[s.index(x, y, z)] = g.surface[s.index(x, y, z)] = 1;
        g.radiance[s.index(x, y, z)] = L;
    };
    setSurface(4, 4, 4, 0.2f);
    setSurface(5, 4, 4, 0.8f);
    setSurface(4, 3, 5, 0.5f);
    setSurface(8, 8, 8, 0.9f); // beyond the 3x3x3 block of the vertex below

    glm::vec3 x = s.center(4, 4, 4) + glm::vec3(0.07f, -0.02f, 0.05f);
    double num = 0.0, den = 0.0;
    using Sample = std::pair<glm::ivec3, double>;
    for (auto [ijk, L] : std::vector<Sample>{{{4, 4, 4}, 0.2}, {{5, 4, 4}, 0.8}, {{4, 3, 5}, 0.5}}) {
        double r = glm::length(glm::dvec3(s.center(ijk.x, ijk.y, ijk.z)) - glm::dvec3(x));
        double k = std::exp(-2.0 * r / (std::sqrt(3.0) * s.voxelSize));
        num += L * k;
        den += k;
    }
    uint32_t unshaded = 99;
    std::vector<float> got = shade({x}, g, &unshaded);
    EXPECT_EQ(unshaded, 0u);
    EXPECT_NEAR(got[0], num / den, 1e-6);

    // Fallback to the 5x5x5 block: only (8, 8, 8) is within two voxels of (6, 6, 8), none within one.
    got = shade({s.center(6, 6, 8)}, g, &unshaded);
    EXPECT_EQ(unshaded, 0u);
    EXPECT_FLOAT_EQ(got[0], 0.9f);
    // Nothing within two voxels: 0, counted.
    got = shade({s.center(1, 8, 1), s.center(4, 4, 4), s.center(8, 1, 8)}, g, &unshaded);
    EXPECT_EQ(unshaded, 2u);
    EXPECT_EQ(got[0], 0.0f);
    EXPECT_GT(got[1], 0.0f);
    EXPECT_EQ(got[2], 0.0f);
    // A vertex just outside the grid is clamped into it: beyond the (8, 8, 8) corner.
    glm::vec3 gridMax = s.origin + glm::vec3(s.dims) * s.voxelSize;
    got = shade({gridMax + glm::vec3(0.15f)}, g, &unshaded);
    EXPECT_EQ(unshaded, 0u);
    EXPECT_FLOAT_EQ(got[0], 0.9f);
}

TEST(ReferenceShade, EverySphereVertexGetsAFiniteValue) {
    TestMesh sphere = icosphere(1.0f, 4);
    Material m;
    m.sigmaS = {30.0f, 60.0f, 90.0f};
    for (int N : {32, 64}) {
        VoxelGrid g = runPipeline(sphere, N, glm::vec3(0.0f, 0.0f, -1.0f), m, PropagationSettings{});
        uint32_t unshaded = 99;
        std::vector<float> colours = shade(sphere.positions, g, &unshaded);
        EXPECT_EQ(unshaded, 0u);
        ASSERT_EQ(colours.size(), sphere.positions.size() * 3);
        float brightestTop = 0.0f, brightestBottom = 0.0f;
        for (size_t i = 0; i < sphere.positions.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                float v = colours[i * 3 + size_t(c)];
                ASSERT_TRUE(std::isfinite(v));
                ASSERT_GE(v, 0.0f);
                ASSERT_LE(v, 1.0f);
                if (sphere.positions[i].z > 0.9f) brightestTop = std::max(brightestTop, v);
                if (sphere.positions[i].z < -0.9f) brightestBottom = std::max(brightestBottom, v);
            }
        // Lit from above: the top is bright (about T = 0.5), the far side dark.
        EXPECT_GT(brightestTop, 0.3f);
        EXPECT_LT(brightestBottom, 0.01f);
    }
}

// --- Determinism -----------------------------------------------------------------------------

TEST(ReferencePipeline, IsDeterministic) {
    TestMesh sphere = transformed(icosphere(0.8f, 4), glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(0, 1, 1)));
    Material m;
    m.sigmaS = {40.0f, 70.0f, 120.0f};
    m.density = linearField();
    auto run = [&]() {
        VoxelGrid g =
            runPipeline(sphere, 32, glm::normalize(glm::vec3(-0.4f, 0.1f, -1.0f)), m, PropagationSettings{});
        return std::pair{g, shade(sphere.positions, g)};
    };
    auto [g1, s1] = run();
    auto [g2, s2] = run();
    EXPECT_EQ(g1.solid, g2.solid);
    EXPECT_EQ(g1.surface, g2.surface);
    ASSERT_EQ(g1.lambertSum.size(), g2.lambertSum.size());
    EXPECT_EQ(std::memcmp(g1.lambertSum.data(), g2.lambertSum.data(), g1.lambertSum.size() * sizeof(double)),
              0);
    EXPECT_EQ(std::memcmp(g1.areaSum.data(), g2.areaSum.data(), g1.areaSum.size() * sizeof(double)), 0);
    expectBitEqual(g1.a, g2.a);
    expectBitEqual(g1.cost, g2.cost);
    expectBitEqual(g1.w, g2.w);
    expectBitEqual(g1.radiance, g2.radiance);
    expectBitEqual(s1, s2);
}

} // namespace
} // namespace stepmap::reference
