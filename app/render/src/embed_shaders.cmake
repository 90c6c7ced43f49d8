# Writes OUTPUT, a C++ file holding every shader in SHADERS (a ;-list of paths) as a raw string,
# the build-time fallback of ShaderLibrary. Run with cmake -P.
set(_body "// Generated from shaders/ by embed_shaders.cmake: do not edit.\n#include <cstring>\n#include <string>\n\nnamespace anicoat {\n\nnamespace {\nstruct Embedded { const char* name; const char* text; };\nconst Embedded kShaders[] = {\n")
foreach(_path IN LISTS SHADERS)
  get_filename_component(_name "${_path}" NAME)
  file(READ "${_path}" _text)
  string(APPEND _body "  {\"${_name}\", R\"anicoat_glsl(${_text})anicoat_glsl\"},\n")
endforeach()
string(APPEND _body "};\n}  // namespace\n\nconst char* embeddedShader(const std::string& name) {\n  for (const auto& s : kShaders)\n    if (name == s.name) return s.text;\n  return nullptr;\n}\n\n}  // namespace anicoat\n")
file(WRITE "${OUTPUT}.tmp" "${_body}")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
