// The GL/CPU contract checked on the GPU (llvmpipe): the generated uniform block has the C++
// struct's layout as GL reports it, and the GLSL half/difference lookup (common_halfdiff.glsl)
// computes what its C++ twin (halfdiff_lookup.h) computes on the same thousands of inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "anicoat/app/coating_uniforms.h"
#include "anicoat/app/shader_library.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/halfdiff_lookup.h"
#include "gl_api.h"
#include "support/render_fixture.h"

using namespace anicoat;

namespace {

detail::GlApi& api() {
    static detail::GlApi a = [] {
        (void)test::gl();  // the process's headless context, current on this thread
        detail::GlApi g;
        detail::loadGlApi(g, HeadlessContext::getProcAddress());
        return g;
    }();
    return a;
}

GLuint compileStage(GLenum stage, const std::string& text) {
    detail::GlApi& gl = api();
    const GLuint s = gl.CreateShader(stage);
    const char* src = text.c_str();
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    char log[4096] = {0};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    INFO(log);
    REQUIRE(ok);
    return s;
}

GLuint linkProgram(const std::string& vert, const std::string& frag) {
    detail::GlApi& gl = api();
    const GLuint p = gl.CreateProgram(), vs = compileStage(GL_VERTEX_SHADER, vert),
                 fs = compileStage(GL_FRAGMENT_SHADER, frag);
    gl.AttachShader(p, vs);
    gl.AttachShader(p, fs);
    gl.LinkProgram(p);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    char log[4096] = {0};
    gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
    INFO(log);
    REQUIRE(ok);
    return p;
}

// A full-screen triangle from gl_VertexID.
const char* kFullScreenVert = R"(#version 330 core
void main() {
    vec2 p = vec2((gl_VertexID & 1) * 4 - 1, (gl_VertexID & 2) * 2 - 1);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";

}  // namespace

TEST_CASE("the generated uniform block has the C++ layout as GL reports it", "[gpu][uniforms]") {
    detail::GlApi& gl = api();
    const ShaderLibrary lib;
    const ShaderSource block = lib.load(kCoatingUniformsShader);
    CHECK(block.origin.find("embedded") == 0);
    // A program that only declares the block: std140 members are active whether used or not.
    const std::string frag =
        std::string("#version 330 core\n") + block.text + "out vec4 c;\nvoid main() { c = vec4(uEye, 1.0); }\n";
    const GLuint p = linkProgram(kFullScreenVert, frag);
    const GLuint index = gl.GetUniformBlockIndex(p, kCoatingUniformsBlock);
    REQUIRE(index != GL_INVALID_INDEX);
    GLint size = 0;
    gl.GetActiveUniformBlockiv(p, index, GL_UNIFORM_BLOCK_DATA_SIZE, &size);
    CHECK(size == static_cast<GLint>(sizeof(CoatingUniforms)));

    std::size_t count = 0;
    const UniformMember* m = coatingUniformMembers(count);
    REQUIRE(count > 30);
    int checked = 0;
    for (std::size_t i = 0; i < count; ++i) {
        const std::string name = std::string(m[i].name) + (m[i].arrayCount > 0 ? "[0]" : "");
        const char* names[] = {name.c_str()};
        GLuint u = GL_INVALID_INDEX;
        gl.GetUniformIndices(p, 1, names, &u);
        INFO("member " << name);
        REQUIRE(u != GL_INVALID_INDEX);
        GLint offset = -1, blockIndex = -1, stride = -1, arraySize = -1;
        gl.GetActiveUniformsiv(p, 1, &u, GL_UNIFORM_OFFSET, &offset);
        gl.GetActiveUniformsiv(p, 1, &u, GL_UNIFORM_BLOCK_INDEX, &blockIndex);
        gl.GetActiveUniformsiv(p, 1, &u, GL_UNIFORM_ARRAY_STRIDE, &stride);
        gl.GetActiveUniformsiv(p, 1, &u, GL_UNIFORM_SIZE, &arraySize);
        CHECK(blockIndex == static_cast<GLint>(index));
        CHECK(offset == static_cast<GLint>(m[i].offset));
        if (m[i].arrayCount > 0) {
            CHECK(stride == 16);
            CHECK(arraySize == m[i].arrayCount);
        }
        ++checked;
    }
    WARN("uniform block: " << checked << " members, " << size << " bytes, every GL_UNIFORM_OFFSET = offsetof");
    gl.DeleteProgram(p);
    CHECK(gl.GetError() == GL_NO_ERROR);
}

TEST_CASE("the GLSL half/difference lookup matches its C++ twin on 4096 direction pairs", "[gpu][twin]") {
    detail::GlApi& gl = api();
    constexpr int kW = 64, kH = 64, kN = kW * kH;
    // The paper's uniform grid (5° θh, 10° θd from 0, 15° φh) offset so that no node sits on 0.
    const glm::vec3 start(degToRad(1.0), degToRad(2.0), degToRad(7.5));
    const glm::vec3 step(degToRad(5.0), degToRad(10.0), degToRad(15.0));
    const glm::ivec3 counts(18, 8, 24);

    // Inputs: random unit pairs over the whole sphere (a tenth below the horizon, for the
    // clamping), plus the specular and retro-reflection pairs (θh = 0, θd = 0) and the pole.
    std::mt19937 rng(20261218);
    std::normal_distribution<float> g;
    auto unit = [&] {
        glm::vec3 v(g(rng), g(rng), g(rng));
        return glm::normalize(v);
    };
    std::vector<float> wi(kN * 4, 0.0f), wo(kN * 4, 0.0f);
    for (int k = 0; k < kN; ++k) {
        glm::vec3 a = unit(), b = unit();
        if (k % 10 != 0) {
            a.z = std::fabs(a.z);
            b.z = std::fabs(b.z);
        }
        if (k % 97 == 1) b = glm::vec3(-a.x, -a.y, a.z);  // mirror pair: θh = 0
        if (k % 89 == 2) b = a;                           // retro pair: θd = 0
        if (k == 3) a = b = glm::vec3(0, 0, 1);
        for (int c = 0; c < 3; ++c) {
            wi[k * 4 + c] = a[c];
            wo[k * 4 + c] = b[c];
        }
    }
    // The segments are fed the C++ (float) angles, so that they are compared on equal inputs.
    std::vector<float> anglesIn(kN * 4, 0.0f);
    for (int k = 0; k < kN; ++k) {
        const glm::vec3 a = halfDiffAngles<float>(glm::make_vec3(&wi[k * 4]), glm::make_vec3(&wo[k * 4]));
        for (int c = 0; c < 3; ++c) anglesIn[k * 4 + c] = a[c];
    }

    const ShaderLibrary lib;
    const std::string frag = std::string("#version 330 core\n") + lib.load("common_halfdiff.glsl").text + R"(
uniform sampler2D uWi;
uniform sampler2D uWo;
uniform sampler2D uAngles;
uniform vec3 uStart;
uniform vec3 uStep;
uniform ivec3 uCount;
uniform int uWhat;
out vec4 result;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 a = texelFetch(uAngles, p, 0).xyz;
    vec3 sh = clampedSegment(a.x, uStart.x, uStep.x, uCount.x);
    vec3 sd = clampedSegment(a.z, uStart.y, uStep.y, uCount.y);
    vec3 sp = wrappedSegment(a.y, uStart.z, uStep.z, uCount.z);
    if (uWhat == 0) {
        result = vec4(halfDiffAngles(texelFetch(uWi, p, 0).xyz, texelFetch(uWo, p, 0).xyz), 0.0);
    } else if (uWhat == 1) {
        result = vec4(sh, segmentWeight(sh, 1) * segmentWeight(sd, 0) * segmentWeight(sp, 1));
    } else if (uWhat == 2) {
        result = vec4(sd, float(segmentIndex(sh, 1) * 10000 + segmentIndex(sd, 0) * 100 + segmentIndex(sp, 1)));
    } else {
        result = vec4(sp, 0.0);
    }
}
)";
    const GLuint prog = linkProgram(kFullScreenVert, frag);
    GLuint tex[4] = {0, 0, 0, 0}, fbo = 0, vao = 0;
    gl.GenTextures(4, tex);
    const std::vector<float>* inputs[3] = {&wi, &wo, &anglesIn};
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int t = 0; t < 4; ++t) {
        gl.ActiveTexture(GL_TEXTURE0 + t);
        gl.BindTexture(GL_TEXTURE_2D, tex[t]);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kW, kH, 0, GL_RGBA, GL_FLOAT, t < 3 ? inputs[t]->data() : nullptr);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    gl.ActiveTexture(GL_TEXTURE0);
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex[3], 0);
    REQUIRE(gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
    gl.GenVertexArrays(1, &vao);
    gl.BindVertexArray(vao);
    gl.UseProgram(prog);
    gl.Uniform1i(gl.GetUniformLocation(prog, "uWi"), 0);
    gl.Uniform1i(gl.GetUniformLocation(prog, "uWo"), 1);
    gl.Uniform1i(gl.GetUniformLocation(prog, "uAngles"), 2);
    gl.Uniform3f(gl.GetUniformLocation(prog, "uStart"), start.x, start.y, start.z);
    gl.Uniform3f(gl.GetUniformLocation(prog, "uStep"), step.x, step.y, step.z);
    gl.Uniform3i(gl.GetUniformLocation(prog, "uCount"), counts.x, counts.y, counts.z);
    gl.Viewport(0, 0, kW, kH);
    gl.Disable(GL_DEPTH_TEST);
    std::vector<float> out[4];
    for (int what = 0; what < 4; ++what) {
        gl.Uniform1i(gl.GetUniformLocation(prog, "uWhat"), what);
        gl.DrawArrays(GL_TRIANGLES, 0, 3);
        out[what].resize(kN * 4);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
        gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
        gl.ReadPixels(0, 0, kW, kH, GL_RGBA, GL_FLOAT, out[what].data());
    }
    CHECK(gl.GetError() == GL_NO_ERROR);
    gl.UseProgram(0);
    gl.BindVertexArray(0);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.DeleteVertexArrays(1, &vao);
    gl.DeleteFramebuffers(1, &fbo);
    gl.DeleteTextures(4, tex);
    gl.DeleteProgram(prog);

    // The GLSL function against the C++ float instantiation (the same steps in the same
    // precision: what remains is llvmpipe's acos, atan and inversesqrt against libm's), and for
    // information against the double instantiation (the CPU reference's precision).
    double maxAngle = 0.0, maxAngleDouble = 0.0, maxSegment = 0.0, maxWeight = 0.0;
    int indexMismatches = 0;
    for (int k = 0; k < kN; ++k) {
        const glm::vec3 a = glm::make_vec3(&wi[k * 4]), b = glm::make_vec3(&wo[k * 4]);
        const glm::vec3 cpu = halfDiffAngles<float>(a, b);
        const glm::dvec3 ref = halfDiffAngles<double>(glm::normalize(glm::dvec3(a)), glm::normalize(glm::dvec3(b)));
        const glm::vec3 angle = glm::make_vec3(&anglesIn[k * 4]);
        const glm::vec3 sh = clampedSegment(angle.x, start.x, step.x, counts.x);
        const glm::vec3 sd = clampedSegment(angle.z, start.y, step.y, counts.y);
        const glm::vec3 sp = wrappedSegment(angle.y, start.z, step.z, counts.z);
        const float w = segmentWeight(sh, 1) * segmentWeight(sd, 0) * segmentWeight(sp, 1);
        const int idx = segmentIndex(sh, 1) * 10000 + segmentIndex(sd, 0) * 100 + segmentIndex(sp, 1);
        for (int c = 0; c < 3; ++c) {
            if (std::fabs(out[0][k * 4 + c] - cpu[c]) > 1e-5)
                std::printf("pair %d: wi (%g %g %g) wo (%g %g %g) component %d GLSL %.9g C++ %.9g\n", k, a.x, a.y, a.z,
                            b.x, b.y, b.z, c, out[0][k * 4 + c], cpu[c]);
            maxAngle = std::max(maxAngle, double(std::fabs(out[0][k * 4 + c] - cpu[c])));
            maxAngleDouble = std::max(maxAngleDouble, std::fabs(out[0][k * 4 + c] - ref[c]));
            maxSegment = std::max(maxSegment, double(std::fabs(out[1][k * 4 + c] - sh[c])));
            maxSegment = std::max(maxSegment, double(std::fabs(out[2][k * 4 + c] - sd[c])));
            maxSegment = std::max(maxSegment, double(std::fabs(out[3][k * 4 + c] - sp[c])));
        }
        maxWeight = std::max(maxWeight, double(std::fabs(out[1][k * 4 + 3] - w)));
        if (int(out[2][k * 4 + 3]) != idx) ++indexMismatches;
    }
    WARN("half/difference twin on " << kN << " pairs: max |GLSL - C++ float| angles " << maxAngle << " rad, segments "
                                    << maxSegment << ", corner weight " << maxWeight << ", index mismatches "
                                    << indexMismatches << "; max |GLSL - C++ double| angles " << maxAngleDouble
                                    << " rad");
    CHECK(maxAngle <= 1e-5);
    CHECK(maxSegment <= 1e-5);
    CHECK(maxWeight <= 1e-5);
    CHECK(indexMismatches == 0);
}
