#include "gl_api.h"

#include <string>

#include "anicoat/core/util/error.h"

namespace anicoat::detail {

void loadGlApi(GlApi& api, GlGetProcAddress getProcAddress) {
    if (!getProcAddress) throw Error("OpenGL: no getProcAddress function given");
#define ANICOAT_GL_LOAD(type, name)                                \
    api.name = reinterpret_cast<type>(getProcAddress("gl" #name)); \
    if (!api.name) throw Error("OpenGL: the context does not provide gl" #name " (need OpenGL 3.3 core)");
    ANICOAT_GL_FUNCTIONS(ANICOAT_GL_LOAD)
#undef ANICOAT_GL_LOAD
}

}  // namespace anicoat::detail
