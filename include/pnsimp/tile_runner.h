// pnsimp — running the tiles of a large input in other processes or on other machines.
//
// An input of 2^18 faces or more collapses in spatial tiles (docs/method.md#tiles). By default
// the tiles run on this process's threads. With SimplifyOptions::tile_runner they run wherever
// the runner sends them (a cluster's workers, a batch queue): simplify() writes each tile as a
// file into a folder that every process can reach, the runner sees to it that run_tile_file()
// turns each into its result, and simplify() reads the results and goes on. The output is the
// same, byte for byte, as that of the run on threads.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace pnsimp {

struct TileRunner {
    /// A folder every process that runs tiles can read and write (a shared file system, or an
    /// object store mounted as a path). Each tiled collapse makes its own new subfolder in it,
    /// and removes it when it is done or fails; nothing else in the folder is touched.
    std::string folder;
    /// Called once per tiled collapse, from the thread that called simplify(), with the paths of
    /// the tile files written and of the results to make. It must return once
    /// run_tile_file(inputs[k], outputs[k]) has completed for every k, in any process and order;
    /// running one twice (a worker lost and its task run again) does no harm. It may call
    /// `progress` (on the same thread) with the fraction of the tiles done, which reaches
    /// SimplifyOptions::progress; a false return asks it to stop. What it throws leaves
    /// simplify().
    std::function<void(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs,
                       const std::function<bool(double)>& progress)>
        run;
};

/// Runs one tile that a TileRunner was given and writes its result to `output`, whole or not at
/// all (a temporary name, then a rename). Runs on one thread. Throws Error(Io) for a file that
/// cannot be read or written and Error(Parse) for one that is not a tile file of this version
/// of pnsimp.
void run_tile_file(const std::string& input, const std::string& output);

}  // namespace pnsimp
