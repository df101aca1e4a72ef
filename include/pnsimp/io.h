// pnsimp — reading and writing meshes (OBJ, PLY, OFF, STL, glTF 2.0 .gltf/.glb, and *.gz of each),
// and the GPU-ready PN patch file of a base mesh (layout: docs/pn-export.md).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// What a reader saw besides the triangles.
struct ReadReport {
    std::string format;              ///< "obj", "ply-binary-le", "off", "stl-ascii", "glb", ...
    bool compressed = false;         ///< the file was gzip-compressed
    std::size_t source_faces = 0;    ///< polygons as stored (before fan triangulation)
    std::size_t polygons_split = 0;  ///< polygons with more than 3 corners, fan-triangulated
    std::size_t welded = 0;          ///< STL only: corners merged with a bit-identical position
    bool file_normals = false;       ///< the file carried per-vertex normals (kept in mesh.normals)
};

struct ReadResult {
    TriangleMesh mesh;
    ReadReport report;
};

/// Reads a mesh; the format is chosen by extension (case-insensitive; a trailing ".gz" means
/// gzip). Polygons are fan-triangulated (v0 v1 v2, v0 v2 v3, ...). STL corners with bit-identical
/// positions are welded. glTF: triangles of every mesh reachable from the default scene (all
/// nodes if there is none), node transforms applied.
/// Throws Error: Io (cannot open/read), Unsupported (extension or format feature), Parse
/// (malformed or truncated: the message names the file and the line or element), InvalidMesh
/// (NaN/Inf coordinate, index out of range or negative, face with < 3 corners, no face at all).
ReadResult read_mesh(const std::string& path);

/// The same from bytes in memory: `name` picks the format by its extension (as for read_mesh)
/// and names the data in messages; a .gltf's external buffers resolve against its folder.
ReadResult read_mesh_from_memory(std::string_view data, const std::string& name);

/// A named float per vertex, written as a PLY vertex property (other formats ignore it).
struct VertexProperty {
    std::string name;
    std::vector<float> values;  ///< #V values
};

struct WriteOptions {
    bool ascii = false;          ///< PLY and STL: ASCII instead of binary little-endian
    bool write_normals = true;   ///< write mesh.normals where the format has normals
    std::vector<VertexProperty> vertex_properties;                ///< PLY only
    std::vector<std::array<std::uint8_t, 3>> vertex_colors;       ///< PLY only: empty or #V RGB
};

/// Writes by extension: .obj .ply .off .stl .gltf .glb, optionally followed by .gz.
/// The data goes to a temporary file in the same folder that is renamed over `path` only when
/// complete, so a failure never leaves a partial file nor touches an existing one.
/// Throws Error: Io, Unsupported.
void write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options = {});

/// Writes several meshes into one glTF (.gltf) or GLB (.glb) file, each its own named mesh and
/// node of the scene (e.g. levels of detail side by side); written like write_mesh.
/// Throws Error(Unsupported) for another extension.
void write_gltf_meshes(const std::string& path, const std::vector<std::pair<std::string, const TriangleMesh*>>& meshes,
                       const WriteOptions& options = {});


struct PNExportOptions {
    /// The crease rule of the tessellation the data is for (`tessellate --crease-angle`); 0 = off.
    double crease_angle_deg = 0;
    /// Scalars as float64 instead of float32. With float64 data, the evaluation rule of
    /// docs/pn-export.md reproduces `tessellate` exactly (every bit of its doubles).
    bool float64 = false;
};

/// The file's bytes: the 8-byte magic "PNSIMPPN", a uint32 JSON header length, the JSON header
/// (padded with spaces to a multiple of 8 bytes from the file start), then the binary body:
/// V vertex records (position, normal) and F face records (3 uint32 vertex indices, uint32 flags —
/// bit k: edge k, corner k → k+1, is a crease with a straight boundary curve —, then the control
/// points b300 b030 b003 b210 b120 b021 b012 b102 b201 b111 and the normal coefficients
/// n200 n020 n002 n110 n011 n101 as 3 scalars each), all little-endian. Degenerate base faces
/// (a repeated index) are left out, as `tessellate` leaves them out.
/// Throws Error(InvalidArgument) if the mesh has no normals or no non-degenerate face.
std::string pn_export_bytes(const TriangleMesh& base, const PNExportOptions& options = {});

/// pn_export_bytes written to `path` as write_mesh writes (temporary file, then rename).
/// Throws Error: InvalidArgument, Io.
void write_pn_export(const std::string& path, const TriangleMesh& base, const PNExportOptions& options = {});

}  // namespace pnsimp
