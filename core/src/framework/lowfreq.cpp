#include "anicoat/core/framework/lowfreq.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "anicoat/core/util/error.h"
#include "anicoat/core/util/parallel.h"

namespace anicoat {

namespace {

// FFTW's planner is not thread-safe; execution of distinct plans is (FFTW 3 manual, 5.4).
std::mutex& plannerMutex() {
    static std::mutex m;
    return m;
}

struct FftwFree {
    void operator()(void* p) const { fftwf_free(p); }
};

// One real 2-D transform pair of a w × h tile, with its buffers.
class TilePlan {
public:
    TilePlan(int w, int h) : m_w(w), m_h(h), m_nc(static_cast<std::size_t>(h) * (w / 2 + 1)) {
        m_real.reset(static_cast<float*>(fftwf_malloc(sizeof(float) * std::size_t(w) * h)));
        m_spec.reset(static_cast<fftwf_complex*>(fftwf_malloc(sizeof(fftwf_complex) * m_nc)));
        if (!m_real || !m_spec)
            throw Error("low-frequency removal: out of memory for a " + std::to_string(w) + "x" + std::to_string(h) +
                        " transform");
        std::lock_guard<std::mutex> lock(plannerMutex());
        // FFTW_ESTIMATE: planning must not overwrite the buffers and stays cheap per tile.
        m_forward = fftwf_plan_dft_r2c_2d(h, w, m_real.get(), m_spec.get(), FFTW_ESTIMATE);
        m_backward = fftwf_plan_dft_c2r_2d(h, w, m_spec.get(), m_real.get(), FFTW_ESTIMATE);
        if (!m_forward || !m_backward) throw Error("low-frequency removal: FFTW could not plan the transform");
    }
    ~TilePlan() {
        std::lock_guard<std::mutex> lock(plannerMutex());
        if (m_forward) fftwf_destroy_plan(m_forward);
        if (m_backward) fftwf_destroy_plan(m_backward);
    }
    TilePlan(const TilePlan&) = delete;
    TilePlan& operator=(const TilePlan&) = delete;

    float* real() { return m_real.get(); }
    fftwf_complex* spectrum() { return m_spec.get(); }
    void forward() { fftwf_execute(m_forward); }
    void backward() { fftwf_execute(m_backward); }

    // Signed frequency of row ky (cycles per tile) and column kx (0..w/2).
    int rowFrequency(int ky) const { return ky <= m_h / 2 ? ky : ky - m_h; }
    int width() const { return m_w; }
    int height() const { return m_h; }
    int spectrumWidth() const { return m_w / 2 + 1; }

private:
    int m_w, m_h;
    std::size_t m_nc;
    std::unique_ptr<float, FftwFree> m_real;
    std::unique_ptr<fftwf_complex, FftwFree> m_spec;
    fftwf_plan m_forward = nullptr;
    fftwf_plan m_backward = nullptr;
};

void checkCutoff(const Image& image, int cutoff) {
    const int limit = std::min(image.width(), image.height()) / 2;
    if (cutoff < 0 || (cutoff > 0 && cutoff >= limit))
        throw ValueError("low-frequency cut-off " + std::to_string(cutoff) + " must be in [0, " +
                         std::to_string(limit) + ") for a " + std::to_string(image.width()) + "x" +
                         std::to_string(image.height()) + " tile");
}

}  // namespace

void removeLowFrequencies(Image& image, int cutoff) {
    if (image.empty()) throw ValueError("low-frequency removal: the image is empty");
    checkCutoff(image, cutoff);
    if (cutoff == 0) return;
    const int w = image.width(), h = image.height(), nc = image.channels();
    const std::size_t n = image.pixelCount();
    TilePlan plan(w, h);
    const double c2 = double(cutoff) * cutoff;
    for (int c = 0; c < nc; ++c) {
        float* px = image.data();
        double mean = 0.0;
        for (std::size_t p = 0; p < n; ++p) {
            plan.real()[p] = px[p * nc + c];
            mean += px[p * nc + c];
        }
        mean /= double(n);
        plan.forward();
        for (int ky = 0; ky < h; ++ky) {
            const int fy = plan.rowFrequency(ky);
            for (int kx = 0; kx < plan.spectrumWidth(); ++kx) {
                if (kx == 0 && ky == 0) continue;  // keep the mean
                if (double(kx) * kx + double(fy) * fy <= c2) {
                    fftwf_complex& z = plan.spectrum()[std::size_t(ky) * plan.spectrumWidth() + kx];
                    z[0] = z[1] = 0.0f;
                }
            }
        }
        plan.backward();
        // FFTW's inverse is unnormalised: divide by the pixel count.
        const float norm = 1.0f / float(n);
        double clampedMean = 0.0;
        for (std::size_t p = 0; p < n; ++p) {
            const float v = std::max(0.0f, plan.real()[p] * norm);
            plan.real()[p] = v;
            clampedMean += v;
        }
        clampedMean /= double(n);
        const float rescale = clampedMean > 0.0 ? float(mean / clampedMean) : 0.0f;
        for (std::size_t p = 0; p < n; ++p) px[p * nc + c] = plan.real()[p] * rescale;
    }
}

void removeLowFrequencies(std::vector<Image>& images, int cutoff) {
    parallelFor(images.size(), [&](std::size_t i) { removeLowFrequencies(images[i], cutoff); });
}

double bandEnergy(const Image& image, double loCutoff, double hiCutoff) {
    if (image.empty()) throw ValueError("band energy: the image is empty");
    const int w = image.width(), h = image.height(), nc = image.channels();
    const std::size_t n = image.pixelCount();
    TilePlan plan(w, h);
    for (std::size_t p = 0; p < n; ++p) {
        const float* v = image.data() + p * nc;
        plan.real()[p] = nc >= 3 ? float(luminance709(v[0], v[1], v[2])) : v[0];
    }
    plan.forward();
    double e = 0.0;
    const double lo2 = loCutoff * loCutoff, hi2 = hiCutoff * hiCutoff;
    for (int ky = 0; ky < h; ++ky) {
        const int fy = plan.rowFrequency(ky);
        for (int kx = 0; kx < plan.spectrumWidth(); ++kx) {
            const double r2 = double(kx) * kx + double(fy) * fy;
            if (r2 <= lo2 || r2 > hi2) continue;
            const fftwf_complex& z = plan.spectrum()[std::size_t(ky) * plan.spectrumWidth() + kx];
            // Columns 1..(w-1)/2 stand for their mirrored negative frequencies too.
            const bool mirrored = kx > 0 && !(w % 2 == 0 && kx == w / 2);
            e += (mirrored ? 2.0 : 1.0) * (double(z[0]) * z[0] + double(z[1]) * z[1]);
        }
    }
    return e / (double(n) * double(n));  // Parseval: per-pixel mean square of the band
}

}  // namespace anicoat
