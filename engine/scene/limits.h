// What a file from anywhere may ask of the loaders: every limit here is checked before the
// allocation or read it bounds, and each one has a row in docs/scene-format.md ("Limits").
#pragma once

#include <cstddef>
#include <cstdint>

namespace stepmap::limits {

// Files (checked with fstat on the open file, before reading a byte of it).
inline constexpr uint64_t kModelFileBytes = uint64_t(1) << 30;   // one .gltf/.glb file, or one external buffer
inline constexpr uint64_t kModelBufferBytes = uint64_t(2) << 30; // all buffers of one model together
inline constexpr uint64_t kSceneFileBytes = uint64_t(16) << 20;  // one scene .json file
inline constexpr size_t kPathBytes = 4096;                       // a path or uri (Linux's PATH_MAX)

// JSON (glTF and scene files): nesting of arrays and objects. tinygltf reads "extras" recursively.
inline constexpr int kJsonDepth = 64;

// glTF contents.
inline constexpr size_t kNodes = size_t(1) << 20;            // nodes in a file (any depth: every walk is iterative)
inline constexpr size_t kJointsPerSkin = 65536;              // JOINTS_0 is at most unsigned short
inline constexpr size_t kJoints = size_t(1) << 20;           // joints of all skins in use together
inline constexpr size_t kKeyframes = size_t(1) << 20;        // keyframes of one animation sampler
inline constexpr size_t kAnimationValues = size_t(1) << 26;  // keyframe values of all samplers together
inline constexpr size_t kVertices = size_t(1) << 24;         // render vertices, over every instance of every primitive
inline constexpr size_t kTriangles = size_t(1) << 24;        // triangles, likewise
inline constexpr size_t kMorphDeltas = size_t(1) << 25;      // morph targets x vertices (dense deltas)

// How much of an offending value an error message quotes.
inline constexpr size_t kExcerptBytes = 48;

} // namespace stepmap::limits
