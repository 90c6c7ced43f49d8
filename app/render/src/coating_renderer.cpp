#include "anicoat/app/coating_renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "anicoat/app/coating_uniforms.h"
#include "anicoat/core/shading/simple_material.h"
#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/shading/light.h"
#include "anicoat/core/shading/render_modes.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/shading/tile_sampling.h"
#include "gl_api.h"

namespace anicoat {

namespace {

// The texture arrays holding one atlas with its mips (the last mip level holds the tile means);
// the second array only where the layout alternates tiles between two (AtlasLayout::arrays).
struct AtlasTexture {
    std::array<GLuint, 2> atlas{0, 0};
    AtlasLayout layout;
    std::size_t bytes = 0;
    std::vector<glm::vec3> means;  // per image (tileMeans), for the mean tables
    FootprintModel footprint;      // tile_sampling.h, the same as CpuShadingData's
};

struct TableTexture {
    GLuint meanTexture = 0;  // 3D RGBA32F, nφh × nθd × nθh: scale × image mean of every cell
    GLuint texture = 0;      // RGBA32F: image and scale of a cell and of its φh neighbour
    // Colour-true gains (RenderTable::channelGain), RGBA32F 2nφh × nθh·nθd: texel 2iφh the
    // cell's RGB gain, 2iφh + 1 its φh neighbour's; 0 when the table has none.
    GLuint gainTexture = 0;
    TileSource tiles = TileSource::Characteristic;
    std::size_t bytes = 0;
    std::vector<glm::vec3> albedo;  // tableAlbedo, for the environment's smooth remainder
};

struct Program {
    GLuint id = 0;
    std::map<std::string, GLint> uniforms;
};

static_assert(kMaxFieldPathPoints == kMaxSwipePoints, "coating_uniforms.h uFieldPath holds the swipe path");
static_assert(kFootprintEntries == FootprintModel::kSteps, "coating_uniforms.h uFootprint holds the footprint table");
static_assert(kAlbedoEntries == kAlbedoSamples, "coating_uniforms.h uAlbedo holds tableAlbedo");

// Conversions into the block's std140 types (float, as glUniform*f took them).
std140::Vec2 vec2(double x, double y) { return {static_cast<float>(x), static_cast<float>(y)}; }
std140::Vec3 vec3(const glm::vec3& v) { return {v.x, v.y, v.z}; }
std140::Vec3 vec3(const glm::dvec3& v) { return vec3(glm::vec3(v)); }
std140::Mat4 mat4(const glm::mat4& m) {
    std140::Mat4 out;
    const float* p = glm::value_ptr(m);
    std::copy(p, p + 16, out.m);
    return out;
}

// The texture unit of every sampler the programs declare, set once when a program is linked.
struct SamplerUnit {
    const char* name;
    int unit;
};
constexpr SamplerUnit kSamplerUnits[] = {
    {"uAtlas", 0},     {"uTable", 1},    {"uAtlasOdd", 2}, {"uEnvironment", 3},
    {"uLights", 4},    {"uFieldMap", 5},  // its own unit: a sampler2D left on unit 0 would clash with the atlas array there
    {"uMeanTable", 6},                    // tile_sampling.h: the mean table (common_tiling.glsl)
    {"uTableGain", 7},                    // colour-true gains (RenderTable::channelGain)
    {"uImage", 0},     {"uOther", 1},  // present_display.frag
};

}  // namespace

struct CoatingRenderer::Impl {
    detail::GlApi gl;
    RendererOptions options;
    RendererLimits limits;
    std::vector<std::string> shaderLog;

    // The coating program per atlas layout (variantOf): padded cells; one tile per layer
    // (ANICOAT_ONE_TILE_PER_LAYER: every corner samples the same unwrapped tile coordinate with
    // the hardware's repeat wrap and mip selection, so the rasterizer shares the coordinate and
    // level work between the eight fetches); the same over two arrays (ANICOAT_TWO_ARRAYS).
    // Each with and without the footprint statistics (ANICOAT_FOOTPRINT, tile_sampling.h): a
    // compile-time choice, since on llvmpipe a texture() under a branch loses the per-quad level
    // selection the plain lookup relies on.
    static constexpr int kLayouts = 3;
    static constexpr int kVariants = 2 * kLayouts;
    std::array<Program, kVariants> coating;
    Program floor;
    Program background;         // present_display.vert + scene_background.frag
    Program accumulateProgram;  // present_display.vert + present_accumulate.frag
    GLuint lightsTexture = 0, environmentTexture = 0;
    GLuint uniformBuffer = 0;  // CoatingUniforms (coating_uniforms.h), binding kCoatingUniformsBinding
    const EnvironmentMap* uploadedEnvironment = nullptr;
    std::shared_ptr<const EnvironmentMap> environmentKeep;
    bool lightsDirty = true;
    int lightCount = 0;
    Program simple;  // surface_simple.frag: the mesh's non-coating parts (mesh.h MeshPart)
    GLuint vao = 0, vbo = 0, ibo = 0;
    GLsizei indexCount = 0;
    std::vector<MeshPart> parts;  // never empty once a mesh is set
    std::vector<SimpleMaterial> materials;
    Bounds bounds;
    double uvScale = 1.0;

    bool hasCoating = false;
    AngularGrid grid;
    UniformAxes axes;
    double tileSizeMm = 6.3;
    AtlasTexture charAtlas, fullAtlas;
    std::map<RenderMode, TableTexture> tables;
    RenderMode mode = RenderMode::Isotropic;

    ShadingSettings settings;
    // The alignment field's (cos, sin) image, uploaded when the field's image changes (a sweep
    // that only turns the field or moves the camera uploads nothing).
    GLuint fieldMap = 0;
    std::shared_ptr<const Image> fieldMapSource;
    // A swipe given without its map is baked here once (bakeSwipeField) for the mesh and scale
    // it is drawn with; `bakedFrom` is the field it was baked from.
    Mesh bakeMesh;
    std::uint64_t meshGeneration = 0, bakedGeneration = 0;
    std::shared_ptr<const AlignmentField> bakedFrom, baked;
    double bakedScale = 0.0;
    glm::dvec3 bodyAxis{1.0, 0.0, 0.0};  // bodyLengthAxis of the mesh
    struct Target {
        GLuint fbo = 0, color = 0, depth = 0;
        int w = 0, h = 0;
        bool rendered = false;
    };
    std::array<Target, CoatingRenderer::kTargets> targets;
    // Supersampling: drawn at supersample × the size into `large`, then each slot's target is
    // the box average of supersample² samples (a GL_LINEAR blit at exactly 2:1 averages 2 × 2).
    int supersample = 1;
    Target large;
    Target scratch;  // accumulate's render before it is folded into a slot
    Program present;
    GLuint presentVao = 0;
    bool floorPerPixelLayers = false;
    std::string lastError;

    GLint uniform(Program& p, const char* name) {
        auto it = p.uniforms.find(name);
        if (it != p.uniforms.end()) return it->second;
        const GLint loc = gl.GetUniformLocation(p.id, name);
        p.uniforms.emplace(name, loc);
        return loc;
    }

    GLuint compile(GLenum stage, const std::string& name, const std::vector<std::string>& defines = {}) {
        ShaderSource src = options.shaders.load(name);
        std::string log = name + ": " + src.origin, block;
        for (const std::string& d : defines) {
            log += (block.empty() ? " with " : ", ") + d;
            block += "#define " + d + " 1\n";
        }
        shaderLog.push_back(log);
        if (!block.empty()) {
            // After the #version line, which must come first.
            const auto eol = src.text.find('\n', src.text.find("#version"));
            if (eol == std::string::npos) throw Error("shader " + name + " has no #version line");
            src.text.insert(eol + 1, block);
        }
        const GLuint s = gl.CreateShader(stage);
        const char* text = src.text.c_str();
        gl.ShaderSource(s, 1, &text, nullptr);
        gl.CompileShader(s);
        GLint ok = 0;
        gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char info[4096] = {0};
            gl.GetShaderInfoLog(s, sizeof info, nullptr, info);
            gl.DeleteShader(s);
            throw Error("shader " + name + " (" + src.origin + ") does not compile: " + info);
        }
        return s;
    }

    // `named`: the uniforms outside the CoatingUniforms block this program may have (set by name
    // per draw); any other non-sampler uniform is an error, so a uniform cannot be declared in
    // GLSL and silently never set.
    Program link(const std::string& vert, const std::string& frag, const std::vector<std::string>& fragDefines = {},
                 const std::vector<std::string>& named = {}) {
        const GLuint vs = compile(GL_VERTEX_SHADER, vert);
        GLuint fs = 0;
        try {
            fs = compile(GL_FRAGMENT_SHADER, frag, fragDefines);
        } catch (...) {
            gl.DeleteShader(vs);
            throw;
        }
        const GLuint p = gl.CreateProgram();
        gl.AttachShader(p, vs);
        gl.AttachShader(p, fs);
        gl.LinkProgram(p);
        gl.DeleteShader(vs);
        gl.DeleteShader(fs);
        GLint ok = 0;
        gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
        if (!ok) {
            char log[4096] = {0};
            gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
            gl.DeleteProgram(p);
            throw Error("shaders " + vert + " + " + frag + " do not link: " + log);
        }
        try {
            bindBlockAndSamplers(p, vert + " + " + frag, named);
        } catch (...) {
            gl.DeleteProgram(p);
            throw;
        }
        return {p, {}};
    }

    // The program's CoatingUniforms block to its binding point (its size must be the struct's),
    // its samplers to their units (kSamplerUnits), and the check that every other uniform is
    // one the renderer sets by name.
    void bindBlockAndSamplers(GLuint p, const std::string& what, const std::vector<std::string>& named) {
        const GLuint block = gl.GetUniformBlockIndex(p, kCoatingUniformsBlock);
        if (block != GL_INVALID_INDEX) {
            GLint size = 0;
            gl.GetActiveUniformBlockiv(p, block, GL_UNIFORM_BLOCK_DATA_SIZE, &size);
            if (size != static_cast<GLint>(sizeof(CoatingUniforms)))
                throw Error("shaders " + what + ": the CoatingUniforms block is " + std::to_string(size) +
                            " bytes, the C++ struct " + std::to_string(sizeof(CoatingUniforms)));
            gl.UniformBlockBinding(p, block, kCoatingUniformsBinding);
        }
        GLint count = 0;
        gl.GetProgramiv(p, GL_ACTIVE_UNIFORMS, &count);
        gl.UseProgram(p);
        for (GLuint i = 0; i < static_cast<GLuint>(count); ++i) {
            char name[256] = {0};
            GLint arraySize = 0, blockIndex = -1;
            GLenum type = 0;
            gl.GetActiveUniform(p, i, sizeof name, nullptr, &arraySize, &type, name);
            gl.GetActiveUniformsiv(p, 1, &i, GL_UNIFORM_BLOCK_INDEX, &blockIndex);
            if (blockIndex >= 0) continue;
            const bool sampler = type == GL_SAMPLER_2D || type == GL_SAMPLER_3D || type == GL_SAMPLER_2D_ARRAY;
            if (sampler) {
                const SamplerUnit* s = nullptr;
                for (const SamplerUnit& u : kSamplerUnits)
                    if (std::string(name) == u.name) s = &u;
                if (!s) {
                    gl.UseProgram(0);
                    throw Error("shaders " + what + ": sampler " + name + " has no texture unit (kSamplerUnits)");
                }
                gl.Uniform1i(gl.GetUniformLocation(p, name), s->unit);
            } else if (std::find(named.begin(), named.end(), std::string(name)) == named.end()) {
                gl.UseProgram(0);
                throw Error("shaders " + what + ": uniform " + name +
                            " is outside the CoatingUniforms block (coating_uniforms.h; docs/renderer.md, how to add a "
                            "uniform)");
            }
        }
        gl.UseProgram(0);
    }

    // The coating program variant for an atlas layout (index into `coating`).
    static int variantOf(const AtlasLayout& l, bool footprint) {
        return (l.arrays == 2 ? 2 : l.oneTilePerLayer ? 1 : 0) + (footprint ? kLayouts : 0);
    }

    void buildPrograms() {
        shaderLog.clear();
        static const std::array<std::vector<std::string>, kVariants> kDefines{
            std::vector<std::string>{},
            {"ANICOAT_ONE_TILE_PER_LAYER"},
            {"ANICOAT_ONE_TILE_PER_LAYER", "ANICOAT_TWO_ARRAYS"},
            {"ANICOAT_FOOTPRINT"},
            {"ANICOAT_ONE_TILE_PER_LAYER", "ANICOAT_FOOTPRINT"},
            {"ANICOAT_ONE_TILE_PER_LAYER", "ANICOAT_TWO_ARRAYS", "ANICOAT_FOOTPRINT"}};
        std::array<Program, kVariants> c;
        Program f, pr, bg, sm, acc;
        try {
            for (int v = 0; v < kVariants; ++v)
                c[v] = link("surface_coating.vert", "surface_coating.frag", kDefines[v]);
            f = link("surface_coating.vert", "bench_floor.frag", {}, {"uLayers", "uPerPixelLayers"});
            sm = link("surface_coating.vert", "surface_simple.frag", {},
                      {"uBaseColor", "uMetallic", "uRoughness", "uEnvLevel"});
            pr = link("present_display.vert", "present_display.frag", {},
                      {"uDifference", "uDifferenceScale", "uExposure", "uSrgb", "uToneCurve"});
            bg = link("present_display.vert", "scene_background.frag");
            acc = link("present_display.vert", "present_accumulate.frag");
        } catch (...) {
            for (Program& p : c) drop(p);
            drop(f);
            drop(pr);
            drop(sm);
            throw;
        }
        deletePrograms();
        coating = std::move(c);
        floor = std::move(f);
        simple = std::move(sm);
        present = std::move(pr);
        background = std::move(bg);
        accumulateProgram = std::move(acc);
    }

    void drop(Program& p) {
        if (p.id) gl.DeleteProgram(p.id);
        p = Program{};
    }

    void deletePrograms() {
        for (Program& p : coating) drop(p);
        drop(floor);
        drop(simple);
        drop(present);
        drop(background);
        drop(accumulateProgram);
    }

    // The light list (light.h sceneLights, packLight) as a 2-row RGBA32F texture
    // (environment_lighting.glsl): where each light is, then what it delivers.
    void uploadLights() {
        std::vector<float> rows[2];
        for (const Light& light : sceneLights(settings)) {
            const PackedLight l = packLight(light);
            rows[0].insert(rows[0].end(), {l.where.x, l.where.y, l.where.z, l.where.w});
            rows[1].insert(rows[1].end(), {l.value.x, l.value.y, l.value.z, 0.0f});
        }
        lightCount = static_cast<int>(rows[0].size() / 4);
        if (lightCount > limits.maxTextureSize) throw Error("more lights than the texture size allows");
        const int w = std::max(lightCount, 1);
        std::vector<float> texels(static_cast<std::size_t>(w) * 8, 0.0f);
        std::copy(rows[0].begin(), rows[0].end(), texels.begin());
        std::copy(rows[1].begin(), rows[1].end(), texels.begin() + static_cast<std::ptrdiff_t>(w) * 4);
        if (!lightsTexture) gl.GenTextures(1, &lightsTexture);
        gl.BindTexture(GL_TEXTURE_2D, lightsTexture);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, 2, 0, GL_RGBA, GL_FLOAT, texels.data());
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        lightsDirty = false;
    }

    // The environment and its prefiltered chain (the CPU's levels, so both filter alike):
    // GL_REPEAT along u, clamped along v, trilinear between levels.
    void uploadEnvironment() {
        const EnvironmentMap* env = settings.environment.get();
        if (env == uploadedEnvironment) return;
        if (!environmentTexture) gl.GenTextures(1, &environmentTexture);
        gl.BindTexture(GL_TEXTURE_2D, environmentTexture);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        if (env) {
            for (int lv = 0; lv < env->levelCount(); ++lv) {
                const Image& im = env->levels[static_cast<std::size_t>(lv)];
                std::vector<float> rgba(im.pixelCount() * 4, 1.0f);
                for (std::size_t i = 0; i < im.pixelCount(); ++i)
                    for (int c = 0; c < 3; ++c) rgba[i * 4 + c] = im.values()[i * 3 + c];
                gl.TexImage2D(GL_TEXTURE_2D, lv, GL_RGBA32F, im.width(), im.height(), 0, GL_RGBA, GL_FLOAT,
                              rgba.data());
            }
            gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, env->levelCount() - 1);
        } else {
            const float black[4] = {0, 0, 0, 1};
            gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, 1, 1, 0, GL_RGBA, GL_FLOAT, black);
            gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
        }
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        uploadedEnvironment = env;
        environmentKeep = settings.environment;
        checkGl("uploading the environment");
    }

    // The scene part of the block: camera, light list and environment (environment_lighting.glsl,
    // shared by every scene program), background and ground (scene_background.frag).
    void fillSceneUniforms(CoatingUniforms& u, int w, int h, const glm::mat4& vp) const {
        u.uViewProjection = mat4(vp);
        u.uEye = vec3(glm::vec3(settings.camera.eye));
        u.uLightPos = vec3(glm::vec3(settings.light.position));
        u.uLightIntensity = static_cast<float>(settings.light.intensity);
        u.uLightCount = lightCount;
        const double r = degToRad(settings.environmentRotationDeg);
        u.uEnvRotation = vec2(std::cos(r), std::sin(r));
        u.uEnvIntensity = static_cast<float>(settings.environmentIntensity);
        const Camera& c = settings.camera;
        const glm::dvec3 fwd = glm::normalize(c.target - c.eye);
        const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
        const glm::dvec3 up = glm::cross(right, fwd);
        const double ty = std::tan(degToRad(c.fovYDeg) * 0.5), tx = ty * w / h;
        u.uForward = vec3(fwd);
        u.uRightTan = vec3(right * tx);
        u.uUpTan = vec3(up * ty);
        u.uBackgroundMode = static_cast<int>(settings.backgroundMode);
        u.uBlurLevel = static_cast<float>(kBlurredBackgroundLevel);
        u.uBackground = vec3(settings.background);
        const GroundPlane& g = settings.ground;
        u.uGround = g.enabled ? 1 : 0;
        u.uGroundAlbedo = static_cast<float>(g.albedo);
        u.uGroundHeight = static_cast<float>(g.height);
        u.uGroundCentre = vec3(g.centre);
        u.uGroundHalfExtent = vec3(g.halfExtent);
        u.uGroundFade = static_cast<float>(g.fadeRadius);
    }

    // The block to its buffer and binding point: one upload per draw, read by every program.
    void uploadUniforms(const CoatingUniforms& u) {
        if (!uniformBuffer) gl.GenBuffers(1, &uniformBuffer);
        gl.BindBuffer(GL_UNIFORM_BUFFER, uniformBuffer);
        gl.BufferData(GL_UNIFORM_BUFFER, sizeof u, &u, GL_DYNAMIC_DRAW);
        gl.BindBuffer(GL_UNIFORM_BUFFER, 0);
        gl.BindBufferBase(GL_UNIFORM_BUFFER, kCoatingUniformsBinding, uniformBuffer);
    }

    // The background and ground under the object (scene_background.frag), no depth written.
    void drawBackground() {
        Program& p = background;
        gl.Disable(GL_DEPTH_TEST);
        gl.DepthMask(GL_FALSE);
        gl.UseProgram(p.id);
        gl.BindVertexArray(presentVao);
        gl.DrawArrays(GL_TRIANGLES, 0, 3);
        gl.BindVertexArray(0);
        gl.DepthMask(GL_TRUE);
        gl.Enable(GL_DEPTH_TEST);
    }

    void checkGl(const char* what) {
        const GLenum e = gl.GetError();
        if (e != GL_NO_ERROR) {
            // Drain the queue so the next check starts clean.
            while (gl.GetError() != GL_NO_ERROR) {}
            throw Error(std::string("OpenGL error 0x") +
                        [&] {
                            char b[16];
                            std::snprintf(b, sizeof b, "%04x", e);
                            return std::string(b);
                        }() +
                        " during " + what);
        }
    }

    AtlasTexture uploadAtlas(const Coating& source, const std::vector<const Image*>& tiles, int tileW, int tileH,
                             int maxArrays) {
        AtlasTexture t;
        const int layers = options.maxArrayLayers > 0 ? std::min(options.maxArrayLayers, limits.maxArrayLayers)
                                                      : limits.maxArrayLayers;
        t.layout = makeAtlasLayout(tiles.size(), tileW, tileH, layers, limits.maxTextureSize, maxArrays);
        const AtlasLayout& l = t.layout;
        for (int a = 0; a < l.arrays; ++a) {
            gl.GenTextures(1, &t.atlas[a]);
            gl.BindTexture(GL_TEXTURE_2D_ARRAY, t.atlas[a]);
            for (int lv = 0; lv < l.levels(); ++lv)
                gl.TexImage3D(GL_TEXTURE_2D_ARRAY, lv, GL_RGB16F, l.levelWidth(lv), l.levelHeight(lv), l.layers, 0,
                              GL_RGB, GL_HALF_FLOAT, nullptr);
            gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_BASE_LEVEL, 0);
            gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, l.levels() - 1);
            gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
            gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_REPEAT);
            gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_REPEAT);
        }
        // RGB halves (atlasLevelToRgbHalf, the same rounding as the CPU reference's): 6-byte
        // texels, so rows of odd width are 2-aligned.
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 2);
        // One tile per layer: entry k is tile k, layer k / arrays of array k % arrays.
        const int entries = l.oneTilePerLayer ? static_cast<int>(tiles.size()) : l.layers;
        for (int k = 0; k < entries; ++k) {
            const AtlasLayer data = buildAtlasLayer(l, tiles, k, false);
            gl.BindTexture(GL_TEXTURE_2D_ARRAY, t.atlas[k % l.arrays]);
            for (int lv = 0; lv < l.levels(); ++lv)
                gl.TexSubImage3D(GL_TEXTURE_2D_ARRAY, lv, 0, 0, k / l.arrays, l.levelWidth(lv), l.levelHeight(lv), 1,
                                 GL_RGB, GL_HALF_FLOAT, atlasLevelToRgbHalf(data.levels[lv]).data());
        }
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        t.bytes = l.bytesRgb16f();
        t.means = tileMeans(tiles);
        t.footprint = buildFootprintModel(source, l.oneTilePerLayer ? l.levels() - 1.0 : double(kAtlasMaxLod));
        return t;
    }

    void freeAtlas(AtlasTexture& t) {
        for (GLuint& a : t.atlas)
            if (a) gl.DeleteTextures(1, &a);
        t = AtlasTexture{};
    }

    TableTexture uploadTable(const RenderTable& table) {
        TableTexture t;
        t.tiles = table.tiles;
        t.albedo = tableAlbedo(grid, table, (table.tiles == TileSource::Full ? fullAtlas : charAtlas).means);
        const int w = axes.nPhi_h, h = axes.nTheta_h * axes.nTheta_d;
        std::vector<float> texels(static_cast<std::size_t>(w) * h * 4);
        for (int ih = 0; ih < axes.nTheta_h; ++ih)
            for (int id = 0; id < axes.nTheta_d; ++id)
                for (int ip = 0; ip < axes.nPhi_h; ++ip) {
                    const std::size_t texel = static_cast<std::size_t>(ih * axes.nTheta_d + id) * w + ip;
                    // The cell and its φh neighbour (wrapping) in one texel: one fetch per
                    // (θh, θd) corner.
                    const int ipNext = (ip + 1) % axes.nPhi_h;
                    const std::size_t a = grid.fullIndex(ih, id, ip), b = grid.fullIndex(ih, id, ipNext);
                    texels[texel * 4] = static_cast<float>(table.source[a]);
                    texels[texel * 4 + 1] = table.scale[a];
                    texels[texel * 4 + 2] = static_cast<float>(table.source[b]);
                    texels[texel * 4 + 3] = table.scale[b];
                }
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        gl.GenTextures(1, &t.texture);
        gl.BindTexture(GL_TEXTURE_2D, t.texture);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, texels.data());
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        t.bytes = texels.size() * sizeof(float);
        if (!table.channelGain.empty()) {
            std::vector<float> gains(static_cast<std::size_t>(2 * w) * h * 4, 1.0f);
            for (int ih = 0; ih < axes.nTheta_h; ++ih)
                for (int id = 0; id < axes.nTheta_d; ++id)
                    for (int ip = 0; ip < axes.nPhi_h; ++ip) {
                        const std::size_t texel = static_cast<std::size_t>(ih * axes.nTheta_d + id) * 2 * w + 2 * ip;
                        const int ipNext = (ip + 1) % axes.nPhi_h;
                        const auto& ga = table.channelGain[grid.fullIndex(ih, id, ip)];
                        const auto& gb = table.channelGain[grid.fullIndex(ih, id, ipNext)];
                        for (int c = 0; c < 3; ++c) {
                            gains[texel * 4 + c] = ga[c];
                            gains[(texel + 1) * 4 + c] = gb[c];
                        }
                    }
            gl.GenTextures(1, &t.gainTexture);
            gl.BindTexture(GL_TEXTURE_2D, t.gainTexture);
            gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, 2 * w, h, 0, GL_RGBA, GL_FLOAT, gains.data());
            gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
            t.bytes += gains.size() * sizeof(float);
        }
        // The mean table (tile_sampling.h): its trilinear filtering over (φh, θd, θh) is the
        // eight-corner interpolation of the cells' scaled means in one fetch (φh repeats, θ clamps).
        const AtlasTexture& atlas = table.tiles == TileSource::Full ? fullAtlas : charAtlas;
        std::vector<float> means(static_cast<std::size_t>(axes.nPhi_h) * axes.nTheta_d * axes.nTheta_h * 4, 0.0f);
        for (int ih = 0; ih < axes.nTheta_h; ++ih)
            for (int id = 0; id < axes.nTheta_d; ++id)
                for (int ip = 0; ip < axes.nPhi_h; ++ip) {
                    const std::size_t a = grid.fullIndex(ih, id, ip);
                    const std::size_t texel = (static_cast<std::size_t>(ih) * axes.nTheta_d + id) * axes.nPhi_h + ip;
                    const glm::vec3 m =
                        table.source[a] < atlas.means.size() ? atlas.means[table.source[a]] : glm::vec3(0.0f);
                    for (int c = 0; c < 3; ++c)
                        means[texel * 4 + c] =
                            table.scale[a] * (table.channelGain.empty() ? 1.0f : table.channelGain[a][c]) * m[c];
                    means[texel * 4 + 3] = 1.0f;
                }
        gl.GenTextures(1, &t.meanTexture);
        gl.BindTexture(GL_TEXTURE_3D, t.meanTexture);
        gl.TexImage3D(GL_TEXTURE_3D, 0, GL_RGBA32F, axes.nPhi_h, axes.nTheta_d, axes.nTheta_h, 0, GL_RGBA, GL_FLOAT,
                      means.data());
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_REPEAT);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
        t.bytes += means.size() * sizeof(float);
        return t;
    }

    static void deleteTable(detail::GlApi& api, TableTexture& t) {
        if (t.meanTexture) api.DeleteTextures(1, &t.meanTexture);
        if (t.gainTexture) api.DeleteTextures(1, &t.gainTexture);
        if (t.texture) api.DeleteTextures(1, &t.texture);
        t = TableTexture{};
    }

    void freeTables() {
        for (auto& [m, t] : tables) deleteTable(gl, t);
        tables.clear();
    }

    bool ensureFramebuffer(Target& t, int w, int h) {
        if (t.fbo && t.w == w && t.h == h) return true;
        if (!t.fbo) {
            gl.GenFramebuffers(1, &t.fbo);
            gl.GenTextures(1, &t.color);
            gl.GenRenderbuffers(1, &t.depth);
        }
        gl.BindTexture(GL_TEXTURE_2D, t.color);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        gl.BindRenderbuffer(GL_RENDERBUFFER, t.depth);
        gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
        gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
        gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.color, 0);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
        if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            lastError = "the float framebuffer is incomplete";
            return false;
        }
        t.w = w;
        t.h = h;
        t.rendered = false;
        return true;
    }

    glm::mat4 viewProjection(int w, int h) const {
        const Camera& c = settings.camera;
        const glm::dmat4 view = glm::lookAt(c.eye, c.target, c.up);
        const double radius = std::max(0.5 * glm::length(bounds.extent()), 1e-6);
        const double dist = glm::length(c.eye - bounds.center());
        const double zFar = dist + 2.0 * radius;
        const double zNear = std::max(dist - 1.5 * radius, zFar * 1e-4);
        const glm::dmat4 proj = glm::perspective(degToRad(c.fovYDeg), static_cast<double>(w) / h, zNear, zFar);
        return glm::mat4(proj * view);
    }

    // Draws with the current framebuffer bound. Throws; callers catch.
    void draw(bool useFloor, int x, int y, int w, int h) {
        if (!hasCoating) throw Error("no coating uploaded");
        if (!indexCount) throw Error("no mesh set");
        const auto it = tables.find(mode);
        if (it == tables.end()) throw Error(std::string("mode ") + renderModeName(mode) + " has no table");
        const TableTexture& table = it->second;
        const AtlasTexture& atlas = table.tiles == TileSource::Full ? fullAtlas : charAtlas;
        if (!atlas.atlas[0]) throw Error("the mode's tiles are not uploaded");
        Program& p =
            useFloor ? floor : coating[static_cast<std::size_t>(variantOf(atlas.layout, settings.footprintStatistics))];

        gl.Viewport(x, y, w, h);
        gl.Enable(GL_DEPTH_TEST);
        gl.DepthFunc(GL_LESS);
        gl.ClearColor(static_cast<float>(settings.background.x), static_cast<float>(settings.background.y),
                      static_cast<float>(settings.background.z), 0.0f);
        gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (!useFloor) {
            if (lightsDirty) uploadLights();
            uploadEnvironment();
            gl.ActiveTexture(GL_TEXTURE3);
            gl.BindTexture(GL_TEXTURE_2D, environmentTexture);
            gl.ActiveTexture(GL_TEXTURE4);
            gl.BindTexture(GL_TEXTURE_2D, lightsTexture);
            gl.ActiveTexture(GL_TEXTURE0);
        }
        const glm::mat4 vp = viewProjection(w, h);
        const double tileScale = settings.metresPerUnit * uvScale / (tileSizeMm * 1e-3);
        const AtlasLayout& l = atlas.layout;
        CoatingUniforms u;
        if (useFloor) {
            u.uViewProjection = mat4(vp);
            u.uTileScale = static_cast<float>(tileScale * l.tileW / l.layerW);
        } else {
            fillSceneUniforms(u, w, h, vp);
            fillCoatingUniforms(u, atlas, table, tileScale);
        }
        uploadUniforms(u);
        if (!useFloor && (settings.backgroundMode != BackgroundMode::Colour || settings.ground.enabled))
            drawBackground();
        gl.UseProgram(p.id);
        gl.ActiveTexture(GL_TEXTURE0);
        gl.BindTexture(GL_TEXTURE_2D_ARRAY, atlas.atlas[0]);
        gl.ActiveTexture(GL_TEXTURE2);
        gl.BindTexture(GL_TEXTURE_2D_ARRAY, atlas.atlas[1]);
        gl.ActiveTexture(GL_TEXTURE1);
        gl.BindTexture(GL_TEXTURE_2D, table.texture);
        gl.ActiveTexture(GL_TEXTURE6);
        gl.BindTexture(GL_TEXTURE_3D, table.meanTexture);
        gl.ActiveTexture(GL_TEXTURE7);
        gl.BindTexture(GL_TEXTURE_2D, table.gainTexture);
        gl.ActiveTexture(GL_TEXTURE0);

        if (useFloor) {
            gl.Uniform1i(uniform(p, "uLayers"), l.layers);
            gl.Uniform1i(uniform(p, "uPerPixelLayers"), floorPerPixelLayers ? 1 : 0);
        } else {
            gl.ActiveTexture(GL_TEXTURE5);
            gl.BindTexture(GL_TEXTURE_2D, fieldMap);
            gl.ActiveTexture(GL_TEXTURE0);
        }
        gl.BindVertexArray(vao);
        // The coating parts with the coating program (the floor benchmark draws everything).
        for (const MeshPart& part : parts)
            if (useFloor || part.material == MeshPart::kCoatingMaterial)
                gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(part.indexCount), GL_UNSIGNED_INT,
                                reinterpret_cast<void*>(std::size_t{part.firstIndex} * sizeof(std::uint32_t)));
        if (!useFloor) drawSimpleParts();
        gl.BindVertexArray(0);
        gl.UseProgram(0);
        checkGl("drawing");
    }

    // The coating part of the block: the lookup axes and the atlas (surface_coating.frag), the
    // anisotropy axis, the clear coat, the alignment field and the footprint statistics.
    void fillCoatingUniforms(CoatingUniforms& u, const AtlasTexture& atlas, const TableTexture& table,
                             double tileScale) const {
        const AtlasLayout& l = atlas.layout;
        u.uChannelGain = table.gainTexture ? 1 : 0;
        u.uAxisStart = vec3(glm::dvec3(axes.theta_h0, axes.theta_d0, axes.phi_h0));
        u.uAxisStep = vec3(glm::dvec3(axes.dTheta_h, axes.dTheta_d, axes.dPhi_h));
        u.uAxisCount = {axes.nTheta_h, axes.nTheta_d, axes.nPhi_h};
        u.uLayerSize = {static_cast<float>(l.layerW), static_cast<float>(l.layerH)};
        u.uAtlasCells = {static_cast<float>(l.tilesPerLayer()), static_cast<float>(l.cols),
                         1.0f / static_cast<float>(l.tilesPerLayer())};
        u.uCellSize = {static_cast<float>(l.cellW) / l.layerW, static_cast<float>(l.cellH) / l.layerH};
        u.uPadOrigin = {static_cast<float>(l.pad) / l.layerW, static_cast<float>(l.pad) / l.layerH};
        u.uTileSizePx = {static_cast<float>(l.tileW), static_cast<float>(l.tileH)};
        u.uMaxLod = static_cast<float>(kAtlasMaxLod);
        u.uMeanSpan = static_cast<float>(atlasFadeSpan(l.tileW, l.tileH));
        u.uTileScale = static_cast<float>(tileScale);
        const double a = degToRad(settings.alignmentDeg);
        u.uAlignment = vec2(std::cos(a), std::sin(a));
        u.uAxisMode = settings.axis == AnisotropyAxis::WorldDirection ? 1 : 0;
        u.uAxisDirection = vec3(glm::vec3(glm::normalize(settings.axisDirection)));
        const bool coat = settings.coat.enabled;
        u.uCoat = coat ? 1 : 0;
        u.uCoatIor = static_cast<float>(settings.coat.ior);
        u.uCoatRoughness = static_cast<float>(settings.coat.roughness);
        u.uCoatEnvironment = coat && settings.environment ? 1 : 0;
        // The environment's smooth remainder (ShadingSettings::lightRemainder).
        const bool remainder = settings.lightRemainder != ShCoefficients{};
        u.uRemainder = remainder ? 1 : 0;
        if (remainder) {
            for (int k = 0; k < kShRemainderCoefficients; ++k)
                u.uShRemainder[k] = vec3(glm::dvec3(settings.lightRemainder[k][0], settings.lightRemainder[k][1],
                                                    settings.lightRemainder[k][2]));
            for (int k = 0; k < kAlbedoEntries && k < static_cast<int>(table.albedo.size()); ++k)
                u.uAlbedo[k] = vec3(table.albedo[static_cast<std::size_t>(k)]);
            u.uCoatRestTransmission = static_cast<float>(1.0 - fresnelHemisphericalMean(settings.coat.ior));
        }
        u.uCoatLevel = coat && settings.environment
                           ? static_cast<float>(coatEnvironmentLevel(*settings.environment, settings.coat.roughness))
                           : 0.0f;
        fillFieldUniforms(u);
        // tile_sampling.h: stochastic tiling and footprint variance (common_tiling.glsl).
        u.uReliableLod = static_cast<float>(atlas.footprint.reliableLod);
        for (int i = 0; i < kFootprintEntries && i < static_cast<int>(atlas.footprint.table.size()); ++i) {
            const FootprintModel::Entry& e = atlas.footprint.table[static_cast<std::size_t>(i)];
            u.uFootprint[i] = vec2(e.ramp, e.gain);
        }
    }

    // shaders/common_alignment.glsl: the same quantities evaluateField uses (alignment_field.h).
    void fillFieldUniforms(CoatingUniforms& u) const {
        const AlignmentField* f = settings.field.get();
        u.uFieldKind = f ? static_cast<int>(f->kind) : -1;
        if (!f) return;
        double rot = settings.alignmentDeg + f->rotationDeg;
        if (f->kind == FieldKind::Uniform) rot += f->angleDeg;
        const double ra = degToRad(rot);
        u.uFieldRotation = vec2(std::cos(ra), std::sin(ra));
        u.uFieldCentre = vec3(glm::vec3(f->centre));
        u.uFieldDirection = vec3(glm::vec3(glm::normalize(f->kind == FieldKind::Body ? bodyAxis : f->direction)));
        u.uFieldAcross = vec3(glm::vec3(glm::normalize(f->across)));
        const double mmPerUnit = settings.metresPerUnit * 1e3;
        u.uFieldParams = {static_cast<float>(degToRad(f->angleDeg)), static_cast<float>(degToRad(f->angle2Deg)),
                          static_cast<float>(mmPerUnit), static_cast<float>(1.0 / f->periodMm)};
        u.uFieldParams2 = {static_cast<float>(std::min(0.5 * f->transitionMm / f->periodMm, 0.5)),
                           static_cast<float>(degToRad(f->twistDegPerMm))};
        const int count = static_cast<int>(std::min<std::size_t>(f->path.size(), kMaxSwipePoints));
        for (int i = 0; i < count; ++i) u.uFieldPath[i] = vec3(f->path[static_cast<std::size_t>(i)]);
        u.uFieldPathCount = count;
        const double sigma = f->widthMm / mmPerUnit;
        u.uFieldSigma2 = static_cast<float>(sigma * sigma);
        u.uFieldBaked =
            f->kind == FieldKind::Swipe && f->directions && f->bakedMetresPerUnit == settings.metresPerUnit ? 1 : 0;
        u.uFieldMapTransform = {static_cast<float>(f->originMm.x), static_cast<float>(f->originMm.y),
                                static_cast<float>(1.0 / f->sizeMm.x), static_cast<float>(1.0 / f->sizeMm.y)};
        u.uFieldUvScale = static_cast<float>(uvScale);
    }

    // An unbaked swipe becomes its baked copy (cached while the field, mesh and scale stay).
    void bakeSwipe() {
        const auto& f = settings.field;
        if (!f || f->kind != FieldKind::Swipe || f->directions || bakeMesh.indices.empty()) return;
        if (f != bakedFrom || meshGeneration != bakedGeneration || settings.metresPerUnit != bakedScale) {
            baked = std::make_shared<AlignmentField>(bakeSwipeField(*f, bakeMesh, settings.metresPerUnit));
            bakedFrom = f;
            bakedGeneration = meshGeneration;
            bakedScale = settings.metresPerUnit;
        }
        settings.field = baked;
    }

    // Uploads the field's (cos, sin) image as RG32F with bilinear filtering and repeat wrap.
    void uploadFieldMap() {
        bakeSwipe();
        const AlignmentField* f = settings.field.get();
        const std::shared_ptr<const Image> img = f ? f->directions : nullptr;
        if (!img || img == fieldMapSource) return;
        if (img->width() > limits.maxTextureSize || img->height() > limits.maxTextureSize)
            throw ValueError("alignment field image: " + std::to_string(img->width()) + "x" +
                             std::to_string(img->height()) + " exceeds the GL texture size limit");
        if (!fieldMap) gl.GenTextures(1, &fieldMap);
        gl.BindTexture(GL_TEXTURE_2D, fieldMap);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RG32F, img->width(), img->height(), 0, GL_RG, GL_FLOAT,
                      img->values().data());
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
        gl.BindTexture(GL_TEXTURE_2D, 0);
        checkGl("uploading the alignment field image");
        fieldMapSource = img;
    }

    // The non-coating parts, each with its simple material (surface_simple.frag).
    void drawSimpleParts() {
        bool bound = false;
        for (const MeshPart& part : parts) {
            if (part.material == MeshPart::kCoatingMaterial) continue;
            Program& p = simple;
            if (!bound) {
                gl.UseProgram(p.id);  // its camera and lights are in the block draw() uploaded
                bound = true;
            }
            const SimpleMaterial& m = materials[static_cast<std::size_t>(part.material)];
            gl.Uniform3f(uniform(p, "uBaseColor"), m.baseColor.x, m.baseColor.y, m.baseColor.z);
            gl.Uniform1f(uniform(p, "uMetallic"), m.metallic);
            gl.Uniform1f(uniform(p, "uRoughness"), m.roughness);
            // shadeSimpleMaterial: the environment map's reflection at the material's width.
            gl.Uniform1f(uniform(p, "uEnvLevel"),
                         settings.environment
                             ? static_cast<float>(coatEnvironmentLevel(*settings.environment, simpleMaterialAlpha(m)))
                             : -1.0f);
            gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(part.indexCount), GL_UNSIGNED_INT,
                            reinterpret_cast<void*>(std::size_t{part.firstIndex} * sizeof(std::uint32_t)));
        }
    }

    // Runs f; an exception becomes lastError and false (the renderer never throws from drawing).
    template <class F>
    bool reportErrors(F&& f) {
        try {
            f();
            lastError.clear();
            return true;
        } catch (const std::exception& e) {
            lastError = e.what();
            return false;
        }
    }

    // Draws into target t (of size w × h): straight, or supersampled through `large` and
    // resolved into t. Throws; callers catch.
    void drawResolved(Target& t, bool useFloor, int w, int h) {
        const int ss = useFloor ? 1 : supersample;
        if (ss > 1 && (ss * w > limits.maxTextureSize || ss * h > limits.maxTextureSize))
            throw Error("render size " + std::to_string(w) + "x" + std::to_string(h) + " with " + std::to_string(ss) +
                        "x supersampling exceeds the GL texture size limit");
        if (ss > 1) {
            if (!ensureFramebuffer(large, ss * w, ss * h)) throw Error(lastError);
            gl.BindFramebuffer(GL_FRAMEBUFFER, large.fbo);
            draw(useFloor, 0, 0, ss * w, ss * h);
            // Colour and coverage (alpha) averaged in linear light, before any exposure or tone
            // curve (as an MSAA resolve).
            gl.BindFramebuffer(GL_READ_FRAMEBUFFER, large.fbo);
            gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, t.fbo);
            gl.BlitFramebuffer(0, 0, ss * w, ss * h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_LINEAR);
            checkGl("resolving the supersampled frame");
        } else {
            gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
            draw(useFloor, 0, 0, w, h);
        }
    }

    bool renderOwn(bool useFloor, int w, int h, int slot) {
        try {
            if (w <= 0 || h <= 0 || w > limits.maxTextureSize || h > limits.maxTextureSize)
                throw Error("render size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range");
            if (slot < 0 || slot >= CoatingRenderer::kTargets) throw Error("render target slot out of range");
            Target& t = targets[static_cast<std::size_t>(slot)];
            if (!ensureFramebuffer(t, w, h)) return false;
            drawResolved(t, useFloor, w, h);
            gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
            t.rendered = true;
            lastError.clear();
            return true;
        } catch (const std::exception& e) {
            gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
            lastError = e.what();
            return false;
        }
    }
};

CoatingRenderer::CoatingRenderer(GlGetProcAddress getProcAddress, RendererOptions options)
    : m_impl(std::make_unique<Impl>()) {
    Impl& d = *m_impl;
    d.options = std::move(options);
    detail::loadGlApi(d.gl, getProcAddress);
    while (d.gl.GetError() != GL_NO_ERROR) {}
    d.gl.GetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &d.limits.maxArrayLayers);
    d.gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &d.limits.maxTextureSize);
    auto str = [&](GLenum e) {
        const auto* s = d.gl.GetString(e);
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    d.limits.version = str(GL_VERSION);
    d.limits.renderer = str(GL_RENDERER);
    d.buildPrograms();
    d.gl.GenVertexArrays(1, &d.vao);
    d.gl.GenVertexArrays(1, &d.presentVao);
    d.gl.GenBuffers(1, &d.vbo);
    d.gl.GenBuffers(1, &d.ibo);
    d.checkGl("renderer set-up");
}

CoatingRenderer::~CoatingRenderer() {
    Impl& d = *m_impl;
    d.freeAtlas(d.charAtlas);
    d.freeAtlas(d.fullAtlas);
    d.freeTables();
    d.deletePrograms();
    if (d.lightsTexture) d.gl.DeleteTextures(1, &d.lightsTexture);
    if (d.environmentTexture) d.gl.DeleteTextures(1, &d.environmentTexture);
    if (d.uniformBuffer) d.gl.DeleteBuffers(1, &d.uniformBuffer);
    if (d.vao) d.gl.DeleteVertexArrays(1, &d.vao);
    if (d.vbo) d.gl.DeleteBuffers(1, &d.vbo);
    if (d.ibo) d.gl.DeleteBuffers(1, &d.ibo);
    auto deleteTarget = [&](Impl::Target& t) {
        if (t.fbo) d.gl.DeleteFramebuffers(1, &t.fbo);
        if (t.color) d.gl.DeleteTextures(1, &t.color);
        if (t.depth) d.gl.DeleteRenderbuffers(1, &t.depth);
    };
    for (auto& t : d.targets) deleteTarget(t);
    deleteTarget(d.large);
    deleteTarget(d.scratch);
    if (d.presentVao) d.gl.DeleteVertexArrays(1, &d.presentVao);
    if (d.fieldMap) d.gl.DeleteTextures(1, &d.fieldMap);
}

const RendererLimits& CoatingRenderer::limits() const { return m_impl->limits; }
const std::vector<std::string>& CoatingRenderer::shaderLog() const { return m_impl->shaderLog; }
bool CoatingRenderer::hasCoating() const { return m_impl->hasCoating; }
const AngularGrid& CoatingRenderer::grid() const { return m_impl->grid; }
RenderMode CoatingRenderer::mode() const { return m_impl->mode; }
const Bounds& CoatingRenderer::meshBounds() const { return m_impl->bounds; }
const ShadingSettings& CoatingRenderer::settings() const { return m_impl->settings; }
const std::string& CoatingRenderer::lastError() const { return m_impl->lastError; }

namespace {

// What setTable requires of a table for the atlas it reads (ValueError otherwise).
void checkTable(RenderMode mode, const RenderTable& table, const AtlasTexture& atlas, const AngularGrid& grid) {
    if (!atlas.atlas[0])
        throw ValueError(std::string("setTable: the coating has no ") +
                         (table.tiles == TileSource::Full ? "full set" : "characteristic slice"));
    table.validate(grid, atlas.layout.tiles);
    if (atlas.layout.arrays == 2 && !alternatesAlongPhi(table, grid))
        throw ValueError(std::string("setTable: the table for mode ") + renderModeName(mode) +
                         " does not alternate image parity along phi_h, which the split full-set atlas needs");
}

}  // namespace

UploadSummary CoatingRenderer::setCoating(const Coating& coating) {
    Impl& d = *m_impl;
    const auto t0 = std::chrono::steady_clock::now();
    const UniformAxes axes = uniformAxes(coating.grid);
    if (!coating.characteristic && !coating.full)
        throw ValueError("coating '" + coating.name + "' has neither a characteristic slice nor a full set");
    AtlasTexture charAtlas, fullAtlas;
    std::vector<std::pair<RenderMode, RenderTable>> tileTables;
    try {
        if (coating.characteristic)
            charAtlas = d.uploadAtlas(coating, tileImages(coating, TileSource::Characteristic), coating.tileWidthPx,
                                      coating.tileHeightPx, atlasArrays(TileSource::Characteristic, coating.grid));
        if (coating.full && d.options.uploadFullSet)
            fullAtlas = d.uploadAtlas(coating, tileImages(coating, TileSource::Full), coating.tileWidthPx,
                                      coating.tileHeightPx, atlasArrays(TileSource::Full, coating.grid));
        d.checkGl("uploading the coating");
        // The tables that follow from the tiles alone (reference, iso, and any such registered
        // mode), for the tiles uploaded; the other modes' tables come through setTable.
        for (const RenderModeSpec& m : renderModes()) {
            if (!m.needs.tilesAlone() || (m.needs.full && !fullAtlas.atlas[0]) ||
                (m.needs.characteristic && !charAtlas.atlas[0]))
                continue;
            try {
                RenderTable t = modeTable(coating, m.mode);
                checkTable(m.mode, t, t.tiles == TileSource::Full ? fullAtlas : charAtlas, coating.grid);
                tileTables.emplace_back(m.mode, std::move(t));
            } catch (const Error& e) {
                throw ValueError("coating '" + coating.name + "', render mode " + std::string(m.name) + ": " +
                                 e.what());
            }
        }
    } catch (...) {
        d.freeAtlas(charAtlas);
        d.freeAtlas(fullAtlas);
        throw;
    }
    d.freeAtlas(d.charAtlas);
    d.freeAtlas(d.fullAtlas);
    d.freeTables();
    d.charAtlas = charAtlas;
    d.fullAtlas = fullAtlas;
    d.grid = coating.grid;
    d.axes = axes;
    d.tileSizeMm = coating.tileSizeMm();
    d.hasCoating = true;
    for (const auto& [mode, table] : tileTables) d.tables[mode] = d.uploadTable(table);
    d.mode = d.fullAtlas.atlas[0] ? RenderMode::Reference : RenderMode::Isotropic;
    d.gl.Finish();
    UploadSummary s;
    s.uploadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    s.characteristicLayout = d.charAtlas.layout;
    s.fullLayout = d.fullAtlas.layout;
    s.gpuBytes = d.charAtlas.bytes + d.fullAtlas.bytes;
    return s;
}

void CoatingRenderer::setTable(RenderMode mode, const RenderTable& table) {
    Impl& d = *m_impl;
    if (!d.hasCoating) throw ValueError("setTable: no coating uploaded");
    checkTable(mode, table, table.tiles == TileSource::Full ? d.fullAtlas : d.charAtlas, d.grid);
    TableTexture t = d.uploadTable(table);
    auto it = d.tables.find(mode);
    if (it != d.tables.end()) Impl::deleteTable(d.gl, it->second);
    d.tables[mode] = t;
}

bool CoatingRenderer::hasMode(RenderMode mode) const { return m_impl->tables.count(mode) != 0; }

void CoatingRenderer::setMode(RenderMode mode) {
    if (!hasMode(mode)) throw ValueError(std::string("render mode ") + renderModeName(mode) + " is not available");
    m_impl->mode = mode;
}

void CoatingRenderer::setMesh(const Mesh& mesh) {
    Impl& d = *m_impl;
    mesh.validate();
    if (mesh.indices.size() > static_cast<std::size_t>(std::numeric_limits<GLsizei>::max()))
        throw FormatError("mesh '" + mesh.name + "' has too many indices");
    struct Vertex {
        float p[3], n[3], uv[2], t[4];
    };
    std::vector<Vertex> v(mesh.vertexCount());
    for (std::size_t i = 0; i < v.size(); ++i) {
        const auto& P = mesh.positions[i];
        const auto& N = mesh.normals[i];
        const auto& U = mesh.uvs[i];
        const auto& T = mesh.tangents[i];
        v[i] = {{P.x, P.y, P.z}, {N.x, N.y, N.z}, {U.x, U.y}, {T.x, T.y, T.z, T.w}};
    }
    d.gl.BindVertexArray(d.vao);
    d.gl.BindBuffer(GL_ARRAY_BUFFER, d.vbo);
    d.gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(), GL_STATIC_DRAW);
    d.gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.ibo);
    d.gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
                    mesh.indices.data(), GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    d.gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, p)));
    d.gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, n)));
    d.gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, uv)));
    d.gl.VertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, t)));
    for (GLuint a = 0; a < 4; ++a) d.gl.EnableVertexAttribArray(a);
    d.gl.BindVertexArray(0);
    d.checkGl("uploading the mesh");
    d.indexCount = static_cast<GLsizei>(mesh.indices.size());
    d.parts = mesh.parts;
    if (d.parts.empty())
        d.parts.push_back({0, static_cast<std::uint32_t>(mesh.indices.size()), MeshPart::kCoatingMaterial, "paint"});
    d.materials = mesh.materials;
    d.bounds = anicoat::meshBounds(mesh);
    d.uvScale = mesh.uvScale;
    d.bodyAxis = bodyLengthAxis(d.bounds.extent());
    d.bakeMesh = mesh;
    ++d.meshGeneration;
    // A swipe baked for the previous mesh: bake it again from the field it came from.
    if (d.settings.field && d.settings.field == d.baked) d.settings.field = d.bakedFrom;
    try {
        d.uploadFieldMap();
    } catch (const std::exception& e) {
        d.lastError = e.what();
    }
}

void CoatingRenderer::setSettings(const ShadingSettings& settings) {
    settings.validate();
    const ShadingSettings previous = m_impl->settings;
    m_impl->settings = settings;
    m_impl->lightsDirty = true;
    try {
        m_impl->uploadFieldMap();
    } catch (...) {
        m_impl->settings = previous;
        throw;
    }
}

bool CoatingRenderer::render(int width, int height, int slot) { return m_impl->renderOwn(false, width, height, slot); }

bool CoatingRenderer::accumulate(int width, int height, int slot, int index) {
    Impl& d = *m_impl;
    if (index <= 0) return d.renderOwn(false, width, height, slot);
    try {
        if (slot < 0 || slot >= kTargets) throw Error("render target slot out of range");
        Impl::Target& t = d.targets[static_cast<std::size_t>(slot)];
        if (!t.rendered || t.w != width || t.h != height)
            throw Error("accumulate: the slot holds no render of this size");
        if (width > d.limits.maxTextureSize || height > d.limits.maxTextureSize)
            throw Error("render size out of range");
        if (!d.ensureFramebuffer(d.scratch, width, height)) return false;
        d.drawResolved(d.scratch, false, width, height);  // supersampled like render()
        // The running mean: new × 1/(k+1) + old × k/(k+1), in the blend stage (alpha too, so
        // the coverage stays what every render says).
        d.gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
        d.gl.Viewport(0, 0, width, height);
        d.gl.Disable(GL_DEPTH_TEST);
        d.gl.Enable(GL_BLEND);
        d.gl.BlendColor(0.0f, 0.0f, 0.0f, 1.0f / static_cast<float>(index + 1));
        d.gl.BlendFunc(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA);
        d.gl.UseProgram(d.accumulateProgram.id);
        d.gl.ActiveTexture(GL_TEXTURE0);
        d.gl.BindTexture(GL_TEXTURE_2D, d.scratch.color);
        d.gl.Uniform1i(d.uniform(d.accumulateProgram, "uImage"), 0);
        d.gl.BindVertexArray(d.presentVao);
        d.gl.DrawArrays(GL_TRIANGLES, 0, 3);
        d.gl.BindVertexArray(0);
        d.gl.Disable(GL_BLEND);
        d.gl.Enable(GL_DEPTH_TEST);
        d.gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
        d.checkGl("accumulating");
        d.lastError.clear();
        return true;
    } catch (const std::exception& e) {
        d.gl.Disable(GL_BLEND);
        d.gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
        d.lastError = e.what();
        return false;
    }
}
bool CoatingRenderer::renderFloor(int width, int height, bool perPixelLayers) {
    m_impl->floorPerPixelLayers = perPixelLayers;
    return m_impl->renderOwn(true, width, height, 0);
}

bool CoatingRenderer::present(unsigned framebuffer, int x, int y, int width, int height, const PresentOptions& o) {
    Impl& d = *m_impl;
    return d.reportErrors([&] {
        if (width <= 0 || height <= 0) throw Error("empty viewport");
        if (o.slot < 0 || o.slot >= kTargets || !d.targets[static_cast<std::size_t>(o.slot)].rendered)
            throw Error("present: slot " + std::to_string(o.slot) + " holds no render");
        const bool diff = o.differenceFrom >= 0;
        if (diff && (o.differenceFrom >= kTargets || !d.targets[static_cast<std::size_t>(o.differenceFrom)].rendered))
            throw Error("present: slot " + std::to_string(o.differenceFrom) + " holds no render");
        if (!std::isfinite(o.exposureEv) || !std::isfinite(o.differenceScale)) throw Error("present: bad exposure");
        d.gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
        d.gl.Viewport(x, y, width, height);
        d.gl.Disable(GL_DEPTH_TEST);
        d.gl.UseProgram(d.present.id);
        d.gl.ActiveTexture(GL_TEXTURE0);
        d.gl.BindTexture(GL_TEXTURE_2D, d.targets[static_cast<std::size_t>(o.slot)].color);
        d.gl.ActiveTexture(GL_TEXTURE1);
        d.gl.BindTexture(GL_TEXTURE_2D, d.targets[static_cast<std::size_t>(diff ? o.differenceFrom : o.slot)].color);
        d.gl.ActiveTexture(GL_TEXTURE0);
        d.gl.Uniform1i(d.uniform(d.present, "uDifference"), diff ? 1 : 0);
        d.gl.Uniform1f(d.uniform(d.present, "uDifferenceScale"), static_cast<float>(o.differenceScale));
        d.gl.Uniform1f(d.uniform(d.present, "uExposure"), static_cast<float>(std::exp2(o.exposureEv)));
        d.gl.Uniform1i(d.uniform(d.present, "uSrgb"), o.srgb ? 1 : 0);
        d.gl.Uniform1i(d.uniform(d.present, "uToneCurve"), static_cast<int>(o.toneCurve));
        d.gl.BindVertexArray(d.presentVao);
        d.gl.DrawArrays(GL_TRIANGLES, 0, 3);
        d.gl.BindVertexArray(0);
        d.gl.UseProgram(0);
        d.checkGl("presenting");
    });
}

unsigned CoatingRenderer::colorTexture(int slot) const {
    if (slot < 0 || slot >= kTargets) return 0;
    return m_impl->targets[static_cast<std::size_t>(slot)].color;
}

bool CoatingRenderer::renderTo(unsigned framebuffer, int x, int y, int width, int height) {
    Impl& d = *m_impl;
    return d.reportErrors([&] {
        if (width <= 0 || height <= 0) throw Error("empty viewport");
        d.gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
        d.draw(false, x, y, width, height);
    });
}

Image CoatingRenderer::readPixels(int slot) const { return readPixels(slot, nullptr); }

Image CoatingRenderer::readPixels(int slot, std::vector<unsigned char>* coverage) const {
    Impl& d = *m_impl;
    if (slot < 0 || slot >= kTargets || !d.targets[static_cast<std::size_t>(slot)].rendered) return {};
    const auto& t = d.targets[static_cast<std::size_t>(slot)];
    const int fbW = t.w, fbH = t.h;
    std::vector<float> rgba(static_cast<std::size_t>(fbW) * fbH * 4);
    d.gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    d.gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    d.gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    d.gl.ReadPixels(0, 0, fbW, fbH, GL_RGBA, GL_FLOAT, rgba.data());
    d.gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    Image out(fbW, fbH, 3);
    if (coverage) coverage->assign(static_cast<std::size_t>(fbW) * fbH, 0);
    for (int y = 0; y < fbH; ++y) {
        const float* src = &rgba[static_cast<std::size_t>(fbH - 1 - y) * fbW * 4];  // GL rows go up
        for (int x = 0; x < fbW; ++x) {
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = src[x * 4 + c];
            // Alpha: 1 where the object was drawn, 0 from the clear and the background pass.
            if (coverage) (*coverage)[static_cast<std::size_t>(y) * fbW + x] = src[x * 4 + 3] > 0.5f;
        }
    }
    return out;
}

void CoatingRenderer::finish() const { m_impl->gl.Finish(); }

void CoatingRenderer::setSupersample(int factor) {
    if (factor != 1 && factor != 2)
        throw ValueError("supersampling factor " + std::to_string(factor) + " must be 1 or 2");
    m_impl->supersample = factor;
}
int CoatingRenderer::supersample() const { return m_impl->supersample; }

Image CoatingRenderer::readAlpha(int slot) const {
    Impl& d = *m_impl;
    if (slot < 0 || slot >= kTargets || !d.targets[static_cast<std::size_t>(slot)].rendered) return {};
    const auto& t = d.targets[static_cast<std::size_t>(slot)];
    std::vector<float> a(static_cast<std::size_t>(t.w) * t.h);
    d.gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    d.gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    d.gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    d.gl.ReadPixels(0, 0, t.w, t.h, GL_ALPHA, GL_FLOAT, a.data());
    d.gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    Image out(t.w, t.h, 1);
    for (int y = 0; y < t.h; ++y)
        for (int x = 0; x < t.w; ++x) out.at(x, y, 0) = a[static_cast<std::size_t>(t.h - 1 - y) * t.w + x];
    return out;
}

std::size_t CoatingRenderer::gpuBytes(RenderMode mode) const {
    const Impl& d = *m_impl;
    const auto it = d.tables.find(mode);
    if (it == d.tables.end()) return 0;
    const AtlasTexture& atlas = it->second.tiles == TileSource::Full ? d.fullAtlas : d.charAtlas;
    return atlas.bytes + it->second.bytes;
}

bool CoatingRenderer::reloadShaders() {
    try {
        m_impl->buildPrograms();
        return true;
    } catch (const std::exception& e) {
        m_impl->lastError = e.what();
        return false;
    }
}

}  // namespace anicoat
