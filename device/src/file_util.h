// Small file helpers of the device layer: atomic text writes and durable appends.
#pragma once

#include <filesystem>
#include <string>

namespace anicoat::device::detail {

// Writes `text` atomically and durably (anicoat/core/util/atomic_file.h).
void writeFileAtomic(const std::filesystem::path& path, const std::string& text);
// Appends one line (a '\n' is added) and fsyncs, so that a killed process leaves at most a
// truncated last line behind.
void appendLineDurable(const std::filesystem::path& path, const std::string& line);
// fsyncs a directory so that a rename inside it survives a crash.
void syncDirectory(const std::filesystem::path& dir);

}  // namespace anicoat::device::detail
