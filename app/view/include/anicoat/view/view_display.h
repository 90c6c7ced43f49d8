// The reduced-resolution display path of a drag: the renderer presents the small view (exposure,
// sRGB) into an RGBA8 framebuffer of the view's own size, which one linear glBlitFramebuffer
// scales up into the window. On llvmpipe this costs a fraction of presenting the float view
// straight over the whole window, where the sRGB shader would run once per window pixel.
#pragma once

#include <vector>

#include "anicoat/app/gl_context.h"

namespace anicoat {

class CoatingRenderer;
struct PresentRequest;

class ScaledDisplay {
public:
    explicit ScaledDisplay(GlGetProcAddress getProcAddress);
    ~ScaledDisplay();  // the same context must be current
    ScaledDisplay(const ScaledDisplay&) = delete;
    ScaledDisplay& operator=(const ScaledDisplay&) = delete;

    // The framebuffer to present a viewW × viewH view into (re-allocated when the size changes);
    // 0 when the context lacks framebuffer objects.
    unsigned target(int viewW, int viewH);
    // Scales the target's content up into `framebuffer` over (x, y, width, height), GL window
    // coordinates. Never throws.
    void blitTo(unsigned framebuffer, int width, int height) { blitTo(framebuffer, 0, 0, width, height); }
    void blitTo(unsigned framebuffer, int x, int y, int width, int height);
    // Restricts drawing to a rectangle (GL window coordinates), or lifts it: the wipe view
    // presents each mode into its part of the view.
    void scissor(bool enable, int x = 0, int y = 0, int width = 0, int height = 0);
    // Makes the target hold these 8-bit RGBA pixels (rows top first), for blitTo: the false-colour
    // difference, composed on the CPU.
    void upload(const std::vector<unsigned char>& rgba, int width, int height);

private:
    struct Api;
    Api* m_api = nullptr;
    unsigned m_fbo = 0, m_color = 0;
    int m_w = 0, m_h = 0;
};

}  // namespace anicoat
