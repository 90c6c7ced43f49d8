#include "anicoat/view/view_display.h"

#include <algorithm>

#include <GL/glcorearb.h>

namespace anicoat {

struct ScaledDisplay::Api {
    PFNGLGENTEXTURESPROC GenTextures = nullptr;
    PFNGLDELETETEXTURESPROC DeleteTextures = nullptr;
    PFNGLBINDTEXTUREPROC BindTexture = nullptr;
    PFNGLTEXIMAGE2DPROC TexImage2D = nullptr;
    PFNGLGENFRAMEBUFFERSPROC GenFramebuffers = nullptr;
    PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers = nullptr;
    PFNGLBINDFRAMEBUFFERPROC BindFramebuffer = nullptr;
    PFNGLFRAMEBUFFERTEXTURE2DPROC FramebufferTexture2D = nullptr;
    PFNGLBLITFRAMEBUFFERPROC BlitFramebuffer = nullptr;
    PFNGLSCISSORPROC Scissor = nullptr;
    PFNGLENABLEPROC Enable = nullptr;
    PFNGLDISABLEPROC Disable = nullptr;
    bool ok() const {
        return GenTextures && DeleteTextures && BindTexture && TexImage2D && GenFramebuffers && DeleteFramebuffers &&
               BindFramebuffer && FramebufferTexture2D && BlitFramebuffer;
    }
};

ScaledDisplay::ScaledDisplay(GlGetProcAddress get) : m_api(new Api) {
    Api& a = *m_api;
    a.GenTextures = reinterpret_cast<PFNGLGENTEXTURESPROC>(get("glGenTextures"));
    a.DeleteTextures = reinterpret_cast<PFNGLDELETETEXTURESPROC>(get("glDeleteTextures"));
    a.BindTexture = reinterpret_cast<PFNGLBINDTEXTUREPROC>(get("glBindTexture"));
    a.TexImage2D = reinterpret_cast<PFNGLTEXIMAGE2DPROC>(get("glTexImage2D"));
    a.GenFramebuffers = reinterpret_cast<PFNGLGENFRAMEBUFFERSPROC>(get("glGenFramebuffers"));
    a.DeleteFramebuffers = reinterpret_cast<PFNGLDELETEFRAMEBUFFERSPROC>(get("glDeleteFramebuffers"));
    a.BindFramebuffer = reinterpret_cast<PFNGLBINDFRAMEBUFFERPROC>(get("glBindFramebuffer"));
    a.FramebufferTexture2D = reinterpret_cast<PFNGLFRAMEBUFFERTEXTURE2DPROC>(get("glFramebufferTexture2D"));
    a.BlitFramebuffer = reinterpret_cast<PFNGLBLITFRAMEBUFFERPROC>(get("glBlitFramebuffer"));
    a.Scissor = reinterpret_cast<PFNGLSCISSORPROC>(get("glScissor"));
    a.Enable = reinterpret_cast<PFNGLENABLEPROC>(get("glEnable"));
    a.Disable = reinterpret_cast<PFNGLDISABLEPROC>(get("glDisable"));
}

void ScaledDisplay::scissor(bool enable, int x, int y, int width, int height) {
    Api& a = *m_api;
    if (!a.Scissor || !a.Enable || !a.Disable) return;
    if (enable) {
        a.Enable(GL_SCISSOR_TEST);
        a.Scissor(x, y, width, height);
    } else {
        a.Disable(GL_SCISSOR_TEST);
    }
}

void ScaledDisplay::upload(const std::vector<unsigned char>& rgba, int width, int height) {
    Api& a = *m_api;
    if (target(width, height) == 0 || rgba.size() != static_cast<std::size_t>(width) * height * 4) return;
    // The texture's rows bottom first, as GL reads them; the caller's rows are top first.
    std::vector<unsigned char> flipped(rgba.size());
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height; ++y) std::copy_n(rgba.data() + (height - 1 - y) * row, row, flipped.data() + y * row);
    a.BindTexture(GL_TEXTURE_2D, m_color);
    a.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
    a.BindTexture(GL_TEXTURE_2D, 0);
}

ScaledDisplay::~ScaledDisplay() {
    if (m_api->ok()) {
        if (m_fbo) m_api->DeleteFramebuffers(1, &m_fbo);
        if (m_color) m_api->DeleteTextures(1, &m_color);
    }
    delete m_api;
}

unsigned ScaledDisplay::target(int viewW, int viewH) {
    Api& a = *m_api;
    if (!a.ok() || viewW <= 0 || viewH <= 0) return 0;
    if (!m_fbo) {
        a.GenFramebuffers(1, &m_fbo);
        a.GenTextures(1, &m_color);
    }
    if (viewW != m_w || viewH != m_h) {
        a.BindTexture(GL_TEXTURE_2D, m_color);
        a.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, viewW, viewH, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
        a.BindTexture(GL_TEXTURE_2D, 0);
        a.BindFramebuffer(GL_FRAMEBUFFER, m_fbo);
        a.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_color, 0);
        a.BindFramebuffer(GL_FRAMEBUFFER, 0);
        m_w = viewW;
        m_h = viewH;
    }
    return m_fbo;
}

void ScaledDisplay::blitTo(unsigned framebuffer, int x, int y, int width, int height) {
    Api& a = *m_api;
    if (!a.ok() || !m_fbo) return;
    a.BindFramebuffer(GL_READ_FRAMEBUFFER, m_fbo);
    a.BindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
    a.BlitFramebuffer(0, 0, m_w, m_h, x, y, x + width, y + height, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    a.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
}

}  // namespace anicoat
