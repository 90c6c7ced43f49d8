// Sweep output: a video through the ffmpeg program (scripts/install-deps.sh installs Debian's),
// or a numbered PNG sequence. One writer per sequence; frames are display-referred RGB in [0, 1].
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "anicoat/core/dataset/image.h"

namespace anicoat::cli {

enum class SequenceFormat { Mp4, Webm, Webp, Png };

// From --out: .mp4, .webm, .webp, or a .png name. A PNG name with a printf pattern
// (frame_%04d.png) numbers frames with it; without one, NAME_0000.png … as before. Throws
// ValueError for other extensions or a bad pattern.
SequenceFormat sequenceFormat(const std::filesystem::path& out);
std::filesystem::path pngFrameName(const std::filesystem::path& out, int index);

struct VideoOptions {
    double fps = 24.0;
    // Lossless encodings (mp4: libx264rgb -qp 0, webm: VP9 -lossless 1 in GBR, webp: -lossless 1):
    // every frame decodes to exactly the PNG it came from.
    bool lossless = false;
    void validate() const;
};

// Writes frames to ffmpeg's stdin (rawvideo rgb24) and encodes into a temporary file next to
// `out`, renamed into place by finish(). Throws IoError naming the file (ffmpeg missing, a
// failed encode with the last line of ffmpeg's log).
class VideoWriter {
public:
    VideoWriter(const std::filesystem::path& out, SequenceFormat format, int width, int height, VideoOptions options);
    ~VideoWriter();
    VideoWriter(const VideoWriter&) = delete;
    VideoWriter& operator=(const VideoWriter&) = delete;
    void addFrame(const Image& display);
    void finish();
    int frames() const { return m_frames; }

private:
    void abort();
    std::filesystem::path m_out, m_tmp, m_log;
    int m_width, m_height, m_frames = 0;
    int m_pid = -1;
    std::FILE* m_pipe = nullptr;
};

}  // namespace anicoat::cli
