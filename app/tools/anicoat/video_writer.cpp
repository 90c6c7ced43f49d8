#include "video_writer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include "anicoat/core/util/error.h"

extern char** environ;

namespace anicoat::cli {

namespace fs = std::filesystem;

namespace {

std::string lowerExt(const fs::path& p) {
    std::string e = p.extension().string();
    for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

std::string lastLine(const fs::path& log) {
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return last;
}

}  // namespace

SequenceFormat sequenceFormat(const fs::path& out) {
    const std::string e = lowerExt(out);
    if (e == ".mp4") return SequenceFormat::Mp4;
    if (e == ".webm") return SequenceFormat::Webm;
    if (e == ".webp") return SequenceFormat::Webp;
    if (e == ".png") {
        const std::string name = out.filename().string();
        const auto pc = name.find('%');
        if (pc != std::string::npos) {
            // Only one %d / %0Nd conversion: the name is passed to snprintf.
            std::size_t i = pc + 1;
            while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i;
            if (i >= name.size() || name[i] != 'd' || name.find('%', i) != std::string::npos || i - pc > 3)
                throw ValueError("--out: the frame pattern must hold one %d or %0Nd (got " + name + ")");
        }
        return SequenceFormat::Png;
    }
    throw ValueError("--out for a sweep must end in .mp4, .webm, .webp or .png (got " + out.string() + ")");
}

fs::path pngFrameName(const fs::path& out, int index) {
    const std::string name = out.filename().string();
    char buf[512];
    if (name.find('%') != std::string::npos) {
        std::snprintf(buf, sizeof buf, name.c_str(), index);
        return out.parent_path() / buf;
    }
    std::snprintf(buf, sizeof buf, "_%04d", index);
    return out.parent_path() / (out.stem().string() + buf + out.extension().string());
}

void VideoOptions::validate() const {
    if (!(fps >= 1.0 && fps <= 240.0)) throw ValueError("--fps must be in [1, 240]");
}

VideoWriter::VideoWriter(const fs::path& out, SequenceFormat format, int width, int height, VideoOptions o)
    : m_out(out), m_width(width), m_height(height) {
    o.validate();
    if (format == SequenceFormat::Png) throw InvariantError("VideoWriter: PNG sequences are written frame by frame");
    // H.264 in 4:2:0 needs even sizes.
    if (format == SequenceFormat::Mp4 && !o.lossless && (width % 2 || height % 2))
        throw ValueError(out.string() + ": an mp4 needs an even width and height (got " + std::to_string(width) + "x" +
                         std::to_string(height) + ")");
    if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
    m_tmp = out.string() + ".tmp";
    m_log = out.string() + ".ffmpeg.log";
    char fps[32];
    std::snprintf(fps, sizeof fps, "%g", o.fps);
    std::vector<std::string> args = {
        "ffmpeg",   "-nostdin", "-hide_banner", "-loglevel",
        "error",    "-y",       "-f",           "rawvideo",
        "-pix_fmt", "rgb24",    "-s",           std::to_string(width) + "x" + std::to_string(height),
        "-r",       fps,        "-i",           "-"};
    auto add = [&](std::initializer_list<const char*> a) {
        for (const char* s : a) args.emplace_back(s);
    };
    switch (format) {
        case SequenceFormat::Mp4:
            if (o.lossless) add({"-c:v", "libx264rgb", "-qp", "0", "-preset", "veryfast", "-pix_fmt", "rgb24"});
            else add({"-c:v", "libx264", "-crf", "18", "-preset", "veryfast", "-pix_fmt", "yuv420p"});
            add({"-movflags", "+faststart", "-f", "mp4"});
            break;
        case SequenceFormat::Webm:
            if (o.lossless) add({"-c:v", "libvpx-vp9", "-lossless", "1", "-pix_fmt", "gbrp"});
            else add({"-c:v", "libvpx-vp9", "-crf", "30", "-b:v", "0", "-pix_fmt", "yuv420p"});
            add({"-deadline", "realtime", "-cpu-used", "8", "-row-mt", "1", "-f", "webm"});
            break;
        case SequenceFormat::Webp:
            add({"-c:v", "libwebp_anim", "-loop", "0"});
            if (o.lossless) add({"-lossless", "1"});
            else add({"-quality", "85"});
            add({"-f", "webp"});
            break;
        case SequenceFormat::Png: break;
    }
    args.push_back(m_tmp.string());

    int fds[2];
    if (::pipe(fds) != 0) throw IoError(out.string() + ": cannot create a pipe to ffmpeg");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    posix_spawn_file_actions_addopen(&fa, 1, m_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = -1;
    const int rc = posix_spawnp(&pid, "ffmpeg", &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[0]);
    if (rc != 0) {
        ::close(fds[1]);
        throw IoError(out.string() + ": cannot run ffmpeg (install it with scripts/install-deps.sh)");
    }
    m_pid = pid;
    m_pipe = ::fdopen(fds[1], "wb");
    if (!m_pipe) {
        ::close(fds[1]);
        abort();
        throw IoError(out.string() + ": cannot open the pipe to ffmpeg");
    }
}

VideoWriter::~VideoWriter() {
    if (m_pid > 0) abort();
}

void VideoWriter::abort() {
    if (m_pipe) std::fclose(m_pipe);
    m_pipe = nullptr;
    if (m_pid > 0) {
        ::kill(m_pid, SIGTERM);
        int st = 0;
        ::waitpid(m_pid, &st, 0);
    }
    m_pid = -1;
    std::error_code ec;
    fs::remove(m_tmp, ec);
    fs::remove(m_log, ec);
}

void VideoWriter::addFrame(const Image& d) {
    if (d.width() != m_width || d.height() != m_height || d.channels() < 3)
        throw InvariantError("VideoWriter: frame size differs from the video's");
    std::vector<unsigned char> row(static_cast<std::size_t>(m_width) * 3 * m_height);
    std::size_t k = 0;
    for (int y = 0; y < m_height; ++y)
        for (int x = 0; x < m_width; ++x)
            for (int c = 0; c < 3; ++c) {
                // The same quantization as writePng8 (round to nearest of the clamped value).
                float v = d.at(x, y, c);
                v = v != v ? 0.0f : std::clamp(v, 0.0f, 1.0f);
                row[k++] = static_cast<unsigned char>(v * 255.0f + 0.5f);
            }
    signal(SIGPIPE, SIG_IGN);
    if (std::fwrite(row.data(), 1, row.size(), m_pipe) != row.size()) {
        const std::string why = lastLine(m_log);
        abort();
        throw IoError(m_out.string() + ": ffmpeg stopped taking frames" + (why.empty() ? "" : " (" + why + ")"));
    }
    ++m_frames;
}

void VideoWriter::finish() {
    std::fclose(m_pipe);
    m_pipe = nullptr;
    int st = 0;
    ::waitpid(m_pid, &st, 0);
    m_pid = -1;
    const std::string why = lastLine(m_log);
    std::error_code ec;
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        fs::remove(m_tmp, ec);
        fs::remove(m_log, ec);
        throw IoError(m_out.string() + ": ffmpeg failed" + (why.empty() ? "" : ": " + why));
    }
    fs::remove(m_log, ec);
    fs::rename(m_tmp, m_out, ec);
    if (ec) throw IoError(m_out.string() + ": cannot rename into place (" + ec.message() + ")");
}

}  // namespace anicoat::cli
