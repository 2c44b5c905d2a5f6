#version 450
// light, step 1, one pair of atomics per triangle-voxel hit: light_accumulate.glsl.
#extension GL_GOOGLE_include_directive : require
#include "light_accumulate.glsl"
