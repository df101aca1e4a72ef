// pnsimp — reading and writing meshes (OBJ, PLY, OFF, STL, glTF 2.0 .gltf/.glb, and *.gz of each),
// and the GPU-ready PN patch file of a base mesh (layout: docs/pn-export.md).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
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
    /// What the file carried that the mesh does not hold, one line each ("2 skins", "normals
    /// (vn): they differ between faces at a vertex"): the command line prints each as a warning.
    std::vector<std::string> dropped;
    std::string attributes;  ///< what the mesh carries besides positions (describe_attributes)
    std::string scene;       ///< glTF: "3 nodes, 2 meshes (3 primitives), 4 materials, 1 texture, 1 image"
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
/// `progress`, if set, is called on the calling thread with 0 between slabs of the file's bytes
/// and of decompression, then with the fraction of the file parsed every 65,536 lines or records
/// (OBJ, OFF, PLY, STL); returning false cancels (Error(Cancelled)). A .gz of a binary PLY or STL or of
/// an OBJ is read twice, streamed (once to find its inflated length, then to parse it), and those
/// two passes report from 0 to 0.5 and from 0.5 to 1.
ReadResult read_mesh(const std::string& path, const std::function<bool(double)>& progress = {});

/// The same from bytes in memory: `name` picks the format by its extension (as for read_mesh)
/// and names the data in messages; a .gltf's external buffers resolve against its folder.
ReadResult read_mesh_from_memory(std::string_view data, const std::string& name,
                                 const std::function<bool(double)>& progress = {});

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
    /// Called on the calling thread with the share of the records formatted, every 65,536 of
    /// them (OBJ, OFF, PLY, STL), then with 1 between slabs of compression and of the file's
    /// bytes; returning false cancels (Error(Cancelled)): the temporary file is removed, and an
    /// existing file at the path stays as it was.
    std::function<bool(double)> progress;
};

/// What a writer could not put in its format, one line each ("vertex colours (.stl has none)").
struct WriteReport {
    std::vector<std::string> not_written;
};

/// Writes by extension: .obj .ply .off .stl .gltf .glb, optionally followed by .gz.
/// Attributes: OBJ writes uv (vt), colours ("v x y z r g b"), materials (usemtl, and mtllib for
/// the libraries the mesh was read with, named from the output's folder); PLY uv and colours;
/// glTF all but groups, an OBJ library's materials (Kd, d, map_Kd) as glTF materials with their
/// textures; what the format cannot hold is listed in the report.
/// The data goes to a temporary file in the same folder that is renamed over `path` only when
/// complete, so a failure never leaves a partial file nor touches an existing one.
/// Throws Error: Io, Unsupported.
WriteReport write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options = {});

/// Refuses, before any work, outputs that would lose what the user has, or fail only once the
/// work is done. Error(Io): an output's folder does not exist, or the output is a folder.
/// Error(InvalidArgument): an output names one of `inputs` (it would be replaced by its own
/// result), or an earlier output (the later file would replace it). Two paths name one file
/// where they are the same file (links followed, hard links too), or resolve to the same path.
void require_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs);

/// Error(Unsupported), with the message read_mesh would give, unless `path`'s extension is a mesh
/// format that read_mesh and write_mesh know: for an output checked before the work.
void require_mesh_format(const std::string& path);

/// Writes several meshes into one glTF (.gltf) or GLB (.glb) file, each its own named mesh and
/// node of the scene (e.g. levels of detail side by side); written like write_mesh.
/// Throws Error(Unsupported) for another extension.
void write_gltf_meshes(const std::string& path, const std::vector<std::pair<std::string, const TriangleMesh*>>& meshes,
                       const WriteOptions& options = {});

/// A glTF 2.0 asset (.gltf or .glb) kept whole, for simplifying a scene into the same scene:
/// nodes and their transforms, materials, textures, samplers, images, cameras and animations stay
/// as read, and only the triangles of its mesh primitives are replaced. Each triangle primitive
/// is one TriangleMesh in its mesh's own frame (node transforms not applied), with its normals,
/// TEXCOORD_0/1 and COLOR_0; a mesh drawn by several nodes appears once.
class GltfScene {
public:
    struct Primitive {
        std::size_t mesh = 0, primitive = 0;  ///< indices in the asset
        std::string name;                     ///< "<mesh name or mesh_<i>>/<primitive index>"
        int material = -1;                    ///< the asset's material index (−1: none)
        std::size_t instances = 0;            ///< nodes of the default scene that draw its mesh
        TriangleMesh geometry;                ///< as read; replace it, and write() writes it
    };
    /// Throws as read_mesh does for a glTF.
    static GltfScene read(const std::string& path);
    GltfScene(GltfScene&&) noexcept;
    GltfScene& operator=(GltfScene&&) noexcept;
    ~GltfScene();

    std::vector<Primitive> primitives;
    /// What the asset holds that the primitives' meshes do not carry (skins, morph targets,
    /// TANGENT, other attributes, point and line primitives, extensions), one line each.
    std::vector<std::string> not_carried;

    struct Counts {
        std::size_t nodes = 0, meshes = 0, materials = 0, textures = 0, samplers = 0, images = 0, animations = 0, skins = 0;
    };
    Counts counts() const;

    /// Writes the asset with each primitive's current geometry, by extension (.gltf or .glb,
    /// the other form allowed): a fresh binary buffer holds the new geometry and every buffer view
    /// the rest of the asset still uses; attributes a primitive no longer matches (TANGENT,
    /// skins' JOINTS/WEIGHTS, morph targets) are left out, as not_carried says. Images: those in
    /// the binary buffer stay there; a GLB embeds external images; a .gltf names them from its
    /// own folder. Written as write_mesh writes (temporary file, then rename).
    /// Throws Error: Io, Unsupported (another extension).
    void write(const std::string& path) const;
    /// The same with the scene once per level of detail: a root node "lod<i>" over a copy of the
    /// scene's nodes and meshes whose primitives have `levels[i][k]` (k: the index in
    /// `primitives`) as geometry; materials, textures and images are shared by every level.
    /// Throws as write(), and Error(InvalidArgument) if a level has the wrong number of meshes.
    void write_levels(const std::string& path, const std::vector<std::vector<const TriangleMesh*>>& levels) const;

private:
    GltfScene();
    struct Model;
    std::unique_ptr<Model> model_;
};

/// How a material looks, for a viewer: its base colour (glTF baseColorFactor; OBJ Kd and d) and,
/// where it has one, its base colour texture as the file's encoded bytes (PNG or JPEG).
struct MaterialLook {
    std::string name;
    std::array<double, 4> color{1, 1, 1, 1};
    std::string image;      ///< encoded image bytes; empty: no texture
    std::string mime_type;  ///< "image/png" or "image/jpeg" when `image` is set
};
struct MaterialLooks {
    std::vector<MaterialLook> looks;    ///< one per entry of the mesh's `materials`, in order
    std::vector<std::string> problems;  ///< what could not be read (a library, a texture), one line each
};
/// The looks of `mesh`'s materials, read from `path` (the file `mesh` was read from): a glTF's
/// materials, an OBJ's material libraries. A material the file does not describe (a PLY's, a
/// name with no definition) is white with no texture. Throws as read_mesh does for the file.
MaterialLooks read_material_looks(const std::string& path, const TriangleMesh& mesh);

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
