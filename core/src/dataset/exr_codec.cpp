// The OpenEXR adapter: the only file of anicoat that includes OpenEXR. The header is read with
// OpenEXR's core C library, which reads nothing beyond it (the C++ InputFile reads the chunk
// offset table on opening, whose size a hostile header chooses); the pixels with the C++ library,
// which converts half to float exactly.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/openexr.h>

#include "anicoat/core/util/error.h"
#include "anicoat/core/util/half.h"
#include "image_codecs.h"

namespace anicoat::detail {

namespace fs = std::filesystem;

namespace {

// OpenImageIO's order for the channels of one layer (the order anicoat's EXR files have always
// been read in): colour, then alpha, then depth; other names after these, alphabetically.
int channelRank(const std::string& name) {
    static const char* const kOrder[] = {"R",     "Red", "G",  "Green", "B",  "Blue", "Y",  "real", "imag",  "A",
                                         "Alpha", "AR",  "RA", "AG",    "GA", "AB",   "BA", "Z",    "Depth", "Zback"};
    const std::size_t dot = name.rfind('.');
    const std::string base = dot == std::string::npos ? name : name.substr(dot + 1);
    for (int i = 0; i < int(std::size(kOrder)); ++i)
        if (base == kOrder[i]) return i;
    return int(std::size(kOrder));
}

struct ExrChannel {
    std::string name;
    bool unsignedInt = false;
};

// Unlayered channels first, then each layer (the name up to its last '.') alphabetically; within
// a layer by channelRank, ties alphabetically (the file's order).
void orderChannels(std::vector<ExrChannel>& channels) {
    auto layer = [](const std::string& n) {
        const std::size_t dot = n.rfind('.');
        return dot == std::string::npos ? std::string() : n.substr(0, dot);
    };
    std::stable_sort(channels.begin(), channels.end(), [&](const ExrChannel& a, const ExrChannel& b) {
        const std::string la = layer(a.name), lb = layer(b.name);
        if (la != lb) return la < lb;
        return channelRank(a.name) < channelRank(b.name);
    });
}

struct CoreMessage {
    std::string text;
};

void keepCoreMessage(exr_const_context_t ctxt, exr_result_t code, const char* msg) {
    void* user = nullptr;
    if (exr_get_user_data(ctxt, &user) == EXR_ERR_SUCCESS && user) {
        auto* m = static_cast<CoreMessage*>(user);
        if (m->text.empty()) m->text = msg ? msg : exr_get_default_error_message(code);
    }
}

class ExrDecoder final : public ImageDecoder {
public:
    explicit ExrDecoder(const fs::path& path) : m_path(path) { readHeader(); }

    ImageHeader header() const override {
        ImageHeader h;
        h.width = m_width;
        h.height = m_height;
        h.channels = int(m_channels.size());
        h.floatingPoint =
            std::none_of(m_channels.begin(), m_channels.end(), [](const ExrChannel& c) { return c.unsignedInt; });
        return h;
    }

    void readPixels(float* pixels) override {
        const std::size_t nc = m_channels.size();
        const std::size_t xStride = sizeof(float) * nc, yStride = xStride * std::size_t(m_width);
        try {
            Imf::InputFile in(m_path.c_str(), 0);
            // The slices address pixel (x, y) of the data window at base + x xStride + y yStride.
            char* base = reinterpret_cast<char*>(pixels) - std::ptrdiff_t(m_x0) * std::ptrdiff_t(xStride) -
                         std::ptrdiff_t(m_y0) * std::ptrdiff_t(yStride);
            Imf::FrameBuffer fb;
            for (std::size_t c = 0; c < nc; ++c)
                fb.insert(m_channels[c].name,
                          Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xStride, yStride, 1, 1, 0.0));
            in.setFrameBuffer(fb);
            in.readPixels(m_y0, m_y0 + m_height - 1);
        } catch (const std::exception& e) {
            throw FormatError(m_path.string() + ": cannot read pixels: " + e.what());
        }
        // 32-bit unsigned channels scaled to [0, 1] in float, as OpenImageIO scales integers.
        for (std::size_t c = 0; c < nc; ++c) {
            if (!m_channels[c].unsignedInt) continue;
            const std::size_t count = std::size_t(m_width) * std::size_t(m_height);
            for (std::size_t i = 0; i < count; ++i) pixels[i * nc + c] *= 1.0f / 4294967295.0f;
        }
    }

private:
    void readHeader() {
        CoreMessage message;
        exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
        init.error_handler_fn = &keepCoreMessage;
        init.user_data = &message;
        exr_context_t ctxt = nullptr;
        exr_result_t rv = exr_start_read(&ctxt, m_path.c_str(), &init);
        auto fail = [&](const std::string& what) {
            if (ctxt) exr_finish(&ctxt);
            throw FormatError(m_path.string() + ": " + what);
        };
        auto cannotOpen = [&](exr_result_t code) {
            if (ctxt) exr_finish(&ctxt);
            throw IoError(m_path.string() + ": cannot open image: " +
                          (message.text.empty() ? exr_get_default_error_message(code) : message.text));
        };
        if (rv != EXR_ERR_SUCCESS) cannotOpen(rv);
        exr_storage_t storage = EXR_STORAGE_SCANLINE;
        exr_attr_box2i_t dw{};
        const exr_attr_chlist_t* list = nullptr;
        if ((rv = exr_get_storage(ctxt, 0, &storage)) != EXR_ERR_SUCCESS ||
            (rv = exr_get_data_window(ctxt, 0, &dw)) != EXR_ERR_SUCCESS ||
            (rv = exr_get_channels(ctxt, 0, &list)) != EXR_ERR_SUCCESS || !list)
            cannotOpen(rv);
        if (storage == EXR_STORAGE_DEEP_SCANLINE || storage == EXR_STORAGE_DEEP_TILED)
            fail("is a deep OpenEXR image (samples per pixel); anicoat reads flat images");
        const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1, h = std::int64_t(dw.max.y) - dw.min.y + 1;
        for (int i = 0; i < list->num_channels; ++i) {
            const exr_attr_chlist_entry_t& e = list->entries[i];
            const std::string name(e.name.str, std::size_t(e.name.length));
            if (e.x_sampling != 1 || e.y_sampling != 1)
                fail("channel " + name + " is subsampled; anicoat reads full-resolution channels");
            m_channels.push_back({name, e.pixel_type == EXR_PIXEL_UINT});
        }
        exr_finish(&ctxt);
        // Non-positive or oversized windows are refused by the caller's header check.
        m_width = int(std::clamp<std::int64_t>(w, 0, INT32_MAX));
        m_height = int(std::clamp<std::int64_t>(h, 0, INT32_MAX));
        m_x0 = dw.min.x;
        m_y0 = dw.min.y;
        orderChannels(m_channels);
    }

    fs::path m_path;
    int m_width = 0, m_height = 0, m_x0 = 0, m_y0 = 0;
    std::vector<ExrChannel> m_channels;
};

}  // namespace

std::unique_ptr<ImageDecoder> openExr(const fs::path& path) { return std::make_unique<ExrDecoder>(path); }

void writeExrFile(const fs::path& path, const fs::path& tmp, const Image& image, PixelStorage storage) {
    static const char* const kRgba[] = {"R", "G", "B", "A"};
    const int nc = image.channels();
    if (nc > 4) throw ValueError(path.string() + ": " + std::to_string(nc) + " channels; anicoat writes at most 4");
    try {
        Imf::Header header(image.width(), image.height());
        header.compression() = Imf::ZIP_COMPRESSION;
        const bool half = storage == PixelStorage::Half;
        const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
        // The frame buffer holds the file's own type (OpenEXR converts on reading only): halves
        // rounded to nearest, ties to even (util/half.h, as Imath::half and roundToHalf round).
        std::vector<Half> halves;
        if (half) {
            halves.resize(image.values().size());
            floatsToHalves(image.data(), halves.size(), halves.data());
        }
        static_assert(sizeof(Half) == 2, "OpenEXR's HALF samples are 16-bit binary16");
        const std::size_t sample = half ? sizeof(Half) : sizeof(float);
        const std::size_t xStride = sample * std::size_t(nc), yStride = xStride * std::size_t(image.width());
        // OpenEXR reads the frame buffer only; the cast is its interface's.
        char* base =
            half ? reinterpret_cast<char*>(halves.data()) : reinterpret_cast<char*>(const_cast<float*>(image.data()));
        Imf::FrameBuffer fb;
        for (int c = 0; c < nc; ++c) {
            const char* name = nc == 1 ? "Y" : kRgba[c];
            header.channels().insert(name, Imf::Channel(type));
            fb.insert(name, Imf::Slice(type, base + std::size_t(c) * sample, xStride, yStride));
        }
        Imf::OutputFile out(tmp.c_str(), header, 0);
        out.setFrameBuffer(fb);
        out.writePixels(image.height());
    } catch (const std::exception& e) {
        throw IoError(path.string() + ": write failed: " + e.what());
    }
}

}  // namespace anicoat::detail
