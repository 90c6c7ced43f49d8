#include "anicoat/core/plot/plot.h"

#include "font.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"

namespace anicoat::plot {

namespace {

struct Glyph {
    char32_t codepoint;
    std::uint8_t rows[7];
};

// 5x7 glyphs: code point, then 7 rows, bit 4 = leftmost column.
constexpr Glyph kGlyphs[] = {
    {32, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}},  {33, {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}},
    {34, {0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00}},  {35, {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}},
    {36, {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04}},  {37, {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {38, {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D}},  {39, {0x04, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00}},
    {40, {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},  {41, {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {42, {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}},  {43, {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {44, {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},  {45, {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {46, {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},  {47, {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {48, {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},  {49, {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {50, {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},  {51, {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {52, {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},  {53, {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {54, {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},  {55, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {56, {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},  {57, {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {58, {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},  {59, {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}},
    {60, {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}},  {61, {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {62, {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},  {63, {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}},
    {64, {0x0E, 0x11, 0x01, 0x0D, 0x15, 0x15, 0x0E}},  {65, {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {66, {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},  {67, {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {68, {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},  {69, {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {70, {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},  {71, {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {72, {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},  {73, {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {74, {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},  {75, {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {76, {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},  {77, {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {78, {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},  {79, {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {80, {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},  {81, {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {82, {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},  {83, {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {84, {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},  {85, {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {86, {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},  {87, {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {88, {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},  {89, {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04}},
    {90, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},  {91, {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}},
    {92, {0x00, 0x10, 0x08, 0x04, 0x02, 0x01, 0x00}},  {93, {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}},
    {94, {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00}},  {95, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {96, {0x08, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00}},  {97, {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}},
    {98, {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}},  {99, {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}},
    {100, {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}}, {101, {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}},
    {102, {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}}, {103, {0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x0E}},
    {104, {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}}, {105, {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}},
    {106, {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C}}, {107, {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}},
    {108, {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {109, {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}},
    {110, {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}}, {111, {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}},
    {112, {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}}, {113, {0x00, 0x00, 0x0D, 0x13, 0x0F, 0x01, 0x01}},
    {114, {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}}, {115, {0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E}},
    {116, {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}}, {117, {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}},
    {118, {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}}, {119, {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}},
    {120, {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}}, {121, {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}},
    {122, {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}}, {123, {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02}},
    {124, {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}}, {125, {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08}},
    {126, {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00}}, {952, {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x0E}},
    {966, {0x04, 0x0E, 0x15, 0x15, 0x15, 0x0E, 0x04}}, {176, {0x0C, 0x12, 0x12, 0x0C, 0x00, 0x00, 0x00}},
    {963, {0x00, 0x00, 0x0F, 0x12, 0x11, 0x11, 0x0E}}, {956, {0x00, 0x11, 0x11, 0x11, 0x19, 0x16, 0x10}},
    {961, {0x00, 0x00, 0x0E, 0x11, 0x11, 0x1E, 0x10}}, {916, {0x00, 0x04, 0x0A, 0x0A, 0x11, 0x11, 0x1F}},
    {183, {0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00}}, {177, {0x04, 0x04, 0x1F, 0x04, 0x04, 0x00, 0x1F}},
    {178, {0x0C, 0x02, 0x04, 0x0E, 0x00, 0x00, 0x00}}, {8722, {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
};

constexpr int kGlyphW = 5, kGlyphH = 7, kCellW = 6, kCellH = 9;

const Glyph& findGlyph(char32_t cp) {
    for (const Glyph& g : kGlyphs)
        if (g.codepoint == cp) return g;
    for (const Glyph& g : kGlyphs)
        if (g.codepoint == U'?') return g;
    return kGlyphs[0];
}

// Decodes UTF-8; malformed bytes become U+FFFD (drawn as '?').
std::u32string decodeUtf8(std::string_view s) {
    std::u32string out;
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
        if (len == 0 || i + std::size_t(len) > s.size()) {
            out.push_back(0xFFFD);
            ++i;
            continue;
        }
        char32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
        for (int k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + std::size_t(k)]) & 0x3F);
        out.push_back(cp);
        i += std::size_t(len);
    }
    return out;
}

Rgb lerp(Rgb a, Rgb b, float t) { return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t}; }

Rgb sampleAnchors(const Rgb* anchors, int n, double t) {
    t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
    const double x = t * (n - 1);
    const int i = std::min(n - 2, int(x));
    return lerp(anchors[i], anchors[i + 1], float(x - i));
}

}  // namespace

Rgb seriesColor(std::size_t index) {
    static constexpr Rgb k[] = {{0.122f, 0.467f, 0.706f}, {1.0f, 0.498f, 0.055f},   {0.173f, 0.627f, 0.173f},
                                {0.839f, 0.153f, 0.157f}, {0.580f, 0.404f, 0.741f}, {0.549f, 0.337f, 0.294f},
                                {0.890f, 0.467f, 0.761f}, {0.498f, 0.498f, 0.498f}, {0.737f, 0.741f, 0.133f},
                                {0.090f, 0.745f, 0.812f}};
    return k[index % 10];
}

Rgb mapColor(ColorMap map, double t) {
    // Viridis (van der Walt & Smith, matplotlib 2015) at nine evenly spaced anchors.
    static constexpr Rgb viridis[] = {{0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
                                      {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
                                      {0.135f, 0.659f, 0.518f}, {0.267f, 0.749f, 0.441f}, {0.478f, 0.821f, 0.318f},
                                      {0.741f, 0.873f, 0.150f}, {0.993f, 0.906f, 0.144f}};
    // Blue – near-white – red, symmetric about t = 0.5 (after Moreland 2009's cool-warm ends).
    static constexpr Rgb diverging[] = {{0.230f, 0.299f, 0.754f},
                                        {0.552f, 0.690f, 0.996f},
                                        {0.970f, 0.970f, 0.970f},
                                        {0.957f, 0.604f, 0.482f},
                                        {0.706f, 0.016f, 0.150f}};
    if (map == ColorMap::Diverging) return sampleAnchors(diverging, 5, t);
    return sampleAnchors(viridis, 11, t);
}

// U+0303 COMBINING TILDE: drawn over the previous glyph (ρ̃), takes no width.
constexpr char32_t kCombiningTilde = 0x0303;

namespace {
int emPixels(int scale) { return 10 * std::max(1, scale); }
bool useSans(Face face) { return face == Face::Sans && font::available(); }
}  // namespace

bool sansAvailable() { return font::available(); }

int textWidth(std::string_view utf8, int scale, Face face) {
    if (useSans(face)) return font::advance(decodeUtf8(utf8), emPixels(scale));
    std::size_t n = 0;
    for (char32_t cp : decodeUtf8(utf8)) n += cp != kCombiningTilde;
    return n == 0 ? 0 : int(n) * kCellW * scale - scale;
}

int textHeight(int scale) { return kGlyphH * scale; }

Canvas::Canvas(int width, int height, Rgb background) : m_image(std::max(1, width), std::max(1, height), 3) {
    fillRect(0, 0, width, height, background);
}

void Canvas::pixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width() || y >= height()) return;
    m_image.at(x, y, 0) = c.r;
    m_image.at(x, y, 1) = c.g;
    m_image.at(x, y, 2) = c.b;
}

void Canvas::fillRect(int x, int y, int w, int h, Rgb c) {
    const int x0 = std::max(0, x), y0 = std::max(0, y);
    const int x1 = std::min(width(), x + w), y1 = std::min(height(), y + h);
    for (int yy = y0; yy < y1; ++yy)
        for (int xx = x0; xx < x1; ++xx) pixel(xx, yy, c);
}

void Canvas::rect(int x, int y, int w, int h, Rgb c) {
    fillRect(x, y, w, 1, c);
    fillRect(x, y + h - 1, w, 1, c);
    fillRect(x, y, 1, h, c);
    fillRect(x + w - 1, y, 1, h, c);
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, int thickness) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, int(std::ceil(len * 2)));
    const double r = 0.5 * thickness;
    for (int s = 0; s <= steps; ++s) {
        const double t = double(s) / steps;
        const double x = x0 + (x1 - x0) * t, y = y0 + (y1 - y0) * t;
        if (thickness <= 1) {
            pixel(int(std::lround(x)), int(std::lround(y)), c);
        } else {
            for (int yy = int(std::floor(y - r)); yy <= int(std::ceil(y + r)); ++yy)
                for (int xx = int(std::floor(x - r)); xx <= int(std::ceil(x + r)); ++xx)
                    if ((xx - x) * (xx - x) + (yy - y) * (yy - y) <= r * r) pixel(xx, yy, c);
        }
    }
}

void Canvas::disc(double cx, double cy, double radius, Rgb c) {
    for (int y = int(std::floor(cy - radius)); y <= int(std::ceil(cy + radius)); ++y)
        for (int x = int(std::floor(cx - radius)); x <= int(std::ceil(cx + radius)); ++x)
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= radius * radius) pixel(x, y, c);
}

void Canvas::blend(int x, int y, Rgb c, float a) {
    if (x < 0 || y < 0 || x >= width() || y >= height()) return;
    float* p = &m_image.at(x, y, 0);
    p[0] = c.r * a + p[0] * (1.0f - a);
    p[1] = c.g * a + p[1] * (1.0f - a);
    p[2] = c.b * a + p[2] * (1.0f - a);
}

void Canvas::text(int x, int y, std::string_view utf8, Rgb c, int scale, Align align) {
    scale = std::max(1, scale);
    const int w = textWidth(utf8, scale, m_face);
    if (align == Align::Center) x -= w / 2;
    if (align == Align::Right) x -= w;
    if (useSans(m_face)) {
        // The cap height sits on the layout's 7 px × scale, so both faces lay out alike.
        const int em = emPixels(scale);
        const int baseline = y + static_cast<int>(std::lround(font::capHeight(em)));
        font::draw(decodeUtf8(utf8), em, x, baseline, [&](int px, int py, float a) { blend(px, py, c, a); });
        return;
    }
    int pen = x;
    for (char32_t cp : decodeUtf8(utf8)) {
        if (cp == kCombiningTilde) {  // a 4-px wave two rows above the previous glyph
            const int gx = pen - kCellW * scale, gy = y - 2 * scale;
            fillRect(gx + 1 * scale, gy + scale, scale, scale, c);
            fillRect(gx + 2 * scale, gy, scale, scale, c);
            fillRect(gx + 3 * scale, gy + scale, scale, scale, c);
            fillRect(gx + 4 * scale, gy, scale, scale, c);
            continue;
        }
        const Glyph& g = findGlyph(cp);
        for (int row = 0; row < kGlyphH; ++row)
            for (int col = 0; col < kGlyphW; ++col)
                if (g.rows[row] & (1u << (kGlyphW - 1 - col)))
                    fillRect(pen + col * scale, y + row * scale, scale, scale, c);
        pen += kCellW * scale;
    }
}

void Canvas::textVertical(int cx, int cy, std::string_view utf8, Rgb c, int scale) {
    // 2 rows of headroom for a combining tilde.
    // and 4 below for descenders.
    const int w = std::max(1, textWidth(utf8, scale, m_face)), h = textHeight(scale) + 6 * scale;
    Canvas tmp(w, h, kWhite);
    tmp.setFace(m_face);
    // Draw into a mask: black text on white, then blend it in rotated with its coverage.
    tmp.text(0, 2 * scale, utf8, kBlack, scale);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float a = 1.0f - tmp.m_image.at(x, y, 0);
            if (a > 0.0f) blend(cx - h / 2 + y, cy + w / 2 - x, c, a);
        }
}

void Canvas::blit(const Image& src, int x, int y) {
    for (int yy = 0; yy < src.height(); ++yy)
        for (int xx = 0; xx < src.width(); ++xx) {
            const int c0 = src.channels();
            const float r = src.at(xx, yy, 0);
            const float g = c0 > 1 ? src.at(xx, yy, 1) : r;
            const float b = c0 > 2 ? src.at(xx, yy, 2) : r;
            pixel(x + xx, y + yy, {r, g, b});
        }
}

std::vector<double> niceTicks(double lo, double hi, int target) {
    std::vector<double> ticks;
    if (!std::isfinite(lo) || !std::isfinite(hi)) return ticks;
    if (hi < lo) std::swap(lo, hi);
    if (hi - lo <= 0) {
        ticks.push_back(lo);
        return ticks;
    }
    const double raw = (hi - lo) / std::max(1, target);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    const double first = std::ceil(lo / step - 1e-9) * step;
    for (double t = first; t <= hi + step * 1e-9; t += step) ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
    return ticks;
}

std::string formatTick(double value, double step) {
    char buf[64];
    const double a = std::abs(value);
    if (a != 0 && (a >= 1e5 || a < 1e-3)) {
        std::snprintf(buf, sizeof buf, "%.3g", value);
        return buf;
    }
    int decimals = 0;
    if (step > 0 && step < 1) decimals = std::min(6, int(std::ceil(-std::log10(step) - 1e-9)));
    if (step > 0 && std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6)
        ++decimals;  // 2.5 × 10^k steps
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
    return buf;
}

namespace {

struct Frame {
    int x0, y0, x1, y1;  // plot area in pixels, inclusive-exclusive
};

void drawTitle(Canvas& cv, const std::string& title) {
    if (!title.empty()) cv.text(cv.width() / 2, 6, title, kBlack, 2, Align::Center);
}

}  // namespace

HeatMap anisoSliceHeatMap(const AngularGrid& grid, std::vector<double> values, std::string title,
                          std::string colorbarLabel) {
    HeatMap h;
    h.title = std::move(title);
    h.colorbarLabel = std::move(colorbarLabel);
    h.values = std::move(values);
    h.rows = grid.nTheta_h();
    h.cols = grid.nPhi_h();
    h.xFirst = radToDeg(grid.phi_h.front());
    h.xLast = radToDeg(grid.phi_h.back());
    h.yFirst = radToDeg(grid.theta_h.front());
    h.yLast = radToDeg(grid.theta_h.back());
    h.xLabel = "φh [°]";
    h.yLabel = "θh [°]";
    return h;
}

Image renderHeatMap(const HeatMap& h, int width, int height) {
    if (h.rows == 0 || h.cols == 0 || h.values.size() != h.rows * h.cols)
        throw ValueError("heat map '" + h.title + "': " + std::to_string(h.values.size()) + " values for " +
                         std::to_string(h.rows) + " x " + std::to_string(h.cols) + " cells");
    Canvas cv(width, height);
    drawTitle(cv, h.title);
    double lo = h.vmin, hi = h.vmax;
    if (std::isnan(lo) || std::isnan(hi)) {
        double dlo = std::numeric_limits<double>::infinity(), dhi = -dlo;
        for (double v : h.values)
            if (std::isfinite(v)) {
                dlo = std::min(dlo, v);
                dhi = std::max(dhi, v);
            }
        if (!std::isfinite(dlo)) dlo = dhi = 0;
        if (h.map == ColorMap::Diverging) {
            const double m = std::max(std::abs(dlo), std::abs(dhi));
            dlo = -m;
            dhi = m;
        }
        if (std::isnan(lo)) lo = dlo;
        if (std::isnan(hi)) hi = dhi;
    }
    if (hi <= lo) hi = lo + 1e-12;

    const int titleH = h.title.empty() ? 6 : 6 + textHeight(2) + 8;
    const int barW = 14, barLabelW = 48;
    const Frame f{52, titleH, width - barW - barLabelW - 16, height - 40};
    const int pw = f.x1 - f.x0, ph = f.y1 - f.y0;
    if (pw < 8 || ph < 8)
        throw ValueError("heat map '" + h.title + "': " + std::to_string(width) + " x " + std::to_string(height) +
                         " px is too small");
    // Cells: column c spans [c, c+1) of cols in x; row r spans [r, r+1) of rows in y.
    for (std::size_t r = 0; r < h.rows; ++r)
        for (std::size_t c = 0; c < h.cols; ++c) {
            const std::size_t rr = h.yDown ? r : h.rows - 1 - r;
            const int x0 = f.x0 + int(std::lround(double(c) * pw / double(h.cols)));
            const int x1 = f.x0 + int(std::lround(double(c + 1) * pw / double(h.cols)));
            const int y0 = f.y0 + int(std::lround(double(rr) * ph / double(h.rows)));
            const int y1 = f.y0 + int(std::lround(double(rr + 1) * ph / double(h.rows)));
            const double v = h.values[r * h.cols + c];
            const Rgb col = std::isfinite(v) ? mapColor(h.map, (v - lo) / (hi - lo)) : kLightGray;
            cv.fillRect(x0, y0, x1 - x0, y1 - y0, col);
        }
    cv.rect(f.x0 - 1, f.y0 - 1, pw + 2, ph + 2, kBlack);

    // Axis ticks at data coordinates of cell centres.
    auto xPix = [&](double x) {
        const double span = h.cols > 1 ? (h.xLast - h.xFirst) / double(h.cols - 1) : 1.0;
        const double pos = h.cols > 1 ? (x - h.xFirst) / span + 0.5 : 0.5;
        return f.x0 + pos * pw / double(h.cols);
    };
    auto yPix = [&](double y) {
        const double span = h.rows > 1 ? (h.yLast - h.yFirst) / double(h.rows - 1) : 1.0;
        double pos = h.rows > 1 ? (y - h.yFirst) / span + 0.5 : 0.5;
        if (!h.yDown) pos = double(h.rows) - pos;
        return f.y0 + pos * ph / double(h.rows);
    };
    const auto xt = niceTicks(std::min(h.xFirst, h.xLast), std::max(h.xFirst, h.xLast), std::max(2, pw / 60));
    const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
    for (double t : xt) {
        const int px = int(std::lround(xPix(t)));
        cv.fillRect(px, f.y1 + 1, 1, 4, kBlack);
        cv.text(px, f.y1 + 7, formatTick(t, xs), kBlack, 1, Align::Center);
    }
    const auto yt = niceTicks(std::min(h.yFirst, h.yLast), std::max(h.yFirst, h.yLast), std::max(2, ph / 40));
    const double ys = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
    for (double t : yt) {
        const int py = int(std::lround(yPix(t)));
        cv.fillRect(f.x0 - 5, py, 4, 1, kBlack);
        cv.text(f.x0 - 8, py - 3, formatTick(t, ys), kBlack, 1, Align::Right);
    }
    if (!h.xLabel.empty()) cv.text((f.x0 + f.x1) / 2, f.y1 + 20, h.xLabel, kBlack, 1, Align::Center);
    if (!h.yLabel.empty()) cv.textVertical(8, (f.y0 + f.y1) / 2, h.yLabel, kBlack, 1);

    // Colour bar with its own ticks.
    const int bx = f.x1 + 12;
    for (int y = f.y0; y < f.y1; ++y)
        cv.fillRect(bx, y, barW, 1, mapColor(h.map, 1.0 - double(y - f.y0) / double(std::max(1, ph - 1))));
    cv.rect(bx - 1, f.y0 - 1, barW + 2, ph + 2, kBlack);
    const auto bt = niceTicks(lo, hi, std::max(2, ph / 40));
    const double bs = bt.size() > 1 ? bt[1] - bt[0] : 1.0;
    for (double t : bt) {
        const int py = f.y1 - 1 - int(std::lround((t - lo) / (hi - lo) * (ph - 1)));
        cv.fillRect(bx + barW + 1, py, 3, 1, kBlack);
        cv.text(bx + barW + 6, py - 3, formatTick(t, bs), kBlack);
    }
    if (!h.colorbarLabel.empty()) cv.text(bx + barW / 2, f.y1 + 20, h.colorbarLabel, kBlack, 1, Align::Center);
    return cv.image();
}

Image renderLineChart(const LineChart& c, int width, int height) {
    Canvas cv(width, height);
    drawTitle(cv, c.title);
    auto ty = [&](double y) { return c.logY ? std::log10(y) : y; };
    double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
    for (const Series& s : c.series) {
        if (s.x.size() != s.y.size())
            throw ValueError("chart '" + c.title + "': series '" + s.label + "' has " + std::to_string(s.x.size()) +
                             " x and " + std::to_string(s.y.size()) + " y values");
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (c.logY && s.y[i] <= 0)) continue;
            xlo = std::min(xlo, s.x[i]);
            xhi = std::max(xhi, s.x[i]);
            ylo = std::min(ylo, ty(s.y[i]));
            yhi = std::max(yhi, ty(s.y[i]));
        }
    }
    if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
    if (!std::isnan(c.xMin)) xlo = c.xMin;
    if (!std::isnan(c.xMax)) xhi = c.xMax;
    if (!std::isnan(c.yMin)) ylo = ty(c.yMin);
    if (!std::isnan(c.yMax)) yhi = ty(c.yMax);
    if (xhi <= xlo) xhi = xlo + 1;
    if (yhi <= ylo) yhi = ylo + 1;
    if (std::isnan(c.yMin) || std::isnan(c.yMax)) {  // 5% headroom on automatic y ranges
        const double pad = 0.05 * (yhi - ylo);
        if (std::isnan(c.yMin)) ylo -= pad;
        if (std::isnan(c.yMax)) yhi += pad;
    }

    const int titleH = c.title.empty() ? 8 : 6 + textHeight(2) + 8;
    const Frame f{64, titleH, width - 16, height - 40};
    const int pw = f.x1 - f.x0, ph = f.y1 - f.y0;
    if (pw < 8 || ph < 8)
        throw ValueError("chart '" + c.title + "': " + std::to_string(width) + " x " + std::to_string(height) +
                         " px is too small");
    auto xPix = [&](double x) { return f.x0 + (x - xlo) / (xhi - xlo) * (pw - 1); };
    auto yPix = [&](double y) { return f.y1 - 1 - (y - ylo) / (yhi - ylo) * (ph - 1); };

    const auto xt = niceTicks(xlo, xhi, std::max(2, pw / 70));
    const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
    for (double t : xt) {
        const int px = int(std::lround(xPix(t)));
        cv.fillRect(px, f.y0, 1, ph, kLightGray);
        cv.fillRect(px, f.y1, 1, 4, kBlack);
        cv.text(px, f.y1 + 7, formatTick(t, xs), kBlack, 1, Align::Center);
    }
    std::vector<double> yt = niceTicks(ylo, yhi, std::max(2, ph / 45));
    if (c.logY) {  // ticks at integer decades when the range spans one or more
        std::vector<double> decades;
        for (double d = std::ceil(ylo); d <= yhi; d += 1.0) decades.push_back(d);
        if (decades.size() >= 2) yt = decades;
    }
    const double ys = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
    for (double t : yt) {
        const int py = int(std::lround(yPix(t)));
        cv.fillRect(f.x0, py, pw, 1, kLightGray);
        cv.fillRect(f.x0 - 5, py, 4, 1, kBlack);
        const std::string label = c.logY ? formatTick(std::pow(10.0, t), std::pow(10.0, t) * 0.1) : formatTick(t, ys);
        cv.text(f.x0 - 8, py - 3, label, kBlack, 1, Align::Right);
    }
    cv.rect(f.x0 - 1, f.y0 - 1, pw + 2, ph + 2, kBlack);
    if (!c.xLabel.empty()) cv.text((f.x0 + f.x1) / 2, f.y1 + 20, c.xLabel, kBlack, 1, Align::Center);
    if (!c.yLabel.empty()) cv.textVertical(8, (f.y0 + f.y1) / 2, c.yLabel, kBlack, 1);

    auto inside = [&](double px, double py) { return px >= f.x0 - 1 && px <= f.x1 && py >= f.y0 - 1 && py <= f.y1; };
    for (const Series& s : c.series) {
        const bool lines = s.style != SeriesStyle::Points, points = s.style != SeriesStyle::Line;
        bool havePrev = false;
        double px0 = 0, py0 = 0;
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (c.logY && s.y[i] <= 0)) {
                havePrev = false;
                continue;
            }
            const double px = xPix(s.x[i]), py = yPix(ty(s.y[i]));
            if (lines && havePrev && inside(px0, py0) && inside(px, py))
                cv.line(px0, py0, px, py, s.color, s.lineWidth);
            if (points && inside(px, py)) {
                cv.disc(px, py, s.pointRadius + 1.0, kWhite);
                cv.disc(px, py, s.pointRadius, s.color);
            }
            px0 = px;
            py0 = py;
            havePrev = true;
        }
    }
    if (c.legend) {
        int rows = 0, wmax = 0;
        for (const Series& s : c.series)
            if (!s.label.empty()) {
                ++rows;
                wmax = std::max(wmax, textWidth(s.label));
            }
        if (rows > 0) {
            const int lw = wmax + 34, lh = rows * 13 + 6;
            const int lx = f.x1 - lw - 6, ly = f.y0 + 6;
            cv.fillRect(lx, ly, lw, lh, kWhite);
            cv.rect(lx, ly, lw, lh, kGray);
            int row = 0;
            for (const Series& s : c.series) {
                if (s.label.empty()) continue;
                const int yy = ly + 5 + row * 13;
                if (s.style != SeriesStyle::Points) cv.line(lx + 5, yy + 3, lx + 23, yy + 3, s.color, s.lineWidth);
                if (s.style != SeriesStyle::Line) cv.disc(lx + 14, yy + 3, s.pointRadius, s.color);
                cv.text(lx + 28, yy, s.label, kBlack);
                ++row;
            }
        }
    }
    return cv.image();
}

Image composeGrid(const std::vector<Image>& panels, int columns, int gap, const std::string& title, Rgb background) {
    if (panels.empty()) throw ValueError("composeGrid: no panels");
    columns = std::max(1, std::min(columns, int(panels.size())));
    const int rows = (int(panels.size()) + columns - 1) / columns;
    std::vector<int> colW(std::size_t(columns), 0), rowH(std::size_t(rows), 0);
    for (std::size_t i = 0; i < panels.size(); ++i) {
        colW[i % std::size_t(columns)] = std::max(colW[i % std::size_t(columns)], panels[i].width());
        rowH[i / std::size_t(columns)] = std::max(rowH[i / std::size_t(columns)], panels[i].height());
    }
    int W = gap, H = gap;
    for (int w : colW) W += w + gap;
    // The title never widens the figure (that left empty margins beside the panels): it shrinks
    // to the small size, and is cut with an ellipsis only if even that does not fit.
    int titleScale = 2;
    std::string shown = title;
    if (!shown.empty() && textWidth(shown, 2) + 2 * gap > W) titleScale = 1;
    if (!shown.empty() && textWidth(shown, titleScale) + 2 * gap > W) {
        // Cut whole UTF-8 characters until the text and an ellipsis fit.
        while (!shown.empty() && textWidth(shown + "…", titleScale) + 2 * gap > W) {
            while (!shown.empty() && (static_cast<unsigned char>(shown.back()) & 0xC0) == 0x80) shown.pop_back();
            if (!shown.empty()) shown.pop_back();
        }
        shown += "…";
    }
    // Room above the caps for ascenders and accents and below for descenders, even with gap 0.
    const int tpad = std::max(gap, 3 * titleScale);
    const int titleH = shown.empty() ? 0 : textHeight(titleScale) + 2 * tpad;
    H += titleH;
    for (int h : rowH) H += h + gap;
    Canvas cv(W, H, background);
    if (!shown.empty()) cv.text(W / 2, tpad, shown, kBlack, titleScale, Align::Center);
    int y = gap + titleH;
    for (int r = 0; r < rows; ++r) {
        int x = gap;
        for (int c = 0; c < columns; ++c) {
            const std::size_t i = std::size_t(r * columns + c);
            if (i < panels.size()) cv.blit(panels[i], x, y);
            x += colW[std::size_t(c)] + gap;
        }
        y += rowH[std::size_t(r)] + gap;
    }
    return cv.image();
}

void labelPanel(Image& display, std::string_view utf8, int scale) {
    if (display.channels() < 3 || utf8.empty()) return;
    const int pad = 3 * scale;
    // A label wider than a small panel keeps only its letter, "(a)".
    if (textWidth(utf8, scale) + 2 * pad > display.width() && utf8.find(' ') != std::string_view::npos)
        utf8 = utf8.substr(0, utf8.find(' '));
    const int w = textWidth(utf8, scale) + 2 * pad, h = textHeight(scale) + 2 * pad + 2 * scale;
    Canvas cv(w, h, {0.08f, 0.08f, 0.08f});
    cv.text(pad, pad, utf8, {0.97f, 0.97f, 0.97f}, scale);
    const Image& box = cv.image();
    for (int y = 0; y < std::min(h, display.height()); ++y)
        for (int x = 0; x < std::min(w, display.width()); ++x)
            for (int c = 0; c < 3; ++c) {
                // 80 % opaque: the render stays faintly visible under the box.
                float& d = display.at(x, y, c);
                d = 0.8f * box.at(x, y, c) + 0.2f * d;
            }
}

void letterPanels(std::vector<Image>& panels, int first) {
    for (std::size_t i = 0; i < panels.size(); ++i) {
        const std::string label = std::string("(") + static_cast<char>('a' + (first + static_cast<int>(i)) % 26) + ")";
        labelPanel(panels[i], label);
    }
}

Image colorScale(int width, ColorMap map, double vmin, double vmax, const std::string& label, Rgb background) {
    const int barH = 10, h = 6 + barH + 4 + textHeight(1) + 10 + textHeight(1) + 4;
    Canvas cv(width, h, background);
    const int x0 = 12 + textWidth(formatTick(vmin, 1.0), 1) / 2, x1 = width - 24;
    if (x1 - x0 < 16) throw ValueError("colour scale '" + label + "': " + std::to_string(width) + " px is too narrow");
    if (!(vmax > vmin)) vmax = vmin + 1e-12;
    for (int x = x0; x < x1; ++x) cv.fillRect(x, 6, 1, barH, mapColor(map, double(x - x0) / double(x1 - x0 - 1)));
    cv.rect(x0 - 1, 5, x1 - x0 + 2, barH + 2, kBlack);
    const auto ticks = niceTicks(vmin, vmax, std::max(2, (x1 - x0) / 70));
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    for (double t : ticks) {
        if (t < vmin - 1e-12 || t > vmax + 1e-12) continue;
        const int px = x0 + int(std::lround((t - vmin) / (vmax - vmin) * (x1 - x0 - 1)));
        cv.fillRect(px, 6 + barH + 1, 1, 3, kBlack);
        cv.text(px, 6 + barH + 5, formatTick(t, step), kBlack, 1, Align::Center);
    }
    cv.text(width / 2, 6 + barH + 5 + textHeight(1) + 8, label, kBlack, 1, Align::Center);
    return cv.image();
}

void savePng(const std::filesystem::path& path, const Image& figure) { writePng8(path, figure); }

}  // namespace anicoat::plot
