#version 450
// shade, step 2: one thread per vertex of the draw mesh, which takes the radiance of its welded
// vertex (drawWeldIds), so that the draw reads it as a vertex attribute. lavapipe's vertex stage
// fetched it from a storage buffer by the weld id, lane by lane, for a sixth of the draw's time.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = STEPMAP_WG_LINEAR) in;

layout(std430, binding = 0) readonly buffer VertexRadiance { vec4 vertexRadiance[]; };
layout(std430, binding = 1) readonly buffer WeldIds { uint weldIds[]; };
layout(std430, binding = 2) writeonly buffer DrawRadiance { vec4 drawRadiance[]; };
layout(push_constant) uniform Push { ShadeDrawPush push; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < push.count.x) drawRadiance[i] = vertexRadiance[weldIds[i]];
}
