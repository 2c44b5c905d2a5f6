// SPIR-V compiled at build time from shaders/ (see shaders/CMakeLists.txt), looked up by file name.
#pragma once

#include <cstdint>
#include <span>

namespace stepmap::gpu {
// The SPIR-V words of shader `name` (e.g. "propagate_bricks.comp"); empty if there is no such shader.
std::span<const uint32_t> shaderCode(const char* name);
} // namespace stepmap::gpu
