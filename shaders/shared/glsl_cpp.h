// Lets one header be read by both GLSL and C++ (after nvpro-samples/vk_mini_path_tracer).
// In C++ the GLSL vector types come from GLM; `PRECISE` marks values that must round identically
// on the GPU and in the CPU reference (GLSL `precise` forbids FMA contraction; the C++ side is
// built with -ffp-contract=off).
#ifndef STEPMAP_GLSL_CPP_H
#define STEPMAP_GLSL_CPP_H

#ifdef __cplusplus
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
namespace stepmap::shader {
using std::abs;
using std::max;
using std::min;
using glm::ivec3;
using glm::ivec4;
using glm::uvec3;
using glm::uvec4;
using glm::vec2;
using glm::vec3;
using glm::vec4;
using glm::mat4;
using uint = uint32_t;
} // namespace stepmap::shader
#define PRECISE
#define SHADER_NS_BEGIN namespace stepmap::shader {
#define SHADER_NS_END }
#define INOUT(T) T&
#define OUT(T) T&
#define SHADER_INLINE inline
#else
#define PRECISE precise
#define SHADER_NS_BEGIN
#define SHADER_NS_END
#define INOUT(T) inout T
#define OUT(T) out T
#define SHADER_INLINE
#endif

#endif
