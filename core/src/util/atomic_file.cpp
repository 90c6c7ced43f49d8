#include "anicoat/core/util/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <random>

#include "anicoat/core/util/error.h"

namespace anicoat {

namespace fs = std::filesystem;

std::string uniqueTempSuffix() {
    // The random part keeps names unique across pid reuse and across threads of one process.
    static std::atomic<unsigned> counter{0};
    thread_local std::mt19937_64 rng{std::random_device{}() ^ (std::uint64_t(::getpid()) << 32)};
    char buf[64];
    std::snprintf(buf, sizeof buf, "%ld-%08llx%x", static_cast<long>(::getpid()),
                  static_cast<unsigned long long>(rng() & 0xffffffffu), counter++);
    return buf;
}

fs::path temporarySiblingOf(const fs::path& path) {
    return path.parent_path() / ("." + path.stem().string() + ".tmp-" + uniqueTempSuffix() + path.extension().string());
}

void syncFile(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(path.string() + ": cannot open to flush: " + std::strerror(errno));
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0) throw IoError(path.string() + ": cannot flush to disk: " + std::strerror(err));
}

void syncDirectory(const fs::path& dir) {
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
    }
}

namespace {

void renameIntoPlace(const fs::path& tmp, const fs::path& path) {
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        std::error_code ignore;
        fs::remove(tmp, ignore);
        throw IoError(path.string() + ": cannot move the written file into place: " + ec.message());
    }
    syncDirectory(path.parent_path());
}

}  // namespace

void writeFileAtomic(const fs::path& path, std::string_view bytes, WriteMode mode) {
    if (mode == WriteMode::Staged) {
        writeFileAtomicWith(
            path,
            [&](const fs::path& target) {
                std::FILE* f = std::fopen(target.c_str(), "wb");
                if (!f) throw IoError(path.string() + ": cannot create: " + std::strerror(errno));
                const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
                if (std::fclose(f) != 0 || !ok)
                    throw IoError(path.string() + ": write failed: " + std::strerror(errno));
            },
            mode);
        return;
    }
    // Temporaries of this name left by killed writers go first.
    removeStaleTemporaries(path.parent_path(), "." + path.stem().string() + ".tmp-");
    const fs::path tmp = temporarySiblingOf(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(path.string() + ": cannot create a file in its folder: " + std::strerror(errno));
    auto fail = [&](const char* what) {
        const std::string err = std::strerror(errno);
        ::close(fd);
        std::error_code ec;
        fs::remove(tmp, ec);
        throw IoError(path.string() + ": " + what + ": " + err);
    };
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail("write failed");
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) fail("cannot flush to disk");
    if (::close(fd) != 0) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw IoError(path.string() + ": close failed: " + std::strerror(errno));
    }
    renameIntoPlace(tmp, path);
}

void writeFileAtomicWith(const fs::path& path, const std::function<void(const fs::path&)>& writeTo, WriteMode mode) {
    if (mode == WriteMode::Staged) {
        try {
            writeTo(path);
        } catch (...) {
            std::error_code ec;
            fs::remove(path, ec);
            throw;
        }
        return;
    }
    const fs::path tmp = temporarySiblingOf(path);
    try {
        writeTo(tmp);
        syncFile(tmp);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
    renameIntoPlace(tmp, path);
}

void syncFileSystem(const fs::path& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) throw IoError(dir.string() + ": cannot open to flush it: " + std::strerror(errno));
    const int rc = ::syncfs(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0) throw IoError(dir.string() + ": cannot flush to disk: " + std::strerror(err));
}

bool exchangePaths(const fs::path& a, const fs::path& b) {
#if defined(SYS_renameat2)
    // 2 = RENAME_EXCHANGE (linux/fs.h); called through syscall() because glibc 2.36's wrapper
    // needs _GNU_SOURCE headers that differ between versions.
    if (::syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), 2u) == 0) return true;
    if (errno == EINVAL || errno == ENOSYS || errno == ENOTSUP) return false;
    throw IoError(b.string() + ": cannot exchange with " + a.string() + ": " + std::strerror(errno));
#else
    (void)a;
    (void)b;
    return false;
#endif
}

std::size_t removeStaleTemporaries(const fs::path& dir, const std::string& prefix) {
    std::size_t removed = 0;
    std::error_code ec;
    for (auto it = fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
        char* end = nullptr;
        const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
        if (pid <= 0 || end == nullptr || *end != '-') continue;
        if (pid == ::getpid()) continue;
        if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
        std::error_code rm;
        fs::remove_all(it->path(), rm);
        if (!rm) ++removed;
    }
    return removed;
}

}  // namespace anicoat
