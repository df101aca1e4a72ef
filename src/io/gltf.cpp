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
#include <sstream>
#include <string>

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
    double get(std::size_t i, int k) const {
        const unsigned char* p = data_ + i * stride_ + std::size_t(k * comp_);
        switch (type_) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t u; std::memcpy(&u, p, 4); return u; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t u; std::memcpy(&u, p, 2); return u; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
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
};

bool ignore_images(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;  // geometry only: images are neither decoded nor needed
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

}  // namespace

ReadResult read_gltf(std::string_view data, const std::string& source, const std::string& base_dir, bool binary) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(ignore_images, nullptr);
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
    if (!ok) {
        std::string msg = err.empty() ? "cannot parse glTF" : err;
        while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
        for (char& ch : msg)
            if (ch == '\n') ch = ';';
        throw Error(ErrorKind::Parse, source + ": " + msg);
    }
    ReadResult r;
    r.report.format = binary ? "glb" : "gltf";
    bool all_normals = true;
    std::vector<Vec3> normals;

    std::vector<std::pair<int, Mat4>> stack;
    std::vector<int> roots;
    if (model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size()))
        roots = model.scenes[std::size_t(model.defaultScene)].nodes;
    else if (!model.scenes.empty())
        roots = model.scenes[0].nodes;
    else
        for (int i = 0; i < int(model.nodes.size()); ++i) roots.push_back(i);
    for (int n : roots) stack.emplace_back(n, identity());
    std::size_t visited = 0;
    while (!stack.empty()) {
        auto [ni, parent] = stack.back();
        stack.pop_back();
        if (ni < 0 || ni >= int(model.nodes.size())) throw Error(ErrorKind::Parse, source + ": node index out of range");
        if (++visited > 4 * model.nodes.size() + 16) throw Error(ErrorKind::Parse, source + ": node hierarchy has a cycle");
        const tinygltf::Node& node = model.nodes[std::size_t(ni)];
        const Mat4 m = mul(parent, node_matrix(node));
        for (int child : node.children) stack.emplace_back(child, m);
        if (node.mesh < 0) continue;
        if (node.mesh >= int(model.meshes.size())) throw Error(ErrorKind::Parse, source + ": mesh index out of range");
        for (const tinygltf::Primitive& prim : model.meshes[std::size_t(node.mesh)].primitives) {
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;  // points/lines/strips: not surfaces
            const auto pos_it = prim.attributes.find("POSITION");
            if (pos_it == prim.attributes.end()) continue;
            const AccessorView pos(model, pos_it->second, source, "POSITION");
            if (pos.components() != 3) throw Error(ErrorKind::Parse, source + ": POSITION is not VEC3");
            const auto base = std::uint32_t(r.mesh.positions.size());
            for (std::size_t i = 0; i < pos.count(); ++i)
                r.mesh.positions.push_back(apply_point(m, {pos.get(i, 0), pos.get(i, 1), pos.get(i, 2)}));
            const auto nrm_it = prim.attributes.find("NORMAL");
            if (nrm_it != prim.attributes.end()) {
                const AccessorView nrm(model, nrm_it->second, source, "NORMAL");
                if (nrm.count() != pos.count() || nrm.components() != 3) throw Error(ErrorKind::Parse, source + ": NORMAL does not match POSITION");
                for (std::size_t i = 0; i < nrm.count(); ++i) {
                    Vec3 n = apply_normal(m, {nrm.get(i, 0), nrm.get(i, 1), nrm.get(i, 2)});
                    normals.push_back(squared_norm(n) == 0 ? Vec3{0, 0, 1} : n);
                }
            } else {
                all_normals = false;
                normals.resize(r.mesh.positions.size());
            }
            std::vector<std::uint32_t> idx;
            if (prim.indices >= 0) {
                const AccessorView ia(model, prim.indices, source, "indices");
                for (std::size_t i = 0; i < ia.count(); ++i) {
                    const double v = ia.get(i, 0);
                    if (!(v >= 0 && v < double(pos.count())))
                        throw Error(ErrorKind::InvalidMesh, source + ": index " + std::to_string(i) + " = " +
                                                                number_text(v) + " out of range (" +
                                                                std::to_string(pos.count()) + " vertices)");
                    idx.push_back(base + std::uint32_t(v));
                }
            } else {
                for (std::size_t i = 0; i < pos.count(); ++i) idx.push_back(base + std::uint32_t(i));
            }
            if (idx.size() % 3) throw Error(ErrorKind::Parse, source + ": triangle index count is not a multiple of 3");
            for (std::size_t i = 0; i < idx.size(); i += 3) add_polygon(r.mesh, &idx[i], 3, r.report);
        }
    }
    if (all_normals && !normals.empty()) r.mesh.normals = std::move(normals);
    return r;
}

std::string write_gltf(const TriangleMesh& mesh, const WriteOptions& o, bool binary) {
    return write_gltf_meshes({{"pnsimp", &mesh}}, o, binary);
}

std::string write_gltf_meshes(const std::vector<std::pair<std::string, const TriangleMesh*>>& meshes, const WriteOptions& o,
                              bool binary) {
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "pnsimp";
    tinygltf::Buffer buffer;
    auto append = [&](const void* p, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        buffer.data.insert(buffer.data.end(), b, b + n);
    };
    auto view = [&](std::size_t offset, std::size_t length, int target) {
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = offset;
        v.byteLength = length;
        v.target = target;
        model.bufferViews.push_back(v);
        return int(model.bufferViews.size() - 1);
    };
    auto accessor = [&](int view_index, int comp, int type, std::size_t count) {
        tinygltf::Accessor a;
        a.bufferView = view_index;
        a.componentType = comp;
        a.type = type;
        a.count = count;
        model.accessors.push_back(a);
        return int(model.accessors.size() - 1);
    };
    tinygltf::Scene scene;
    for (const auto& [name, mesh_ptr] : meshes) {
        const TriangleMesh& mesh = *mesh_ptr;
        const bool normals = o.write_normals && mesh.has_normals();
        const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
        std::vector<double> lo(3, 0), hi(3, 0);
        if (nv) lo = {1e300, 1e300, 1e300}, hi = {-1e300, -1e300, -1e300};
        const std::size_t position_offset = buffer.data.size();
        for (const Vec3& p : mesh.positions) {
            const float f[3] = {float(p.x) + 0.0f, float(p.y) + 0.0f, float(p.z) + 0.0f};  // +0.0f: no −0
            for (int k = 0; k < 3; ++k) lo[std::size_t(k)] = std::min(lo[std::size_t(k)], double(f[k])), hi[std::size_t(k)] = std::max(hi[std::size_t(k)], double(f[k]));
            append(f, 12);
        }
        const std::size_t normal_offset = buffer.data.size();
        if (normals)
            for (const Vec3& n : mesh.normals) {
                const float f[3] = {float(n.x) + 0.0f, float(n.y) + 0.0f, float(n.z) + 0.0f};
                append(f, 12);
            }
        const std::size_t index_offset = buffer.data.size();
        for (const Triangle& t : mesh.triangles) append(t.data(), 12);

        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        const int pa = accessor(view(position_offset, 12 * nv, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                TINYGLTF_TYPE_VEC3, nv);
        model.accessors[std::size_t(pa)].minValues = lo;
        model.accessors[std::size_t(pa)].maxValues = hi;
        prim.attributes["POSITION"] = pa;
        if (normals)
            prim.attributes["NORMAL"] = accessor(view(normal_offset, 12 * nv, TINYGLTF_TARGET_ARRAY_BUFFER),
                                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
        prim.indices = accessor(view(index_offset, 12 * nf, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 3 * nf);
        tinygltf::Mesh m;
        m.name = name;
        m.primitives.push_back(prim);
        model.meshes.push_back(m);
        tinygltf::Node node;
        node.mesh = int(model.meshes.size() - 1);
        node.name = name;
        model.nodes.push_back(node);
        scene.nodes.push_back(int(model.nodes.size() - 1));
    }
    model.buffers.push_back(std::move(buffer));
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    tinygltf::TinyGLTF writer;
    std::ostringstream os;
    if (!writer.WriteGltfSceneToStream(&model, os, !binary, binary))
        throw Error(ErrorKind::Io, "glTF serialisation failed");
    return os.str();
}

}  // namespace pnsimp::io
