// GLSL sources by file name (shaders/prefix_name.stage). Looked up at run time in
// $ANICOAT_SHADER_DIR, then in shaders/ next to the executable, then in the source tree's
// shaders/, and finally taken from the copy embedded at build time; never relative to the
// working directory. `#include "file"` lines are expanded from the same place.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace anicoat {

struct ShaderSource {
    std::string text;
    std::string origin;  // the file read, or "embedded"
};

class ShaderLibrary {
public:
    // The default search path (see above).
    ShaderLibrary();
    explicit ShaderLibrary(std::vector<std::filesystem::path> directories);

    // Throws anicoat::Error when the name is neither found nor embedded, or an include nests
    // deeper than 8 levels.
    ShaderSource load(const std::string& name) const;

    const std::vector<std::filesystem::path>& directories() const { return m_dirs; }

private:
    ShaderSource loadRaw(const std::string& name) const;
    std::string expand(const std::string& text, int depth) const;
    std::vector<std::filesystem::path> m_dirs;
};

// The copy embedded at build time, or nullptr.
const char* embeddedShader(const std::string& name);

}  // namespace anicoat
