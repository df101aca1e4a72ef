// The pnsimp subcommands: each registers its options on the CLI11 app and returns the function
// that runs it. Errors propagate as pnsimp::Error and are mapped to exit codes in main.cpp.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace pnsimp::cli {

using Command = std::function<int()>;

/// Refuses, before any work, an output path whose folder does not exist (Error::Io naming it),
/// so a long run does not end in a write failure after some of its files were written.
void require_output_folder(const std::string& path);

Command add_info(CLI::App& app);
Command add_tessellate(CLI::App& app);
Command add_demo(CLI::App& app);
Command add_simplify(CLI::App& app);
Command add_features(CLI::App& app);
Command add_measure(CLI::App& app);
Command add_render(CLI::App& app);
Command add_figure(CLI::App& app);
Command add_lod(CLI::App& app);

}  // namespace pnsimp::cli
