#include "anicoat/app/headless_context.h"

#include <GL/osmesa.h>

#include "anicoat/core/util/error.h"

namespace anicoat {

struct HeadlessContext::Impl {
    OSMesaContext context = nullptr;
    // OSMesa needs a colour buffer to make a context current; rendering goes to the renderer's
    // own framebuffer objects, so a 1×1 buffer is enough.
    std::vector<unsigned char> buffer = std::vector<unsigned char>(4, 0);
};

HeadlessContext::HeadlessContext() : m_impl(std::make_unique<Impl>()) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    m_impl->context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!m_impl->context) throw Error("OSMesa: could not create an OpenGL 3.3 core context");
    makeCurrent();
}

HeadlessContext::~HeadlessContext() {
    if (m_impl && m_impl->context) OSMesaDestroyContext(m_impl->context);
}

void HeadlessContext::makeCurrent() {
    if (!OSMesaMakeCurrent(m_impl->context, m_impl->buffer.data(), GL_UNSIGNED_BYTE, 1, 1))
        throw Error("OSMesa: could not make the context current");
}

GlGetProcAddress HeadlessContext::getProcAddress() { return reinterpret_cast<GlGetProcAddress>(&OSMesaGetProcAddress); }

}  // namespace anicoat
