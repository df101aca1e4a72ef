// Checks shared by the commands.
#include <fmt/core.h>

#include <filesystem>

#include "commands.h"
#include "report.h"
#include "io/formats.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"

namespace pnsimp::cli {

ReadResult read_input(const std::string& path, bool progress) {
    ProgressLine line(progress, "reading");
    ReadResult r = read_mesh(path, [&](double f) { return line.update(f); });
    line.finish();
    for (const std::string& d : r.report.dropped) fmt::print(stderr, "warning: {}: not kept: {}\n", path, d);
    return r;
}

void write_output(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options) {
    const WriteReport w = write_mesh(path, mesh, options);
    for (const std::string& d : w.not_written) fmt::print(stderr, "warning: {}: not written: {}\n", path, d);
}

bool is_gltf(const std::string& path) {
    const std::string ext = io::lower_extension(path);
    return ext == ".gltf" || ext == ".glb";
}

}  // namespace pnsimp::cli
