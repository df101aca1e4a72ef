// Files as whole byte strings (util/whole_file.h).
#include "util/whole_file.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "pnsimp/errors.h"
#include "util/huge_page_allocator.h"
#include "util/progress_check.h"

namespace pnsimp {

namespace fs = std::filesystem;

std::ifstream open_for_reading(const std::string& path, std::size_t& size) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw Error(ErrorKind::Io, path + ": is a directory, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorKind::Io, path + ": cannot open for reading (" + std::strerror(errno) + ")");
    in.seekg(0, std::ios::end);
    const auto end = in.tellg();
    if (end < 0) throw Error(ErrorKind::Io, path + ": cannot determine file size");
    size = std::size_t(end);
    in.seekg(0);
    return in;
}

std::string read_whole_file(const std::string& path, const std::function<bool(double)>& progress) {
    std::size_t total = 0;
    std::ifstream in = open_for_reading(path, total);
    // Reserved, then grown a slab at a time: resizing it whole at once would clear every byte
    // first, a long step with no cancel point on a large file.
    std::string data;
    reserve_on_huge_pages(data, total);
    for (std::size_t done = 0; done < total; done += kIoSlab) {
        report_progress(progress, 0, "reading");
        const std::size_t n = std::min(kIoSlab, total - done);
        data.resize(done + n);
        in.read(data.data() + done, std::streamsize(n));
        if (!in) throw Error(ErrorKind::Io, path + ": read failed");
    }
    return data;
}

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
        for (std::size_t done = 0; done < bytes.size() && out; done += kIoSlab) {
            try {
                report_progress(progress, 1, "writing");
            } catch (...) {
                out.close();
                fs::remove(tmp, ec);
                throw;
            }
            out.write(bytes.data() + done, std::streamsize(std::min(kIoSlab, bytes.size() - done)));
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
