#include "file_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/util/error.h"

namespace anicoat::device::detail {

void syncDirectory(const std::filesystem::path& dir) { anicoat::syncDirectory(dir); }

void writeFileAtomic(const std::filesystem::path& path, const std::string& text) {
    anicoat::writeFileAtomic(path, text);
}

void appendLineDurable(const std::filesystem::path& path, const std::string& line) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError("cannot open " + path.string() + ": " + std::strerror(errno));
    const std::string text = line + "\n";
    std::size_t done = 0;
    while (done < text.size()) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            const std::string err = std::strerror(errno);
            ::close(fd);
            throw IoError("cannot write " + path.string() + ": " + err);
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0)
        throw IoError("cannot flush " + path.string() + ": " + std::strerror(errno));
}

}  // namespace anicoat::device::detail
