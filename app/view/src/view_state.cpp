#include "anicoat/view/view_state.h"

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/plot/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "anicoat/core/util/error.h"

namespace anicoat {

void EditHistory::push(const AnisoModelParams& before) {
    m_before.push_back(before);
    while (m_before.size() > kMaxUndo) m_before.pop_front();
    m_after.clear();
}

std::optional<AnisoModelParams> EditHistory::undo(const AnisoModelParams& current) {
    auto p = undo();
    if (p) m_after.push_back(current);
    return p;
}

std::optional<AnisoModelParams> EditHistory::redo(const AnisoModelParams& current) {
    if (m_after.empty()) return std::nullopt;
    AnisoModelParams p = m_after.back();
    m_after.pop_back();
    m_before.push_back(current);
    return p;
}

std::optional<AnisoModelParams> EditHistory::undo() {
    if (m_before.empty()) return std::nullopt;
    AnisoModelParams p = m_before.back();
    m_before.pop_back();
    return p;
}

void RecentList::add(const std::filesystem::path& dir) {
    std::error_code ec;
    auto abs = std::filesystem::absolute(dir, ec);
    const std::string s = (ec ? dir : abs).lexically_normal().string();
    m_items.erase(std::remove(m_items.begin(), m_items.end(), s), m_items.end());
    m_items.insert(m_items.begin(), s);
    if (m_items.size() > kMaxRecent) m_items.resize(kMaxRecent);
}

void RecentList::load(const std::filesystem::path& file) {
    std::ifstream f(file);
    if (!f) return;
    std::vector<std::string> lines;
    for (std::string line; std::getline(f, line);)
        if (!line.empty()) lines.push_back(line);
    m_items.clear();
    for (auto it = lines.rbegin(); it != lines.rend(); ++it) add(*it);
}

void RecentList::save(const std::filesystem::path& file) const {
    std::error_code ec;
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
    std::string text;
    for (const auto& s : m_items) text += s + '\n';
    writeFileAtomic(file, text);
}

std::filesystem::path defaultRecentFile() {
    if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x)
        return std::filesystem::path(x) / "anicoat" / "recent-coatings.txt";
    if (const char* h = std::getenv("HOME"); h && *h)
        return std::filesystem::path(h) / ".config" / "anicoat" / "recent-coatings.txt";
    return {};
}

void InteractiveResolution::update(double lastRenderMs, double lastOtherMs) {
    if (!(lastRenderMs > 0.0) || !std::isfinite(lastRenderMs)) return;
    if (!(lastOtherMs >= 0.0) || !std::isfinite(lastOtherMs)) lastOtherMs = 0.0;
    // Render time ∝ pixels ∝ scale²; 0.9: aim a little under the budget so noise does not
    // push every other frame over it. What the rest of the frame takes is not scaled; at least
    // a tenth of the budget stays for the render.
    const double renderBudget = std::max(0.9 * budgetMs - lastOtherMs, 0.1 * budgetMs);
    const double next = scale * std::sqrt(renderBudget / lastRenderMs);
    // Move at most ×2 per frame so a single slow frame does not collapse the resolution.
    scale = std::clamp(std::clamp(next, scale * 0.5, scale * 2.0), kMinScale, 1.0);
}

int InteractiveResolution::apply(int size) const { return std::max(16, static_cast<int>(std::lround(size * scale))); }

int dragSphereSegments(int height) {
    int n = 16;
    while (n < height / 4 && n < 192) n *= 2;
    return std::min(n, 192);
}

Image differenceX3(const Image& a, const Image& b) {
    if (!a.sameShape(b)) throw ValueError("difference: images differ in shape");
    Image out(a.width(), a.height(), a.channels());
    for (std::size_t i = 0; i < a.values().size(); ++i)
        out.values()[i] = 3.0f * std::fabs(a.values()[i] - b.values()[i]);
    return out;
}

Image relativeDifference(const Image& a, const Image& b, double scale) {
    if (!a.sameShape(b) || a.channels() < 3) throw ValueError("difference view: the two modes differ in size");
    Image out(a.width(), a.height(), 3);
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const double ya = luminance709(a.at(x, y, 0), a.at(x, y, 1), a.at(x, y, 2));
            const double yb = luminance709(b.at(x, y, 0), b.at(x, y, 1), b.at(x, y, 2));
            const double m = std::max(ya, yb);
            const double d = m > 0.0 ? std::fabs(ya - yb) / m : 0.0;
            const plot::Rgb c = plot::mapColor(plot::ColorMap::Viridis, d / scale);
            out.at(x, y, 0) = c.r;
            out.at(x, y, 1) = c.g;
            out.at(x, y, 2) = c.b;
        }
    return out;
}

Image wipeCompose(const Image& a, const Image& b, int splitX) {
    if (!a.sameShape(b)) throw ValueError("wipe view: the two modes differ in size");
    Image out = a;
    for (int y = 0; y < out.height(); ++y)
        for (int x = std::max(splitX, 0); x < out.width(); ++x)
            for (int c = 0; c < out.channels(); ++c) out.at(x, y, c) = b.at(x, y, c);
    return out;
}

Image sideBySide(const Image& left, const Image& right) {
    if (left.height() != right.height() || left.channels() != right.channels())
        throw ValueError("split view: halves differ in height or channels");
    Image out(left.width() + right.width(), left.height(), left.channels());
    for (int y = 0; y < out.height(); ++y)
        for (int c = 0; c < out.channels(); ++c) {
            for (int x = 0; x < left.width(); ++x) out.at(x, y, c) = left.at(x, y, c);
            for (int x = 0; x < right.width(); ++x) out.at(left.width() + x, y, c) = right.at(x, y, c);
        }
    return out;
}

}  // namespace anicoat
