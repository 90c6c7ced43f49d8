// Options shared by anicoat-capture and anicoat-gonio-sim: the instrument file and the grid.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/device/instrument.h"

namespace anicoat::device::tools {

inline InstrumentSpec instrumentFrom(const std::string& path) {
    return path.empty() ? defaultInstrument() : loadInstrument(path);
}

// "N:STEP" (count and step in degrees, starting at 0).
inline void parseAxis(const std::string& text, const char* option, std::size_t& n, double& step) {
    const auto colon = text.find(':');
    try {
        if (colon == std::string::npos) throw std::invalid_argument("no colon");
        std::size_t used = 0;
        const long nn = std::stol(text.substr(0, colon), &used);
        if (used != colon || nn < 1) throw std::invalid_argument("count");
        if (static_cast<unsigned long>(nn) > kMaxAxisSamples)
            throw ValueError(std::string(option) + " '" + text + "': at most " + std::to_string(kMaxAxisSamples) +
                             " samples per axis");
        const std::string s = text.substr(colon + 1);
        step = std::stod(s, &used);
        if (used != s.size() || !(step > 0.0)) throw std::invalid_argument("step");
        n = static_cast<std::size_t>(nn);
    } catch (const ValueError&) {
        throw;
    } catch (const std::exception&) {
        throw ValueError(std::string(option) + " '" + text + "': expected COUNT:STEP_DEG, e.g. 18:5");
    }
}

struct GridOptions {
    std::string theta_h = "18:5", theta_d = "5:15", phi_h = "24:15";
    double phi_dDeg = 90.0;
    void add(CLI::App& app) {
        app.add_option("--theta-h", theta_h, "theta_h samples as COUNT:STEP_DEG from 0 (paper: 18:5)")
            ->capture_default_str();
        app.add_option("--theta-d", theta_d, "theta_d samples as COUNT:STEP_DEG from 0 (paper: 5:15)")
            ->capture_default_str();
        app.add_option("--phi-h", phi_h, "phi_h samples as COUNT:STEP_DEG from 0 (paper: 24:15)")
            ->capture_default_str();
        app.add_option("--phi-d", phi_dDeg, "fixed phi_d in degrees (paper: 90)")->capture_default_str();
    }
    AngularGrid grid() const {
        std::size_t a, b, c;
        double sa, sb, sc;
        parseAxis(theta_h, "--theta-h", a, sa);
        parseAxis(theta_d, "--theta-d", b, sb);
        parseAxis(phi_h, "--phi-h", c, sc);
        AngularGrid g = AngularGrid::uniformDeg(a, sa, b, sb, c, sc, phi_dDeg);
        g.validate();
        return g;
    }
};

}  // namespace anicoat::device::tools
