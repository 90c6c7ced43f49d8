#include "anicoat/app/coating_uniforms.h"

#include <cstdio>

namespace anicoat {

const UniformMember* coatingUniformMembers(std::size_t& count) {
#define ANICOAT_UNIFORM_ROW(type, name, comment)        \
    UniformMember{#name,                                \
                  std140::Traits<std140::type>::kGlsl,  \
                  std140::Traits<std140::type>::kCount, \
                  offsetof(CoatingUniforms, name),      \
                  std140::Traits<std140::type>::kSize,  \
                  std140::Traits<std140::type>::kAlign, \
                  comment},
    static const UniformMember kMembers[] = {ANICOAT_COATING_UNIFORMS(ANICOAT_UNIFORM_ROW)};
#undef ANICOAT_UNIFORM_ROW
    count = sizeof kMembers / sizeof kMembers[0];
    return kMembers;
}

std::string coatingUniformsGlsl() {
    std::string out =
        "// Generated from app/render/include/anicoat/app/coating_uniforms.h at build time: do not edit.\n"
        "// The members are those of the C++ struct CoatingUniforms, padded to its offsets.\n"
        "layout(std140) uniform " +
        std::string(kCoatingUniformsBlock) + " {\n";
    std::size_t count = 0;
    const UniformMember* m = coatingUniformMembers(count);
    std::size_t cursor = 0;  // the std140 offset after the previous member
    int pads = 0;
    char line[256];
    for (std::size_t i = 0; i < count; ++i) {
        // std140 would place the member at the next multiple of its base alignment; the C++
        // offset can only be later (a C++ vec3 is 16 bytes), and float pads make up the gap.
        cursor = (cursor + m[i].std140Align - 1) / m[i].std140Align * m[i].std140Align;
        for (; cursor < m[i].offset; cursor += 4) {
            std::snprintf(line, sizeof line, "    float _pad%d;\n", pads++);
            out += line;
        }
        if (m[i].arrayCount > 0)
            std::snprintf(line, sizeof line, "    %s %s[%d];  // +%zu: %s\n", m[i].glslType, m[i].name, m[i].arrayCount,
                          m[i].offset, m[i].comment);
        else
            std::snprintf(line, sizeof line, "    %s %s;  // +%zu: %s\n", m[i].glslType, m[i].name, m[i].offset,
                          m[i].comment);
        out += line;
        cursor = m[i].offset + m[i].std140Size;
    }
    for (cursor = (cursor + 15) / 16 * 16; cursor < sizeof(CoatingUniforms); cursor += 4) {
        std::snprintf(line, sizeof line, "    float _pad%d;\n", pads++);
        out += line;
    }
    std::snprintf(line, sizeof line, "};  // %zu bytes\n", sizeof(CoatingUniforms));
    out += line;
    return out;
}

}  // namespace anicoat
