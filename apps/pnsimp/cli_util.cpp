// Checks shared by the commands.
#include <filesystem>

#include "commands.h"
#include "pnsimp/errors.h"

namespace pnsimp::cli {

void require_output_folder(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::absolute(fs::path(path)).parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw Error(ErrorKind::Io, path + ": cannot write there: folder " + dir.string() + " does not exist");
}

}  // namespace pnsimp::cli
