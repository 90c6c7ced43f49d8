// Every format but EXR and PNG, through OpenImageIO in its own module (oiio_module.cpp), loaded
// with dlopen on first use. The module is found at ANICOAT_OIIO_MODULE (an environment variable
// naming the file) or where the build put it.
#include <dlfcn.h>

#include <cstdlib>
#include <string>

#include "anicoat/core/util/error.h"
#include "image_codecs.h"
#include "oiio_module_abi.h"

#ifndef ANICOAT_OIIO_MODULE_PATH
#error "ANICOAT_OIIO_MODULE_PATH names the built OpenImageIO module (core/CMakeLists.txt)"
#endif

namespace anicoat::detail {

namespace fs = std::filesystem;

namespace {

struct OiioModule {
    std::string path;
    std::string problem;  // empty when loaded
    AnicoatOiioOpenFn open = nullptr;
    AnicoatOiioReadFn read = nullptr;
    AnicoatOiioCloseFn close = nullptr;
};

OiioModule loadModule() {
    OiioModule m;
    const char* env = std::getenv("ANICOAT_OIIO_MODULE");
    m.path = env && *env ? env : ANICOAT_OIIO_MODULE_PATH;
    // Never closed: OpenImageIO keeps threads and plugin state for the life of the process.
    void* lib = dlopen(m.path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        const char* why = dlerror();
        m.problem = why ? why : "dlopen failed";
        return m;
    }
    auto abi = reinterpret_cast<AnicoatOiioAbiFn>(dlsym(lib, "anicoat_oiio_abi"));
    m.open = reinterpret_cast<AnicoatOiioOpenFn>(dlsym(lib, "anicoat_oiio_open"));
    m.read = reinterpret_cast<AnicoatOiioReadFn>(dlsym(lib, "anicoat_oiio_read"));
    m.close = reinterpret_cast<AnicoatOiioCloseFn>(dlsym(lib, "anicoat_oiio_close"));
    if (!abi || !m.open || !m.read || !m.close)
        m.problem = "not an anicoat OpenImageIO module (its functions are missing)";
    else if (abi() != ANICOAT_OIIO_ABI)
        m.problem =
            "module interface " + std::to_string(abi()) + ", this anicoat needs " + std::to_string(ANICOAT_OIIO_ABI);
    return m;
}

const OiioModule& oiioModule() {
    static const OiioModule m = loadModule();  // thread-safe: the readers run in parallel
    return m;
}

class OiioDecoder final : public ImageDecoder {
public:
    OiioDecoder(const fs::path& path, ImageFormat sniffed) : m_path(path) {
        const OiioModule& m = oiioModule();
        if (!m.problem.empty())
            throw IoError(path.string() + ": reading " +
                          (sniffed == ImageFormat::Unknown ? std::string("this file")
                                                           : std::string("a ") + imageFormatName(sniffed) + " file") +
                          " needs anicoat's OpenImageIO module " + m.path + ", which did not load: " + m.problem);
        char error[512] = {};
        AnicoatOiioHeader h{};
        m_handle = m.open(path.c_str(), &h, error, sizeof error);
        if (!m_handle) throw IoError(path.string() + ": cannot open image: " + error);
        m_header.width = h.width;
        m_header.height = h.height;
        m_header.channels = h.channels;
        m_header.floatingPoint = h.floatingPoint != 0;
    }
    ~OiioDecoder() override { oiioModule().close(m_handle); }
    OiioDecoder(const OiioDecoder&) = delete;
    OiioDecoder& operator=(const OiioDecoder&) = delete;

    ImageHeader header() const override { return m_header; }

    void readPixels(float* pixels) override {
        char error[512] = {};
        if (!oiioModule().read(m_handle, pixels, error, sizeof error))
            throw FormatError(m_path.string() + ": cannot read pixels: " + error);
    }

private:
    fs::path m_path;
    void* m_handle = nullptr;
    ImageHeader m_header;
};

}  // namespace

std::unique_ptr<ImageDecoder> openWithOpenImageIO(const fs::path& path, ImageFormat sniffed) {
    return std::make_unique<OiioDecoder>(path, sniffed);
}

}  // namespace anicoat::detail
