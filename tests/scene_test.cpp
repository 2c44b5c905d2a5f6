// Scene: procedural meshes, mesh checks and welding, glTF loading (the assets/ meshes and generated bad
// files), the scene file, density fields, .npy output and atomic writes.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <linux/capability.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/atomic_write.h"
#include "scene/density.h"
#include "scene/mesh_io.h"
#include "scene/npy.h"
#include "scene/scene.h"
#include "test_assets.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace stepmap;

namespace {

// ---------------------------------------------------------------------------------------------
// Helpers

// A fresh folder under the system temp folder, removed again at the end of the test.
struct TempDir {
    fs::path path;
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path = fs::temp_directory_path() / ("stepmap-scene-" + std::to_string(::getpid()) + "-" +
                                            info->test_suite_name() + "-" + info->name());
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::permissions(path, fs::perms::owner_all, fs::perm_options::add, ec);
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& name) const { return path / name; }
};

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

void writeBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<uint8_t> readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string readText(const fs::path& path) {
    std::vector<uint8_t> b = readBytes(path);
    return {b.begin(), b.end()};
}

// Signed volume of a closed mesh (divergence theorem); positive when faces point outward.
double signedVolume(const Mesh& m) {
    double v = 0.0;
    for (size_t t = 0; t < m.triangleCount(); ++t) {
        glm::dvec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                   c = m.positions[m.indices[3 * t + 2]];
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

// Every directed welded edge used once and its reverse used once: closed and consistently wound.
bool consistentlyWound(const Mesh& m) {
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (size_t t = 0; t < m.triangleCount(); ++t)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = m.weldIndex[m.indices[3 * t + k]], b = m.weldIndex[m.indices[3 * t + (k + 1) % 3]];
            if (++directed[{a, b}] > 1) return false;
        }
    for (const auto& [edge, count] : directed)
        if (!directed.count({edge.second, edge.first})) return false;
    return true;
}

float longestSide(const Bounds& b) {
    glm::vec3 e = b.extent();
    return std::fmax(e.x, std::fmax(e.y, e.z));
}

// A tetrahedron with outward counter-clockwise faces.
Mesh tetrahedron() {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    return m;
}

void expectErrorContains(const Expected<Mesh>& r, const std::string& part) {
    ASSERT_FALSE(r.ok()) << "expected an error containing \"" << part << "\"";
    EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
}

// ---------------------------------------------------------------------------------------------
// glTF files built in the test. Buffers go into a data: URI (.gltf) or the BIN chunk (.glb).

std::string base64(const std::vector<uint8_t>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
        uint32_t n = uint32_t(data[i]) << 16;
        if (i + 1 < data.size()) n |= uint32_t(data[i + 1]) << 8;
        if (i + 2 < data.size()) n |= data[i + 2];
        out += table[(n >> 18) & 63];
        out += table[(n >> 12) & 63];
        out += i + 1 < data.size() ? table[(n >> 6) & 63] : '=';
        out += i + 2 < data.size() ? table[n & 63] : '=';
    }
    return out;
}

struct GltfBuilder {
    json doc = {{"asset", {{"version", "2.0"}}}};
    std::vector<uint8_t> bin;

    // Appends bytes (4-aligned) as a new bufferView; returns its index.
    int addView(const void* data, size_t size, size_t stride = 0) {
        while (bin.size() % 4)
            bin.push_back(0);
        json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
        if (stride) view["byteStride"] = stride;
        const uint8_t* p = static_cast<const uint8_t*>(data);
        bin.insert(bin.end(), p, p + size);
        doc["bufferViews"].push_back(view);
        return int(doc["bufferViews"].size()) - 1;
    }
    int addAccessor(int view, int componentType, size_t count, const char* type, size_t byteOffset = 0) {
        doc["accessors"].push_back({{"bufferView", view},
                                    {"componentType", componentType},
                                    {"count", count},
                                    {"type", type},
                                    {"byteOffset", byteOffset}});
        return int(doc["accessors"].size()) - 1;
    }
    int addPositions(const std::vector<glm::vec3>& p) {
        return addAccessor(addView(p.data(), p.size() * sizeof(glm::vec3)), 5126, p.size(), "VEC3");
    }
    int addIndices32(const std::vector<uint32_t>& i) {
        return addAccessor(addView(i.data(), i.size() * 4), 5125, i.size(), "SCALAR");
    }
    // One mesh of one primitive, one node using it, one scene with that node.
    void addPrimitive(json attributes, int indices = -1, int mode = 4, json node = json::object()) {
        json prim = {{"attributes", attributes}, {"mode", mode}};
        if (indices >= 0) prim["indices"] = indices;
        doc["meshes"].push_back({{"primitives", json::array({prim})}});
        node["mesh"] = int(doc["meshes"].size()) - 1;
        doc["nodes"].push_back(node);
        doc["scenes"] = json::array({{{"nodes", json::array({int(doc["nodes"].size()) - 1})}}});
        doc["scene"] = 0;
    }
    json withBuffer() const {
        json d = doc;
        d["buffers"] = json::array(
            {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
        return d;
    }
    void writeGltf(const fs::path& path) const { writeText(path, withBuffer().dump(1)); }
    std::vector<uint8_t> glb() const {
        json d = doc;
        d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        std::string text = d.dump();
        while (text.size() % 4)
            text += ' ';
        std::vector<uint8_t> data = bin;
        while (data.size() % 4)
            data.push_back(0);
        std::vector<uint8_t> out;
        auto u32 = [&](uint32_t v) {
            for (int k = 0; k < 4; ++k)
                out.push_back(uint8_t(v >> (8 * k)));
        };
        u32(0x46546C67); // "glTF"
        u32(2);
        u32(uint32_t(12 + 8 + text.size() + 8 + data.size()));
        u32(uint32_t(text.size()));
        u32(0x4E4F534A); // "JSON"
        out.insert(out.end(), text.begin(), text.end());
        u32(uint32_t(data.size()));
        u32(0x004E4942); // "BIN\0"
        out.insert(out.end(), data.begin(), data.end());
        return out;
    }
};

GltfBuilder tetrahedronGltf(json node = json::object()) {
    GltfBuilder g;
    Mesh t = tetrahedron();
    int pos = g.addPositions(t.positions);
    int idx = g.addIndices32(t.indices);
    g.addPrimitive({{"POSITION", pos}}, idx, 4, node);
    return g;
}

} // namespace

// =============================================================================================
// Procedural meshes

struct ProceduralCase {
    const char* name;
    Mesh (*make)();
    double volume; // analytic volume of the ideal shape
    double tolerance;
};

class ProceduralMesh : public ::testing::TestWithParam<ProceduralCase> {};

TEST_P(ProceduralMesh, ClosedOutwardAndClean) {
    const ProceduralCase& c = GetParam();
    Mesh m = c.make();
    ASSERT_GT(m.triangleCount(), 12u);
    EXPECT_EQ(m.degenerateTriangles, 0u);
    EXPECT_EQ(m.boundaryEdges, 0u);
    EXPECT_EQ(m.normals.size(), m.positions.size());
    EXPECT_EQ(m.weldIndex.size(), m.positions.size());
    EXPECT_TRUE(consistentlyWound(m));
    EXPECT_TRUE(m.outwardClosed);
    double v = signedVolume(m);
    EXPECT_GT(v, 0.0);
    EXPECT_NEAR(v, c.volume, c.tolerance * c.volume);
    // Vertex normals are unit length and agree with the faces around them (outward).
    for (size_t t = 0; t < m.triangleCount(); ++t) {
        glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                  cc = m.positions[m.indices[3 * t + 2]];
        glm::vec3 face = glm::normalize(glm::cross(b - a, cc - a));
        for (int k = 0; k < 3; ++k) {
            glm::vec3 n = m.normals[m.indices[3 * t + k]];
            EXPECT_NEAR(glm::length(n), 1.0f, 1e-4f);
            EXPECT_GT(glm::dot(n, face), 0.5f) << c.name << " triangle " << t;
        }
    }
    EXPECT_LE(longestSide(m.bounds()), 1.0f + 1e-5f);
}

constexpr double kPi = 3.14159265358979323846;

INSTANTIATE_TEST_SUITE_P(
    Meshes, ProceduralMesh,
    ::testing::Values(ProceduralCase{"sphere", [] { return makeSphere(); }, 4.0 / 3.0 * kPi * 0.125, 0.01},
                      ProceduralCase{"torus", [] { return makeTorus(); }, 2.0 * kPi* kPi * 0.35 * 0.15 * 0.15,
                                     0.01},
                      ProceduralCase{"box", [] { return makeBox(); }, 1.0 * 0.6 * 0.4, 1e-5},
                      ProceduralCase{"plate", [] { return makePlate(); }, 1.0 * 0.7 * 0.05, 1e-5}),
    [](const auto& param) { return std::string(param.param.name); });

TEST(Procedural, SphereHasOnePoleVertexEachEnd) {
    Mesh m = makeSphere(0.5f, 16, 8);
    EXPECT_EQ(m.positions.size(), size_t(2 + 16 * 7));
    EXPECT_EQ(m.triangleCount(), size_t(2 * 16 * 7));
    EXPECT_EQ(m.weldedPositions.size(), m.positions.size()); // no seam duplicates
}

TEST(Procedural, BoxIsSubdividedAndWeldsItsFaceEdges) {
    Mesh m = makeBox();
    EXPECT_GT(m.triangleCount(), 12u);
    EXPECT_LT(m.weldedPositions.size(), m.positions.size()); // face-edge vertices share positions
    Mesh plate = makePlate();
    glm::vec3 e = plate.bounds().extent();
    EXPECT_NEAR(e.x, 1.0f, 1e-6f);
    EXPECT_NEAR(e.y, 0.7f, 1e-6f);
    EXPECT_NEAR(e.z, 0.05f, 1e-6f);
}

TEST(Procedural, TorusFacesTheZAxis) {
    glm::vec3 e = makeTorus().bounds().extent();
    EXPECT_NEAR(e.x, 1.0f, 1e-3f);
    EXPECT_NEAR(e.y, 1.0f, 1e-3f);
    EXPECT_NEAR(e.z, 0.3f, 1e-3f);
}

// =============================================================================================
// finalizeMesh

TEST(FinalizeMesh, WeldsDuplicatedSeamVertices) {
    // A quad as two triangles whose shared edge has its own copies of the vertices (a UV seam).
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.indices = {0, 1, 2, 3, 4, 5};
    Expected<Mesh> r = finalizeMesh(m);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->weldedPositions.size(), 4u);
    EXPECT_EQ(r->weldIndex[0], r->weldIndex[3]);
    EXPECT_EQ(r->weldIndex[2], r->weldIndex[4]);
    EXPECT_NE(r->weldIndex[0], r->weldIndex[1]);
    for (size_t i = 0; i < r->positions.size(); ++i)
        EXPECT_EQ(r->weldedPositions[r->weldIndex[i]], r->positions[i]);
    EXPECT_EQ(r->boundaryEdges, 4u); // the quad's outline; the seam edge is interior once welded
    // Computed normals are the same on both copies of a seam vertex.
    EXPECT_EQ(r->normals[0], r->normals[3]);
    EXPECT_NEAR(r->normals[0].z, 1.0f, 1e-6f);
}

TEST(FinalizeMesh, OutwardClosedNeedsAClosedConsistentOutwardWinding) {
    Expected<Mesh> closed = finalizeMesh(tetrahedron());
    ASSERT_TRUE(closed.ok()) << closed.error().message;
    EXPECT_TRUE(closed->outwardClosed);

    Mesh inward = tetrahedron(); // every triangle flipped: closed and consistent, but inside out
    for (size_t t = 0; t < inward.indices.size(); t += 3) std::swap(inward.indices[t + 1], inward.indices[t + 2]);
    Expected<Mesh> r = finalizeMesh(inward);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->outwardClosed);

    Mesh oneFlipped = tetrahedron();
    std::swap(oneFlipped.indices[1], oneFlipped.indices[2]);
    r = finalizeMesh(oneFlipped);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->boundaryEdges, 0u);
    EXPECT_FALSE(r->outwardClosed);

    Mesh open = tetrahedron();
    open.indices.resize(9);
    r = finalizeMesh(open);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->boundaryEdges, 3u);
    EXPECT_FALSE(r->outwardClosed);
}

TEST(FinalizeMesh, WeldsPlusAndMinusZero) {
    Mesh m = tetrahedron();
    m.positions.push_back({-0.0f, 0.0f, -0.0f}); // same point as vertex 0
    m.indices[0] = 4;
    Expected<Mesh> r = finalizeMesh(m);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->weldIndex[4], r->weldIndex[0]);
    EXPECT_EQ(r->boundaryEdges, 0u);
}

TEST(FinalizeMesh, WeldIsConsistentOnTheBox) {
    Mesh m = makeBox();
    std::map<std::tuple<float, float, float>, uint32_t> seen;
    for (size_t i = 0; i < m.positions.size(); ++i) {
        auto key = std::make_tuple(m.positions[i].x, m.positions[i].y, m.positions[i].z);
        auto [it, inserted] = seen.emplace(key, m.weldIndex[i]);
        EXPECT_EQ(it->second, m.weldIndex[i]);
        EXPECT_EQ(m.weldedPositions[m.weldIndex[i]], m.positions[i]);
    }
    EXPECT_EQ(seen.size(), m.weldedPositions.size());
}

TEST(FinalizeMesh, DropsAndCountsDegenerateTriangles) {
    Mesh m = tetrahedron();
    m.indices.insert(m.indices.end(), {0, 1, 1}); // repeated index
    m.positions.push_back({0.5f, 0, 0});          // on the edge 0-1: collinear triangle
    m.indices.insert(m.indices.end(), {0, 4, 1});
    Expected<Mesh> r = finalizeMesh(m);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->degenerateTriangles, 2u);
    EXPECT_EQ(r->triangleCount(), 4u);
    EXPECT_EQ(r->boundaryEdges, 0u);
}

TEST(FinalizeMesh, ComputesOutwardNormalsWhenMissingOrWrongSize) {
    for (size_t normalCount : {size_t(0), size_t(2)}) {
        Mesh m = tetrahedron();
        m.normals.assign(normalCount, glm::vec3(0, 0, 1));
        Expected<Mesh> r = finalizeMesh(m);
        ASSERT_TRUE(r.ok()) << r.error().message;
        ASSERT_EQ(r->normals.size(), 4u);
        const glm::vec3 centroid(0.25f);
        for (size_t i = 0; i < 4; ++i) {
            EXPECT_NEAR(glm::length(r->normals[i]), 1.0f, 1e-5f);
            EXPECT_GT(glm::dot(r->normals[i], r->positions[i] - centroid), 0.0f);
        }
    }
}

TEST(FinalizeMesh, KeepsGivenNormals) {
    Mesh m = tetrahedron();
    m.normals.assign(4, glm::vec3(0, 1, 0));
    Expected<Mesh> r = finalizeMesh(m);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->normals[2], glm::vec3(0, 1, 0));
}

TEST(FinalizeMesh, RejectsBadInput) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    {
        Mesh m = tetrahedron();
        m.positions[1].y = nan;
        expectErrorContains(finalizeMesh(m), "vertex 1: position is not finite");
    }
    {
        Mesh m = tetrahedron();
        m.positions[3].z = inf;
        expectErrorContains(finalizeMesh(m), "vertex 3: position is not finite");
    }
    {
        Mesh m = tetrahedron();
        m.normals.assign(4, glm::vec3(0, 0, 1));
        m.normals[2].x = nan;
        expectErrorContains(finalizeMesh(m), "vertex 2: normal is not finite");
    }
    {
        Mesh m = tetrahedron();
        m.indices[5] = 9;
        expectErrorContains(finalizeMesh(m), "index 5 (triangle 1) is 9, but there are only 4 vertices");
    }
    {
        Mesh m = tetrahedron();
        m.indices.pop_back();
        expectErrorContains(finalizeMesh(m), "not a multiple of 3");
    }
    {
        Mesh m = tetrahedron();
        m.indices.clear();
        expectErrorContains(finalizeMesh(m), "no triangles");
    }
    {
        Mesh m;
        expectErrorContains(finalizeMesh(m), "no vertices");
    }
    {
        Mesh m;
        m.name = "dot";
        m.positions.assign(3, glm::vec3(0.5f, 0.5f, 0.5f));
        m.indices = {0, 1, 2};
        expectErrorContains(finalizeMesh(m), "mesh \"dot\": all vertices are at one point");
    }
    {
        Mesh m;
        m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
        m.indices = {0, 1, 2, 0, 0, 1};
        expectErrorContains(finalizeMesh(m), "no triangles (all 2 have zero area)");
    }
}

TEST(NormaliseMesh, CentresAndScalesToUnitLongestSide) {
    Mesh m = tetrahedron();
    for (glm::vec3& p : m.positions)
        p = p * 10.0f + glm::vec3(3, -2, 7);
    Expected<Mesh> r = finalizeMesh(m);
    ASSERT_TRUE(r.ok());
    normaliseMesh(*r);
    Bounds b = r->bounds();
    EXPECT_NEAR(longestSide(b), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::length(b.center()), 0.0f, 1e-6f);
    for (size_t i = 0; i < r->positions.size(); ++i)
        EXPECT_EQ(r->weldedPositions[r->weldIndex[i]], r->positions[i]);
}

// =============================================================================================
// glTF: the meshes in assets/

struct AssetCase {
    const char* file;
    size_t triangles;
    uint32_t boundaryEdges;
    size_t weldedVertices; // 0: not checked
};

class AssetMesh : public ::testing::TestWithParam<AssetCase> {};

TEST_P(AssetMesh, LoadsWithExpectedCounts) {
    const AssetCase& c = GetParam();
    STEPMAP_REQUIRE_ASSET(c.file);
    Expected<Mesh> r = loadGltf(test::assetPath(c.file));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->triangleCount(), c.triangles);
    EXPECT_EQ(r->boundaryEdges, c.boundaryEdges);
    EXPECT_EQ(r->degenerateTriangles, 0u);
    EXPECT_EQ(r->normals.size(), r->positions.size());
    if (c.weldedVertices) {
        EXPECT_EQ(r->weldedPositions.size(), c.weldedVertices);
    }
    if (c.boundaryEdges == 0) {
        EXPECT_GT(signedVolume(*r), 0.0);
    }
}

INSTANTIATE_TEST_SUITE_P(Assets, AssetMesh,
                         ::testing::Values(AssetCase{"bunny_lo.glb", 4998, 0, 2501},
                                           AssetCase{"dragon_lo.glb", 4848, 0, 2424},
                                           AssetCase{"buddha_lo.glb", 4992, 0, 2482},
                                           AssetCase{"bunny_open.glb", 69451, 223, 0},
                                           AssetCase{"deforming/AnimatedMorphSphere.gltf", 960, 0, 482},
                                           AssetCase{"deforming/AnimatedMorphSphere.glb", 960, 0, 482},
                                           AssetCase{"deforming/CesiumMan.glb", 4672, 0, 2338}),
                         [](const auto& param) {
                             std::string name = fs::path(param.param.file).filename().string();
                             for (char& ch : name)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return name;
                         });

TEST(GltfAsset, StaticMeshesAreNormalisedAlready) {
    STEPMAP_REQUIRE_ASSET("bunny_lo.glb");
    Expected<Mesh> r = loadGltf(test::assetPath("bunny_lo.glb"));
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(longestSide(r->bounds()), 1.0f, 1e-4f);
}

// =============================================================================================
// glTF: files built here

TEST(Gltf, LoadsGeneratedTetrahedronAsGltfAndGlb) {
    TempDir dir;
    GltfBuilder g = tetrahedronGltf();
    g.writeGltf(dir / "tet.gltf");
    writeBytes(dir / "tet.glb", g.glb());
    for (const char* name : {"tet.gltf", "tet.glb"}) {
        Expected<Mesh> r = loadGltf(dir / name);
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_EQ(r->triangleCount(), 4u);
        EXPECT_EQ(r->boundaryEdges, 0u);
        EXPECT_NEAR(signedVolume(*r), 1.0 / 6.0, 1e-6);
        EXPECT_EQ(r->normals.size(), 4u); // computed
    }
}

TEST(Gltf, AppliesNodeTransformsAndKeepsWindingUnderMirrors) {
    TempDir dir;
    // Translation, rotation 90 degrees about z, and a mirroring scale.
    const double s = std::sqrt(0.5);
    json node = {
        {"translation", {1.0, 2.0, 3.0}}, {"rotation", {0.0, 0.0, s, s}}, {"scale", {-2.0, 2.0, 2.0}}};
    tetrahedronGltf(node).writeGltf(dir / "trs.gltf");
    Expected<Mesh> r = loadGltf(dir / "trs.gltf");
    ASSERT_TRUE(r.ok()) << r.error().message;
    // Vertex 1 (1,0,0): scale -> (-2,0,0), rotate z 90 -> (0,-2,0), translate -> (1,0,3).
    EXPECT_NEAR(r->positions[1].x, 1.0f, 1e-5f);
    EXPECT_NEAR(r->positions[1].y, 0.0f, 1e-5f);
    EXPECT_NEAR(r->positions[1].z, 3.0f, 1e-5f);
    EXPECT_NEAR(signedVolume(*r), 8.0 / 6.0, 1e-4); // still outward after the mirror

    // The same as a column-major matrix, as a child of a translated parent.
    GltfBuilder g;
    Mesh t = tetrahedron();
    int pos = g.addPositions(t.positions);
    int idx = g.addIndices32(t.indices);
    g.doc["meshes"] = json::array(
        {{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}}});
    g.doc["nodes"] =
        json::array({{{"children", {1}}, {"translation", {10.0, 0.0, 0.0}}},
                     {{"mesh", 0}, {"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 5, 1}}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    g.writeGltf(dir / "matrix.gltf");
    r = loadGltf(dir / "matrix.gltf");
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->positions[3], glm::vec3(10, 0, 7)); // (0,0,1) * 2 + (0,0,5) + (10,0,0)
}

TEST(Gltf, ReadsSmallIndicesInterleavedAttributesAndUnindexedPrimitives) {
    TempDir dir;
    Mesh t = tetrahedron();
    // Interleaved position + normal, stride 24.
    std::vector<float> interleaved;
    for (glm::vec3 p : t.positions) {
        glm::vec3 n = glm::normalize(p - glm::vec3(0.25f));
        interleaved.insert(interleaved.end(), {p.x, p.y, p.z, n.x, n.y, n.z});
    }
    for (int componentType : {5121, 5123}) {
        GltfBuilder g;
        int view = g.addView(interleaved.data(), interleaved.size() * 4, 24);
        int pos = g.addAccessor(view, 5126, 4, "VEC3", 0);
        int nrm = g.addAccessor(view, 5126, 4, "VEC3", 12);
        std::vector<uint8_t> bytes;
        for (uint32_t i : t.indices) {
            bytes.push_back(uint8_t(i));
            if (componentType == 5123) bytes.push_back(0);
        }
        int idx = g.addAccessor(g.addView(bytes.data(), bytes.size()), componentType, 12, "SCALAR");
        g.addPrimitive({{"POSITION", pos}, {"NORMAL", nrm}}, idx);
        g.writeGltf(dir / "small.gltf");
        Expected<Mesh> r = loadGltf(dir / "small.gltf");
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_EQ(r->triangleCount(), 4u);
        EXPECT_EQ(r->boundaryEdges, 0u);
        EXPECT_NEAR(r->normals[1].x, glm::normalize(glm::vec3(0.75f, -0.25f, -0.25f)).x, 1e-5f);
    }
    // Non-indexed: every three vertices are a triangle.
    GltfBuilder g;
    std::vector<glm::vec3> soup;
    for (uint32_t i : t.indices)
        soup.push_back(t.positions[i]);
    g.addPrimitive({{"POSITION", g.addPositions(soup)}});
    g.writeGltf(dir / "soup.gltf");
    Expected<Mesh> r = loadGltf(dir / "soup.gltf");
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->triangleCount(), 4u);
    EXPECT_EQ(r->weldedPositions.size(), 4u);
    EXPECT_EQ(r->boundaryEdges, 0u);
}

TEST(Gltf, SkipsPointAndLinePrimitivesBesideTriangles) {
    TempDir dir;
    GltfBuilder g = tetrahedronGltf();
    int pts = g.addPositions({{0, 0, 0}, {5, 5, 5}});
    g.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", pts}}}, {"mode", 0}});
    g.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", pts}}}, {"mode", 1}});
    g.writeGltf(dir / "mixed.gltf");
    Expected<Mesh> r = loadGltf(dir / "mixed.gltf");
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->triangleCount(), 4u);
    EXPECT_EQ(r->positions.size(), 4u);
}

TEST(Gltf, BadFilesGiveErrorsThatSayWhatAndWhere) {
    TempDir dir;
    const Mesh t = tetrahedron();
    std::vector<std::pair<std::string, std::string>> cases; // file name, expected substring

    writeText(dir / "empty.glb", "");
    cases.push_back({"empty.glb", "empty.glb: file is empty"});

    std::vector<uint8_t> glb = tetrahedronGltf().glb();
    glb.resize(glb.size() / 2);
    writeBytes(dir / "truncated.glb", glb);
    cases.push_back({"truncated.glb", "truncated.glb: truncated: the .glb header says"});

    writeText(dir / "garbage.glb", "this is not a glb file at all, only some text");
    cases.push_back({"garbage.glb", "Invalid magic"});

    writeText(dir / "garbage.gltf", "{ this is not json");
    cases.push_back({"garbage.gltf", "garbage.gltf: not valid JSON: parse error at line 1, column 4"});

    writeText(dir / "nomesh.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}], "scene": 0})");
    cases.push_back({"nomesh.gltf", "nomesh.gltf: no meshes"});

    {
        GltfBuilder g;
        g.addPrimitive({{"POSITION", g.addPositions(t.positions)}}, -1, 0);
        g.writeGltf(dir / "points.gltf");
        cases.push_back({"points.gltf", "points.gltf: no triangle primitives (found: 1 POINTS primitive)"});
    }
    {
        GltfBuilder g;
        std::vector<uint32_t> idx = {0, 1, 7};
        g.addPrimitive({{"POSITION", g.addPositions(t.positions)}}, g.addIndices32(idx));
        g.writeGltf(dir / "badindex.gltf");
        cases.push_back(
            {"badindex.gltf", "mesh 0 primitive 0: index 2 is 7, but POSITION has only 4 vertices"});
    }
    {
        // An accessor that claims more elements than its bufferView holds.
        GltfBuilder g;
        int view = g.addView(t.positions.data(), 4 * 12);
        g.addPrimitive({{"POSITION", g.addAccessor(view, 5126, 40, "VEC3")}});
        g.writeGltf(dir / "pastview.gltf");
        cases.push_back({"pastview.gltf",
                         "accessor 0: 40 elements of 12 bytes (stride 12, offset 0) run past the end "
                         "of bufferView 0 (48 bytes)"});
    }
    {
        // A bufferView that reaches past the end of its buffer.
        GltfBuilder g = tetrahedronGltf();
        json d = g.withBuffer();
        d["bufferViews"][0]["byteLength"] = 4096;
        d["accessors"][0]["count"] = 300;
        writeText(dir / "pastbuffer.gltf", d.dump());
        cases.push_back(
            {"pastbuffer.gltf", "bufferView 0: bytes 0 + 4096 run past the end of buffer 0 (96 bytes)"});
    }
    {
        GltfBuilder g;
        std::vector<uint16_t> half(12, 0);
        int acc = g.addAccessor(g.addView(half.data(), 24), 5123, 4, "VEC3");
        g.addPrimitive({{"POSITION", acc}});
        g.writeGltf(dir / "intpos.gltf");
        cases.push_back({"intpos.gltf", "intpos.gltf: accessor 0: POSITION must be float VEC3"});
    }
    {
        GltfBuilder g = tetrahedronGltf();
        json d = g.doc;
        d["buffers"] = json::array({{{"byteLength", g.bin.size()}, {"uri", "missing.bin"}}});
        writeText(dir / "nobin.gltf", d.dump());
        cases.push_back({"nobin.gltf", "nobin.gltf: buffer 0: uri \"missing.bin\": no such file"});
    }
    {
        GltfBuilder g = tetrahedronGltf();
        g.doc["accessors"][0]["bufferView"] = 7;
        g.writeGltf(dir / "noview.gltf");
        cases.push_back({"noview.gltf", "noview.gltf: accessor 0: bufferView 7 does not exist"});
    }
    writeText(dir / "mesh.obj", "v 0 0 0");
    cases.push_back({"mesh.obj", "mesh.obj: unknown extension \".obj\""});
    cases.push_back({"absent.glb", "absent.glb: no such file"});

    for (const auto& [name, part] : cases) {
        SCOPED_TRACE(name);
        Expected<Mesh> r = loadGltf(dir / name);
        ASSERT_FALSE(r.ok());
        EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
        EXPECT_EQ(r.error().message.rfind((dir / name).string(), 0), 0u)
            << "names the file: " << r.error().message;
    }
}

// The committed bad files: tests/data/bad/README.md lists each file and a part of its message.
TEST(BadFiles, EachGivesTheMessageItsReadmeNames) {
    const fs::path folder = test::sourceDir() / "tests" / "data" / "bad";
    const std::string readme = readText(folder / "README.md");
    ASSERT_FALSE(readme.empty()) << "missing " << (folder / "README.md");
    // Table rows: | `file` | `message part` |
    std::regex row(R"(^\|\s*`([^`]+)`\s*\|\s*`([^`]+)`\s*\|)");
    std::istringstream lines(readme);
    std::set<std::string> listed;
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (!std::regex_search(line, m, row)) continue;
        const std::string file = m[1], part = m[2];
        SCOPED_TRACE(file);
        listed.insert(file);
        const fs::path path = folder / file;
        ASSERT_TRUE(fs::exists(path)) << path;
        std::string message;
        if (path.extension() == ".json") {
            Expected<Scene> r = loadSceneFile(path);
            ASSERT_FALSE(r.ok());
            message = r.error().message;
        } else if (path.extension() == ".npy") {
            Expected<NpyVolume> r = readNpyVolume(path);
            ASSERT_FALSE(r.ok());
            message = r.error().message;
        } else {
            Expected<Mesh> r = loadGltf(path);
            ASSERT_FALSE(r.ok());
            message = r.error().message;
        }
        EXPECT_NE(message.find(part), std::string::npos) << message;
        EXPECT_EQ(message.rfind(path.string(), 0), 0u) << "names the file: " << message;
    }
    EXPECT_GE(listed.size(), 10u);
    for (const auto& entry : fs::directory_iterator(folder)) {
        const std::string name = entry.path().filename().string();
        if (name == "README.md" || entry.path().extension() == ".bin") continue;
        EXPECT_TRUE(listed.count(name)) << name << " is not listed in README.md";
    }
}

// =============================================================================================
// Camera, transform, default scene

TEST(Camera, ProjectionIsVulkanClipSpace) {
    Camera c;
    c.position = {0, 0, 5};
    c.nearPlane = 1.0f;
    c.farPlane = 10.0f;
    glm::mat4 vp = c.projection(1.0f) * c.view();
    glm::vec4 above = vp * glm::vec4(0, 1, 0, 1);
    EXPECT_LT(above.y / above.w, 0.0f); // y points down in Vulkan clip space
    glm::vec4 nearPoint = vp * glm::vec4(0, 0, 4, 1), farPoint = vp * glm::vec4(0, 0, -5, 1);
    EXPECT_NEAR(nearPoint.z / nearPoint.w, 0.0f, 1e-5f);
    EXPECT_NEAR(farPoint.z / farPoint.w, 1.0f, 1e-5f);
}

TEST(Transform, ScalesThenRotatesXYZThenTranslates) {
    Transform t;
    t.scale = 2.0f;
    t.rotationDegrees = {0, 0, 90};
    t.translation = {1, 0, 0};
    glm::vec4 p = t.matrix() * glm::vec4(1, 0, 0, 1);
    EXPECT_NEAR(p.x, 1.0f, 1e-5f);
    EXPECT_NEAR(p.y, 2.0f, 1e-5f);
    EXPECT_NEAR(p.z, 0.0f, 1e-5f);
    Transform r;
    r.rotationDegrees = {90, 90, 0}; // x first: (0,1,0) -> (0,0,1); then y: -> (1,0,0)
    glm::vec4 q = r.matrix() * glm::vec4(0, 1, 0, 1);
    EXPECT_NEAR(q.x, 1.0f, 1e-5f);
    EXPECT_NEAR(q.y, 0.0f, 1e-5f);
    EXPECT_NEAR(q.z, 0.0f, 1e-5f);
}

TEST(DefaultScene, IsABackLitMarbleTorus) {
    Scene s = sceneFileDefaults();
    EXPECT_EQ(s.meshSource, "procedural:torus");
    EXPECT_GT(s.mesh.triangleCount(), 0u);
    EXPECT_EQ(s.mesh.boundaryEdges, 0u);
    EXPECT_NEAR(glm::length(s.light.direction), 1.0f, 1e-6f);
    // The light travels towards the camera: the camera sees the side away from the light.
    EXPECT_GT(glm::dot(s.light.direction, glm::normalize(s.camera.position - s.camera.target)), 0.8f);
    EXPECT_EQ(s.material.sigmaS, glm::vec3(100.0f));
    EXPECT_EQ(s.material.sigmaA, glm::vec3(5.0f));
    EXPECT_EQ(s.material.transmittance, 0.5f);
    EXPECT_EQ(s.material.colour, glm::vec3(0.95f, 0.93f, 0.88f));
    EXPECT_TRUE(s.material.density.empty());
    EXPECT_EQ(s.resolution, 32);
    EXPECT_EQ(s.imageSize, glm::ivec2(256, 256));
}

TEST(DefaultScene, IsTheTiltedBackLitTorus) {
    Scene s = defaultScene();
    EXPECT_EQ(s.meshSource, "procedural:torus");
    EXPECT_EQ(s.transform.rotationDegrees, glm::vec3(-55.0f, 0.0f, 20.0f));
    EXPECT_NEAR(glm::length(s.light.direction), 1.0f, 1e-6f);
    // Still back-lit: the light travels towards the camera.
    EXPECT_GT(glm::dot(s.light.direction, glm::normalize(s.camera.position - s.camera.target)), 0.8f);
    EXPECT_TRUE(s.material.isGrey());
    EXPECT_TRUE(s.material.density.empty());
}

// =============================================================================================
// Scene files

TEST(SceneFile, ExampleScenesParse) {
    const fs::path folder = test::sourceDir() / "tests" / "data" / "scenes";
    int parsed = 0;
    for (const auto& entry : fs::directory_iterator(folder)) {
        if (entry.path().extension() != ".json") continue;
        SCOPED_TRACE(entry.path().string());
        json doc = json::parse(readText(entry.path()), nullptr, true, true);
        std::string mesh = doc.at("mesh");
        if (mesh.rfind("procedural:", 0) != 0 && !fs::exists(folder / mesh)) {
            std::cout << "[  SKIP    ] " << entry.path().filename() << ": needs " << (folder / mesh) << "\n";
            continue;
        }
        Expected<Scene> r = loadSceneFile(entry.path());
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_GT(r->mesh.triangleCount(), 0u);
        EXPECT_NEAR(glm::length(r->light.direction), 1.0f, 1e-5f);
        if (mesh.rfind("procedural:", 0) != 0) {
            EXPECT_TRUE(fs::path(r->meshSource).is_absolute() || fs::exists(r->meshSource));
            EXPECT_NEAR(longestSide(r->mesh.bounds()), 1.0f, 1e-5f); // normalised by default
        }
        ++parsed;
    }
    EXPECT_GE(parsed, 3);
}

TEST(SceneFile, TheExampleInTheFormatDocParses) {
    STEPMAP_REQUIRE_ASSET("bunny_lo.glb");
    const std::string doc = readText(test::sourceDir() / "docs" / "scene-format.md");
    const size_t start = doc.find("```json\n");
    ASSERT_NE(start, std::string::npos);
    const size_t end = doc.find("```", start + 8);
    ASSERT_NE(end, std::string::npos);
    // Its mesh path is written relative to tests/data/scenes/, like the example scenes.
    Expected<Scene> r = parseScene(doc.substr(start + 8, end - start - 8), "scene-format.md",
                                   test::sourceDir() / "tests" / "data" / "scenes");
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->material.sigmaA, glm::vec3(4, 5, 7));
    EXPECT_EQ(r->material.density.dims, glm::ivec3(48));
}

TEST(SceneFile, BunnySceneFindsTheAssetRelativeToItself) {
    STEPMAP_REQUIRE_ASSET("bunny_lo.glb");
    Expected<Scene> r = loadSceneFile(test::sourceDir() / "tests" / "data" / "scenes" / "bunny_back.json");
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->mesh.triangleCount(), 4998u);
    EXPECT_TRUE(fs::equivalent(r->meshSource, test::assetPath("bunny_lo.glb")));
}

TEST(SceneFile, MinimalSceneTakesTheDefaults) {
    Expected<Scene> r = parseScene(R"({"mesh": "procedural:sphere"})", "min.json", ".");
    ASSERT_TRUE(r.ok()) << r.error().message;
    Scene d = sceneFileDefaults();
    EXPECT_EQ(r->meshSource, "procedural:sphere");
    EXPECT_EQ(r->mesh.triangleCount(), makeSphere().triangleCount());
    EXPECT_EQ(r->light.direction, d.light.direction);
    EXPECT_EQ(r->camera.position, d.camera.position);
    EXPECT_EQ(r->material.sigmaS, d.material.sigmaS);
    EXPECT_EQ(r->resolution, 32);
    EXPECT_EQ(r->propagation.cutoffRadiance, 1.0f / 1024.0f);
}

TEST(SceneFile, ReadsEveryKey) {
    const char* text = R"({
        // comments are allowed
        "mesh": "procedural:box",
        "normalise": true,
        "transform": {"translation": [1, 2, 3], "rotation_degrees": [10, 20, 30], "scale": 2},
        "material": {"sigma_s": [1, 2, 3], "sigma_a": 0.5, "transmittance": 0.25, "g": 0,
                     "colour": [0.5, 0.6, 0.7], "specular": 0, "shininess": 10,
                     "density": {"kind": "uniform"}, "calibration": "diffusion", "radiance_scale": 0.05},
        "light": {"type": "directional", "direction": [0, 0, 2], "colour": [1, 0.5, 0.25], "intensity": 3},
        "camera": {"position": [0, 1, 3], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_degrees": 30,
                   "near": 0.1, "far": 20},
        "resolution": 48,
        "image": {"width": 320, "height": 200},
        "cutoff": 0,
        "background": [0.1, 0.2, 0.3]
    })";
    Expected<Scene> r = parseScene(text, "all.json", ".");
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Scene& s = *r;
    EXPECT_EQ(s.transform.translation, glm::vec3(1, 2, 3));
    EXPECT_EQ(s.transform.rotationDegrees, glm::vec3(10, 20, 30));
    EXPECT_EQ(s.transform.scale, 2.0f);
    EXPECT_EQ(s.material.sigmaS, glm::vec3(1, 2, 3));
    EXPECT_EQ(s.material.sigmaA, glm::vec3(0.5f));
    EXPECT_EQ(s.material.transmittance, 0.25f);
    EXPECT_EQ(s.material.colour, glm::vec3(0.5f, 0.6f, 0.7f));
    EXPECT_EQ(s.material.specular, 0.0f);
    EXPECT_EQ(s.material.shininess, 10.0f);
    EXPECT_TRUE(s.material.density.empty());
    EXPECT_EQ(s.material.calibration, Calibration::Diffusion);
    EXPECT_EQ(s.material.radianceScaleOverride, 0.05f);
    EXPECT_EQ(radianceScale(s.material), 0.05f) << "material.radiance_scale replaces the calibration's scale";
    EXPECT_EQ(s.light.direction, glm::vec3(0, 0, 1));
    EXPECT_EQ(s.light.colour, glm::vec3(1, 0.5f, 0.25f));
    EXPECT_EQ(s.light.intensity, 3.0f);
    EXPECT_EQ(s.camera.position, glm::vec3(0, 1, 3));
    EXPECT_EQ(s.camera.fovYDegrees, 30.0f);
    EXPECT_EQ(s.camera.nearPlane, 0.1f);
    EXPECT_EQ(s.camera.farPlane, 20.0f);
    EXPECT_EQ(s.resolution, 48);
    EXPECT_EQ(s.imageSize, glm::ivec2(320, 200));
    EXPECT_EQ(s.propagation.cutoffRadiance, 0.0f);
    EXPECT_EQ(s.background, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_NEAR(longestSide(s.mesh.bounds()), 1.0f, 1e-6f);
}

TEST(SceneFile, NormaliseDefaultsToTrueForGltfAndCanBeTurnedOff) {
    TempDir dir;
    fs::create_directories(dir / "meshes");
    json node = {{"scale", {10.0, 10.0, 10.0}}, {"translation", {5.0, 0.0, 0.0}}};
    tetrahedronGltf(node).writeGltf(dir / "meshes" / "big.gltf");
    writeText(dir / "on.json", R"({"mesh": "meshes/big.gltf"})");
    writeText(dir / "off.json", R"({"mesh": "meshes/big.gltf", "normalise": false})");
    Expected<Scene> on = loadSceneFile(dir / "on.json");
    ASSERT_TRUE(on.ok()) << on.error().message;
    EXPECT_NEAR(longestSide(on->mesh.bounds()), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::length(on->mesh.bounds().center()), 0.0f, 1e-6f);
    Expected<Scene> off = loadSceneFile(dir / "off.json");
    ASSERT_TRUE(off.ok()) << off.error().message;
    EXPECT_NEAR(longestSide(off->mesh.bounds()), 10.0f, 1e-5f);
    EXPECT_EQ(off->mesh.bounds().min, glm::vec3(5, 0, 0));
}

TEST(SceneFile, BakesCoreAndVeinDensities) {
    Expected<Scene> core = parseScene(
        R"({"mesh": "procedural:sphere", "material": {"density": {"kind": "core", "inner_radius": 0.2,
            "inner_density": 5, "outer_density": 0.5, "samples": 9}}})",
        "core.json", ".");
    ASSERT_TRUE(core.ok()) << core.error().message;
    const DensityField& f = core->material.density;
    ASSERT_EQ(f.dims, glm::ivec3(9));
    ASSERT_EQ(f.values.size(), 729u);
    Bounds b = core->mesh.bounds();
    EXPECT_EQ(f.boxMin, b.min);
    EXPECT_EQ(f.boxMax, b.max);
    EXPECT_EQ(f.values[4 + 9 * (4 + 9 * 4)], 5.0f); // the centre sample
    EXPECT_EQ(f.values[0], 0.5f);                   // a corner
    EXPECT_TRUE(core->material.isHeterogeneous());

    auto veins = [](int seed) {
        std::string text = R"({"mesh": "procedural:torus", "material": {"density": {"kind": "veins",
            "frequency": 5, "contrast": 2, "samples": 16, "seed": )" +
                           std::to_string(seed) + "}}}";
        Expected<Scene> r = parseScene(text, "veins.json", ".");
        EXPECT_TRUE(r.ok()) << r.error().message;
        return r.ok() ? r->material.density.values : std::vector<float>{};
    };
    std::vector<float> a = veins(3), again = veins(3), other = veins(4);
    ASSERT_EQ(a.size(), 16u * 16u * 16u);
    EXPECT_EQ(a, again); // deterministic
    EXPECT_NE(a, other); // the seed matters
    float lo = 1e9f, hi = -1e9f;
    for (float v : a) {
        lo = std::fmin(lo, v);
        hi = std::fmax(hi, v);
    }
    EXPECT_GE(lo, 1.0f);
    EXPECT_LE(hi, 3.0f + 1e-5f);
    EXPECT_GT(hi - lo, 1.0f); // there are veins
}

TEST(SceneFile, ErrorsNameTheSourceAndTheKey) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {R"({"mesh": "procedural:torus",)", "not valid JSON: parse error at line 1, column 29"},
        {R"([1, 2])", "scene: expected an object, got array"},
        {R"({})", "mesh: required key is missing"},
        {R"({"mesh": 3})", "mesh: expected a string, got number"},
        {R"({"mesh": "procedural:cube"})", "unknown procedural mesh"},
        {R"({"mesh": "nowhere/absent.glb"})", "mesh: nowhere/absent.glb: no such file"},
        {R"({"mesh": "procedural:torus", "lamps": {}})", "lamps: unknown key"},
        {R"({"mesh": "procedural:torus", "material": {"sigma_x": 1}})", "material.sigma_x: unknown key"},
        {R"({"mesh": "procedural:torus", "camera": {"fov_y_degrees": "wide"}})",
         "camera.fov_y_degrees: expected a number, got string"},
        {R"({"mesh": "procedural:torus", "camera": {"fov_y_degrees": 180}})",
         "camera.fov_y_degrees: must be in (0, 180)"},
        {R"({"mesh": "procedural:torus", "camera": {"position": [1, 2]}})",
         "camera.position: expected an array of 3 numbers, got 2 elements"},
        {R"({"mesh": "procedural:torus", "camera": {"position": [0, 0, 2], "target": [0, 0, 0], "up": [0, 0, 1]}})",
         "camera.up: is parallel to the view direction"},
        {R"({"mesh": "procedural:torus", "camera": {"position": [0, 0, 0]}})", "camera.target: must differ"},
        {R"({"mesh": "procedural:torus", "camera": {"fov_y_degrees": 40, "fov_y_degrees": 50}})",
         "camera.fov_y_degrees: duplicate key"},
        {R"({"mesh": "procedural:torus", "material": {"sigma_s": -1}})",
         "material.sigma_s: must be >= 0, got -1"},
        {R"({"mesh": "procedural:torus", "material": {"sigma_a": [1, -2, 3]}})",
         "material.sigma_a[1]: must be >= 0"},
        {R"({"mesh": "procedural:torus", "material": {"sigma_a": [1, "x", 3]}})",
         "material.sigma_a[1]: expected a number, got string"},
        {R"({"mesh": "procedural:torus", "material": {"transmittance": 1.5}})",
         "material.transmittance: must be in [0, 1], got 1.5"},
        {R"({"mesh": "procedural:torus", "material": {"g": -1.5}})", "material.g: must be in [-1, 1]"},
        {R"({"mesh": "procedural:torus", "material": {"g": 0.3}})", "material.g: only g = 0"},
        {R"({"mesh": "procedural:torus", "material": {"shininess": 0}})", "material.shininess: must be > 0"},
        {R"({"mesh": "procedural:torus", "material": {"colour": [1, 1, -1]}})",
         "material.colour[2]: must be >= 0"},
        {R"({"mesh": "procedural:torus", "material": {"radiance_scale": 0}})",
         "material.radiance_scale: must be in (0, 1e6] (it replaces the calibration's radiance scale), got 0"},
        {R"({"mesh": "procedural:torus", "material": {"radiance_scale": -0.1}})",
         "material.radiance_scale: must be in (0, 1e6]"},
        {R"({"mesh": "procedural:torus", "material": {"radiance_scale": 2e6}})",
         "material.radiance_scale: must be in (0, 1e6]"},
        {R"({"mesh": "procedural:torus", "material": {"radiance_scale": "fitted"}})",
         "material.radiance_scale: expected a number, got string"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "marble"}}})",
         "material.density.kind: unknown density kind \"marble\" (expected uniform, core, veins, shell or npy)"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "npy"}}})",
         "material.density.file: required key is missing"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "npy", "file": "a.npy", "scale": -1}}})",
         "material.density.scale: must be >= 0"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "npy", "file": "absent.npy"}}})",
         "material.density.file: absent.npy: no such file"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "shell", "thickness": 0}}})",
         "material.density.thickness: must be > 0"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "shell", "transition": -0.1}}})",
         "material.density.transition: must be >= 0"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "shell", "file": "a.npy"}}})",
         "material.density.file: unknown key"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "core", "frequency": 2}}})",
         "material.density.frequency: unknown key"},
        {R"({"mesh": "procedural:torus", "material": {"density": {"kind": "veins", "samples": 1}}})",
         "material.density.samples: must be in [2, 256]"},
        {R"({"mesh": "procedural:torus", "material": {"density": {}}})",
         "material.density.kind: required key"},
        {R"({"mesh": "procedural:torus", "light": {"direction": [0, 0, 0]}})",
         "light.direction: must be nonzero"},
        {R"({"mesh": "procedural:torus", "light": {"type": "area"}})", "light.type: unknown light type \"area\""},
        {R"({"mesh": "procedural:torus", "light": {"intensity": -1}})", "light.intensity: must be >= 0"},
        {R"({"mesh": "procedural:torus", "resolution": 1})", "resolution: must be in [2, 1024], got 1"},
        {R"({"mesh": "procedural:torus", "resolution": 3.5})", "resolution: expected an integer, got 3.5"},
        {R"({"mesh": "procedural:torus", "image": {"width": 0}})",
         "image.width: must be in [1, 16384], got 0"},
        {R"({"mesh": "procedural:torus", "image": {"height": -5}})", "image.height: must be in [1, 16384]"},
        {R"({"mesh": "procedural:torus", "image": [256, 256]})", "image: expected an object, got array"},
        {R"({"mesh": "procedural:torus", "cutoff": 1})", "cutoff: must be in [0, 1)"},
        {R"({"mesh": "procedural:torus", "normalise": "yes"})",
         "normalise: expected true or false, got string"},
        {R"({"mesh": "procedural:torus", "transform": {"scale": 0}})", "transform.scale: must be in [1e-06, 1e+06], got 0"},
        {R"({"mesh": "procedural:torus", "background": [0, 0]})",
         "background: expected an array of 3 numbers"},
    };
    for (const auto& [text, part] : cases) {
        SCOPED_TRACE(text);
        Expected<Scene> r = parseScene(text, "test.json", ".");
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().message.rfind("test.json: ", 0), 0u) << r.error().message;
        EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
    }
}

TEST(SceneFile, MissingFile) {
    Expected<Scene> r = loadSceneFile("no/such/scene.json");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message, "no/such/scene.json: no such file");
}

TEST(MeshSource, ProceduralNamesAndFiles) {
    for (const char* name : {"sphere", "torus", "box", "plate"}) {
        Expected<Mesh> r = loadMeshSource(std::string("procedural:") + name, "");
        ASSERT_TRUE(r.ok()) << name;
        EXPECT_EQ(r->name, name);
    }
    Expected<Mesh> bad = loadMeshSource("procedural:", "");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("known: sphere, torus, box, plate"), std::string::npos);
    Expected<Mesh> empty = loadMeshSource("", "");
    ASSERT_FALSE(empty.ok());
}

// =============================================================================================
// .npy and atomic writes

TEST(Npy, WritesFloatArrayWithNumpyHeader) {
    TempDir dir;
    const glm::ivec3 dims(3, 2, 4); // x, y, z
    std::vector<float> values(24);
    for (size_t i = 0; i < values.size(); ++i)
        values[i] = float(i) * 0.5f - 3.0f;
    ASSERT_TRUE(writeNpy(dir / "a.npy", values, dims).ok());
    std::vector<uint8_t> bytes = readBytes(dir / "a.npy");
    ASSERT_GT(bytes.size(), 10u);
    EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 6), "\x93NUMPY");
    EXPECT_EQ(bytes[6], 1);
    EXPECT_EQ(bytes[7], 0);
    const size_t headerLength = size_t(bytes[8]) | size_t(bytes[9]) << 8;
    EXPECT_EQ((10 + headerLength) % 64, 0u);
    const std::string header(bytes.begin() + 10, bytes.begin() + 10 + std::ptrdiff_t(headerLength));
    EXPECT_EQ(header.back(), '\n');
    EXPECT_NE(header.find("'descr': '<f4'"), std::string::npos) << header;
    EXPECT_NE(header.find("'fortran_order': False"), std::string::npos) << header;
    EXPECT_NE(header.find("'shape': (4, 2, 3)"), std::string::npos) << header; // (z, y, x)
    ASSERT_EQ(bytes.size(), 10 + headerLength + values.size() * 4);
    std::vector<float> back(values.size());
    std::memcpy(back.data(), bytes.data() + 10 + headerLength, back.size() * 4);
    EXPECT_EQ(back, values);
}

TEST(Npy, WritesByteArray) {
    TempDir dir;
    std::vector<uint8_t> values = {0, 1, 2, 255, 7, 9, 11, 13};
    ASSERT_TRUE(writeNpy(dir / "b.npy", values, glm::ivec3(2, 2, 2)).ok());
    std::vector<uint8_t> bytes = readBytes(dir / "b.npy");
    const size_t headerLength = size_t(bytes[8]) | size_t(bytes[9]) << 8;
    const std::string header(bytes.begin() + 10, bytes.begin() + 10 + std::ptrdiff_t(headerLength));
    EXPECT_NE(header.find("'descr': '|u1'"), std::string::npos) << header;
    EXPECT_NE(header.find("'shape': (2, 2, 2)"), std::string::npos) << header;
    EXPECT_EQ(std::vector<uint8_t>(bytes.begin() + 10 + std::ptrdiff_t(headerLength), bytes.end()), values);
}

TEST(Npy, RejectsMismatchedSizes) {
    TempDir dir;
    Status s = writeNpy(dir / "c.npy", std::vector<float>(5), glm::ivec3(2, 2, 2));
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("5 values given for shape (2, 2, 2)"), std::string::npos)
        << s.error().message;
    EXPECT_FALSE(fs::exists(dir / "c.npy"));
    EXPECT_FALSE(writeNpy(dir / "d.npy", std::vector<float>(), glm::ivec3(0, 1, 1)).ok());
}

TEST(AtomicWrite, ReplacesTheFileAndLeavesNoTemporary) {
    TempDir dir;
    const std::string first = "first version", second = "second";
    ASSERT_TRUE(writeFileAtomically(dir / "f.txt", first.data(), first.size()).ok());
    ASSERT_TRUE(writeFileAtomically(dir / "f.txt", second.data(), second.size()).ok());
    EXPECT_EQ(readText(dir / "f.txt"), second);
    int files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path))
        ++files;
    EXPECT_EQ(files, 1);
}

TEST(AtomicWrite, MissingFolderFailsAndCreatesNothing) {
    TempDir dir;
    const std::string bytes = "x";
    Status s = writeFileAtomically(dir / "absent" / "f.txt", bytes.data(), bytes.size());
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("does not exist"), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().message.find("f.txt"), std::string::npos) << s.error().message;
    EXPECT_FALSE(fs::exists(dir / "absent"));
    Status n = writeNpy(dir / "absent" / "g.npy", std::vector<float>(1), glm::ivec3(1));
    EXPECT_FALSE(n.ok());
}

TEST(AtomicWrite, FolderInTheWayFailsAndLeavesNoTemporary) {
    TempDir dir;
    fs::create_directories(dir / "taken" / "inside");
    const std::string bytes = "x";
    Status s = writeFileAtomically(dir / "taken", bytes.data(), bytes.size());
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("taken: is a folder"), std::string::npos) << s.error().message;
    int files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path))
        ++files;
    EXPECT_EQ(files, 1);
}

// Holds the folder permission bits to this thread while it lives: the effective capabilities that
// bypass them (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER) are dropped, and restored after.
// For a process without them (not root) it changes nothing.
class WithoutPermissionOverrides {
  public:
    WithoutPermissionOverrides() {
        ok_ = ::syscall(SYS_capget, &header_, saved_) == 0;
        __user_cap_data_struct lowered[2] = {saved_[0], saved_[1]};
        for (int cap : {CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER})
            lowered[cap / 32].effective &= ~(1u << (cap % 32));
        ok_ = ok_ && ::syscall(SYS_capset, &header_, lowered) == 0;
    }
    ~WithoutPermissionOverrides() { ::syscall(SYS_capset, &header_, saved_); }
    bool ok() const { return ok_; }

  private:
    __user_cap_header_struct header_{_LINUX_CAPABILITY_VERSION_3, 0};
    __user_cap_data_struct saved_[2] = {};
    bool ok_ = false;
};

// A folder whose permissions refuse writing: also as root, whose capabilities to override them are
// dropped for the write.
TEST(AtomicWrite, ReadOnlyFolderFailsAndLeavesNothing) {
    TempDir dir;
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    const std::string bytes = "x";
    Status s;
    {
        WithoutPermissionOverrides heldToPermissions;
        ASSERT_TRUE(heldToPermissions.ok()) << "capget/capset: " << std::strerror(errno);
        s = writeFileAtomically(dir / "ro" / "f.txt", bytes.data(), bytes.size());
    }
    fs::permissions(dir / "ro", fs::perms::owner_all);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("read-only"), std::string::npos) << s.error().message;
    EXPECT_TRUE(fs::is_empty(dir / "ro"));
}
