// anicoat-view: the desktop viewer (docs/viewer.md).
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "anicoat/core/framework/render_mode.h"
#include "anicoat/core/util/error.h"
#include "viewer_app.h"

int main(int argc, char** argv) {
    CLI::App app{"anicoat-view: show, compare and edit anisotropic effect coatings"};
    anicoat::ViewerOptions o;
    std::vector<std::string> coatings;
    std::string params, script, size;
    app.add_option("coatings", coatings, "Coating folders to open; the last one is shown, all lend their anisotropy");
    app.add_option("--params", params, "Model params (JSON) for the first coating instead of DIR/params.json");
    app.add_option("--script", script, "Replay the UI actions of FILE (docs/viewer.md), then quit");
    app.add_option("--mesh", o.mesh, "sphere, car or a glTF file")->capture_default_str();
    app.add_option("--mode", o.mode, "Render mode: " + anicoat::renderModeNames());
    app.add_option("--size", size, "Window size WxH in screen coordinates (default 1280x800)");
    app.add_flag("--no-panel", o.hidePanel, "Hide the control panel");
    bool noRecent = false;
    app.add_flag("--no-recent", noRecent, "Neither read nor write the recent-coatings list");
    CLI11_PARSE(app, argc, argv);
    try {
        for (const auto& c : coatings) o.coatings.emplace_back(c);
        if (!params.empty()) o.params = params;
        if (!script.empty()) o.script = script;
        o.persistRecent = !noRecent;
        if (!size.empty()) {
            int w = 0, h = 0;
            char extra = 0;
            if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &extra) != 2)
                throw anicoat::ValueError("--size '" + size + "' is not WxH");
            o.width = w;
            o.height = h;
        }
        return anicoat::runViewer(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "anicoat-view: %s\n", e.what());
        return 1;
    }
}
