#include "report_html.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/util/error.h"

namespace anicoat::cli {

namespace fs = std::filesystem;

std::string HtmlReport::escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            default: o += c;
        }
    }
    return o;
}

void HtmlReport::section(const std::string& title, const std::string& introHtml) {
    const std::string id = "s" + std::to_string(++m_sections);
    m_toc += "<li><a href=\"#" + id + "\">" + escape(title) + "</a></li>\n";
    m_body += "<h2 id=\"" + id + "\">" + escape(title) + "</h2>\n";
    if (!introHtml.empty()) m_body += "<p>" + introHtml + "</p>\n";
}

void HtmlReport::paragraph(const std::string& html) { m_body += "<p>" + html + "</p>\n"; }

void HtmlReport::figure(const ReportFigure& f) {
    m_files.push_back(f.file);
    m_body += "<figure>\n<a href=\"" + escape(f.file) + "\"><img src=\"" + escape(f.file) + "\" alt=\"" +
              escape(f.title) + "\"></a>\n<figcaption><b>" + escape(f.title) + ".</b> " + f.caption;
    if (!f.commands.empty()) {
        m_body += "<details><summary>reproduce</summary><pre>";
        for (const std::string& c : f.commands) m_body += escape(c) + "\n";
        m_body += "</pre></details>";
    }
    m_body += "</figcaption>\n</figure>\n";
}

void HtmlReport::videos(const ReportVideos& v) {
    m_body += "<figure>\n<div class=\"videos\">";
    for (std::size_t i = 0; i < v.files.size(); ++i) {
        m_files.push_back(v.files[i]);
        const std::string label = i < v.labels.size() ? v.labels[i] : "";
        const std::string ext = fs::path(v.files[i]).extension().string();
        m_body += "<div><div class=\"vlabel\">" + escape(label) +
                  "</div><video controls loop muted autoplay playsinline preload=\"auto\"><source src=\"" +
                  escape(v.files[i]) + "\" type=\"video/" + (ext == ".mp4" ? "mp4" : "webm") + "\"></video></div>";
    }
    m_body += "</div>\n<figcaption><b>" + escape(v.title) + ".</b> " + v.caption;
    if (!v.commands.empty()) {
        m_body += "<details><summary>reproduce</summary><pre>";
        for (const std::string& c : v.commands) m_body += escape(c) + "\n";
        m_body += "</pre></details>";
    }
    m_body += "</figcaption>\n</figure>\n";
}

void HtmlReport::table(const ReportTable& t) {
    m_body += "<h3>" + escape(t.title) + "</h3>\n<table>\n<tr>";
    for (const std::string& h : t.header) m_body += "<th>" + escape(h) + "</th>";
    m_body += "</tr>\n";
    for (const auto& row : t.rows) {
        m_body += "<tr>";
        for (const std::string& c : row) m_body += "<td>" + escape(c) + "</td>";
        m_body += "</tr>\n";
    }
    m_body += "</table>\n";
    if (!t.note.empty()) m_body += "<p class=\"note\">" + t.note + "</p>\n";
}

void HtmlReport::commandBlock(const std::string& title, const std::vector<std::string>& lines) {
    m_body += "<h3>" + escape(title) + "</h3>\n<pre>";
    for (const std::string& l : lines) m_body += escape(l) + "\n";
    m_body += "</pre>\n";
}

void HtmlReport::write(const fs::path& dir) const {
    const fs::path path = dir / "index.html";
    {
        std::ostringstream out;
        out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" << escape(m_title)
            << "</title>\n<style>\n"
               "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 "
               "1em;color:#222;background:#fafafa}\n"
               "figure{margin:1.5em 0;padding:.5em;background:#fff;border:1px solid #ddd}\n"
               "figure img{max-width:100%;image-rendering:auto}\n"
               "figcaption{font-size:.9em;margin-top:.4em}\n"
               ".videos{display:flex;flex-wrap:wrap;gap:12px}\n"
               ".videos video{display:block;max-width:100%}\n"
               ".vlabel{font-weight:bold;font-size:.9em;margin-bottom:.2em}\n"
               "table{border-collapse:collapse;margin:.5em 0;font-size:.85em;background:#fff}\n"
               "td,th{border:1px solid #bbb;padding:.2em .5em;text-align:right}\n"
               "th{background:#eee}\n"
               "pre{background:#f0f0f0;padding:.5em;overflow-x:auto;font-size:.8em}\n"
               ".note{font-size:.85em;color:#444}\n"
               "</style></head><body>\n<h1>"
            << escape(m_title) << "</h1>\n<ol>\n"
            << m_toc << "</ol>\n"
            << m_body << "</body></html>\n";
        writeFileAtomic(path, out.str());
    }
}

}  // namespace anicoat::cli
