// The only file that includes FreeType (font.h).
#include "font.h"

#include <cmath>
#include <cstdlib>
#include <mutex>

#include <ft2build.h>
#include FT_FREETYPE_H

namespace anicoat::font {

namespace {

struct Face {
    FT_Library lib = nullptr;
    FT_Face face = nullptr;
    std::string path;
    std::mutex mutex;  // FreeType faces are not thread-safe
    Face() {
        const char* env = std::getenv("ANICOAT_FONT");
        path = env && *env ? env : "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
        if (FT_Init_FreeType(&lib) != 0) {
            lib = nullptr;
            return;
        }
        if (FT_New_Face(lib, path.c_str(), 0, &face) != 0) face = nullptr;
    }
    ~Face() {
        if (face) FT_Done_Face(face);
        if (lib) FT_Done_FreeType(lib);
    }
};

Face& instance() {
    static Face f;
    return f;
}

}  // namespace

bool available() { return instance().face != nullptr; }
std::string facePath() { return instance().path; }

namespace {

// The pen walk that measuring and drawing share: kerning between neighbours, then one glyph load
// (with `loadFlags`); onGlyph(pen) sees the loaded glyph at the pen position (1/64 px).
template <class OnGlyph>
long walkGlyphs(Face& f, std::u32string_view text, long pen, FT_Int32 loadFlags, OnGlyph&& onGlyph) {
    FT_UInt prev = 0;
    for (char32_t cp : text) {
        const FT_UInt gi = FT_Get_Char_Index(f.face, cp);
        if (prev && gi && FT_HAS_KERNING(f.face)) {
            FT_Vector k;
            FT_Get_Kerning(f.face, prev, gi, FT_KERNING_DEFAULT, &k);
            pen += k.x;
        }
        prev = gi;
        if (FT_Load_Glyph(f.face, gi, loadFlags) != 0) continue;
        onGlyph(pen);
        pen += f.face->glyph->advance.x;
    }
    return pen;
}

}  // namespace

int advance(std::u32string_view text, int pixelSize) {
    Face& f = instance();
    if (!f.face) return 0;
    std::lock_guard<std::mutex> lock(f.mutex);
    FT_Set_Pixel_Sizes(f.face, 0, static_cast<FT_UInt>(pixelSize));
    const long pen = walkGlyphs(f, text, 0, FT_LOAD_DEFAULT, [](long) {});
    return static_cast<int>(std::lround(pen / 64.0));
}

void draw(std::u32string_view text, int pixelSize, int penX, int baselineY,
          const std::function<void(int, int, float)>& plot) {
    Face& f = instance();
    if (!f.face) return;
    std::lock_guard<std::mutex> lock(f.mutex);
    FT_Set_Pixel_Sizes(f.face, 0, static_cast<FT_UInt>(pixelSize));
    walkGlyphs(f, text, static_cast<long>(penX) * 64, FT_LOAD_RENDER, [&](long pen) {
        const FT_GlyphSlot g = f.face->glyph;
        const FT_Bitmap& bm = g->bitmap;
        const int x0 = static_cast<int>(std::lround(pen / 64.0)) + g->bitmap_left, y0 = baselineY - g->bitmap_top;
        for (unsigned row = 0; row < bm.rows; ++row)
            for (unsigned col = 0; col < bm.width; ++col) {
                const unsigned char a = bm.buffer[row * static_cast<unsigned>(std::abs(bm.pitch)) + col];
                if (a) plot(x0 + static_cast<int>(col), y0 + static_cast<int>(row), a / 255.0f);
            }
    });
}

double capHeight(int pixelSize) {
    Face& f = instance();
    if (!f.face) return 0.0;
    std::lock_guard<std::mutex> lock(f.mutex);
    FT_Set_Pixel_Sizes(f.face, 0, static_cast<FT_UInt>(pixelSize));
    if (FT_Load_Char(f.face, 'H', FT_LOAD_DEFAULT) != 0) return 0.73 * pixelSize;
    return f.face->glyph->metrics.horiBearingY / 64.0;
}

}  // namespace anicoat::font
