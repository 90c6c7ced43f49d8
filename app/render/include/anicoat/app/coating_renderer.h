// The OpenGL coating renderer shared by `anicoat render` (headless, OSMesa) and the desktop
// viewer (GLFW window). It works in whatever context is current when it is created and used:
// upload a coating once, then switch modes, replace a mode's table (a few KiB: what makes
// editing live), change mesh, camera, light and alignment, and render into its own linear float
// framebuffer or into any framebuffer (the window's default one included).
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "anicoat/app/gl_context.h"
#include "anicoat/app/shader_library.h"
#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

struct RendererLimits {
    int maxArrayLayers = 0;
    int maxTextureSize = 0;
    std::string version;   // GL_VERSION
    std::string renderer;  // GL_RENDERER
};

// What one upload cost.
struct UploadSummary {
    double uploadMs = 0.0;
    std::size_t gpuBytes = 0;
    AtlasLayout characteristicLayout;  // tiles == 0 when the slice is absent
    AtlasLayout fullLayout;            // tiles == 0 when the full set is absent or not uploaded
};

struct RendererOptions {
    bool uploadFullSet = true;  // false: skip the reference set (saves its memory)
    int maxArrayLayers = 0;     // > 0: use at most this many array layers (below the GL limit)
    ShaderLibrary shaders;      // where the GLSL files come from
};

class CoatingRenderer {
public:
    // Loads the GL entry points through `getProcAddress` and builds the shaders in the current
    // context. Throws anicoat::Error when the context lacks something or a shader fails.
    explicit CoatingRenderer(GlGetProcAddress getProcAddress, RendererOptions options = {});
    ~CoatingRenderer();  // the same context must be current
    CoatingRenderer(const CoatingRenderer&) = delete;
    CoatingRenderer& operator=(const CoatingRenderer&) = delete;

    const RendererLimits& limits() const;
    // One line per shader file: which copy was used.
    const std::vector<std::string>& shaderLog() const;

    // Uploads the coating's characteristic slice and (if present and enabled) full set, and sets
    // the tables of the modes whose table follows from those tiles alone (RenderModeNeeds::
    // tilesAlone: reference, iso and any such registered mode). Throws Error / ValueError on bad
    // data, or naming the mode whose table fails; on failure the previous coating stays.
    UploadSummary setCoating(const Coating& coating);
    bool hasCoating() const;
    const AngularGrid& grid() const;

    // Replaces one mode's table (validated; throws ValueError and keeps the previous table).
    // Only the small table texture is uploaded.
    void setTable(RenderMode mode, const RenderTable& table);
    bool hasMode(RenderMode mode) const;
    // Throws ValueError when the mode has no table yet.
    void setMode(RenderMode mode);
    RenderMode mode() const;

    // Throws FormatError when the mesh is invalid; the previous mesh stays.
    void setMesh(const Mesh& mesh);
    const Bounds& meshBounds() const;
    // Throws ValueError when the settings are invalid; the previous ones stay.
    void setSettings(const ShadingSettings& settings);
    const ShadingSettings& settings() const;

    // Own render targets (linear RGBA32F): two, so that a viewer can compare two modes.
    static constexpr int kTargets = 2;

    // Renders into own target `slot` at this size. Never throws: returns false and sets
    // lastError() when something is missing or GL reports an error.
    bool render(int width, int height, int slot = 0);
    // Anti-aliasing of render(): 2 draws at twice the size and resolves each pixel to the mean of
    // its 2 × 2 samples (colour and coverage, in linear light); 1 (the default) draws at the size.
    // ValueError for any other factor.
    void setSupersample(int factor);
    int supersample() const;
    // The coverage (alpha) of a slot's last render, 1 channel, rows top to bottom: 0 background,
    // 1 object, between on silhouettes when supersampled.
    Image readAlpha(int slot = 0) const;
    // Progressive refinement: renders the current settings and folds the result into `slot` as
    // the running mean of renders 0 … index (index 0 replaces the slot; index k weighs the new
    // render 1 / (k + 1)). With a different light set per call (environmentLightBatches) the
    // slot converges to the render with all their lights. Never throws.
    bool accumulate(int width, int height, int slot, int index);
    // Renders linear radiance straight into `framebuffer` (0: the default one) over the given
    // viewport (the framebuffer should be floating point or sRGB-aware). Never throws.
    bool renderTo(unsigned framebuffer, int x, int y, int width, int height);
    // Draws a rendered slot into `framebuffer` over the viewport with exposure and the sRGB
    // transfer (the viewer's display path), or |slot − differenceFrom| × differenceScale.
    // Never throws.
    struct PresentOptions {
        int slot = 0;
        int differenceFrom = -1;       // >= 0: show the difference from this slot
        double differenceScale = 3.0;  // Filip et al. 2021, Fig. 14 insets
        double exposureEv = 0.0;
        bool srgb = true;
        ToneCurve toneCurve = ToneCurve::Clip;  // the difference view is always clipped
    };
    bool present(unsigned framebuffer, int x, int y, int width, int height, const PresentOptions& options);
    // The GL texture of a slot (RGBA32F), for compositing by the caller; 0 before the first render.
    unsigned colorTexture(int slot = 0) const;
    // A slot's last render: linear RGB, rows top to bottom. Empty when nothing was rendered.
    Image readPixels(int slot = 0) const;
    // With `coverage`: also 1 per pixel the object covers, 0 for the background and ground.
    Image readPixels(int slot, std::vector<unsigned char>* coverage) const;
    const std::string& lastError() const;

    // The benchmark floor: eight plain mipmapped texture-array fetches per fragment on the same
    // mesh and atlas, into the own framebuffer (slot 0); `perPixelLayers` makes the layers vary
    // from pixel to pixel as the coating lookup's do. Never throws.
    bool renderFloor(int width, int height, bool perPixelLayers = false);
    // Blocks until the GPU has finished (for timing).
    void finish() const;

    // Texture memory a mode needs (its atlas, means and table), bytes.
    std::size_t gpuBytes(RenderMode mode) const;

    // Rebuilds the shaders from the shader library; on failure keeps the old ones, returns false
    // and sets lastError(). Never throws.
    bool reloadShaders();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace anicoat
