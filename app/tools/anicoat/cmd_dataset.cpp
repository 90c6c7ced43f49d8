// anicoat info / validate.
#include <iostream>
#include <memory>
#include <string>
#include <CLI/CLI.hpp>

#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/dataset/dataset.h"
#include "commands.h"

namespace anicoat::cli {

void addDatasetCommands(CLI::App& app, int& rc) {
    auto dir = std::make_shared<std::string>();
    CLI::App* info = app.add_subcommand("info", "Print a coating's grid, slices, sizes and BRDF range");
    info->add_option("DIR", *dir, "Coating folder")->required();
    info->callback([dir, &rc] {
        LoadOptions o;
        const Coating c = loadCoating(*dir, o);
        std::cout << describeCoating(c);
        if (c.anisotropic) std::cout << describeAzimuthCandidates(c.grid, c.anisotropic->values);
        rc = 0;
    });

    auto vdir = std::make_shared<std::string>();
    CLI::App* validate = app.add_subcommand("validate", "Check a coating folder; exit 1 listing every problem");
    validate->add_option("DIR", *vdir, "Coating folder")->required();
    validate->callback([vdir, &rc] {
        const auto issues = validateDataset(*vdir);
        if (issues.empty()) {
            std::cout << *vdir << ": valid coating\n";
            rc = 0;
            return;
        }
        for (const auto& i : issues) std::cerr << i.message << "\n";
        std::cerr << *vdir << ": " << issues.size() << " problem" << (issues.size() == 1 ? "" : "s") << "\n";
        rc = 1;
    });
}

}  // namespace anicoat::cli
