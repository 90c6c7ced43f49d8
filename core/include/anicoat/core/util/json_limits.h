// Bounded JSON reading: every JSON file anicoat reads (coating.json, parameter files,
// capture.json, journal lines, instrument files, glTF) goes through here, so that a hostile
// file cannot exhaust the stack with deep nesting or the memory with its size.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace anicoat {

// 64 levels: the deepest file anicoat writes nests 5; glTF scenes nest about 8.
inline constexpr int kMaxJsonDepth = 64;
// 256 MiB: a paper-grid full-set manifest is about 1 MB.
inline constexpr std::size_t kMaxJsonBytes = std::size_t(256) << 20;

// Throws FormatError "<what>: JSON nests deeper than N levels (at byte B)" when arrays/objects
// nest deeper than maxDepth. A linear scan that skips strings; it does not validate the rest.
void checkJsonDepth(std::string_view text, const std::string& what, int maxDepth = kMaxJsonDepth);

// checkJsonDepth, then nlohmann::json::parse; a parse error becomes FormatError naming `what`.
nlohmann::json parseJsonBounded(std::string_view text, const std::string& what, int maxDepth = kMaxJsonDepth);

// Reads a whole file (IoError naming it when missing, unreadable or over maxBytes).
std::string readFileBounded(const std::filesystem::path& path, std::size_t maxBytes = kMaxJsonBytes);

// readFileBounded + parseJsonBounded with `what` = the path.
nlohmann::json readJsonFile(const std::filesystem::path& path, int maxDepth = kMaxJsonDepth);

// "field 'grid.theta_h_deg[3]' must be a number, is string": the type-error message every
// hand-written JSON reader uses, naming the path to the value.
std::string jsonTypeMessage(const std::string& field, const char* expected, const nlohmann::json& value);

}  // namespace anicoat
