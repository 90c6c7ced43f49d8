// A headless OpenGL context through OSMesa (Mesa llvmpipe): no display, no window. Lives in its
// own library (anicoat_headless) because a binary must not link libOSMesa and libGL together.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "anicoat/app/gl_context.h"

namespace anicoat {

class HeadlessContext {
public:
    // Creates an OpenGL 3.3+ core-profile context and makes it current on this thread.
    // Throws anicoat::Error when OSMesa cannot create one.
    HeadlessContext();
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;

    void makeCurrent();
    static GlGetProcAddress getProcAddress();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace anicoat
