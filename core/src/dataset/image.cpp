#include "anicoat/core/dataset/image.h"

#include <cmath>

#include "anicoat/core/util/error.h"

namespace anicoat {

Image::Image(int width, int height, int channels, float fill) : m_width(width), m_height(height), m_channels(channels) {
    if (width <= 0 || height <= 0 || channels <= 0)
        throw ValueError("image size " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                         std::to_string(channels) + " is not positive");
    m_data.assign(static_cast<std::size_t>(width) * height * channels, fill);
}

std::vector<double> Image::channelMeans() const {
    std::vector<double> sums(static_cast<std::size_t>(m_channels), 0.0);
    const std::size_t n = pixelCount();
    for (std::size_t p = 0; p < n; ++p)
        for (int c = 0; c < m_channels; ++c) sums[c] += m_data[p * m_channels + c];
    for (double& s : sums) s /= n > 0 ? double(n) : 1.0;
    return sums;
}

double srgbEncode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

double srgbDecode(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

double meanLuminance(const Image& image) {
    const std::vector<double> m = image.channelMeans();
    if (m.size() >= 3) return luminance709(m[0], m[1], m[2]);
    return m.empty() ? 0.0 : m[0];
}

}  // namespace anicoat
