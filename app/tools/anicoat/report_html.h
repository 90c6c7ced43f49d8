// The demo's report: one self-contained index.html (no scripts, no network) that lists every
// figure with the command that reproduces it, and the validation tables.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace anicoat::cli {

struct ReportFigure {
    std::string file;  // relative to the report folder
    std::string title;
    std::string caption;
    std::vector<std::string> commands;  // shell lines that reproduce it
};

// Videos shown side by side (looping, muted, with controls), e.g. a turntable, or before | after.
struct ReportVideos {
    std::vector<std::string> files;   // relative to the report folder (.webm / .mp4)
    std::vector<std::string> labels;  // one per video, shown above it
    std::string title;
    std::string caption;
    std::vector<std::string> commands;
};

struct ReportTable {
    std::string title;
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::string note;
};

class HtmlReport {
public:
    explicit HtmlReport(std::string title) : m_title(std::move(title)) {}
    void section(const std::string& title, const std::string& introHtml);
    void paragraph(const std::string& html);
    void figure(const ReportFigure& f);
    void videos(const ReportVideos& v);
    void table(const ReportTable& t);
    void commandBlock(const std::string& title, const std::vector<std::string>& lines);

    // Every figure and video file the report refers to, in order.
    const std::vector<std::string>& figureFiles() const { return m_files; }
    // Writes <dir>/index.html atomically.
    void write(const std::filesystem::path& dir) const;

    static std::string escape(const std::string& s);

private:
    std::string m_title;
    std::string m_body;
    std::string m_toc;
    std::vector<std::string> m_files;
    int m_sections = 0;
};

}  // namespace anicoat::cli
