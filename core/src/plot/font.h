// Text through FreeType (core/src/plot/font_freetype.cpp is the only file that includes it): DejaVu
// Sans from Debian's fonts-dejavu-core, for the plots' titles, labels and ticks. Internal to core.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace anicoat::font {

// True when the face could be loaded ($ANICOAT_FONT, else
// /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf). Loaded once, thread-safe.
bool available();
std::string facePath();

// Horizontal advance of the text in pixels at `pixelSize` (the em size).
int advance(std::u32string_view text, int pixelSize);

// Draws anti-aliased text with its pen starting at penX on the baseline; plot(x, y, coverage)
// receives every covered pixel, coverage in (0, 1].
void draw(std::u32string_view text, int pixelSize, int penX, int baselineY,
          const std::function<void(int, int, float)>& plot);

// The cap height (height of 'H') at `pixelSize`, in pixels.
double capHeight(int pixelSize);

}  // namespace anicoat::font
