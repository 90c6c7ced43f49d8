#include "anicoat/app/shader_library.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "anicoat/app/coating_uniforms.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

namespace {

std::filesystem::path executableDir() {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

ShaderLibrary::ShaderLibrary() {
    if (const char* env = std::getenv("ANICOAT_SHADER_DIR"); env && *env) m_dirs.emplace_back(env);
    if (auto dir = executableDir(); !dir.empty()) m_dirs.push_back(dir / "shaders");
#ifdef ANICOAT_SHADER_SOURCE_DIR
    m_dirs.emplace_back(ANICOAT_SHADER_SOURCE_DIR);
#endif
}

ShaderLibrary::ShaderLibrary(std::vector<std::filesystem::path> directories) : m_dirs(std::move(directories)) {}

ShaderSource ShaderLibrary::loadRaw(const std::string& name) const {
    if (name.find('/') != std::string::npos || name.find("..") != std::string::npos)
        throw Error("shader name '" + name + "' must be a plain file name");
    // The uniform block is generated from the C++ struct it must match (coating_uniforms.h): only
    // the copy built with this binary is ever right, so no directory overrides it.
    if (name == kCoatingUniformsShader) {
        const char* text = embeddedShader(name);
        if (!text) throw Error("shader '" + name + "' is not embedded (the build generates it)");
        return {text, "embedded (generated from coating_uniforms.h)"};
    }
    for (const auto& dir : m_dirs) {
        const auto path = dir / name;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) continue;
        std::ifstream in(path, std::ios::binary);
        if (!in) continue;
        std::ostringstream ss;
        ss << in.rdbuf();
        return {ss.str(), path.string()};
    }
    if (const char* text = embeddedShader(name)) return {text, "embedded"};
    throw Error("shader '" + name + "' not found in the shader directories nor embedded");
}

std::string ShaderLibrary::expand(const std::string& text, int depth) const {
    if (depth > 8) throw Error("shader includes nest deeper than 8 levels");
    std::istringstream in(text);
    std::ostringstream out;
    std::string line;
    while (std::getline(in, line)) {
        const auto pos = line.find("#include");
        if (pos != std::string::npos && line.find_first_not_of(" \t") == pos) {
            const auto q0 = line.find('"', pos), q1 = q0 == std::string::npos ? q0 : line.find('"', q0 + 1);
            if (q1 == std::string::npos) throw Error("shader include line without a quoted name: " + line);
            out << expand(loadRaw(line.substr(q0 + 1, q1 - q0 - 1)).text, depth + 1) << "\n";
        } else {
            out << line << "\n";
        }
    }
    return out.str();
}

ShaderSource ShaderLibrary::load(const std::string& name) const {
    ShaderSource s = loadRaw(name);
    s.text = expand(s.text, 0);
    return s;
}

}  // namespace anicoat
