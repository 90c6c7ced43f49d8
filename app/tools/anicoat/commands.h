// Subcommands of the anicoat executable. Each add*Commands registers its subcommands on the
// application; a callback reports its exit status through `rc`.
#pragma once

// CLI11 is forward-declared: only the files that define options include <CLI/CLI.hpp>.
namespace CLI {
class App;
}  // namespace CLI

namespace anicoat::cli {

void addDatasetCommands(CLI::App& app, int& rc);    // info, validate
void addSynthCommands(CLI::App& app, int& rc);      // synth
void addImportCommands(CLI::App& app, int& rc);     // import
void addFrameworkCommands(CLI::App& app, int& rc);  // reconstruct, compare
void addModelCommands(CLI::App& app, int& rc);      // fit, edit, slice, transfer
void addRenderCommands(CLI::App& app, int& rc);     // render, figure
void addDemoCommands(CLI::App& app, int& rc);       // demo, plot-slices

}  // namespace anicoat::cli
