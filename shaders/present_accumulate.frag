// Folds a render into the running mean of a progressive refinement (CoatingRenderer::accumulate):
// the blend stage weights this output by 1 / (k + 1) and the target by k / (k + 1).
#version 330 core

in vec2 vUv;

uniform sampler2D uImage;

out vec4 fragColor;

void main() { fragColor = texture(uImage, vUv); }
