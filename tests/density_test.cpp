// Density fields from files and from the surface: the .npy reader (every dtype and header form
// it accepts, and that no cut of a valid file crashes it), point-to-mesh distance against brute
// force, the shell bake on a sphere (exact depth known) and on the scanned meshes (inside/outside
// against the winding number), and the scene file's "npy" and "shell" kinds.
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "reference/deform.h"
#include "reference/reference.h"
#include "render/deform_frame.h"
#include "render/density_warp.h"
#include "scene/density.h"
#include "scene/mesh_io.h"
#include "scene/npy.h"
#include "scene/scene.h"
#include "scene/surface_distance.h"
#include "test_assets.h"

using namespace stepmap;
namespace fs = std::filesystem;

namespace {

struct TempDir {
    fs::path path;
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path = fs::temp_directory_path() /
               ("stepmap_density_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& name) const { return path / name; }
};

// A .npy file's bytes: magic, version, header dict padded to 64 bytes, then `data`.
std::vector<uint8_t> npyBytes(const std::string& dict, const std::vector<uint8_t>& data, int major = 1) {
    const size_t lengthBytes = major == 1 ? 2 : 4;
    const size_t unpadded = 8 + lengthBytes + dict.size() + 1;
    std::string text = dict + std::string((unpadded + 63) / 64 * 64 - unpadded, ' ') + "\n";
    std::vector<uint8_t> out = {0x93, 'N', 'U', 'M', 'P', 'Y', uint8_t(major), 0};
    for (size_t i = 0; i < lengthBytes; ++i)
        out.push_back(uint8_t((text.size() >> (8 * i)) & 0xff));
    out.insert(out.end(), text.begin(), text.end());
    out.insert(out.end(), data.begin(), data.end());
    return out;
}

template <class T> std::vector<uint8_t> bytesOf(const std::vector<T>& values, bool swap = false) {
    std::vector<uint8_t> out(values.size() * sizeof(T));
    std::memcpy(out.data(), values.data(), out.size());
    if (swap)
        for (size_t i = 0; i < values.size(); ++i)
            for (size_t k = 0; k < sizeof(T) / 2; ++k)
                std::swap(out[i * sizeof(T) + k], out[i * sizeof(T) + sizeof(T) - 1 - k]);
    return out;
}

Expected<NpyVolume> parse(const std::vector<uint8_t>& bytes) {
    return parseNpyVolume(bytes.data(), bytes.size(), "test.npy");
}

// 24 values 0, 0.5, 1, ... over shape (z, y, x) = (4, 3, 2).
std::vector<float> ramp() {
    std::vector<float> v(24);
    for (size_t i = 0; i < v.size(); ++i)
        v[i] = 0.5f * float(i);
    return v;
}

// Winding number of the closed triangle mesh about p (solid angles, Van Oosterom & Strackee).
double windingNumber(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                     glm::dvec3 p) {
    double total = 0.0;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        glm::dvec3 a = glm::dvec3(positions[indices[t]]) - p, b = glm::dvec3(positions[indices[t + 1]]) - p,
                   c = glm::dvec3(positions[indices[t + 2]]) - p;
        double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
        double numerator = glm::dot(a, glm::cross(b, c));
        double denominator = la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
        total += 2.0 * std::atan2(numerator, denominator);
    }
    return total / (4.0 * std::numbers::pi);
}

std::vector<uint32_t> weldedIndices(const Mesh& mesh) {
    std::vector<uint32_t> out(mesh.indices.size());
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = mesh.weldIndex[mesh.indices[i]];
    return out;
}

} // namespace

// =============================================================================================
// .npy reading

TEST(NpyRead, ReadsWhatWriteNpyWrites) {
    TempDir dir;
    const glm::ivec3 dims(2, 3, 4);
    ASSERT_TRUE(writeNpy(dir / "a.npy", ramp(), dims).ok());
    Expected<NpyVolume> v = readNpyVolume(dir / "a.npy");
    ASSERT_TRUE(v.ok()) << v.error().message;
    EXPECT_EQ(v->dims, dims);
    EXPECT_EQ(v->values, ramp());
    EXPECT_EQ(v->dtype, "<f4");
}

TEST(NpyRead, ConvertsEveryAcceptedDtypeAndHeaderForm) {
    const std::vector<float> want = ramp();
    std::vector<double> f8(want.begin(), want.end());
    std::vector<uint8_t> u1(24);
    for (size_t i = 0; i < u1.size(); ++i)
        u1[i] = uint8_t(i * 10);
    // float16 of 0, 0.5, 1, ..., 11.5 (all exact in half precision): bit patterns by hand.
    std::vector<uint16_t> f2(24);
    for (size_t i = 0; i < f2.size(); ++i) {
        float f = want[i];
        if (f == 0.0f) continue;
        int e;
        float m = std::frexp(f, &e); // f = m 2^e, m in [0.5, 1)
        f2[i] = uint16_t((e - 1 + 15) << 10 | uint16_t((m * 2.0f - 1.0f) * 1024.0f));
    }
    const std::string shape = "'shape': (4, 3, 2)";
    struct Case {
        std::string dict;
        std::vector<uint8_t> data;
        int major;
    };
    const std::vector<Case> cases = {
        {"{'descr': '<f8', 'fortran_order': False, " + shape + ", }", bytesOf(f8), 1},
        {"{'descr': '>f4', 'fortran_order': False, " + shape + "}", bytesOf(want, true), 1},
        {"{'descr': '>f8', 'fortran_order': False, " + shape + "}", bytesOf(f8, true), 1},
        {"{'descr': '<f2', 'fortran_order': False, " + shape + "}", bytesOf(f2), 1},
        {"{\"descr\": \"<f4\", \"shape\": (4,3,2,), \"fortran_order\": False}", bytesOf(want), 2},
        {"{'fortran_order': False, 'descr': '=f4', " + shape + "}", bytesOf(want), 3},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.dict);
        Expected<NpyVolume> v = parse(npyBytes(c.dict, c.data, c.major));
        ASSERT_TRUE(v.ok()) << v.error().message;
        EXPECT_EQ(v->dims, glm::ivec3(2, 3, 4));
        EXPECT_EQ(v->values, want);
    }
    Expected<NpyVolume> bytes =
        parse(npyBytes("{'descr': '|u1', 'fortran_order': False, " + shape + "}", u1));
    ASSERT_TRUE(bytes.ok()) << bytes.error().message;
    for (size_t i = 0; i < 24; ++i)
        EXPECT_EQ(bytes->values[i], float(i * 10));
}

TEST(NpyRead, ErrorsSayWhatIsWrong) {
    const std::vector<uint8_t> data = bytesOf(ramp());
    const std::string ok = "'descr': '<f4', 'fortran_order': False, 'shape': (4, 3, 2)";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"{" + ok + ", 'extra': 1}", "header: unknown key 'extra'"},
        {"{" + ok + ", 'descr': '<f4'}", "header: duplicate key 'descr'"},
        {"{'descr': '<f4', 'shape': (4, 3, 2)}", "header: the key 'fortran_order' is missing"},
        {"{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (4, 3, 2)}",
         "structured dtypes are not supported"},
        {"{'descr': '<f4', 'fortran_order': Maybe, 'shape': (4, 3, 2)}",
         "expected True or False for fortran_order"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (4, -3, 2)}",
         "expected a non-negative integer in shape"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (4, 3, 2)} trailing",
         "unexpected text after the dict"},
        {"{'descr': '<f4, 'fortran_order': False}", "expected '}' or ',' after a value"},
        {"{'descr' '<f4'}", "expected ':' after the key 'descr'"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (24,)}",
         "shape (24,) has 1 dimensions, expected 3"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (4, 3, 1)}", "every axis needs 2 to 512 samples"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (513, 3, 2)}",
         "every axis needs 2 to 512 samples"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (512, 512, 512)}",
         "more than the 16777216 accepted"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (4, 3, 3)}", "truncated: the data is 96 bytes"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 2)}", "wrong size: the data is 96 bytes"},
        {"{'descr': '<c8', 'fortran_order': False, 'shape': (4, 3, 2)}", "dtype '<c8' is not supported"},
    };
    for (const auto& [dict, part] : cases) {
        SCOPED_TRACE(dict);
        Expected<NpyVolume> v = parse(npyBytes(dict, data));
        ASSERT_FALSE(v.ok());
        EXPECT_EQ(v.error().message.rfind("test.npy: ", 0), 0u) << v.error().message;
        EXPECT_NE(v.error().message.find(part), std::string::npos) << v.error().message;
    }
    std::vector<float> inf = ramp();
    inf[7] = std::numeric_limits<float>::infinity(); // [1, 0, 1]
    Expected<NpyVolume> v = parse(npyBytes("{" + ok + "}", bytesOf(inf)));
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.error().message.find("value at [1, 0, 1] is inf"), std::string::npos) << v.error().message;
    std::vector<double> huge(24, 1.0);
    huge[23] = 1e300;
    v = parse(npyBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (4, 3, 2)}", bytesOf(huge)));
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.error().message.find("value at [3, 2, 1] is inf (or beyond float32's range)"),
              std::string::npos)
        << v.error().message;
}

TEST(NpyRead, EveryCutOfAValidFileIsAnErrorNotACrash) {
    const std::vector<uint8_t> whole =
        npyBytes("{'descr': '<f4', 'fortran_order': False, 'shape': (4, 3, 2), }", bytesOf(ramp()));
    ASSERT_TRUE(parse(whole).ok());
    for (size_t n = 0; n < whole.size(); ++n) {
        std::vector<uint8_t> cut(whole.begin(), whole.begin() + std::ptrdiff_t(n));
        Expected<NpyVolume> v = parseNpyVolume(cut.data(), cut.size(), "cut.npy");
        EXPECT_FALSE(v.ok()) << n << " bytes";
    }
    // Every single byte of the header changed to each of a few values: an error or a volume, never a crash.
    int errors = 0;
    for (size_t i = 0; i < whole.size() - 96; ++i)
        for (uint8_t b :
             {uint8_t(0), uint8_t('}'), uint8_t(','), uint8_t('\''), uint8_t('9'), uint8_t(0xff)}) {
            std::vector<uint8_t> changed = whole;
            changed[i] = b;
            if (!parse(changed).ok()) ++errors;
        }
    EXPECT_GT(errors, 0);
}

TEST(NpyRead, MissingFileAndFolderAreErrors) {
    TempDir dir;
    Expected<NpyVolume> v = readNpyVolume(dir / "absent.npy");
    ASSERT_FALSE(v.ok());
    EXPECT_EQ(v.error().message, (dir / "absent.npy").string() + ": no such file");
    v = readNpyVolume(dir.path);
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.error().message.find("is a folder"), std::string::npos) << v.error().message;
}

// =============================================================================================
// Distance to the surface

TEST(SurfaceDistance, PointTriangleDistanceInEveryRegion) {
    const glm::vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    EXPECT_FLOAT_EQ(pointTriangleDistance({0.2f, 0.2f, 0.5f}, a, b, c), 0.5f);      // above the face
    EXPECT_FLOAT_EQ(pointTriangleDistance({-1, -1, 0}, a, b, c), std::sqrt(2.0f));  // beyond vertex a
    EXPECT_FLOAT_EQ(pointTriangleDistance({2, -1, 0}, a, b, c), std::sqrt(2.0f));   // beyond vertex b
    EXPECT_FLOAT_EQ(pointTriangleDistance({0.5f, -2, 0}, a, b, c), 2.0f);           // beyond edge ab
    EXPECT_FLOAT_EQ(pointTriangleDistance({-3, 0.5f, 0}, a, b, c), 3.0f);           // beyond edge ac
    EXPECT_NEAR(pointTriangleDistance({1, 1, 0}, a, b, c), std::sqrt(0.5f), 1e-6f); // beyond edge bc
    EXPECT_FLOAT_EQ(pointTriangleDistance({0.5f, 0.5f, 0}, a, a, b), 0.5f);         // degenerate: a segment
}

TEST(SurfaceDistance, MatchesBruteForceOnAScan) {
    Mesh torus = makeTorus();
    const std::vector<uint32_t> indices = weldedIndices(torus);
    SurfaceDistance surface(torus.weldedPositions, indices);
    std::mt19937 random(7);
    std::uniform_real_distribution<float> coordinate(-0.7f, 0.7f);
    for (int i = 0; i < 300; ++i) {
        glm::vec3 p(coordinate(random), coordinate(random), coordinate(random));
        float brute = std::numeric_limits<float>::infinity();
        for (size_t t = 0; t + 2 < indices.size(); t += 3)
            brute = std::fmin(brute, pointTriangleDistance(p, torus.weldedPositions[indices[t]],
                                                           torus.weldedPositions[indices[t + 1]],
                                                           torus.weldedPositions[indices[t + 2]]));
        EXPECT_EQ(surface.distance(p, std::numeric_limits<float>::infinity()), brute) << i;
        EXPECT_EQ(surface.distance(p, 0.05f), std::fmin(brute, 0.05f)) << i;
    }
}

// =============================================================================================
// The shell

TEST(ShellDensity, DepthProfile) {
    ShellDensity hard{0.1f, 2.0f, 0.5f, 0.0f};
    EXPECT_EQ(shellDensityAtDepth(hard, 0.0f), 2.0f);
    EXPECT_EQ(shellDensityAtDepth(hard, 0.099f), 2.0f);
    EXPECT_EQ(shellDensityAtDepth(hard, 0.1f), 0.5f);
    ShellDensity soft{0.1f, 2.0f, 0.5f, 0.04f};
    EXPECT_EQ(shellDensityAtDepth(soft, 0.08f), 2.0f);
    EXPECT_FLOAT_EQ(shellDensityAtDepth(soft, 0.1f), 1.25f); // halfway
    EXPECT_EQ(shellDensityAtDepth(soft, 0.12f), 0.5f);
}

TEST(ShellDensity, SphereSamplesFollowTheDepthBelowTheSurface) {
    const float radius = 0.5f;
    Mesh sphere = makeSphere(radius, 96, 64);
    const ShellDensity shell{0.1f, 3.0f, 1.0f, 0.0f};
    DensityField f = bakeShellDensity(sphere, 33, shell);
    // One spacing on every axis: the sphere's box is a cube, so 33 samples per axis.
    ASSERT_EQ(f.dims, glm::ivec3(33));
    const glm::vec3 step = (f.boxMax - f.boxMin) / glm::vec3(f.dims - 1);
    EXPECT_NEAR(step.x, step.y, 1e-6f);
    EXPECT_NEAR(step.x, step.z, 1e-6f);
    // The faceted sphere lies within 1e-3 of the true one (96 x 64 segments): test away from it.
    int checked = 0;
    for (int z = 0; z < f.dims.z; ++z)
        for (int y = 0; y < f.dims.y; ++y)
            for (int x = 0; x < f.dims.x; ++x) {
                const glm::vec3 p = f.boxMin + glm::vec3(x, y, z) * step;
                const float depth = radius - glm::length(p - sphere.bounds().center());
                const float v =
                    f.values[size_t(x) + size_t(f.dims.x) * (size_t(y) + size_t(f.dims.y) * size_t(z))];
                if (std::fabs(depth) < 0.005f || std::fabs(depth - shell.thickness) < 0.005f) continue;
                ++checked;
                // Outside and in the skin: the outer density; deeper: the inner one.
                const float expected = depth < shell.thickness ? 3.0f : 1.0f;
                EXPECT_EQ(v, expected) << "at " << x << " " << y << " " << z << ", depth " << depth;
            }
    EXPECT_GT(checked, 30000);
}

class ShellOnScan : public ::testing::TestWithParam<const char*> {};

// On the scanned meshes the voxelized inside must agree with the winding number, and the depth
// with the brute-force distance, at samples not within half a sample of the surface.
TEST_P(ShellOnScan, InsideAgreesWithTheWindingNumberAndDepthWithBruteForce) {
    STEPMAP_REQUIRE_ASSET(GetParam());
    Expected<Mesh> loaded = loadGltf(test::assetPath(GetParam()));
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    Mesh mesh = std::move(loaded).value();
    normaliseMesh(mesh);
    const ShellDensity shell{0.04f, 5.0f, 1.0f, 0.0f};
    DensityField f = bakeShellDensity(mesh, 48, shell);
    const std::vector<uint32_t> indices = weldedIndices(mesh);
    SurfaceDistance surface(mesh.weldedPositions, indices);
    const glm::vec3 step = (f.boxMax - f.boxMin) / glm::vec3(f.dims - 1);
    std::mt19937 random(11);
    int inside = 0, skin = 0, checked = 0;
    for (int i = 0; i < 400; ++i) {
        const glm::ivec3 s(int(random() % uint32_t(f.dims.x)), int(random() % uint32_t(f.dims.y)),
                           int(random() % uint32_t(f.dims.z)));
        const glm::vec3 p = f.boxMin + glm::vec3(s) * step;
        const float distance = surface.distance(p, std::numeric_limits<float>::infinity());
        if (distance < 0.5f * step.x || std::fabs(distance - shell.thickness) < 1e-4f) continue;
        ++checked;
        const bool in = std::fabs(windingNumber(mesh.weldedPositions, indices, glm::dvec3(p))) > 0.5;
        const float v =
            f.values[size_t(s.x) + size_t(f.dims.x) * (size_t(s.y) + size_t(f.dims.y) * size_t(s.z))];
        const float expected = in ? shellDensityAtDepth(shell, distance) : shell.outerDensity;
        EXPECT_EQ(v, expected) << "sample " << s.x << " " << s.y << " " << s.z
                               << (in ? " inside" : " outside") << ", distance " << distance;
        inside += in;
        skin += in && distance < shell.thickness;
    }
    EXPECT_GT(checked, 300);
    EXPECT_GT(inside, 20);
    EXPECT_GT(skin, 5);
}

INSTANTIATE_TEST_SUITE_P(Scans, ShellOnScan, ::testing::Values("bunny_lo.glb", "dragon_lo.glb"));

// =============================================================================================
// The scene file

TEST(SceneDensity, NpyKindMapsTheVolumeOntoTheMeshBounds) {
    TempDir dir;
    ASSERT_TRUE(writeNpy(dir / "field.npy", ramp(), glm::ivec3(2, 3, 4)).ok());
    std::ofstream(dir / "scene.json")
        << R"({"mesh": "procedural:box", "material": {"density": {"kind": "npy", "file": "field.npy", "scale": 2}}})";
    Expected<Scene> s = loadSceneFile(dir / "scene.json");
    ASSERT_TRUE(s.ok()) << s.error().message;
    const DensityField& f = s->material.density;
    EXPECT_EQ(f.dims, glm::ivec3(2, 3, 4));
    EXPECT_EQ(f.boxMin, s->mesh.bounds().min);
    EXPECT_EQ(f.boxMax, s->mesh.bounds().max);
    std::vector<float> doubled = ramp();
    for (float& v : doubled)
        v *= 2.0f;
    EXPECT_EQ(f.values, doubled);
    EXPECT_TRUE(s->material.isHeterogeneous());

    std::ofstream(dir / "bad.json")
        << R"({"mesh": "procedural:box", "material": {"density": {"kind": "npy", "file": "scene.json"}}})";
    Expected<Scene> bad = loadSceneFile(dir / "bad.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("material.density.file: " + (dir / "scene.json").string() +
                                       ": not a .npy file"),
              std::string::npos)
        << bad.error().message;
}

TEST(SceneDensity, ShellKindBakesOverTheRestPose) {
    Expected<Scene> s = parseScene(R"({"mesh": "procedural:sphere", "material": {"density": {"kind": "shell",
        "thickness": 0.1, "outer_density": 4, "inner_density": 0.5, "transition": 0.02, "samples": 17}}})",
                                   "shell.json", ".");
    ASSERT_TRUE(s.ok()) << s.error().message;
    const DensityField& f = s->material.density;
    EXPECT_EQ(f.dims, glm::ivec3(17));
    EXPECT_EQ(f.values[8 + 17 * (8 + 17 * 8)], 0.5f); // the centre: flesh
    EXPECT_EQ(f.values[0], 4.0f);                     // a corner, outside: skin
    Expected<Scene> defaults = parseScene(
        R"({"mesh": "procedural:sphere", "material": {"density": {"kind": "shell"}}})", "shell.json", ".");
    ASSERT_TRUE(defaults.ok()) << defaults.error().message;
    EXPECT_EQ(defaults->material.density.dims, glm::ivec3(64));
}

TEST(SceneDensity, CommittedReferenceFieldLoads) {
    Expected<NpyVolume> v =
        readNpyVolume(test::sourceDir() / "tests" / "data" / "references" / "fields" / "strata_32.npy");
    ASSERT_TRUE(v.ok()) << v.error().message;
    EXPECT_EQ(v->dims, glm::ivec3(32));
    EXPECT_EQ(v->dtype, "<f4");
}

// =============================================================================================
// The field follows the deforming mesh

// Every procedural deformer: a rest point, deformed on the CPU exactly as the deform pass does,
// goes back to itself through the warp, to float rounding: 1e-5 object units (1/4000 of a voxel
// at N = 24); the folded side of a strong bend of a thin axis (the torus along z) comes nearest.
TEST(DensityWarp, ProceduralDeformersAreInvertedExactly) {
    const Mesh torus = makeTorus();
    for (DeformKind kind : {DeformKind::Twist, DeformKind::Bend, DeformKind::Breathe}) {
        for (int axis = 0; axis < 3; ++axis) {
            for (float amplitude : {1.4f, -0.9f, 1e-4f}) {
                DeformSettings settings;
                settings.kind = kind;
                settings.amplitude = kind == DeformKind::Breathe ? 0.2f * amplitude : amplitude;
                settings.speed = 0.3f;
                settings.axis = axis;
                SCOPED_TRACE(std::string(deformKindName(kind)) + " axis " + std::to_string(axis) +
                             " amplitude " + std::to_string(settings.amplitude));
                Expected<DeformFrame> frame = makeDeformFrame(torus, settings, 24, 2);
                ASSERT_TRUE(frame.ok()) << frame.error().message;
                const double t = 0.7;
                const shader::DensityWarp warp = densityWarpAt(*frame, torus, t);
                EXPECT_EQ(warp.kind.x, kind == DeformKind::Twist  ? STEPMAP_DEFORM_TWIST
                                       : kind == DeformKind::Bend ? STEPMAP_DEFORM_BEND
                                                                  : STEPMAP_DEFORM_BREATHE);
                Pose unused;
                const shader::DeformParams d = deformParamsAt(*frame, torus, t, &unused);
                float worst = 0.0f;
                for (const glm::vec3& rest : torus.weldedPositions)
                    worst = std::fmax(worst, glm::length(shader::densityRestPosition(
                                                             shader::deformProcedural(rest, d), warp) -
                                                         rest));
                EXPECT_LT(worst, 1e-5f);
            }
        }
    }
}

// A rigid animation (one joint moving the whole mesh) is undone exactly; the average of joint
// matrices weighs each joint by its vertices' skin weights.
TEST(DensityWarp, RigidAnimationIsUndoneExactly) {
    MeshAnimation anim;
    anim.joints = {glm::uvec4(0, 1, 0, 0), glm::uvec4(1, 0, 0, 0), glm::uvec4(1, 0, 0, 0)};
    anim.weights = {glm::vec4(0.5f, 0.5f, 0, 0), glm::vec4(1, 0, 0, 0), glm::vec4(1, 0, 0, 0)};
    const glm::mat4 a = glm::translate(glm::mat4(1.0f), glm::vec3(1, 0, 0));
    const glm::mat4 b = glm::translate(glm::mat4(1.0f), glm::vec3(0, 4, 0));
    // Joint 0 carries weight 0.5, joint 1 weight 2.5 in all: (0.5 a + 2.5 b) / 3.
    const glm::mat4 average = averageJointMatrix(anim, {a, b});
    EXPECT_NEAR(average[3].x, 0.5f / 3.0f, 1e-6f);
    EXPECT_NEAR(average[3].y, 10.0f / 3.0f, 1e-6f);
    // Both joints alike: the average is that matrix.
    const glm::mat4 turn = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.2f, -0.3f, 0.1f)), 0.8f,
                                       glm::vec3(0.3f, 1.0f, 0.2f));
    const glm::mat4 same = averageJointMatrix(anim, {turn, turn});
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            EXPECT_NEAR(same[c][r], turn[c][r], 1e-6f);
}

// The CPU reference's cost with a warp looks the field up at the rest position: a twisted
// voxel costs what its rest point costs.
TEST(DensityWarp, CostLooksTheFieldUpAtTheRestPosition) {
    Material m;
    m.density = bakeVeinDensity(makeTorus().bounds(), 16, VeinDensity{});
    reference::VoxelGrid g;
    g.spec = fitGrid(makeTorus().bounds(), 8);
    g.solid.assign(g.spec.voxelCount(), 1);
    shader::DensityWarp warp{};
    warp.kind = glm::ivec4(STEPMAP_DEFORM_ANIMATION, 0, 0, 0);
    warp.affine0 = glm::vec4(0, 1, 0, 0.1f); // x_rest = y + 0.1
    warp.affine1 = glm::vec4(1, 0, 0, 0);    // y_rest = x
    warp.affine2 = glm::vec4(0, 0, 1, 0);
    reference::cost(m, warp, g);
    for (int z = 0; z < g.spec.dims.z; ++z)
        for (int y = 0; y < g.spec.dims.y; ++y)
            for (int x = 0; x < g.spec.dims.x; ++x) {
                const glm::vec3 p = g.spec.center(x, y, z);
                const float density = reference::sampleDensity(m.density, glm::vec3(p.y + 0.1f, p.x, p.z));
                EXPECT_EQ(g.cost[g.spec.index(x, y, z)], stepCostPerUnit(m, 0, density));
            }
}
