// Readers and writers: round trips, polygon handling, and refusal of bad input (library and CLI).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "io/gzip.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "test_util.h"

using namespace pnsimp;
using pnsimp::test::TempDir;
namespace fs = std::filesystem;

namespace {

// Not inlined: GCC 12 at -O3 folded the vectorised double→float→double round trip of x and y
// into a no-op here (seen in this test), which made the comparison wrong, not the reader.
[[gnu::noinline]] double round_to_float(double v) { return double(float(v)); }
Vec3 to_float(const Vec3& p) { return {round_to_float(p.x), round_to_float(p.y), round_to_float(p.z)}; }

// Every triangle of `b` has the same corner positions, in the same order, as in `a` (after the
// optional float rounding); vertex order may differ (STL welding renumbers).
void expect_same_geometry(const TriangleMesh& a, const TriangleMesh& b, bool as_float) {
    ASSERT_EQ(a.num_faces(), b.num_faces());
    for (std::size_t f = 0; f < a.num_faces(); ++f)
        for (int k = 0; k < 3; ++k) {
            const Vec3 pa = a.positions[a.triangles[f][std::size_t(k)]];
            const Vec3 expected = as_float ? to_float(pa) : pa;
            ASSERT_EQ(expected, b.positions[b.triangles[f][std::size_t(k)]]) << "face " << f;
        }
}

TriangleMesh sample_mesh() {
    TriangleMesh m = shapes::torus(9, 7, 1.0, 0.3);
    for (Vec3& p : m.positions) p = p * 1.7 + Vec3{0.1, -0.2, 1.0 / 3.0};  // not float-exact
    return m;
}

}  // namespace

TEST(MeshIO, RoundTripEveryFormat) {
    TempDir tmp;
    const TriangleMesh m = sample_mesh();
    struct Case {
        const char* name;
        bool float_positions, ordered_vertices, normals;
        bool ascii;
    } cases[] = {
        {"m.obj", false, true, true, false},     {"m.off", false, true, true, false},
        {"m.ply", true, true, true, false},      {"m_ascii.ply", true, true, true, true},
        {"m.stl", true, false, false, false},    {"m_ascii.stl", true, false, false, true},
        {"m.gltf", true, true, true, false},     {"m.glb", true, true, true, false},
        {"m.obj.gz", false, true, true, false},  {"m.ply.gz", true, true, true, false},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        WriteOptions o;
        o.ascii = c.ascii;
        write_mesh(tmp.file(c.name), m, o);
        const ReadResult r = read_mesh(tmp.file(c.name));
        expect_same_geometry(m, r.mesh, c.float_positions);
        if (c.ordered_vertices) {
            ASSERT_EQ(r.mesh.num_vertices(), m.num_vertices());
            EXPECT_EQ(r.mesh.triangles, m.triangles);
        } else {
            EXPECT_EQ(r.mesh.num_vertices(), m.num_vertices());  // welded back to the torus
        }
        EXPECT_EQ(r.report.file_normals, c.normals);
        if (c.normals) {
            for (std::size_t i = 0; i < m.num_vertices(); ++i)
                EXPECT_NEAR(norm(r.mesh.normals[i] - m.normals[i]), 0.0, 1e-6);
        }
        // Binary formats: a second write of what was read gives the same bytes.
        if (!c.ascii && c.float_positions) {
            const std::string again = tmp.file(std::string("again_") + c.name);
            write_mesh(again, r.mesh, o);
            if (c.ordered_vertices) {
                // Compared as a flag so that a failure does not print two whole files.
                const bool same = pnsimp::test::read_text(again) == pnsimp::test::read_text(tmp.file(c.name));
                EXPECT_TRUE(same) << "re-writing what was read changed the bytes";
            }
        }
    }
}

// require_outputs names one file however it is spelled: the same path, relative or through
// "..", a symbolic or a hard link; outputs that do not exist yet by their resolved paths.
TEST(MeshIO, RequireOutputsRefusesAnOutputThatNamesAnInputOrAnotherOutput) {
    test::TempDir tmp;
    const std::string in = tmp.file("in.ply");
    write_mesh(in, shapes::torus(8, 4));
    fs::create_symlink(in, tmp.file("link.ply"));
    fs::create_hard_link(in, tmp.file("hard.ply"));
    fs::create_directory(tmp.file("sub"));
    const auto kind_of = [](const std::vector<std::string>& ins, const std::vector<std::string>& outs) {
        try {
            require_outputs(ins, outs);
        } catch (const Error& e) {
            return std::optional<ErrorKind>(e.kind());
        }
        return std::optional<ErrorKind>();
    };
    for (const std::string& same : {in, tmp.file("link.ply"), tmp.file("hard.ply"), tmp.file("sub/../in.ply")})
        EXPECT_EQ(kind_of({in}, {same}), ErrorKind::InvalidArgument) << same;
    EXPECT_EQ(kind_of({tmp.file("link.ply")}, {in}), ErrorKind::InvalidArgument);
    EXPECT_EQ(kind_of({in}, {tmp.file("a.ply"), tmp.file("sub/../a.ply")}), ErrorKind::InvalidArgument);
    EXPECT_EQ(kind_of({in}, {tmp.file("a.ply"), tmp.file("a.ply.gz")}), std::nullopt);
    EXPECT_EQ(kind_of({in}, {tmp.file("sub")}), ErrorKind::Io);
    EXPECT_EQ(kind_of({in}, {tmp.file("missing/a.ply")}), ErrorKind::Io);
    EXPECT_EQ(kind_of({in, tmp.file("hard.ply")}, {tmp.file("out.ply")}), std::nullopt);
    EXPECT_EQ(kind_of({}, {in}), std::nullopt) << "an existing file that is no input may be replaced";
    EXPECT_NO_THROW(require_mesh_format(tmp.file("a.OBJ.gz")));
    EXPECT_THROW(require_mesh_format(tmp.file("a.xyz")), Error);
    EXPECT_THROW(require_mesh_format(tmp.file("a")), Error);
}

TEST(MeshIO, StlSaysItDropsTheNormalsThatDefineAPnSurface) {
    test::TempDir tmp;
    const TriangleMesh s = shapes::icosphere(1);
    const WriteReport stl = write_mesh(tmp.file("a.stl"), s);
    ASSERT_EQ(stl.not_written.size(), 1u);
    EXPECT_NE(stl.not_written[0].find("vertex normals"), std::string::npos);
    for (const char* kept : {"a.obj", "a.ply", "a.off", "a.glb"}) EXPECT_TRUE(write_mesh(tmp.file(kept), s).not_written.empty()) << kept;
    WriteOptions no_normals;
    no_normals.write_normals = false;
    EXPECT_TRUE(write_mesh(tmp.file("b.stl"), s, no_normals).not_written.empty());
}

TEST(MeshIO, ObjPolygonsNegativeIndicesAndCornerForms) {
    TempDir tmp;
    pnsimp::test::write_text(tmp.file("q.obj"),
                             "# quad and pentagon\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                             "vt 0 0\nvn 0 0 1\n"
                             "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
                             "f -5//1 -1//1 -2//1\n"
                             "f 1/1 3/1 4/1\n");
    const ReadResult r = read_mesh(tmp.file("q.obj"));
    EXPECT_EQ(r.report.source_faces, 3u);
    EXPECT_EQ(r.report.polygons_split, 1u);
    ASSERT_EQ(r.mesh.num_faces(), 4u);
    EXPECT_EQ(r.mesh.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(r.mesh.triangles[1], (Triangle{0, 2, 3}));
    // Corners without a texture coordinate, in a file with them, are vertices of their own (uv 0 0).
    EXPECT_EQ(r.mesh.triangles[2], (Triangle{4, 5, 6}));
    EXPECT_EQ(r.mesh.positions[4], r.mesh.positions[0]);
    EXPECT_EQ(r.mesh.positions[6], r.mesh.positions[3]);
    EXPECT_EQ(r.mesh.uvs.size(), 7u);
    EXPECT_EQ(r.mesh.triangles[3], (Triangle{0, 2, 3}));
    EXPECT_FALSE(r.report.file_normals);  // not every corner carries a normal
}

TEST(MeshIO, PlyBigEndianListTypesAndExtraProperties) {
    TempDir tmp;
    std::string s = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                    "property double z\nproperty uchar red\nelement face 1\nproperty uchar flags\n"
                    "property list ushort uint vertex_index\nelement extra 1\nproperty list uchar float junk\nend_header\n";
    auto be = [&](const void* p, std::size_t n) {
        const char* c = static_cast<const char*>(p);
        for (std::size_t i = 0; i < n; ++i) s += c[n - 1 - i];
    };
    const double xyz[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
    for (auto& v : xyz) {
        for (double d : v) be(&d, 8);
        s += char(7);
    }
    s += char(1);
    const std::uint16_t n = 3;
    be(&n, 2);
    for (std::uint32_t i : {0u, 1u, 2u}) be(&i, 4);
    s += char(1);
    const float junk = 5;
    be(&junk, 4);
    pnsimp::test::write_text(tmp.file("be.ply"), s);
    const ReadResult r = read_mesh(tmp.file("be.ply"));
    EXPECT_EQ(r.report.format, "ply-binary-be");
    ASSERT_EQ(r.mesh.num_vertices(), 3u);
    EXPECT_EQ(r.mesh.positions[2], (Vec3{0, 2, 0}));
    EXPECT_EQ(r.mesh.triangles.at(0), (Triangle{0, 1, 2}));
}

// The errors of reading `bytes` as the file `path` (streamed) and from memory.
static std::pair<std::string, std::string> errors_from_file_and_memory(const std::string& path, const std::string& bytes) {
    pnsimp::test::write_text(path, bytes);
    std::pair<std::string, std::string> e;
    try {
        read_mesh(path);
    } catch (const Error& x) {
        e.first = x.what();
    }
    try {
        read_mesh_from_memory(bytes, path);
    } catch (const Error& x) {
        e.second = x.what();
    }
    return e;
}

// The same mesh and the same report of what was not kept, from two ways of reading one file.
static void expect_same_read(const ReadResult& a, const ReadResult& b) {
    EXPECT_EQ(a.report.format, b.report.format);
    EXPECT_EQ(a.report.dropped, b.report.dropped);
    EXPECT_EQ(a.report.welded, b.report.welded);
    EXPECT_TRUE(a.mesh.positions == b.mesh.positions);
    EXPECT_TRUE(a.mesh.normals == b.mesh.normals);
    EXPECT_TRUE(a.mesh.uvs == b.mesh.uvs);
    EXPECT_TRUE(a.mesh.colors == b.mesh.colors);
    EXPECT_TRUE(a.mesh.triangles == b.mesh.triangles);
}

// A binary PLY file is streamed a slab (1 MiB) at a time rather than read whole: the same mesh as
// from the bytes in memory, over several slabs, with values cut by their ends, and the same error
// where the file is cut short in a later slab.
TEST(MeshIO, ABinaryPlyFileIsStreamedAsTheSameMeshAsItsBytes) {
    TempDir tmp;
    TriangleMesh m = shapes::torus(300, 300, 1.0, 0.3);  // 90,000 vertices, 180,000 faces: about 6 MB
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        m.uvs.push_back({m.positions[i].x, m.positions[i].y});
        m.colors.push_back({float(i % 7) / 6.0f, 0.5f, 1.0f, 1.0f});
    }
    const std::string path = tmp.file("big.ply");
    write_mesh(path, m);
    const std::string bytes = pnsimp::test::read_text(path);
    ASSERT_GT(bytes.size(), std::size_t(5) << 20);
    const ReadResult streamed = read_mesh(path), whole = read_mesh_from_memory(bytes, path);
    EXPECT_EQ(streamed.report.format, "ply-binary-le");
    expect_same_read(streamed, whole);
    EXPECT_EQ(streamed.mesh.num_faces(), m.num_faces());
    EXPECT_EQ(streamed.mesh.positions[4321].x, double(float(m.positions[4321].x)));  // written as float
    // Cut in the faces, several slabs in: the same error, naming the same face.
    const auto [from_file, from_memory] = errors_from_file_and_memory(path, bytes.substr(0, bytes.size() - 7));
    EXPECT_NE(from_file.find("element 'face' 180000 of 180000: file is truncated"), std::string::npos) << from_file;
    EXPECT_EQ(from_file, from_memory);
}

// An OBJ file is read a slab of whole lines at a time: the same mesh as from its bytes, with
// lines cut by a slab's end joined again, and an error several slabs in naming the same line.
TEST(MeshIO, AnObjFileIsStreamedAsTheSameMeshAsItsBytes) {
    TempDir tmp;
    TriangleMesh m = shapes::torus(300, 300, 1.0, 0.3);
    for (const Vec3& p : m.positions) m.uvs.push_back({p.x, p.z});
    const std::string path = tmp.file("big.obj");
    write_mesh(path, m);
    const std::string bytes = pnsimp::test::read_text(path);
    ASSERT_GT(bytes.size(), std::size_t(5) << 20);
    std::vector<double> seen;
    const ReadResult streamed = read_mesh(path, [&](double f) { return seen.push_back(f), true; }),
                     whole = read_mesh_from_memory(bytes, path);
    expect_same_read(streamed, whole);
    EXPECT_EQ(streamed.mesh.num_faces(), m.num_faces());
    ASSERT_GT(seen.size(), 5u);  // rising over the whole file (a checkpoint every 65,536 lines), not per slab
    for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_GE(seen[k], seen[k - 1]);
    EXPECT_GT(seen.back(), 0.8);
    EXPECT_LE(seen.back(), 1.0);
    const std::size_t lines = std::size_t(std::count(bytes.begin(), bytes.end(), '\n'));
    const auto [from_file, from_memory] = errors_from_file_and_memory(path, bytes + "f 1 2 x\n");
    EXPECT_NE(from_file.find("line " + std::to_string(lines + 1) + ": bad face corner 'x'"), std::string::npos) << from_file;
    EXPECT_EQ(from_file, from_memory);
}

// A binary STL file is streamed like a binary PLY, and a .gz of a binary PLY, a binary STL or an
// OBJ is streamed too (zlib's gzread, a slab at a time), never inflated whole: the same mesh as
// from its inflated bytes, over several slabs, from two concatenated gzip members as from one,
// with progress rising over the whole file.
TEST(MeshIO, AGzipOfPlyStlOrObjIsStreamedAsTheSameMeshAsItsInflatedBytes) {
    TempDir tmp;
    // Files of 7 to 11 MB: more slabs than a whole read asks about.
    for (const auto& [ext, n] : {std::pair<std::string, int>{".ply", 400}, {".stl", 300}, {".obj", 200}}) {
        SCOPED_TRACE(ext);
        TriangleMesh m = shapes::torus(n, n, 1.0, 0.3);
        for (const Vec3& p : m.positions) m.uvs.push_back({p.x, p.z});
        const std::string plain = tmp.file("big" + ext), path = plain + ".gz";
        write_mesh(plain, m);
        const std::string bytes = pnsimp::test::read_text(plain);
        ASSERT_GT(bytes.size(), std::size_t(7) << 20);
        const ReadResult whole = read_mesh_from_memory(bytes, plain);
        if (ext == ".stl") expect_same_read(read_mesh(plain), whole);
        const std::size_t cut = bytes.size() / 3;  // inside a record, so the second member goes on from its middle
        for (const std::string& gz : {io::gzip(bytes), io::gzip(bytes.substr(0, cut)) + io::gzip(bytes.substr(cut))}) {
            pnsimp::test::write_text(path, gz);
            std::vector<double> seen;
            const ReadResult r = read_mesh(path, [&](double f) { return seen.push_back(f), true; });
            EXPECT_TRUE(r.report.compressed);
            expect_same_read(r, whole);
            EXPECT_EQ(r.mesh.num_faces(), m.num_faces());
            // The pass that finds the inflated length asks once a slab (1 MiB) with half the share of
            // the compressed bytes read, then the read gives the fraction parsed from 0.5 to 1.
            // (A whole read would ask at 0, then with the fraction parsed: a few times below 0.5.)
            const auto first_pass = std::count_if(seen.begin(), seen.end(), [](double f) { return f > 0 && f < 0.5; });
            EXPECT_GE(std::size_t(first_pass), (bytes.size() >> 20) / 2);
            for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_GE(seen[k], seen[k - 1]);
            EXPECT_GT(seen.back(), 0.8);
            EXPECT_LE(seen.back(), 1.0);
        }
        // A cancel while the inflated length is found (the third call), and one halfway through.
        for (const bool early : {true, false}) {
            int calls = 0;
            try {
                read_mesh(path, [&](double f) { return early ? ++calls < 3 : f < 0.5; });
                ADD_FAILURE() << "not cancelled";
            } catch (const Error& e) {
                EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
            }
        }
    }
}

// The two ways into a .gz, streamed from a file (gzread) and inflated from memory, agree where
// zlib leaves room: bytes after the last member are ignored (as gzip ignores them), and zlib's
// own format, which inflate could read but gzread would pass through as text, is refused.
TEST(MeshIO, AGzipReadsTheSameStreamedAndFromMemory) {
    TempDir tmp;
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::string zlib_format(compressBound(uLong(obj.size())), '\0');
    uLongf n = uLongf(zlib_format.size());
    ASSERT_EQ(compress2(reinterpret_cast<Bytef*>(zlib_format.data()), &n, reinterpret_cast<const Bytef*>(obj.data()),
                        uLong(obj.size()), 6),
              Z_OK);
    zlib_format.resize(n);
    const std::string path = tmp.file("t.obj.gz");
    const auto [file_error, memory_error] = errors_from_file_and_memory(path, zlib_format);
    EXPECT_NE(file_error.find("gzip"), std::string::npos) << file_error;
    EXPECT_NE(memory_error.find("gzip"), std::string::npos) << memory_error;
    const std::string trailed = io::gzip(obj) + std::string(7, '\0') + "junk";
    pnsimp::test::write_text(path, trailed);
    EXPECT_EQ(read_mesh(path).mesh.num_faces(), 1u);
    EXPECT_EQ(read_mesh_from_memory(trailed, path).mesh.num_faces(), 1u);
}

TEST(MeshIO, GltfNodeTransformsAreApplied) {
    TempDir tmp;
    // A triangle in a buffer, instanced by a node translated by (10, 0, 0) and scaled by 2.
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::string bin(reinterpret_cast<const char*>(pos), 36);
    pnsimp::test::write_text(tmp.file("t.bin"), bin);
    pnsimp::test::write_text(tmp.file("t.gltf"), R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
      "nodes":[{"translation":[10,0,0],"children":[1]},{"scale":[2,2,2],"mesh":0}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
      "buffers":[{"uri":"t.bin","byteLength":36}],"bufferViews":[{"buffer":0,"byteLength":36}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}]})");
    const ReadResult r = read_mesh(tmp.file("t.gltf"));
    ASSERT_EQ(r.mesh.num_vertices(), 3u);
    EXPECT_EQ(r.mesh.positions[0], (Vec3{10, 0, 0}));
    EXPECT_EQ(r.mesh.positions[1], (Vec3{12, 0, 0}));
    EXPECT_EQ(r.mesh.positions[2], (Vec3{10, 2, 0}));
}

// A .gltf's external files resolve only inside its folder: a buffer URI that climbs out with
// `..` (to a file that exists and would parse as vertex data), an absolute path and a URI
// scheme other than data: are refused by name; the same buffer beside the file is read.
TEST(MeshIO, GltfExternalFilesStayInsideTheAssetsFolder) {
    TempDir tmp;
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::string bin(reinterpret_cast<const char*>(pos), 36);
    pnsimp::test::write_text(tmp.file("outside.bin"), bin);
    std::filesystem::create_directory(tmp.file("asset"));
    pnsimp::test::write_text(tmp.file("asset/inside.bin"), bin);
    const auto gltf = [&](const std::string& uri) {
        const std::string path = tmp.file("asset/t.gltf");
        pnsimp::test::write_text(path, R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
          "nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
          "buffers":[{"uri":")" + uri + R"(","byteLength":36}],"bufferViews":[{"buffer":0,"byteLength":36}],
          "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}]})");
        return path;
    };
    EXPECT_EQ(read_mesh(gltf("inside.bin")).mesh.num_vertices(), 3u);
    const auto refused = [&](const std::string& uri, const std::string& why) {
        try {
            read_mesh(gltf(uri));
            ADD_FAILURE() << uri << " was read";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Parse) << uri;
            EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << uri << ": " << e.what();
            EXPECT_NE(std::string(e.what()).find("t.gltf"), std::string::npos) << e.what();
        }
    };
    refused("../outside.bin", "outside the asset's folder");
    refused("sub/../../outside.bin", "outside the asset's folder");
    refused(tmp.file("outside.bin"), "outside the asset's folder");
    refused("file:///etc/passwd", "URI scheme other than data:");
}

// pnsimp tessellate skips a face with a repeated corner (it has no patch) and says so on stderr.
TEST(MeshIO, TessellateNamesTheFacesItSkips) {
    TempDir tmp;
    pnsimp::test::write_text(tmp.file("d.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\nf 2 2 4\n");
    const auto r = pnsimp::test::run_cli("tessellate '" + tmp.file("d.obj") + "' -o '" + tmp.file("t.ply") + "' --factor 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("1 of 3 faces have a repeated corner and are skipped"), std::string::npos) << r.err;
    EXPECT_EQ(read_mesh(tmp.file("t.ply")).mesh.num_faces(), 2u * 4u);
}

TEST(MeshIO, StlWeldsBitIdenticalCorners) {
    TempDir tmp;
    pnsimp::test::write_text(tmp.file("a.stl"),
                             "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n"
                             " endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n"
                             "  vertex 0 1 0\n endloop\nendfacet\nendsolid t\n");
    const ReadResult r = read_mesh(tmp.file("a.stl"));
    EXPECT_EQ(r.mesh.num_vertices(), 4u);
    EXPECT_EQ(r.report.welded, 2u);
    EXPECT_EQ(compute_info(r.mesh).boundary_edges, 4u);
}

// ---- bad input: library errors and the CLI's one-line messages ------------------------------

namespace {

struct BadCase {
    const char* file;
    std::string content;
    const char* expect;  // a fragment the message must contain
};

std::vector<BadCase> bad_cases() {
    std::string ply_bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    std::string ply_trunc = ply_bin + std::string(20, '\0');
    std::string ply_huge = "ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\n"
                           "property float y\nproperty float z\nend_header\n" + std::string(100, '\0');
    std::string stl_trunc(84, '\0');
    stl_trunc[80] = 10;  // claims 10 triangles, holds none
    // Found by fuzzing: a GLB whose BIN chunk meets a buffer of byteLength 0 (tinygltf threw
    // std::out_of_range out of the reader).
    std::string glb_json = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":0}]})";
    glb_json.resize((glb_json.size() + 3) / 4 * 4, ' ');
    const auto u32 = [](std::uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; };
    const std::string glb_body = u32(std::uint32_t(glb_json.size())) + "JSON" + glb_json + u32(8) + std::string("BIN\0", 4) +
                                 std::string(8, '\0');
    const std::string glb_empty_buffer = "glTF" + u32(2) + u32(std::uint32_t(12 + glb_body.size())) + glb_body;
    const std::string triangle_gz = io::gzip("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    std::string wrong_check = triangle_gz;
    wrong_check[wrong_check.size() - 8] ^= 1;  // the trailer's CRC-32
    return {
        {"malformed.obj", "v 0 0 0\nv 1 abc 0\nv 0 1 0\nf 1 2 3\n", "line 2"},
        {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "NaN"},
        {"inf.off", "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", "NaN or infinite"},
        {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "out of range"},
        {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "index 0"},
        {"negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "out of range"},
        {"twocorners.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "at least 3"},
        {"twocorners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "at least 3"},
        {"empty.obj", "", "no faces"},
        {"verticesonly.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                             "property float z\nend_header\n0 0 0\n", "no faces"},
        {"truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n", "truncated"},
        {"truncated2.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n  \n\n\n\n\n\n\n\n", "truncated"},
        {"truncated.ply", ply_trunc, "truncated"},
        {"huge.ply", ply_huge, "more than the file"},
        {"truncated.stl", stl_trunc, "truncated"},
        {"notply.ply", "hello\n", "not a PLY"},
        {"noheaderend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "end_header"},
        {"bad.gltf", "{ this is not json", "bad.gltf"},
        {"emptybuffer.glb", glb_empty_buffer, "malformed glTF"},
        {"bad.obj.gz", "not gzip data at all", "gzip"},
        {"bad.ply.gz", "not gzip data at all", "gzip"},
        {"cut.obj.gz", triangle_gz.substr(0, triangle_gz.size() - 6), "gzip stream is truncated"},
        {"check.obj.gz", wrong_check, "gzip: incorrect data check"},
        {"huge.ply.gz", io::gzip(ply_huge), "more than the file's 100 data bytes"},
        {"truncated.ply.gz", io::gzip(ply_trunc), "truncated"},
        {"truncated.stl.gz", io::gzip(stl_trunc), "truncated"},
        {"mesh.xyz", "1 2 3\n", "unknown mesh format"},
        // Found by fuzzing: an index far outside any integer type (was undefined behaviour while
        // formatting the message).
        {"hugeindex.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                          "3 0 1 8.9e58\n", "vertex index 8.9e+58 out of range"},
        {"forward.obj", "f 1//1 2//1 3000000//1\nvn 0 0 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "vertex index 3000000 out of range"},
        {"hugelist.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                         "element face 1\nproperty list uint int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                         "4000000000 0 1 2\n", "list length 4000000000 exceeds the file"},
    };
}

}  // namespace

TEST(MeshIO, LibraryRefusesBadInputNamingTheFile) {
    TempDir tmp;
    for (const BadCase& c : bad_cases()) {
        SCOPED_TRACE(c.file);
        const std::string path = tmp.file(c.file);
        pnsimp::test::write_text(path, c.content);
        try {
            read_mesh(path);
            ADD_FAILURE() << "no error for " << c.file;
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
        }
    }
    EXPECT_THROW(read_mesh(tmp.file("does-not-exist.obj")), Error);
    EXPECT_THROW(read_mesh(tmp.path().string() + "/"), Error);
}

TEST(MeshIO, FromMemoryReadsAndRefusesLikeFiles) {
    const ReadResult ok = read_mesh_from_memory("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "buffer.obj");
    EXPECT_EQ(ok.mesh.num_faces(), 1u);
    EXPECT_EQ(ok.report.format, "obj");
    for (const BadCase& c : bad_cases()) {
        SCOPED_TRACE(c.file);
        try {
            read_mesh_from_memory(c.content, c.file);
            ADD_FAILURE() << "no error for " << c.file;
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(c.file), std::string::npos) << msg;
            EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
        }
    }
}

TEST(MeshIO, CliRefusesBadInputWithExitCodeAndNoOutput) {
    TempDir tmp;
    const std::string existing = tmp.file("existing.ply");
    pnsimp::test::write_text(existing, "precious");
    for (const BadCase& c : bad_cases()) {
        SCOPED_TRACE(c.file);
        const std::string path = tmp.file(c.file);
        pnsimp::test::write_text(path, c.content);
        const auto info = pnsimp::test::run_cli("info '" + path + "'");
        EXPECT_EQ(info.exit_code, 1) << info.err;
        EXPECT_NE(info.err.find(path), std::string::npos) << info.err;
        EXPECT_NE(info.err.find(c.expect), std::string::npos) << info.err;
        const auto tess = pnsimp::test::run_cli("tessellate '" + path + "' -o '" + existing + "' --factor 2");
        EXPECT_EQ(tess.exit_code, 1) << tess.err;
        EXPECT_EQ(pnsimp::test::read_text(existing), "precious");
    }
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(tmp.path())) ++files;
    EXPECT_EQ(files, bad_cases().size() + 1) << "no temporary or partial file is left behind";
    const auto missing = pnsimp::test::run_cli("info '" + tmp.file("nope.obj") + "'");
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
}

TEST(MeshIO, CliUsageErrorsExitWith2) {
    EXPECT_EQ(pnsimp::test::run_cli("").exit_code, 2);
    EXPECT_EQ(pnsimp::test::run_cli("info").exit_code, 2);
    EXPECT_EQ(pnsimp::test::run_cli("frobnicate x").exit_code, 2);
    EXPECT_EQ(pnsimp::test::run_cli("tessellate a.obj -o b.obj --factor 0").exit_code, 2);
    EXPECT_EQ(pnsimp::test::run_cli("tessellate a.obj -o b.obj --factor 2 --levels 1").exit_code, 2);
    // A range check names its rule (not CLI11's "0 to 1.797…e308" written out in 309 digits).
    for (const char* bad : {"--boundary-weight -1", "--max-error -0.5", "--boundary-weight nan", "--crease-min-base-edges -2"}) {
        const auto r = pnsimp::test::run_cli(std::string("simplify a.obj -o b.obj --faces 10 ") + bad);
        EXPECT_EQ(r.exit_code, 2) << bad;
        EXPECT_LT(r.err.size(), 200u) << bad << ": " << r.err;
        EXPECT_TRUE(r.err.find("must be ≥ 0") != std::string::npos || r.err.find("must be a number") != std::string::npos)
            << bad << ": " << r.err;
    }
    const auto help = pnsimp::test::run_cli("tessellate --help");
    EXPECT_EQ(help.exit_code, 0);
    EXPECT_NE(help.out.find("--factor"), std::string::npos);
}

TEST(MeshIO, CliTessellateWritesExactCounts) {
    TempDir tmp;
    write_mesh(tmp.file("s.obj"), shapes::icosphere(1));
    const auto r = pnsimp::test::run_cli("tessellate '" + tmp.file("s.obj") + "' -o '" + tmp.file("t.ply") + "' --levels 2 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ReadResult t = read_mesh(tmp.file("t.ply"));
    EXPECT_EQ(t.mesh.num_faces(), 80u * 16u);
    EXPECT_EQ(t.mesh.num_vertices(), 42u + 120u * 3u + 80u * 3u);
    EXPECT_TRUE(t.report.file_normals);
}

// Progress and cancel points of reading and writing: a writer reports every 65,536 records (so
// exactly floor(records / 65,536) times, with a rising share of them) and then before each 32 MiB
// it writes, a reader through its lines or records; a cancel throws Error(Cancelled), and a cancelled write leaves an existing
// file as it was and no temporary file beside it.
TEST(MeshIO, ReadAndWriteReportProgressAndStopWhenAsked) {
    TempDir tmp;
    const TriangleMesh m = shapes::torus(300, 300, 1.0, 0.3);  // 90,000 vertices with normals, 180,000 faces
    ASSERT_EQ(m.num_vertices(), 90000u);
    struct Case {
        const char* name;
        bool ascii;
        std::size_t records;
    } cases[] = {
        {"big.obj", false, 90000 + 90000 + 180000},  // v, vn, f
        {"big.off", false, 90000 + 180000},
        {"big.ply", false, 90000 + 180000},
        {"big_ascii.ply", true, 90000 + 180000},
        {"big.stl", false, 180000},
        {"big_ascii.stl", true, 180000},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string path = tmp.file(c.name);
        std::vector<double> seen;
        WriteOptions o;
        o.ascii = c.ascii;
        o.progress = [&](double f) {
            seen.push_back(f);
            return true;
        };
        write_mesh(path, m, o);
        // Then 1 before each 32 MiB of the file written.
        const std::size_t formatted = c.records / 65536, slabs = (pnsimp::test::read_text(path).size() >> 25) + 1;
        ASSERT_EQ(seen.size(), formatted + slabs);
        for (std::size_t k = 0; k < formatted; ++k) EXPECT_DOUBLE_EQ(seen[k], double(65536 * (k + 1)) / double(c.records));
        for (std::size_t k = formatted; k < seen.size(); ++k) EXPECT_EQ(seen[k], 1.0);

        seen.clear();
        const ReadResult r = read_mesh(path, [&](double f) {
            seen.push_back(f);
            return true;
        });
        EXPECT_EQ(r.mesh.num_faces(), m.num_faces());
        ASSERT_GE(seen.size(), 3u);  // 0 before (and between slabs of a whole read), then at least two in the data
        EXPECT_EQ(seen[0], 0.0);
        for (std::size_t k = 1; k < seen.size(); ++k) {
            EXPECT_GE(seen[k], seen[k - 1]);
            EXPECT_LE(seen[k], 1.0);
        }
        EXPECT_GT(seen.back(), 0.5);

        const std::string before = pnsimp::test::read_text(path);
        int calls = 0;
        o.progress = [&](double) { return ++calls < 2; };
        try {
            write_mesh(path, m, o);
            ADD_FAILURE() << "the write was not cancelled";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
        }
        EXPECT_EQ(calls, 2);
        EXPECT_TRUE(pnsimp::test::read_text(path) == before) << "a cancelled write changed the file";
        calls = 0;
        try {
            read_mesh(path, [&](double) { return ++calls < 3; });
            ADD_FAILURE() << "the read was not cancelled";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
        }
        EXPECT_EQ(calls, 3);
    }
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(tmp.file(""))) ++files;
    EXPECT_EQ(files, std::size(cases)) << "no temporary file is left beside the outputs";
}
