// anicoat: capture, model, edit and view anisotropic effect coatings (command-line front end).
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>

#include <nlohmann/json.hpp>
#include <CLI/CLI.hpp>

#include "anicoat/core/util/error.h"
#include "anicoat/core/util/parameter_flags.h"
#include "commands.h"

namespace {

// One line for a file-system failure: the path(s) and the reason, without the library's prefix.
std::string describe(const std::filesystem::filesystem_error& e) {
    std::string s;
    if (!e.path1().empty()) s += e.path1().string();
    if (!e.path2().empty()) s += (s.empty() ? "" : " -> ") + e.path2().string();
    return (s.empty() ? std::string() : s + ": ") + e.code().message();
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"anicoat: capture, model, edit and render anisotropic effect coatings"};
    app.require_subcommand(1);
    int rc = 0;
    anicoat::cli::addDatasetCommands(app, rc);
    anicoat::cli::addSynthCommands(app, rc);
    anicoat::cli::addImportCommands(app, rc);
    anicoat::cli::addFrameworkCommands(app, rc);
    anicoat::cli::addModelCommands(app, rc);
    anicoat::cli::addRenderCommands(app, rc);
    anicoat::cli::addDemoCommands(app, rc);
    // Everything a user can cause (a bad file, a read-only folder, a mistyped value, an input
    // asking for more memory than there is) ends in one line and exit status 1; only broken
    // invariants of anicoat itself are "internal errors" (status 2).
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const anicoat::Error& e) {
        // The libraries name their parameters; the user typed flags.
        std::cerr << "anicoat: "
                  << anicoat::renameParameters(e.what(), {{"anglesCsv", "--angles"},
                                                          {"phi_hDeg", "--phi-h"},
                                                          {"pixelPitchUm", "--pixel-pitch-um"},
                                                          {"scale", "--scale"},
                                                          {"crop", "--crop"},
                                                          {"intensity", "--intensity"},
                                                          {"params", "--params"}})
                  << "\n";
        return 1;
    } catch (const std::filesystem::filesystem_error& e) {
        std::cerr << "anicoat: " << describe(e) << "\n";
        return 1;
    } catch (const nlohmann::json::exception& e) {
        std::cerr << "anicoat: a JSON value has the wrong type or is missing: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        std::cerr << "anicoat: out of memory: the input asks for more memory than this machine has\n";
        return 1;
    } catch (const anicoat::InvariantError& e) {
        std::cerr << "anicoat: internal error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "anicoat: internal error: " << e.what() << "\n";
        return 2;
    }
    return rc;
}
