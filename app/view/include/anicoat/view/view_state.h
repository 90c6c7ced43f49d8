// Viewer state that needs no window: the undo history of model edits, the recent-coatings list,
// and the image operations behind the split view and the ×3 difference. Tested headless.
#pragma once

#include <cstddef>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

// Undo and redo of model edits: the state before each edit, newest last, at most kMaxUndo of
// them; a new edit drops what could be redone (the usual linear history).
class EditHistory {
public:
    static constexpr std::size_t kMaxUndo = 256;

    void push(const AnisoModelParams& before);
    // The state before the last edit, removed from the history; nullopt when there is none.
    std::optional<AnisoModelParams> undo();
    // As undo(), and `current` becomes what redo() gives back.
    std::optional<AnisoModelParams> undo(const AnisoModelParams& current);
    // The state the last undo(current) left; `current` goes back on the undo side.
    std::optional<AnisoModelParams> redo(const AnisoModelParams& current);
    void clear() {
        m_before.clear();
        m_after.clear();
    }
    std::size_t size() const { return m_before.size(); }
    std::size_t redoSize() const { return m_after.size(); }
    bool empty() const { return m_before.empty(); }

private:
    std::deque<AnisoModelParams> m_before;
    std::deque<AnisoModelParams> m_after;
};

// Most recently opened coating folders first, without duplicates, at most kMaxRecent.
class RecentList {
public:
    static constexpr std::size_t kMaxRecent = 12;

    void add(const std::filesystem::path& dir);
    const std::vector<std::string>& items() const { return m_items; }
    // One path per line. load() ignores a missing file; save() is atomic and throws IoError.
    void load(const std::filesystem::path& file);
    void save(const std::filesystem::path& file) const;

private:
    std::vector<std::string> m_items;
};

// Where the recent list lives: $XDG_CONFIG_HOME/anicoat/recent-coatings.txt, else
// $HOME/.config/anicoat/...; empty when neither variable is set.
std::filesystem::path defaultRecentFile();

// |a − b| · 3 per channel (the paper's difference insets, Fig. 14). Throws ValueError when the
// shapes differ.
Image differenceX3(const Image& a, const Image& b);
// Resolution while the user drags (camera, light or a slider): llvmpipe's frame cost grows with
// the pixel count, so the view renders at a fraction of the window and is scaled up, then once
// at full size when the drag ends. The fraction adapts so that the whole frame meets `budgetMs`.
struct InteractiveResolution {
    static constexpr double kMinScale = 0.125;  // 1/8 of the window side: still shows the highlight's shape
    double budgetMs = 16.0;                     // the whole frame: edit, render, display and UI
    double scale = 1.0;                         // fraction of the window's width and height
    // Updates the scale from the last reduced frame: its render time (∝ pixel count ∝ scale²) and
    // the time of the rest of that frame (the edit, display, UI), which the scale does not change
    // and which comes off the budget first.
    void update(double lastRenderMs, double lastOtherMs = 0.0);
    int apply(int size) const;  // size · scale, at least 16
};

// Longitude segments of the sphere drawn during a drag at a render `height` pixels tall: one per
// ~4 pixels of height, a power of two in [16, 192]. llvmpipe's cost per triangle is high when
// triangles shrink to a pixel or two (its 2×2 quads and tile setup are then mostly waste), so a
// reduced frame with the full 192-segment sphere costs far more than its pixel count says.
int dragSphereSegments(int height);

// The false-colour difference: per pixel the relative luminance difference
// |Y(a) − Y(b)| / max(Y(a), Y(b)) (0 where both are black), mapped to viridis over [0, scale]
// (clamped above). Display values in [0, 1], not linear: the viewer shows and saves them as is.
inline constexpr double kRelativeDifferenceScale = 0.5;  // 50 %: the legend's top
Image relativeDifference(const Image& a, const Image& b, double scale = kRelativeDifferenceScale);
// The wipe view: columns [0, splitX) from `a`, the rest from `b` (same shape, else ValueError).
Image wipeCompose(const Image& a, const Image& b, int splitX);
// `left` and `right` next to each other (same height); ValueError when heights or channels differ.
Image sideBySide(const Image& left, const Image& right);

}  // namespace anicoat
