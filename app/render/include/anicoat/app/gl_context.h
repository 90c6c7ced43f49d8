// What the renderer needs from an OpenGL context: its getProcAddress. Both OSMesa
// (OSMesaGetProcAddress) and GLFW (glfwGetProcAddress) have exactly this signature.
#pragma once

namespace anicoat {

using GlProc = void (*)();
using GlGetProcAddress = GlProc (*)(const char* name);

}  // namespace anicoat
