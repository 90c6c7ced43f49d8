// anicoat: capture, model, edit and view anisotropic effect coatings (command-line front end).
#include <exception>
#include <iostream>

#include "anicoat/core/error.h"
#include "cli/commands.h"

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
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const anicoat::Error& e) {
        std::cerr << "anicoat: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "anicoat: internal error: " << e.what() << "\n";
        return 2;
    }
    return rc;
}
