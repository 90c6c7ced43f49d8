// Surface of a coated object: world-space position, normal, uv tangent and uv (scene units).
// Meshes are already in world space (node transforms are applied when they are loaded).
#version 330 core

#include "coating_uniforms.glsl"  // generated from coating_uniforms.h

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
layout(location = 3) in vec4 aTangent;


out vec3 vPosition;
out vec3 vNormal;
out vec3 vTangent;
out vec2 vUv;

void main() {
    vPosition = aPosition;
    vNormal = aNormal;
    vTangent = aTangent.xyz;
    vUv = aUv;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
