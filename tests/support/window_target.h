// An RGBA8 framebuffer standing in for a window's back buffer in the headless OSMesa context
// (whose own buffer is 1×1 there): what the viewer presents into, and its pixels read back.
#pragma once

#include <vector>

#include <GL/glcorearb.h>

#include "anicoat/app/headless_context.h"

namespace anicoat::test {

struct WindowTarget {
    GLuint fbo = 0, color = 0;
    int width = 0, height = 0;

    WindowTarget(int w, int h) : width(w), height(h) {
        auto genTextures = reinterpret_cast<PFNGLGENTEXTURESPROC>(fn("glGenTextures"));
        auto bindTexture = reinterpret_cast<PFNGLBINDTEXTUREPROC>(fn("glBindTexture"));
        auto texImage2D = reinterpret_cast<PFNGLTEXIMAGE2DPROC>(fn("glTexImage2D"));
        auto genFramebuffers = reinterpret_cast<PFNGLGENFRAMEBUFFERSPROC>(fn("glGenFramebuffers"));
        auto framebufferTexture2D = reinterpret_cast<PFNGLFRAMEBUFFERTEXTURE2DPROC>(fn("glFramebufferTexture2D"));
        genTextures(1, &color);
        bindTexture(GL_TEXTURE_2D, color);
        texImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
        genFramebuffers(1, &fbo);
        bindFramebuffer(fbo);
        framebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
        bindFramebuffer(0);
    }

    // RGBA8 pixels, bottom row first (GL order).
    std::vector<unsigned char> read() const {
        auto readPixels = reinterpret_cast<PFNGLREADPIXELSPROC>(fn("glReadPixels"));
        auto pixelStorei = reinterpret_cast<PFNGLPIXELSTOREIPROC>(fn("glPixelStorei"));
        std::vector<unsigned char> px(static_cast<std::size_t>(width) * height * 4);
        bindFramebuffer(fbo);
        pixelStorei(GL_PACK_ALIGNMENT, 1);
        readPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
        bindFramebuffer(0);
        return px;
    }

private:
    static GlProc fn(const char* name) { return HeadlessContext::getProcAddress()(name); }
    static void bindFramebuffer(GLuint framebuffer) {
        reinterpret_cast<PFNGLBINDFRAMEBUFFERPROC>(fn("glBindFramebuffer"))(GL_FRAMEBUFFER, framebuffer);
    }
};

}  // namespace anicoat::test
