// Flake-alignment fields: the GLSL twin of core/include/anicoat/core/shading/alignment_field.h
// (evaluateField, sampleDirections, alignmentFrame; same names, same cases). Schema and the
// behaviour at undefined points: docs/alignment-fields.md.

// Included after common_shading.glsl (it calls shadingFrame).

// Its values are members of the CoatingUniforms block (coating_uniforms.h), which the including
// shader declares first (#include "coating_uniforms.glsl").
// Set by CoatingRenderer from ShadingSettings::field. uFieldKind < 0: no field (the legacy
// uv tangent / world axis with uAlignment, bit for bit as before).
uniform sampler2D uFieldMap;    // RG32F (cos, sin), GL_LINEAR, GL_REPEAT

float fieldStripeBlend(float f, float h) {
    return smoothstep(1.0 - h, 1.0 + h, f) - smoothstep(2.0 - h, 2.0 + h, f) + 1.0 - smoothstep(-h, h, f);
}

// The raw tangent of the field at a point and its extra rotation (cos, sin) about n.
vec3 evaluateField(vec3 position, vec3 n, vec3 uvTangent, vec2 uvScene, out vec2 rot) {
    rot = vec2(1.0, 0.0);
    int k = uFieldKind;
    if (k == 0) return uvTangent;  // the angle is folded into uFieldRotation
    if (k == 1 || k == 2 || k == 5) {
        vec3 p = uFieldDirection - n * dot(n, uFieldDirection);
        if (k == 5) {
            float s = dot(position - uFieldCentre, uFieldAcross) * uFieldParams.z * uFieldParams.w;
            float ph = s - 2.0 * floor(0.5 * s);
            float h = uFieldParams2.x;
            float w = h > 0.0 ? fieldStripeBlend(ph, h) : (ph >= 1.0 ? 1.0 : 0.0);
            float a = mix(uFieldParams.x, uFieldParams.y, w);
            rot = vec2(cos(a), sin(a));
        }
        return dot(p, p) > 1e-8 ? p : uvTangent;
    }
    if (k == 3 || k == 4 || k == 6) {
        vec3 d = position - uFieldCentre;
        vec3 r = d - n * dot(n, d);
        if (k == 4) rot = vec2(0.0, 1.0);
        if (k == 6) {
            float a = uFieldParams.x + uFieldParams2.y * length(d) * uFieldParams.z;
            rot = vec2(cos(a), sin(a));
        }
        return dot(r, r) > 1e-12 ? r : uvTangent;
    }
    if (k == 7) {
        // Baked: the map where its texels agree (alignment_field.h kSwipeBakeTrust2 = cos²(2°)),
        // the exact sum where they do not.
        if (uFieldBaked != 0) {
            vec2 c = texture(uFieldMap, (uvScene * uFieldParams.z - uFieldMapTransform.xy) * uFieldMapTransform.zw).rg;
            float c2 = dot(c, c);
            if (c2 >= 0.99878203) {
                rot = c * inversesqrt(c2);
                return uvTangent;
            }
        }
        // Segment directions weighted by (σ² / (σ² + d²))²: one pass, no exp, and no underflow
        // before d reaches 10⁹ σ (alignment_field.cpp).
        vec3 sum = vec3(0.0);
        for (int i = 0; i + 1 < uFieldPathCount; ++i) {
            vec3 a = uFieldPath[i], d = uFieldPath[i + 1] - a;
            float len2 = max(dot(d, d), 1e-30);
            float t = clamp(dot(position - a, d) / len2, 0.0, 1.0);
            vec3 q = a + t * d - position;
            float w = uFieldSigma2 / (uFieldSigma2 + dot(q, q));
            sum += (w * w * inversesqrt(len2)) * d;
        }
        vec3 p = sum - n * dot(n, sum);
        return dot(p, p) > 1e-16 * dot(sum, sum) + 1e-30 ? p : uvTangent;
    }
    // 8, 9: the (cos, sin) image in uv (mm).
    vec2 c = texture(uFieldMap, (uvScene * uFieldParams.z - uFieldMapTransform.xy) * uFieldMapTransform.zw).rg;
    float c2 = dot(c, c);
    if (c2 > 1e-12) rot = c * inversesqrt(c2);
    return uvTangent;
}

// The shading frame under the field (alignment_field.h alignmentFrame); uv is the mesh's.
mat3 alignmentFrame(vec3 position, vec3 normal, vec3 uvTangent, vec2 uv, int axisMode, vec3 axisDirection,
                    vec2 alignment) {
    if (uFieldKind < 0) return shadingFrame(normal, uvTangent, axisMode, axisDirection, alignment);
    vec3 n = normalize(normal);
    vec2 rot;
    vec3 raw = evaluateField(position, n, uvTangent, uv * uFieldUvScale, rot);
    // (cos, sin) products: the field's rotation after the global one.
    vec2 total = vec2(uFieldRotation.x * rot.x - uFieldRotation.y * rot.y,
                      uFieldRotation.x * rot.y + uFieldRotation.y * rot.x);
    return shadingFrame(normal, raw, 0, axisDirection, total);
}
