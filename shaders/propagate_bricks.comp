#version 450
// propagate (eq. 3), one round, one channel per work item: propagate_bricks_body.glsl.
#extension GL_GOOGLE_include_directive : require
#include "propagate_bricks_body.glsl"
