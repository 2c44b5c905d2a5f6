#version 450
// propagate (eq. 3), one round, the three colour channels of a step map per work item, as vec3:
// propagate_bricks_body.glsl with STEPMAP_RGB_BRICKS.
#extension GL_GOOGLE_include_directive : require
#define STEPMAP_RGB_BRICKS
#include "propagate_bricks_body.glsl"
