// glTF 2.0 (.gltf and .glb) through tinygltf: triangles of every mesh in the scene, node
// transforms applied; writing one mesh with positions, normals and 32-bit indices.
#include <tiny_gltf.h>

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include "util/whole_file.h"
#include "io/formats.h"
#include "pnsimp/errors.h"

namespace pnsimp::io {
namespace {

using Mat4 = std::array<double, 16>;  // column-major, as glTF

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[std::size_t(k * 4 + rr)] * b[std::size_t(c * 4 + k)];
            r[std::size_t(c * 4 + rr)] = s;
        }
    return r;
}

Mat4 node_matrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) {
        Mat4 m;
        for (int i = 0; i < 16; ++i) m[std::size_t(i)] = n.matrix[std::size_t(i)];
        return m;
    }
    Mat4 t = identity(), r = identity(), s = identity();
    if (n.translation.size() == 3) t[12] = n.translation[0], t[13] = n.translation[1], t[14] = n.translation[2];
    if (n.rotation.size() == 4) {
        const double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
        r = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
             2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
             2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
             0, 0, 0, 1};
    }
    if (n.scale.size() == 3) s[0] = n.scale[0], s[5] = n.scale[1], s[10] = n.scale[2];
    return mul(t, mul(r, s));
}

Vec3 apply_point(const Mat4& m, const Vec3& p) {
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

// Normal matrix: cofactor of the upper 3×3 (inverse transpose up to scale; normalised after).
Vec3 apply_normal(const Mat4& m, const Vec3& n) {
    const Vec3 c0{m[0], m[1], m[2]}, c1{m[4], m[5], m[6]}, c2{m[8], m[9], m[10]};
    const Vec3 r0 = cross(c1, c2), r1 = cross(c2, c0), r2 = cross(c0, c1);
    return normalized(r0 * n.x + r1 * n.y + r2 * n.z);
}

class AccessorView {
public:
    AccessorView(const tinygltf::Model& m, int index, const std::string& src, const char* what) {
        if (index < 0 || index >= int(m.accessors.size())) fail(src, what, "accessor index out of range");
        const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
        if (a.sparse.isSparse) fail(src, what, "sparse accessors are not supported");
        if (a.bufferView < 0 || a.bufferView >= int(m.bufferViews.size())) fail(src, what, "missing buffer view");
        const tinygltf::BufferView& bv = m.bufferViews[std::size_t(a.bufferView)];
        if (bv.buffer < 0 || bv.buffer >= int(m.buffers.size())) fail(src, what, "missing buffer");
        const auto& buf = m.buffers[std::size_t(bv.buffer)].data;
        comp_ = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
        ncomp_ = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
        if (comp_ <= 0 || ncomp_ <= 0) fail(src, what, "bad component type");
        type_ = a.componentType;
        normalized_ = a.normalized;
        stride_ = bv.byteStride ? bv.byteStride : std::size_t(comp_ * ncomp_);
        count_ = a.count;
        const std::size_t begin = bv.byteOffset + a.byteOffset;
        const std::size_t need = count_ ? begin + stride_ * (count_ - 1) + std::size_t(comp_ * ncomp_) : begin;
        if (need > bv.byteOffset + bv.byteLength || bv.byteOffset + bv.byteLength > buf.size())
            fail(src, what, "accessor reaches past the end of its buffer");
        data_ = buf.data() + begin;
    }
    std::size_t count() const { return count_; }
    int components() const { return ncomp_; }
    int component_type() const { return type_; }
    /// Component k of element i; a normalized integer as glTF defines it (unsigned: c / max,
    /// signed: max(c / max, −1)).
    double get(std::size_t i, int k) const {
        const unsigned char* p = data_ + i * stride_ + std::size_t(k * comp_);
        auto norm = [&](double c, double max) { return normalized_ ? std::max(c / max, -1.0) : c; };
        switch (type_) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t u; std::memcpy(&u, p, 4); return u; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t u; std::memcpy(&u, p, 2); return norm(u, 65535); }
            case TINYGLTF_COMPONENT_TYPE_SHORT: { std::int16_t u; std::memcpy(&u, p, 2); return norm(u, 32767); }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return norm(*p, 255);
            case TINYGLTF_COMPONENT_TYPE_BYTE: { std::int8_t u; std::memcpy(&u, p, 1); return norm(u, 127); }
            case TINYGLTF_COMPONENT_TYPE_DOUBLE: { double d; std::memcpy(&d, p, 8); return d; }
            default: return std::numeric_limits<double>::quiet_NaN();
        }
    }

private:
    [[noreturn]] static void fail(const std::string& src, const char* what, const char* why) {
        throw Error(ErrorKind::Parse, src + ": " + what + ": " + why);
    }
    const unsigned char* data_ = nullptr;
    std::size_t stride_ = 0, count_ = 0;
    int comp_ = 0, ncomp_ = 0, type_ = 0;
    bool normalized_ = false;
};

// Images are not decoded: their encoded bytes are kept as they are, to be written back.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                      int size, void*) {
    image->image.assign(bytes, bytes + (size > 0 ? size : 0));
    image->width = image->height = -1;
    return true;
}

// External files of a glTF (buffers, images) resolve only inside the asset's folder: a URI with
// `..` that leaves it, an absolute path elsewhere or a scheme other than data: (tinygltf decodes
// data: itself) is refused by name, so that a crafted file cannot make pnsimp read another file
// as vertex data. Regular files only, no shell-style expansion of the URI (tinygltf's default
// expands it with wordexp), at most 2 GiB each (tinygltf's sizes are 32-bit).
struct AssetFolder {
    std::filesystem::path root;  // canonical
};

// Empty if `path` may be read, else why not.
std::string outside_reason(const std::string& path, const AssetFolder& folder) {
    std::error_code ec;
    const std::filesystem::path p = std::filesystem::weakly_canonical(std::filesystem::path(path), ec);
    if (ec) return "cannot resolve";
    const std::filesystem::path rel = p.lexically_relative(folder.root);
    if (rel.empty() || *rel.begin() == "..") return "outside the asset's folder " + folder.root.string();
    const std::string first = rel.begin()->string();
    const auto colon = first.find(':');
    if (colon != std::string::npos && colon > 0 &&
        std::all_of(first.begin(), first.begin() + std::ptrdiff_t(colon),
                    [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '+' || ch == '-' || ch == '.'; }))
        return "a URI scheme other than data: (" + first.substr(0, colon) + ":)";
    return {};
}

// True for any path inside the folder or not, so that the read below names the refusal (tinygltf
// would only say "not found").
bool file_exists(const std::string& path, void* folder) {
    if (!outside_reason(path, *static_cast<const AssetFolder*>(folder)).empty()) return true;
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
std::string no_expansion(const std::string& path, void*) { return path; }
bool read_regular_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* folder) {
    if (const std::string why = outside_reason(path, *static_cast<const AssetFolder*>(folder)); !why.empty()) {
        if (err) *err += "external file " + path + " refused: " + why + "\n";
        return false;
    }
    struct stat st;
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
        if (err) *err += "external file " + path + " is not a readable regular file\n";
        return false;
    }
    if (std::uint64_t(st.st_size) > (std::uint64_t(1) << 31)) {
        if (err) *err += "external file " + path + " is larger than 2 GiB\n";
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    out->resize(std::size_t(st.st_size));
    if (!in.read(reinterpret_cast<char*>(out->data()), std::streamsize(out->size()))) {
        if (err) *err += "cannot read external file " + path + "\n";
        return false;
    }
    return true;
}
bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "writing is not allowed while reading\n";
    return false;
}

tinygltf::Model load_model(std::string_view data, const std::string& source, const std::string& base_dir, bool binary,
                           std::string* warnings) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keep_image_bytes, nullptr);
    std::error_code ec;
    AssetFolder folder{std::filesystem::weakly_canonical(base_dir.empty() ? std::filesystem::path(".") : std::filesystem::path(base_dir), ec)};
    if (ec) throw Error(ErrorKind::Io, source + ": cannot resolve its folder " + base_dir);
    loader.SetFsCallbacks({file_exists, no_expansion, read_regular_file, refuse_write, &folder});
    if (data.size() > 0xffffffffu) throw Error(ErrorKind::Unsupported, source + ": glTF data larger than 4 GiB");
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    try {
        ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(data.data()),
                                                  unsigned(data.size()), base_dir)
                    : loader.LoadASCIIFromString(&model, &err, &warn, data.data(), unsigned(data.size()), base_dir);
    } catch (const std::exception& e) {
        // tinygltf checks some indices with vector::at (found by fuzzing: a GLB whose BIN chunk
        // meets a buffer of byteLength 0 threw std::out_of_range out of the reader).
        throw Error(ErrorKind::Parse, source + ": malformed glTF (" + e.what() + ")");
    }
    auto one_line = [](std::string msg) {
        while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
        for (char& ch : msg)
            if (ch == '\n') ch = ';';
        return msg;
    };
    if (!ok) throw Error(ErrorKind::Parse, source + ": " + one_line(err.empty() ? "cannot parse glTF" : err));
    // Extensions that change where the geometry is (compressed buffers, instance attributes) are
    // refused by name: read as plain accessors they would give garbage, or lose the instances.
    for (const char* e : {"EXT_meshopt_compression", "KHR_draco_mesh_compression", "EXT_mesh_gpu_instancing"})
        if (std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), e) != model.extensionsUsed.end())
            throw Error(ErrorKind::Unsupported, source + ": uses " + e + ", which pnsimp does not read (decompress or "
                                                "flatten it first, e.g. gltfpack without -c, -cc or -mi)");
    // A missing or refused image is only a warning to tinygltf: the mesh still reads, and says so.
    if (warnings && !warn.empty()) *warnings = one_line(warn);
    return model;
}

std::vector<int> scene_roots(const tinygltf::Model& model) {
    if (model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size()))
        return model.scenes[std::size_t(model.defaultScene)].nodes;
    if (!model.scenes.empty()) return model.scenes[0].nodes;
    std::vector<int> all;
    for (int i = 0; i < int(model.nodes.size()); ++i) all.push_back(i);
    return all;
}

// Every node the scene draws, depth first, with its world matrix.
template <class F>
void for_each_node(const tinygltf::Model& model, const std::string& source, F&& f) {
    std::vector<std::pair<int, Mat4>> stack;
    for (int n : scene_roots(model)) stack.emplace_back(n, identity());
    std::size_t visited = 0;
    while (!stack.empty()) {
        auto [ni, parent] = stack.back();
        stack.pop_back();
        if (ni < 0 || ni >= int(model.nodes.size())) throw Error(ErrorKind::Parse, source + ": node index out of range");
        if (++visited > 4 * model.nodes.size() + 16) throw Error(ErrorKind::Parse, source + ": node hierarchy has a cycle");
        const tinygltf::Node& node = model.nodes[std::size_t(ni)];
        const Mat4 m = mul(parent, node_matrix(node));
        for (int child : node.children) stack.emplace_back(child, m);
        if (node.mesh >= int(model.meshes.size())) throw Error(ErrorKind::Parse, source + ": mesh index out of range");
        f(ni, node, m);
    }
}

bool is_triangles(const tinygltf::Primitive& p) {
    return p.mode == -1 || p.mode == TINYGLTF_MODE_TRIANGLES || p.mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
           p.mode == TINYGLTF_MODE_TRIANGLE_FAN;
}

// The attributes of a primitive that a TriangleMesh holds; the others are named by notes().
bool carried(const std::string& a) {
    return a == "POSITION" || a == "NORMAL" || a == "TEXCOORD_0" || a == "TEXCOORD_1" || a == "COLOR_0";
}

// One primitive's triangles (strips and fans as triangles), with `m` applied (null: its mesh's
// own frame). Texture coordinates turn to v up (docs: mesh.h).
TriangleMesh primitive_geometry(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& source,
                                const Mat4* m) {
    TriangleMesh g;
    const auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) return g;
    const AccessorView pos(model, pos_it->second, source, "POSITION");
    if (pos.components() != 3) throw Error(ErrorKind::Parse, source + ": POSITION is not VEC3");
    const std::size_t nv = pos.count();
    for (std::size_t i = 0; i < nv; ++i) {
        const Vec3 p{pos.get(i, 0), pos.get(i, 1), pos.get(i, 2)};
        g.positions.push_back(m ? apply_point(*m, p) : p);
    }
    auto attribute = [&](const char* name, int min_components, int max_components) -> std::optional<AccessorView> {
        const auto it = prim.attributes.find(name);
        if (it == prim.attributes.end()) return std::nullopt;
        AccessorView a(model, it->second, source, name);
        if (a.count() != nv || a.components() < min_components || a.components() > max_components)
            throw Error(ErrorKind::Parse, source + ": " + name + " does not match POSITION");
        return a;
    };
    if (const auto nrm = attribute("NORMAL", 3, 3))
        for (std::size_t i = 0; i < nv; ++i) {
            Vec3 n{nrm->get(i, 0), nrm->get(i, 1), nrm->get(i, 2)};
            n = m ? apply_normal(*m, n) : normalized(n);
            g.normals.push_back(squared_norm(n) == 0 ? Vec3{0, 0, 1} : n);
        }
    if (const auto uv = attribute("TEXCOORD_0", 2, 2))
        for (std::size_t i = 0; i < nv; ++i) g.uvs.push_back({uv->get(i, 0), 1.0 - uv->get(i, 1)});
    if (const auto uv = attribute("TEXCOORD_1", 2, 2))
        for (std::size_t i = 0; i < nv; ++i) g.uvs1.push_back({uv->get(i, 0), 1.0 - uv->get(i, 1)});
    if (const auto c = attribute("COLOR_0", 3, 4))
        for (std::size_t i = 0; i < nv; ++i)
            g.colors.push_back({float(c->get(i, 0)), float(c->get(i, 1)), float(c->get(i, 2)), c->components() == 4 ? float(c->get(i, 3)) : 1.0f});
    std::vector<std::uint32_t> idx;
    if (prim.indices >= 0) {
        const AccessorView ia(model, prim.indices, source, "indices");
        for (std::size_t i = 0; i < ia.count(); ++i) {
            const double v = ia.get(i, 0);
            if (!(v >= 0 && v < double(nv)))
                throw Error(ErrorKind::InvalidMesh, source + ": index " + std::to_string(i) + " = " + number_text(v) +
                                                        " out of range (" + std::to_string(nv) + " vertices)");
            idx.push_back(std::uint32_t(v));
        }
    } else {
        for (std::size_t i = 0; i < nv; ++i) idx.push_back(std::uint32_t(i));
    }
    if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (std::size_t i = 0; i + 2 < idx.size(); ++i)
            g.triangles.push_back(i % 2 ? Triangle{idx[i + 1], idx[i], idx[i + 2]} : Triangle{idx[i], idx[i + 1], idx[i + 2]});
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        for (std::size_t i = 1; i + 1 < idx.size(); ++i) g.triangles.push_back({idx[0], idx[i], idx[i + 1]});
    } else {
        if (idx.size() % 3) throw Error(ErrorKind::Parse, source + ": triangle index count is not a multiple of 3");
        for (std::size_t i = 0; i < idx.size(); i += 3) g.triangles.push_back({idx[i], idx[i + 1], idx[i + 2]});
    }
    return g;
}

// What the asset holds that pnsimp's meshes do not, one line each (GltfScene::dropped).
std::vector<std::string> not_carried(const tinygltf::Model& model) {
    std::vector<std::string> out;
    std::map<std::string, std::size_t> attributes;
    std::size_t targets = 0, other_modes = 0;
    for (const auto& mesh : model.meshes)
        for (const auto& prim : mesh.primitives) {
            if (!is_triangles(prim)) ++other_modes;
            for (const auto& [name, accessor] : prim.attributes)
                if (!carried(name)) ++attributes[name];
            targets += prim.targets.size();
        }
    for (const auto& [name, n] : attributes)
        out.push_back(std::string("attribute ") + name + (name == "TANGENT" ? " (not regenerated)" : "") + " on " +
                      std::to_string(n) + (n == 1 ? " primitive" : " primitives"));
    if (targets) out.push_back(std::to_string(targets) + " morph targets");
    if (!model.skins.empty()) out.push_back(std::to_string(model.skins.size()) + " skins (drawn in their bind pose)");
    if (other_modes) out.push_back(std::to_string(other_modes) + " point or line primitives (left as they are)");
    for (const std::string& e : model.extensionsUsed) out.push_back("extension " + e + " (kept as read, not updated)");
    return out;
}

}  // namespace

ReadResult read_gltf(std::string_view data, const std::string& source, const std::string& base_dir, bool binary) {
    std::string warnings;
    const tinygltf::Model model = load_model(data, source, base_dir, binary, &warnings);
    ReadResult r;
    r.report.format = binary ? "glb" : "gltf";
    r.report.dropped = not_carried(model);
    if (!warnings.empty()) r.report.dropped.push_back(warnings);
    {
        std::size_t primitives = 0;
        for (const auto& mesh : model.meshes) primitives += mesh.primitives.size();
        auto count = [](std::size_t n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); };
        r.report.scene = count(model.nodes.size(), "node", "nodes") + ", " + count(model.meshes.size(), "mesh", "meshes") + " (" +
                         count(primitives, "primitive", "primitives") + "), " + count(model.materials.size(), "material", "materials") +
                         ", " + count(model.textures.size(), "texture", "textures") + ", " + count(model.images.size(), "image", "images");
    }
    // The scene flattened: every node's primitives with its world matrix, one material per
    // glTF material (and "default" for primitives without one).
    std::vector<TriangleMesh> parts;
    std::vector<std::uint32_t> part_material;
    for_each_node(model, source, [&](int, const tinygltf::Node& node, const Mat4& m) {
        if (node.mesh < 0) return;
        for (const tinygltf::Primitive& prim : model.meshes[std::size_t(node.mesh)].primitives) {
            if (!is_triangles(prim)) continue;
            TriangleMesh g = primitive_geometry(model, prim, source, &m);
            if (g.positions.empty()) continue;
            parts.push_back(std::move(g));
            part_material.push_back(prim.material >= 0 && prim.material < int(model.materials.size()) ? std::uint32_t(prim.material) : UINT32_MAX);
        }
    });
    bool normals = !parts.empty(), uvs = false, uvs1 = false, colors = false;
    for (const TriangleMesh& g : parts) {
        normals = normals && g.has_normals();
        uvs = uvs || !g.uvs.empty();
        uvs1 = uvs1 || !g.uvs1.empty();
        colors = colors || !g.colors.empty();
    }
    const bool materials = std::any_of(part_material.begin(), part_material.end(), [](std::uint32_t x) { return x != UINT32_MAX; });
    if (materials) {
        for (std::size_t i = 0; i < model.materials.size(); ++i)
            r.mesh.materials.push_back(model.materials[i].name.empty() ? "material_" + std::to_string(i) : model.materials[i].name);
        if (std::find(part_material.begin(), part_material.end(), UINT32_MAX) != part_material.end()) r.mesh.materials.push_back("default");
    }
    for (std::size_t k = 0; k < parts.size(); ++k) {
        TriangleMesh& g = parts[k];
        const auto base = std::uint32_t(r.mesh.positions.size());
        const std::size_t n = g.positions.size();
        r.mesh.positions.insert(r.mesh.positions.end(), g.positions.begin(), g.positions.end());
        if (normals) r.mesh.normals.insert(r.mesh.normals.end(), g.normals.begin(), g.normals.end());
        if (uvs) g.uvs.resize(n, Vec2{0, 0}), r.mesh.uvs.insert(r.mesh.uvs.end(), g.uvs.begin(), g.uvs.end());
        if (uvs1) g.uvs1.resize(n, Vec2{0, 0}), r.mesh.uvs1.insert(r.mesh.uvs1.end(), g.uvs1.begin(), g.uvs1.end());
        if (colors) g.colors.resize(n, Rgba{1, 1, 1, 1}), r.mesh.colors.insert(r.mesh.colors.end(), g.colors.begin(), g.colors.end());
        for (Triangle t : g.triangles) {
            for (auto& v : t) v += base;
            std::uint32_t c[3] = {t[0], t[1], t[2]};
            add_polygon(r.mesh, c, 3, r.report);
            if (materials)
                r.mesh.face_materials.push_back(part_material[k] == UINT32_MAX ? std::uint32_t(r.mesh.materials.size() - 1) : part_material[k]);
        }
    }
    if (parts.size() > 1 || (!parts.empty() && model.nodes.size() > 1))
        r.report.dropped.push_back("the scene's " + std::to_string(model.nodes.size()) + " nodes: read as one mesh, transforms applied "
                                   "(write .gltf/.glb from simplify to keep the scene)");
    if (!model.materials.empty() || !model.images.empty())
        r.report.dropped.push_back(std::to_string(model.materials.size()) + " material definitions and " + std::to_string(model.images.size()) +
                                   " images: only the material names are kept in one mesh (write .gltf/.glb from simplify to keep them)");
    return r;
}

// ---------------------------------------------------------------------------------------------
// Writing: new geometry in a fresh buffer.

namespace {

class BufferWriter {
public:
    explicit BufferWriter(tinygltf::Model& m) : model_(m) {}
    std::vector<unsigned char> data;

    int view(const void* bytes, std::size_t n, int target, std::size_t stride = 0) {
        while (data.size() % 4) data.push_back(0);  // every view 4-aligned (glTF 3.6.2.4)
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = data.size();
        v.byteLength = n;
        v.byteStride = stride;
        v.target = target;
        const auto* b = static_cast<const unsigned char*>(bytes);
        data.insert(data.end(), b, b + n);
        model_.bufferViews.push_back(v);
        return int(model_.bufferViews.size() - 1);
    }
    int accessor(const void* bytes, std::size_t count, int comp, int type, int target) {
        const std::size_t size = std::size_t(tinygltf::GetComponentSizeInBytes(std::uint32_t(comp)) *
                                             tinygltf::GetNumComponentsInType(std::uint32_t(type)));
        tinygltf::Accessor a;
        a.bufferView = view(bytes, size * count, target);
        a.componentType = comp;
        a.type = type;
        a.count = count;
        model_.accessors.push_back(a);
        return int(model_.accessors.size() - 1);
    }

private:
    tinygltf::Model& model_;
};

// A primitive's vertex attributes and indices as new accessors (float positions with their
// bounds, as glTF requires; texture coordinates back to v down).
void put_geometry(BufferWriter& w, tinygltf::Model& model, const TriangleMesh& g, bool normals, tinygltf::Primitive& prim) {
    const std::size_t nv = g.positions.size();
    std::vector<float> f;
    auto floats3 = [&](const std::vector<Vec3>& v) {
        f.clear();
        for (const Vec3& p : v) f.insert(f.end(), {float(p.x) + 0.0f, float(p.y) + 0.0f, float(p.z) + 0.0f});  // +0.0f: no −0
    };
    floats3(g.positions);
    const int pa = w.accessor(f.data(), nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    std::vector<double> lo(3, 0), hi(3, 0);
    if (nv) lo = {1e300, 1e300, 1e300}, hi = {-1e300, -1e300, -1e300};
    for (std::size_t i = 0; i < f.size(); ++i) lo[i % 3] = std::min(lo[i % 3], double(f[i])), hi[i % 3] = std::max(hi[i % 3], double(f[i]));
    model.accessors[std::size_t(pa)].minValues = lo;
    model.accessors[std::size_t(pa)].maxValues = hi;
    prim.attributes["POSITION"] = pa;
    prim.attributes.erase("NORMAL");
    if (normals && g.has_normals()) {
        floats3(g.normals);
        prim.attributes["NORMAL"] = w.accessor(f.data(), nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    auto uv = [&](const std::vector<Vec2>& t, const char* name) {
        prim.attributes.erase(name);
        if (t.empty()) return;
        f.clear();
        for (const Vec2& x : t) f.insert(f.end(), {float(x[0]) + 0.0f, float(1.0 - x[1]) + 0.0f});
        prim.attributes[name] = w.accessor(f.data(), nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER);
    };
    uv(g.uvs, "TEXCOORD_0");
    uv(g.uvs1, "TEXCOORD_1");
    prim.attributes.erase("COLOR_0");
    if (!g.colors.empty())
        prim.attributes["COLOR_0"] = w.accessor(g.colors.data(), nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
    for (auto it = prim.attributes.begin(); it != prim.attributes.end();)
        it = carried(it->first) ? std::next(it) : prim.attributes.erase(it);  // no longer one per vertex
    prim.targets.clear();
    std::vector<std::uint32_t> idx;
    for (const Triangle& t : g.triangles)
        if (!is_degenerate(t)) idx.insert(idx.end(), t.begin(), t.end());
    prim.indices = w.accessor(idx.data(), idx.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.mode = TINYGLTF_MODE_TRIANGLES;
}

std::string serialise(tinygltf::Model& model, bool binary) {
    tinygltf::TinyGLTF writer;
    // Images are written as they are held (uri or buffer view), never re-encoded.
    writer.SetImageWriter([](const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) { return false; },
                          nullptr);
    std::ostringstream os;
    if (!writer.WriteGltfSceneToStream(&model, os, !binary, binary)) throw Error(ErrorKind::Io, "glTF serialisation failed");
    return os.str();
}

}  // namespace

std::string write_gltf(const TriangleMesh& mesh, const WriteOptions& o, bool binary, const std::string& output_dir,
                       std::vector<std::string>& not_written) {
    return write_gltf_meshes({{"pnsimp", &mesh}}, o, binary, output_dir, not_written);
}

std::string write_gltf_meshes(const std::vector<std::pair<std::string, const TriangleMesh*>>& meshes, const WriteOptions& o,
                              bool binary, const std::string& output_dir, std::vector<std::string>& not_written) {
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "pnsimp";
    BufferWriter w(model);
    tinygltf::Scene scene;
    // Materials by name, shared by the meshes: an OBJ's, from its material libraries, with their
    // diffuse colour and texture (embedded in a GLB, named from the output's folder in a .gltf);
    // any other name a default PBR material.
    std::map<std::string, int> material_of;
    std::map<std::string, io::MtlMaterial> mtl;
    std::map<std::string, int> texture_of;  // by image file
    {
        std::vector<std::string> libraries;
        for (const auto& [name, mesh_ptr] : meshes)
            for (const std::string& l : mesh_ptr->material_libraries)
                if (std::find(libraries.begin(), libraries.end(), l) == libraries.end()) libraries.push_back(l);
        for (io::MtlMaterial& m : io::read_mtl_files(libraries, not_written)) mtl.emplace(m.name, std::move(m));
    }
    auto texture = [&](const std::string& file) -> int {
        if (const auto it = texture_of.find(file); it != texture_of.end()) return it->second;
        const std::string ext = io::lower_extension(file);
        const char* mime = ext == ".png" ? "image/png" : (ext == ".jpg" || ext == ".jpeg") ? "image/jpeg" : nullptr;
        int index = -1;
        if (!mime) {
            not_written.push_back("texture " + file + " (glTF takes PNG or JPEG)");
        } else {
            tinygltf::Image img;
            img.mimeType = mime;
            std::ifstream in(file, std::ios::binary);
            std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            if (binary && !bytes.empty()) {
                img.bufferView = w.view(bytes.data(), bytes.size(), 0);
            } else {
                if (bytes.empty()) not_written.push_back("texture " + file + " (cannot read it: referenced only)");
                std::error_code ec;
                const std::filesystem::path rel = std::filesystem::relative(file, output_dir, ec);
                img.uri = ec || rel.empty() ? file : rel.generic_string();
            }
            model.images.push_back(img);
            tinygltf::Texture tex;
            tex.source = int(model.images.size() - 1);
            model.textures.push_back(tex);
            index = int(model.textures.size() - 1);
        }
        texture_of[file] = index;
        return index;
    };
    for (const auto& [name, mesh_ptr] : meshes) {
        const TriangleMesh& mesh = *mesh_ptr;
        tinygltf::Mesh m;
        m.name = name;
        // One primitive per material used (all faces when there are none).
        std::map<std::uint32_t, std::vector<std::uint32_t>> faces_of;
        for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
            faces_of[mesh.face_materials.empty() ? UINT32_MAX : mesh.face_materials[f]].push_back(f);
        if (faces_of.empty()) faces_of[UINT32_MAX];
        for (const auto& [material, faces] : faces_of) {
            TriangleMesh part;
            const TriangleMesh* g = &mesh;
            if (faces_of.size() > 1) {  // the part's own vertices, in order
                std::vector<std::uint32_t> local(mesh.positions.size(), UINT32_MAX);
                for (std::uint32_t f : faces) {
                    Triangle t = mesh.triangles[f];
                    for (auto& v : t) {
                        if (local[v] == UINT32_MAX) {
                            local[v] = std::uint32_t(part.positions.size());
                            part.positions.push_back(mesh.positions[v]);
                            if (mesh.has_normals()) part.normals.push_back(mesh.normals[v]);
                            if (!mesh.uvs.empty()) part.uvs.push_back(mesh.uvs[v]);
                            if (!mesh.uvs1.empty()) part.uvs1.push_back(mesh.uvs1[v]);
                            if (!mesh.colors.empty()) part.colors.push_back(mesh.colors[v]);
                        }
                        v = local[v];
                    }
                    part.triangles.push_back(t);
                }
                g = &part;
            }
            tinygltf::Primitive prim;
            put_geometry(w, model, *g, o.write_normals, prim);
            if (material != UINT32_MAX) {
                const std::string& mname = mesh.materials[material];
                auto [it, fresh] = material_of.emplace(mname, int(model.materials.size()));
                if (fresh) {
                    tinygltf::Material mat;
                    mat.name = mname;
                    if (const auto it_m = mtl.find(mname); it_m != mtl.end()) {
                        const io::MtlMaterial& d = it_m->second;
                        mat.pbrMetallicRoughness.baseColorFactor = {d.color[0], d.color[1], d.color[2], d.color[3]};
                        mat.pbrMetallicRoughness.metallicFactor = 0;  // OBJ's diffuse model: not a metal
                        if (d.color[3] < 1) mat.alphaMode = "BLEND";
                        if (!d.texture.empty()) mat.pbrMetallicRoughness.baseColorTexture.index = texture(d.texture);
                    }
                    model.materials.push_back(mat);
                }
                prim.material = it->second;
            }
            m.primitives.push_back(prim);
        }
        model.meshes.push_back(m);
        tinygltf::Node node;
        node.mesh = int(model.meshes.size() - 1);
        node.name = name;
        model.nodes.push_back(node);
        scene.nodes.push_back(int(model.nodes.size() - 1));
    }
    tinygltf::Buffer buffer;
    buffer.data = std::move(w.data);
    model.buffers.push_back(std::move(buffer));
    model.scenes.push_back(scene);
    model.defaultScene = 0;
    return serialise(model, binary);
}

std::vector<MaterialLook> gltf_material_looks(std::string_view data, const std::string& source, const std::string& base_dir,
                                              bool binary, std::vector<std::string>& problems) {
    std::string warnings;
    const tinygltf::Model model = load_model(data, source, base_dir, binary, &warnings);
    std::vector<MaterialLook> looks;
    for (std::size_t i = 0; i < model.materials.size(); ++i) {
        const tinygltf::Material& m = model.materials[i];
        MaterialLook look;
        look.name = m.name.empty() ? "material_" + std::to_string(i) : m.name;
        const auto& f = m.pbrMetallicRoughness.baseColorFactor;
        for (std::size_t k = 0; k < 4 && k < f.size(); ++k) look.color[k] = f[k];
        const int t = m.pbrMetallicRoughness.baseColorTexture.index;
        if (t >= 0 && t < int(model.textures.size())) {
            const int src = model.textures[std::size_t(t)].source;
            const tinygltf::Image* img = src >= 0 && src < int(model.images.size()) ? &model.images[std::size_t(src)] : nullptr;
            // The bytes as the file holds them (the loader keeps them encoded).
            const std::string bytes = img ? std::string(img->image.begin(), img->image.end()) : std::string();
            look.mime_type = image_mime_type(bytes);
            if (look.mime_type.empty())
                problems.push_back("material " + look.name + ": its texture " + (img && !img->uri.empty() ? img->uri : "") +
                                   " is neither PNG nor JPEG, or could not be read");
            else
                look.image = bytes;
        }
        looks.push_back(std::move(look));
    }
    return looks;
}

}  // namespace pnsimp::io

namespace pnsimp {

struct GltfScene::Model {
    tinygltf::Model gltf;
    std::string source, folder;  // the file read, and its folder (absolute)
};

GltfScene::GltfScene() : model_(std::make_unique<Model>()) {}
GltfScene::GltfScene(GltfScene&&) noexcept = default;
GltfScene& GltfScene::operator=(GltfScene&&) noexcept = default;
GltfScene::~GltfScene() = default;

GltfScene GltfScene::read(const std::string& path) {
    std::string ext;
    const std::string data = io::read_file_contents(path, ext);
    if (ext != ".gltf" && ext != ".glb") throw Error(ErrorKind::Unsupported, path + ": a glTF scene must be .gltf or .glb");
    GltfScene scene;
    scene.model_->source = path;
    scene.model_->folder = std::filesystem::absolute(std::filesystem::path(path)).parent_path().string();
    std::string warnings;
    scene.model_->gltf = io::load_model(data, path, scene.model_->folder, ext == ".glb", &warnings);
    const tinygltf::Model& m = scene.model_->gltf;
    scene.not_carried = io::not_carried(m);
    if (!warnings.empty()) scene.not_carried.push_back(warnings);
    std::vector<std::size_t> instances(m.meshes.size(), 0);
    io::for_each_node(m, path, [&](int, const tinygltf::Node& node, const io::Mat4&) {
        if (node.mesh >= 0) ++instances[std::size_t(node.mesh)];
    });
    for (std::size_t mi = 0; mi < m.meshes.size(); ++mi)
        for (std::size_t pi = 0; pi < m.meshes[mi].primitives.size(); ++pi) {
            const tinygltf::Primitive& prim = m.meshes[mi].primitives[pi];
            if (!io::is_triangles(prim)) continue;
            Primitive p;
            p.mesh = mi;
            p.primitive = pi;
            p.name = (m.meshes[mi].name.empty() ? "mesh_" + std::to_string(mi) : m.meshes[mi].name) + "/" + std::to_string(pi);
            p.material = prim.material;
            p.instances = instances[mi];
            p.geometry = io::primitive_geometry(m, prim, path, nullptr);
            if (p.geometry.triangles.empty()) continue;
            validate(p.geometry, path + " (" + p.name + ")");
            scene.primitives.push_back(std::move(p));
        }
    if (scene.primitives.empty()) throw Error(ErrorKind::InvalidMesh, path + ": the file contains no faces");
    return scene;
}

GltfScene::Counts GltfScene::counts() const {
    const tinygltf::Model& m = model_->gltf;
    return {m.nodes.size(), m.meshes.size(), m.materials.size(), m.textures.size(), m.samplers.size(), m.images.size(),
            m.animations.size(), m.skins.size()};
}

void GltfScene::write(const std::string& path) const { write_levels(path, {}); }

void GltfScene::write_levels(const std::string& path, const std::vector<std::vector<const TriangleMesh*>>& levels) const {
    const std::string ext = io::lower_extension(path);
    if (ext != ".gltf" && ext != ".glb") throw Error(ErrorKind::Unsupported, path + ": a glTF scene is written as .gltf or .glb");
    for (const auto& level : levels)
        if (level.size() != primitives.size())
            throw Error(ErrorKind::InvalidArgument, path + ": a level needs one mesh per primitive");
    const bool binary = ext == ".glb";
    tinygltf::Model m = model_->gltf;  // the asset as read; geometry replaced below
    const std::size_t old_accessors = m.accessors.size(), old_views = m.bufferViews.size();
    std::vector<tinygltf::Buffer> old_buffers = std::move(m.buffers);
    m.buffers.clear();
    io::BufferWriter w(m);

    // Levels: the scene once per level, each under a root node "lod<i>", with copies of the
    // meshes and nodes (materials, textures and images shared).
    const std::size_t n_meshes = m.meshes.size(), n_nodes = m.nodes.size();
    if (!levels.empty()) {
        const std::vector<int> roots = io::scene_roots(m);
        tinygltf::Scene scene;
        scene.name = "levels of detail";
        // Level i's copies are meshes [i·M, (i+1)·M) and nodes [i·N, (i+1)·N); the roots follow.
        for (std::size_t i = 1; i < levels.size(); ++i) {
            const int mesh_base = int(i * n_meshes), node_base = int(i * n_nodes);
            for (std::size_t k = 0; k < n_meshes; ++k) m.meshes.push_back(m.meshes[k]);
            for (std::size_t k = 0; k < n_nodes; ++k) {
                tinygltf::Node n = m.nodes[k];
                if (n.mesh >= 0) n.mesh += mesh_base;
                for (int& c : n.children) c += node_base;
                if (!n.name.empty()) n.name += "_lod" + std::to_string(i);
                n.camera = -1;
                m.nodes.push_back(n);
            }
        }
        for (std::size_t i = 0; i < levels.size(); ++i) {
            tinygltf::Node root;
            root.name = "lod" + std::to_string(i);
            for (int r : roots) root.children.push_back(r + int(i * n_nodes));
            m.nodes.push_back(root);
            scene.nodes.push_back(int(m.nodes.size() - 1));
        }
        m.scenes = {scene};
        m.defaultScene = 0;
    }

    // 1. New geometry for every primitive read (their old accessors are no longer used).
    if (levels.empty()) {
        for (const Primitive& p : primitives) io::put_geometry(w, m, p.geometry, true, m.meshes[p.mesh].primitives[p.primitive]);
    } else {
        for (std::size_t i = 0; i < levels.size(); ++i)
            for (std::size_t k = 0; k < primitives.size(); ++k) {
                const Primitive& p = primitives[k];
                io::put_geometry(w, m, *levels[i][k], true, m.meshes[i * n_meshes + p.mesh].primitives[p.primitive]);
            }
    }
    // Skins drive JOINTS/WEIGHTS the new vertices do not have; morph weights have no targets.
    for (tinygltf::Node& n : m.nodes) n.skin = -1;
    for (tinygltf::Mesh& mesh : m.meshes) {
        bool targets = false;
        for (const auto& prim : mesh.primitives) targets = targets || !prim.targets.empty();
        if (!targets) mesh.weights.clear();
    }
    m.skins.clear();

    // 2. The old accessors still used (point and line primitives, animations), and the old
    //    buffer views those and the images use: copied into the new buffer, the rest dropped.
    std::vector<char> accessor_used(m.accessors.size(), 0);
    for (const auto& mesh : m.meshes)
        for (const auto& prim : mesh.primitives) {
            for (const auto& [name, a] : prim.attributes)
                if (a >= 0 && std::size_t(a) < accessor_used.size()) accessor_used[std::size_t(a)] = 1;
            if (prim.indices >= 0 && std::size_t(prim.indices) < accessor_used.size()) accessor_used[std::size_t(prim.indices)] = 1;
            for (const auto& target : prim.targets)
                for (const auto& [name, a] : target)
                    if (a >= 0 && std::size_t(a) < accessor_used.size()) accessor_used[std::size_t(a)] = 1;
        }
    for (const auto& anim : m.animations)
        for (const auto& sampler : anim.samplers)
            for (int a : {sampler.input, sampler.output})
                if (a >= 0 && std::size_t(a) < accessor_used.size()) accessor_used[std::size_t(a)] = 1;
    std::vector<char> view_used(m.bufferViews.size(), 0);
    for (std::size_t a = 0; a < old_accessors; ++a) {
        if (!accessor_used[a]) continue;
        const tinygltf::Accessor& acc = m.accessors[a];
        for (int v : {acc.bufferView, acc.sparse.isSparse ? acc.sparse.indices.bufferView : -1,
                      acc.sparse.isSparse ? acc.sparse.values.bufferView : -1})
            if (v >= 0 && std::size_t(v) < old_views) view_used[std::size_t(v)] = 1;
    }
    for (const auto& img : m.images)
        if (img.bufferView >= 0 && std::size_t(img.bufferView) < old_views) view_used[std::size_t(img.bufferView)] = 1;
    std::vector<int> view_map(m.bufferViews.size(), -1);
    for (std::size_t v = old_views; v < m.bufferViews.size(); ++v) view_map[v] = int(v);  // the new ones
    std::vector<tinygltf::BufferView> views;
    for (std::size_t v = 0; v < m.bufferViews.size(); ++v) {
        if (v < old_views && !view_used[v]) continue;
        tinygltf::BufferView bv = m.bufferViews[v];
        if (v < old_views) {
            const auto& src = old_buffers.at(std::size_t(bv.buffer)).data;
            while (w.data.size() % 4) w.data.push_back(0);
            const std::size_t at = w.data.size();
            w.data.insert(w.data.end(), src.begin() + std::ptrdiff_t(bv.byteOffset), src.begin() + std::ptrdiff_t(bv.byteOffset + bv.byteLength));
            bv.byteOffset = at;
            bv.buffer = 0;
        }
        view_map[v] = int(views.size());
        views.push_back(bv);
    }
    m.bufferViews = std::move(views);
    std::vector<int> accessor_map(m.accessors.size(), -1);
    std::vector<tinygltf::Accessor> accessors;
    for (std::size_t a = 0; a < m.accessors.size(); ++a) {
        if (a < old_accessors && !accessor_used[a]) continue;
        tinygltf::Accessor acc = m.accessors[a];
        auto remap_view = [&](int& v) {
            if (v >= 0) v = view_map[std::size_t(v)];
        };
        remap_view(acc.bufferView);
        if (acc.sparse.isSparse) remap_view(acc.sparse.indices.bufferView), remap_view(acc.sparse.values.bufferView);
        accessor_map[a] = int(accessors.size());
        accessors.push_back(acc);
    }
    m.accessors = std::move(accessors);
    auto remap_accessor = [&](int& a) {
        if (a >= 0 && std::size_t(a) < accessor_map.size()) a = accessor_map[std::size_t(a)];
    };
    for (auto& mesh : m.meshes)
        for (auto& prim : mesh.primitives) {
            for (auto& [name, a] : prim.attributes) remap_accessor(a);
            remap_accessor(prim.indices);
            for (auto& target : prim.targets)
                for (auto& [name, a] : target) remap_accessor(a);
        }
    for (auto& anim : m.animations)
        for (auto& sampler : anim.samplers) remap_accessor(sampler.input), remap_accessor(sampler.output);

    // 3. Images: in a buffer view, they stay there; a data: URI or, in a GLB, an external file
    //    with its bytes read, moves into the buffer; a .gltf names an external file from its folder.
    const std::filesystem::path out_dir = std::filesystem::absolute(std::filesystem::path(path)).parent_path();
    for (auto& img : m.images) {
        if (img.bufferView >= 0) {
            img.bufferView = view_map[std::size_t(img.bufferView)];
        } else if ((img.uri.empty() || binary) && !img.image.empty()) {
            img.bufferView = w.view(img.image.data(), img.image.size(), 0);
            if (img.mimeType.empty()) {
                const std::string e = io::lower_extension(img.uri);
                img.mimeType = e == ".png" ? "image/png" : "image/jpeg";
            }
            img.uri.clear();
        } else if (!img.uri.empty()) {
            std::error_code ec;
            const std::filesystem::path original = std::filesystem::path(model_->folder) / img.uri;
            const std::filesystem::path rel = std::filesystem::relative(original, out_dir, ec);
            if (!ec && !rel.empty()) img.uri = rel.generic_string();
        }
        img.image.clear();
    }
    tinygltf::Buffer buffer;
    buffer.data = std::move(w.data);
    m.buffers.push_back(std::move(buffer));
    m.asset.generator = m.asset.generator.empty() ? "pnsimp" : m.asset.generator + ", simplified by pnsimp";
    write_file_atomically(path, io::serialise(m, binary));
}

}  // namespace pnsimp
