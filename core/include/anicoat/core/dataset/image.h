// A linear-RGB (or gray) float image: one texture tile of a coating.
#pragma once

#include <cstddef>
#include <vector>

namespace anicoat {

class Image {
public:
    Image() = default;
    Image(int width, int height, int channels, float fill = 0.0f);

    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    std::size_t pixelCount() const { return static_cast<std::size_t>(m_width) * m_height; }
    bool empty() const { return m_data.empty(); }

    float& at(int x, int y, int c) { return m_data[(static_cast<std::size_t>(y) * m_width + x) * m_channels + c]; }
    float at(int x, int y, int c) const { return m_data[(static_cast<std::size_t>(y) * m_width + x) * m_channels + c]; }

    float* data() { return m_data.data(); }
    const float* data() const { return m_data.data(); }
    std::vector<float>& values() { return m_data; }
    const std::vector<float>& values() const { return m_data; }

    // Per-channel spatial mean (size = channels()).
    std::vector<double> channelMeans() const;

    bool sameShape(const Image& other) const {
        return m_width == other.m_width && m_height == other.m_height && m_channels == other.m_channels;
    }
    bool operator==(const Image& other) const = default;

private:
    int m_width = 0;
    int m_height = 0;
    int m_channels = 0;
    std::vector<float> m_data;
};

// Rec.709 / sRGB-primaries luminance Y of a linear RGB triple (ITU-R BT.709).
inline double luminance709(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

// IEC 61966-2-1 sRGB transfer: linear [0, 1] -> encoded, and its inverse.
double srgbEncode(double linear);
double srgbDecode(double encoded);

// Mean luminance of an RGB image (or the mean of a one-channel image).
double meanLuminance(const Image& image);

}  // namespace anicoat
