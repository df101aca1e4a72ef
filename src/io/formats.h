// The per-format readers and writers behind read_mesh / write_mesh (internal).
// Readers take the whole (decompressed) file in memory, except that binary PLY, binary STL and OBJ
// files, and their .gz, are streamed; writers return the file's bytes.
#pragma once
#include <array>
#include <cctype>
#include <filesystem>
#include <functional>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pnsimp/io.h"
#include "util/progress_check.h"

namespace pnsimp::io {

/// The path's last extension, lower-cased (".GLB" -> ".glb"; "" if it has none): formats and
/// image types are chosen by it, in any case.
inline std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

/// `progress` as read_mesh's (a cancel point every 65,536 lines or records).
using ReadProgress = std::function<bool(double)>;
/// `base_dir` resolves the material libraries an OBJ names.
ReadResult read_obj(std::string_view data, const std::string& source, const std::string& base_dir,
                    const ReadProgress& progress = {});
/// The same from a stream of `total` bytes (a file, or a .gz file's inflated bytes), named
/// `source`, read a slab of whole lines at a time rather than held whole.
ReadResult read_obj_stream(std::istream& in, std::size_t total, const std::string& source, const std::string& base_dir,
                           const ReadProgress& progress = {});
ReadResult read_off(std::string_view data, const std::string& source, const ReadProgress& progress = {});
ReadResult read_ply(std::string_view data, const std::string& source, const ReadProgress& progress = {});
/// A binary PLY from a stream at its start (a file, or a .gz file's inflated bytes), named
/// `source`, its body read a slab at a time rather than held whole beside the mesh; nullopt for
/// an ASCII PLY, or a header that does not parse, which the caller reads whole (and whose errors
/// it reports). `size()` gives the stream's length in bytes, and is asked only once the header
/// is known to be binary (finding the length of a .gz file's inflated bytes takes a pass over
/// them).
std::optional<ReadResult> read_binary_ply_stream(std::istream& in, const std::function<std::size_t()>& size,
                                                 const std::string& source, const ReadProgress& progress = {});
ReadResult read_stl(std::string_view data, const std::string& source, const ReadProgress& progress = {});
/// A binary STL from a stream at its start (named `source`, `size()` its length in bytes), its
/// facets read a slab at a time; nullopt where the length is not the one its count makes (ASCII,
/// or not STL), which the caller reads whole (and whose errors it reports).
std::optional<ReadResult> read_binary_stl_stream(std::istream& in, const std::function<std::size_t()>& size,
                                                 const std::string& source, const ReadProgress& progress = {});
/// `base_dir` resolves external buffers of a .gltf; `binary` selects GLB.
ReadResult read_gltf(std::string_view data, const std::string& source, const std::string& base_dir, bool binary);

/// The cancel points of a writer's loops: item() once per vertex, face or other record written,
/// and every 65,536 items WriteOptions::progress gets the share of `total` done (a cancel throws
/// Error(Cancelled) before any byte reaches the disk).
class WriteCheckpoints {
public:
    WriteCheckpoints(const WriteOptions& o, std::size_t total) : progress_(o.progress), total_(double(total ? total : 1)) {}
    void item() {
        if (is_checkpoint_item(done_++) && progress_) report_progress(progress_, double(done_) / total_, "writing");
    }

private:
    const std::function<bool(double)>& progress_;
    double total_;
    std::size_t done_ = 0;
};

/// `output_dir`: the folder the file goes to, from which its material libraries are named.
std::string write_obj(const TriangleMesh& mesh, const WriteOptions& options, const std::string& output_dir);
std::string write_off(const TriangleMesh& mesh, const WriteOptions& options);
std::string write_ply(const TriangleMesh& mesh, const WriteOptions& options);
std::string write_stl(const TriangleMesh& mesh, const WriteOptions& options);
/// `output_dir` names external textures from the output's folder (.gltf); what cannot be written
/// is appended to `not_written`.
std::string write_gltf(const TriangleMesh& mesh, const WriteOptions& options, bool binary, const std::string& output_dir,
                       std::vector<std::string>& not_written);
std::string write_gltf_meshes(const std::vector<std::pair<std::string, const TriangleMesh*>>& meshes,
                              const WriteOptions& options, bool binary, const std::string& output_dir,
                              std::vector<std::string>& not_written);

/// What a glTF can hold of an OBJ material: diffuse colour and opacity, diffuse texture.
struct MtlMaterial {
    std::string name;
    std::array<double, 4> color{1, 1, 1, 1};  ///< Kd, and d (or 1 − Tr)
    std::string texture;                      ///< map_Kd, resolved against the library's folder; empty: none
};
/// The materials of these .mtl files, in order; a library that cannot be read is named in `problems`.
std::vector<MtlMaterial> read_mtl_files(const std::vector<std::string>& libraries, std::vector<std::string>& problems);

/// "image/png" or "image/jpeg" by the bytes' signature (which a wrong extension or mimeType does
/// not change); empty for anything else.
inline std::string image_mime_type(const std::string& bytes) {
    if (bytes.rfind("\x89PNG\r\n\x1a\n", 0) == 0) return "image/png";
    if (bytes.rfind("\xff\xd8\xff", 0) == 0) return "image/jpeg";
    return {};
}

/// The looks of a glTF's materials, named as read_gltf names them ("material_<i>" for a material
/// without a name); images that are neither PNG nor JPEG, or cannot be read, go to `problems`.
std::vector<MaterialLook> gltf_material_looks(std::string_view data, const std::string& source, const std::string& base_dir,
                                              bool binary, std::vector<std::string>& problems);

/// The bytes of a mesh file, decompressed if it ends in .gz; `extension` gets its inner extension
/// (".obj", ...). Throws Error: Io, Unsupported (an unknown extension).
std::string read_file_contents(const std::string& path, std::string& extension);

/// Shortest decimal text that reads back to exactly `v` (std::to_chars).
void append_number(std::string& out, double v);

/// A number read from a file as text for a message: integers as such, anything else (huge, NaN,
/// fractional) in %.17g, never through an out-of-range integer conversion.
std::string number_text(double v);

/// Appends a face of `n` corners (already 0-based and range-checked) fan-triangulated.
void add_polygon(TriangleMesh& mesh, const std::uint32_t* corners, std::size_t n, ReadReport& report);

}  // namespace pnsimp::io
