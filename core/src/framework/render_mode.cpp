#include "anicoat/core/framework/render_mode.h"

#include "anicoat/core/util/error.h"

namespace anicoat {

const char* renderModeName(RenderMode mode) {
    for (const RenderModeInfo& m : kRenderModes)
        if (m.mode == mode) return m.name.data();  // the table's literals are NUL-terminated
    return "?";
}

RenderMode parseRenderMode(const std::string& name) {
    for (const RenderModeInfo& m : kRenderModes)
        if (name == m.name || (!m.alias.empty() && name == m.alias)) return m.mode;
    throw ValueError("unknown render mode '" + name + "' (" + renderModeNames() + ")");
}

std::string renderModeNames(bool reconstructOnly) {
    std::string out;
    for (const RenderModeInfo& m : kRenderModes)
        if (!reconstructOnly || m.reconstructs) out += (out.empty() ? "" : ", ") + std::string(m.name);
    return out;
}

}  // namespace anicoat
