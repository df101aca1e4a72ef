// Ctrl-C and kill: a prompt exit that leaves no partial output file (the CLI only).
#pragma once
#include <string>

namespace pnsimp::cli {

/// Blocks SIGINT, SIGTERM and SIGHUP in this thread (and so in every thread started later) and
/// starts a thread that waits for them: on one it removes the temporary files of the registered
/// outputs, says so on stderr and exits with 128 + the signal number. Call first in main.
void install_interrupt_handler();

/// An output path whose temporary files (see pnsimp::temporary_path_prefix) are removed on
/// interruption. Finished outputs are complete files and stay.
void register_output(const std::string& path);

}  // namespace pnsimp::cli
