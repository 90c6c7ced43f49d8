// Atomic, durable file writes: the one implementation every writer of anicoat uses, so that a
// kill or a power cut leaves either the previous file or the complete new one, never a part.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace anicoat {

// A name unique to this process and call: "<pid>-<random>". The pid comes first so that
// removeStaleTemporaries() can tell a dead writer's leftovers from a live writer's.
std::string uniqueTempSuffix();

// The temporary sibling used for `path`: ".<name>.tmp-<pid>-<random><ext>" in the same folder
// (same file system, so the final rename is atomic). The extension stays last so that a tool
// which picks the format from the name still recognises a temporary left behind.
std::filesystem::path temporarySiblingOf(const std::filesystem::path& path);

// How a file is written. Durable: its own temporary, fsync, rename and folder fsync. Staged: for
// files inside a staging folder that is synced as a whole (syncFileSystem) and then moved into
// place in one rename (saveCoating): the folder is never taken for a result before that rename,
// so its files need neither a temporary nor an fsync each (2160 fsyncs cost tens of seconds).
enum class WriteMode { Durable, Staged };

// Writes `bytes` to a temporary sibling, fsyncs it, renames it over `path` and fsyncs the
// folder. On any failure the temporary is removed and IoError names `path`. Temporaries of the
// same name left by dead processes are removed first.
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes, WriteMode mode = WriteMode::Durable);

// The same for writers that need a file name (image libraries): `writeTo` writes the complete
// file at the temporary path it is given; then fsync, rename, folder fsync as above. Whatever
// `writeTo` throws propagates after the temporary is removed.
void writeFileAtomicWith(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp)>& writeTo,
                         WriteMode mode = WriteMode::Durable);

// fsyncs a file (by path); throws IoError naming it when that fails.
void syncFile(const std::filesystem::path& path);
// fsyncs a folder so that renames and creations inside it survive a power cut. Best effort:
// file systems that cannot sync a folder are not an error.
void syncDirectory(const std::filesystem::path& dir);

// Flushes everything written to the file system that holds `dir` (syncfs(2)): one call for a
// whole staging folder. Throws IoError naming `dir` when it cannot be opened or synced.
void syncFileSystem(const std::filesystem::path& dir);

// Exchanges two paths atomically (Linux renameat2 RENAME_EXCHANGE). False when the file system
// or kernel does not support it (the caller falls back to two renames); IoError otherwise.
bool exchangePaths(const std::filesystem::path& a, const std::filesystem::path& b);

// Removes entries of `dir` named "<prefix><pid>-..." whose pid is not a running process: the
// temporaries of killed writers. Returns how many were removed. Never throws.
std::size_t removeStaleTemporaries(const std::filesystem::path& dir, const std::string& prefix);

}  // namespace anicoat
