// Outputs checked before the work that makes them (pnsimp/io.h: require_outputs).
#include <filesystem>
#include <system_error>

#include "pnsimp/errors.h"
#include "pnsimp/io.h"

namespace pnsimp {
namespace {

namespace fs = std::filesystem;

// The path as the file system resolves it: links followed as far as the path exists, then
// normalised. Without a file system answer, the absolute path as written, normalised.
fs::path resolved(const std::string& path) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(fs::path(path)), ec);
    if (ec || p.empty()) p = fs::absolute(fs::path(path)).lexically_normal();
    return p;
}

// One file: the same file where both exist (hard links too), else the same resolved path.
bool same_file(const std::string& a, const std::string& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) {
        const bool same = fs::equivalent(a, b, ec);
        if (!ec) return same;
    }
    return resolved(a) == resolved(b);
}

}  // namespace

void require_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs) {
    for (std::size_t i = 0; i < outputs.size(); ++i) {
        const std::string& out = outputs[i];
        std::error_code ec;
        const fs::path dir = fs::absolute(fs::path(out)).parent_path();
        if (!fs::is_directory(dir, ec))
            throw Error(ErrorKind::Io, out + ": cannot write there: folder " + dir.string() + " does not exist");
        if (fs::is_directory(fs::path(out), ec)) throw Error(ErrorKind::Io, out + ": is a folder, not a file to write");
        for (const std::string& in : inputs)
            if (same_file(in, out))
                throw Error(ErrorKind::InvalidArgument,
                            out + ": is the input " + in + ", which would be replaced by its own result; write it elsewhere");
        for (std::size_t k = 0; k < i; ++k)
            if (same_file(outputs[k], out))
                throw Error(ErrorKind::InvalidArgument, out + ": named for two outputs, and the second would replace the first");
    }
}

}  // namespace pnsimp
