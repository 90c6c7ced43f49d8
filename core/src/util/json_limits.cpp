#include "anicoat/core/util/json_limits.h"

#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "anicoat/core/util/error.h"

namespace anicoat {

namespace fs = std::filesystem;

void checkJsonDepth(std::string_view text, const std::string& what, int maxDepth) {
    int depth = 0;
    bool inString = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\') ++i;
            else if (c == '"') inString = false;
            continue;
        }
        if (c == '"') inString = true;
        else if (c == '[' || c == '{') {
            if (++depth > maxDepth)
                throw FormatError((what.empty() ? std::string() : what + ": ") + "JSON nests deeper than " +
                                  std::to_string(maxDepth) + " levels (at byte " + std::to_string(i) + ")");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

nlohmann::json parseJsonBounded(std::string_view text, const std::string& what, int maxDepth) {
    checkJsonDepth(text, what, maxDepth);
    try {
        return nlohmann::json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::exception& e) {
        throw FormatError(what + ": is not valid JSON: " + e.what());
    }
}

std::string readFileBounded(const fs::path& path, std::size_t maxBytes) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot be read (missing or no permission)");
    std::string text;
    char buf[1 << 16];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, static_cast<std::size_t>(in.gcount()));
        if (text.size() > maxBytes)
            throw IoError(path.string() + ": is larger than " + std::to_string(maxBytes >> 20) + " MiB");
    }
    if (in.bad()) throw IoError(path.string() + ": read failed");
    return text;
}

nlohmann::json readJsonFile(const fs::path& path, int maxDepth) {
    return parseJsonBounded(readFileBounded(path), path.string(), maxDepth);
}

std::string jsonTypeMessage(const std::string& field, const char* expected, const nlohmann::json& value) {
    return "field '" + field + "' must be " + expected + ", is " +
           (value.is_null() ? std::string("missing or null") : std::string(value.type_name()));
}

}  // namespace anicoat
