#version 450
// light, step 1, the hits of a subgroup's lanes summed per voxel first: light_accumulate.glsl.
#extension GL_GOOGLE_include_directive : require
#define STEPMAP_LIGHT_MERGE
#include "light_accumulate.glsl"
