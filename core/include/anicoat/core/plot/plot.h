// Small raster plotting for reports and fit figures: heat maps with a colour bar, line and point
// charts with axes, ticks and titles, drawn with a built-in 5×7 bitmap font, composed into one
// RGB Image of display values in [0, 1] (sRGB-coded) that writePng8 saves.
#pragma once

#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat::plot {

struct Rgb {
    float r = 0.f, g = 0.f, b = 0.f;
};
inline constexpr Rgb kWhite{1.f, 1.f, 1.f};
inline constexpr Rgb kBlack{0.f, 0.f, 0.f};
inline constexpr Rgb kGray{0.55f, 0.55f, 0.55f};
inline constexpr Rgb kLightGray{0.88f, 0.88f, 0.88f};

// A few distinguishable series colours (Tableau 10), cycled by index.
Rgb seriesColor(std::size_t index);

enum class ColorMap {
    Viridis,    // perceptually uniform, for magnitudes
    Diverging,  // blue – white – red, for signed differences (use a symmetric range)
};
// Colour of t in [0, 1] (clamped).
Rgb mapColor(ColorMap map, double t);

enum class Align { Left, Center, Right };

// Two faces. Sans: DejaVu Sans (Debian fonts-dejavu-core) through FreeType, anti-aliased, at an
// em of 10 px × scale, with descenders, accents and Greek; the text's top edge is its cap height
// (descenders reach about 2.5 px × scale below textHeight). Where the font file is missing
// (sansAvailable() false) Sans falls back to Bitmap. Bitmap: glyphs 5×7 on a 6×9 cell at scale 1;
// printable ASCII plus θ φ ° σ μ ρ Δ · ± ² (UTF-8); unknown characters draw as '?'.
enum class Face { Sans, Bitmap };
bool sansAvailable();
int textWidth(std::string_view utf8, int scale = 1, Face face = Face::Sans);
int textHeight(int scale = 1);  // the cap height, both faces: 7 px × scale

// An RGB canvas with drawing primitives; coordinates in pixels, origin top left.
class Canvas {
public:
    Canvas(int width, int height, Rgb background = kWhite);

    int width() const { return m_image.width(); }
    int height() const { return m_image.height(); }
    const Image& image() const { return m_image; }
    Image& image() { return m_image; }

    void pixel(int x, int y, Rgb c);
    void fillRect(int x, int y, int w, int h, Rgb c);
    void rect(int x, int y, int w, int h, Rgb c);  // 1-px outline
    void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1);
    void disc(double cx, double cy, double radius, Rgb c);
    // Text whose top edge is y and whose left edge, centre or right edge is x.
    void text(int x, int y, std::string_view utf8, Rgb c, int scale = 1, Align align = Align::Left);
    // Text rotated 90° counter-clockwise (reading bottom to top), centred on (cx, cy).
    void textVertical(int cx, int cy, std::string_view utf8, Rgb c, int scale = 1);
    void blit(const Image& src, int x, int y);
    void setFace(Face face) { m_face = face; }
    Face face() const { return m_face; }

private:
    void blend(int x, int y, Rgb c, float alpha);
    Image m_image;
    Face m_face = Face::Sans;
};

// About `target` round tick values covering [lo, hi] (1, 2, 5 × 10^k steps).
std::vector<double> niceTicks(double lo, double hi, int target = 5);
// A tick label with as many decimals as the step needs.
std::string formatTick(double value, double step);

inline constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();

// A table of rows × cols values drawn as cells, x along columns, y along rows.
struct HeatMap {
    std::string title, xLabel, yLabel, colorbarLabel;
    std::vector<double> values;  // row-major: values[row * cols + col]
    std::size_t rows = 0, cols = 0;
    double xFirst = 0, xLast = 1;  // x of the first and last column centres
    double yFirst = 0, yLast = 1;  // y of the first and last row centres
    bool yDown = true;             // first row at the top (the paper's slice layout)
    ColorMap map = ColorMap::Viridis;
    double vmin = kAuto, vmax = kAuto;  // colour range; auto: data range (symmetric for Diverging)
};
Image renderHeatMap(const HeatMap& h, int width, int height);
// The heat map of an anisotropic slice (rows θh, columns φh, AngularGrid::anisoIndex order) with
// the grid's axes in degrees and the θh / φh labels.
HeatMap anisoSliceHeatMap(const AngularGrid& grid, std::vector<double> values, std::string title,
                          std::string colorbarLabel);

enum class SeriesStyle { Line, Points, LineAndPoints };
struct Series {
    std::string label;
    std::vector<double> x, y;
    Rgb color = kBlack;
    SeriesStyle style = SeriesStyle::Line;
    double pointRadius = 2.5;
    int lineWidth = 2;
};
struct LineChart {
    std::string title, xLabel, yLabel;
    std::vector<Series> series;
    double xMin = kAuto, xMax = kAuto, yMin = kAuto, yMax = kAuto;
    bool logY = false;  // log10 axis; values <= 0 are left out
    bool legend = true;
};
Image renderLineChart(const LineChart& c, int width, int height);

// Panels laid out left to right in `columns` columns, top-aligned per row, with an optional
// title above all of them.
Image composeGrid(const std::vector<Image>& panels, int columns, int gap = 12, const std::string& title = "",
                  Rgb background = kWhite);

// Writes a panel label ("(a) reference") into the top left corner of a display image: light text
// on a dark box, so that it reads on any render.
void labelPanel(Image& display, std::string_view utf8, int scale = 1);

// Labels panels (a), (b), ... in order (labelPanel), starting at letter `first` (0 = a).
void letterPanels(std::vector<Image>& panels, int first = 0);

// A horizontal false-colour scale `width` px wide: the map from vmin to vmax with ticks and a label.
Image colorScale(int width, ColorMap map, double vmin, double vmax, const std::string& label, Rgb background = kWhite);

// Saves as an 8-bit PNG (writePng8: atomic, IoError naming the file).
void savePng(const std::filesystem::path& path, const Image& figure);

}  // namespace anicoat::plot
