// Files written whole or not at all (util/atomic_file.h).
#include "util/atomic_file.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "pnsimp/errors.h"
#include "util/progress_check.h"

namespace pnsimp {

namespace fs = std::filesystem;

namespace {
// Writes go in slabs of this size with a cancel point between them: about 0.1 s each on this
// project's machine (the readers' slab, io/mesh_io.cpp).
constexpr std::size_t kWriteSlab = std::size_t(32) << 20;
}  // namespace

std::string temporary_path_prefix(const std::string& path) {
    const fs::path target(path);
    fs::path dir = target.parent_path();
    if (dir.empty()) dir = ".";
    std::string name = ".";  // appended piecewise: GCC 12 warns (-Wrestrict) on the chained form
    name.append(target.filename().string()).append(".tmp").append(std::to_string(::getpid())).append("-");
    return (dir / name).string();
}

void write_file_atomically(const std::string& path, const std::string& bytes, const std::function<bool(double)>& progress) {
    const fs::path target(path);
    std::error_code ec;
    if (fs::is_directory(target, ec)) throw Error(ErrorKind::Io, path + ": is a directory");
    fs::path dir = target.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec)) throw Error(ErrorKind::Io, path + ": folder " + dir.string() + " does not exist");
    std::string tmp_name = temporary_path_prefix(path);
    tmp_name.append(std::to_string(std::random_device{}()));
    const fs::path tmp(tmp_name);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error(ErrorKind::Io, path + ": cannot write in " + dir.string() + " (" + std::strerror(errno) + ")");
        for (std::size_t done = 0; done < bytes.size() && out; done += kWriteSlab) {
            try {
                report_progress(progress, 1, "writing");
            } catch (...) {
                out.close();
                fs::remove(tmp, ec);
                throw;
            }
            out.write(bytes.data() + done, std::streamsize(std::min(kWriteSlab, bytes.size() - done)));
        }
        out.flush();
        if (!out) {
            out.close();
            fs::remove(tmp, ec);
            throw Error(ErrorKind::Io, path + ": write failed (disk full?)");
        }
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        std::error_code ec2;
        fs::remove(tmp, ec2);
        throw Error(ErrorKind::Io, path + ": cannot rename temporary file into place (" + ec.message() + ")");
    }
}

}  // namespace pnsimp
