// Voxelization of meshes that are not watertight (reference::voxelize with robust = true): a ray
// through a hole must not leak along its whole length, and the interior must stay filled. Each
// open mesh is compared with its watertight counterpart on the same grid.
#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "core/grid.h"
#include "reference/reference.h"
#include "scene/mesh_io.h"
#include "test_assets.h"

namespace stepmap {
namespace {

using reference::VoxelGrid;
using reference::voxelize;

// Mesh positions by welded vertex and triangle indices into them, as the renderer voxelizes.
std::vector<uint32_t> weldedIndices(const Mesh& m) {
    std::vector<uint32_t> out(m.indices.size());
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = m.weldIndex[m.indices[i]];
    return out;
}

VoxelGrid voxelizeMesh(const Mesh& m, const GridSpec& spec, bool robust) {
    return voxelize(m.weldedPositions, weldedIndices(m), spec, robust);
}

size_t solidCount(const VoxelGrid& g) {
    return size_t(std::count(g.solid.begin(), g.solid.end(), uint8_t(1)));
}

// The solid grown (grow = true) or shrunk by `steps` voxels through face neighbours; outside the
// grid counts as empty.
std::vector<uint8_t> morph(const VoxelGrid& g, int steps, bool grow) {
    const GridSpec& s = g.spec;
    std::vector<uint8_t> cur = g.solid;
    for (int i = 0; i < steps; ++i) {
        std::vector<uint8_t> next = cur;
        for (int z = 0; z < s.dims.z; ++z)
            for (int y = 0; y < s.dims.y; ++y)
                for (int x = 0; x < s.dims.x; ++x) {
                    const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
                    bool any = false, all = true;
                    for (const auto& o : d) {
                        int u = x + o[0], v = y + o[1], w = z + o[2];
                        bool in = s.contains(u, v, w) && cur[s.index(u, v, w)] != 0;
                        any |= in;
                        all &= in;
                    }
                    size_t idx = s.index(x, y, z);
                    next[idx] = grow ? uint8_t(cur[idx] || any) : uint8_t(cur[idx] && all);
                }
        cur = std::move(next);
    }
    return cur;
}

// Near a hole, inside and outside are not defined: there the open mesh's solid may differ from the
// watertight one's (whose holes are filled) by a voxel or two. A leak is a different thing: a ray
// through a hole inverts the rest of its ray, out to the grid's edge or deep into the interior.
constexpr int kNearHole = 2;

struct Comparison {
    size_t solid = 0;
    size_t outsideDilation = 0; // solid voxels more than kNearHole voxels outside the watertight solid
    size_t interiorMissing = 0; // voxels more than kNearHole voxels inside the watertight solid, not solid
    size_t paddingSolid = 0;    // solid voxels in the grid's empty padding layer: where a leaking ray ends
};

Comparison compare(const VoxelGrid& open, const VoxelGrid& closed) {
    std::vector<uint8_t> dilated = morph(closed, kNearHole, true);
    std::vector<uint8_t> interior = morph(closed, kNearHole + 1, false);
    Comparison c;
    c.solid = solidCount(open);
    for (size_t v = 0; v < open.solid.size(); ++v) {
        if (open.solid[v] && !dilated[v]) ++c.outsideDilation;
        if (interior[v] && !open.solid[v]) ++c.interiorMissing;
    }
    const GridSpec& s = open.spec;
    for (int z = 0; z < s.dims.z; ++z)
        for (int y = 0; y < s.dims.y; ++y)
            for (int x = 0; x < s.dims.x; ++x) {
                bool padding =
                    x == 0 || y == 0 || z == 0 || x == s.dims.x - 1 || y == s.dims.y - 1 || z == s.dims.z - 1;
                if (padding && open.solid[s.index(x, y, z)]) ++c.paddingSolid;
            }
    return c;
}

void expectFilledWithoutLeaks(const Comparison& c, size_t closedSolid, const char* what) {
    EXPECT_NEAR(double(c.solid) / double(closedSolid), 1.0, 0.03) << what;
    EXPECT_EQ(c.outsideDilation, 0u) << what << ": solid voxels outside the watertight solid's dilation";
    EXPECT_EQ(c.interiorMissing, 0u) << what << ": interior voxels left empty";
    EXPECT_EQ(c.paddingSolid, 0u) << what << ": solid voxels in the padding (a ray leaked)";
}

TEST(ReferenceOpenMesh, HoledSphereNeedsTheVoteAndGetsItsInteriorBack) {
    Mesh closed = makeSphere();
    Mesh holed = makeHoledSphere();
    ASSERT_GT(holed.boundaryEdges, 0u);
    ASSERT_LT(holed.triangleCount(), closed.triangleCount());
    for (int N : {24, 32, 48}) {
        const GridSpec spec = fitGrid(closed.bounds(), N);
        ASSERT_EQ(fitGrid(holed.bounds(), N).dims, spec.dims);
        VoxelGrid reference = voxelizeMesh(closed, spec, false);
        // A watertight mesh gets the same solid either way.
        EXPECT_EQ(voxelizeMesh(closed, spec, true).solid, reference.solid) << "N = " << N;

        // Plain parity along z leaks through the +z hole: its columns stay solid up to the padding.
        Comparison parity = compare(voxelizeMesh(holed, spec, false), reference);
        EXPECT_GT(parity.paddingSolid, size_t(N)) << "N = " << N << ": the test mesh should make parity leak";

        Comparison robust = compare(voxelizeMesh(holed, spec, true), reference);
        expectFilledWithoutLeaks(robust, solidCount(reference),
                                 ("holed sphere, N = " + std::to_string(N)).c_str());
    }
}

TEST(ReferenceOpenMesh, ScannedBunnyWithOpenBaseMatchesTheWatertightBunny) {
    STEPMAP_REQUIRE_ASSET("bunny_open.glb");
    STEPMAP_REQUIRE_ASSET("bunny.glb");
    Expected<Mesh> open = loadGltf(test::assetPath("bunny_open.glb"));
    ASSERT_TRUE(open) << open.error().message;
    Expected<Mesh> closed = loadGltf(test::assetPath("bunny.glb"));
    ASSERT_TRUE(closed) << closed.error().message;
    EXPECT_EQ(open->boundaryEdges, 223u);
    EXPECT_EQ(closed->boundaryEdges, 0u);
    for (int N : {32, 64}) {
        // Both files share one normalisation, so one grid (the watertight bunny's) serves both.
        const GridSpec spec = fitGrid(closed->bounds(), N);
        VoxelGrid reference = voxelizeMesh(*closed, spec, false);
        Comparison robust = compare(voxelizeMesh(*open, spec, true), reference);
        expectFilledWithoutLeaks(robust, solidCount(reference),
                                 ("open bunny, N = " + std::to_string(N)).c_str());
    }
}

} // namespace
} // namespace stepmap
