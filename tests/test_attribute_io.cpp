// Attributes through the readers and writers: what a reader accepts every writer that can hold
// it writes back; what a format cannot hold, or a reader cannot keep, is named; a glTF scene
// goes in and the same scene comes out.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>

#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/scene.h"
#include "pnsimp/simplify.h"
#include "test_util.h"

namespace pnsimp {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

// Two triangles with a uv seam at their shared edge, colours (alpha < 1 on one vertex) and two
// materials: every kind of attribute once.
TriangleMesh attributed_quad() {
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}, {1, 1, 0}};
    m.triangles = {{0, 1, 2}, {4, 5, 3}};
    m.normals.assign(6, Vec3{0, 0, 1});
    m.uvs = {{0, 0}, {0.5, 0}, {0.5, 0.5}, {0.25, 0.75}, {0.125, 0.25}, {0.75, 1}};
    m.colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 0, 0.5f}, {0, 1, 1, 1}, {1, 0, 1, 1}};
    m.face_materials = {0, 1};
    m.materials = {"red", "blue"};
    m.face_groups = {1, 0};
    m.groups = {"left part", "right"};
    return m;
}

TEST(AttributeIO, EveryAttributeAReaderAcceptsIsWrittenBackByEveryWriterThatHoldsIt) {
    TempDir tmp;
    const TriangleMesh m = attributed_quad();
    // A material library for the OBJ to name.
    test::write_text(tmp.file("lib.mtl"), "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n");
    TriangleMesh with_lib = m;
    with_lib.material_libraries = {tmp.file("lib.mtl")};
    struct Case {
        const char* name;
        bool uvs, colors, alpha, materials;
        double tol;  // float formats
    };
    for (const Case& c : {Case{"a.obj", true, true, false, true, 0}, Case{"a.ply", true, true, true, false, 1e-7},
                          Case{"a.glb", true, true, true, true, 1e-7}, Case{"a.gltf", true, true, true, true, 1e-7},
                          Case{"a.off", false, false, false, false, 1e-7}, Case{"a.stl", false, false, false, false, 1e-7}}) {
        SCOPED_TRACE(c.name);
        const WriteReport w = write_mesh(tmp.file(c.name), with_lib, {});
        const ReadResult r = read_mesh(tmp.file(c.name));
        // What is not written is said: a kind each.
        const auto said = [&](const std::string& what) {
            return std::any_of(w.not_written.begin(), w.not_written.end(), [&](const std::string& s) { return s.find(what) != std::string::npos; });
        };
        EXPECT_EQ(said("texture coordinates"), !c.uvs);
        EXPECT_EQ(said("colour"), !c.colors || !c.alpha);
        EXPECT_EQ(said("materials"), !c.materials);
        EXPECT_EQ(said("groups"), std::string(c.name) != "a.obj");
        if (std::string(c.name) == "a.stl") continue;  // STL welds corners; positions only
        ASSERT_EQ(r.mesh.num_faces(), 2u);
        ASSERT_EQ(r.mesh.num_vertices(), c.uvs ? 6u : r.mesh.num_vertices());
        // Compared corner by corner (a reader may number the vertices its own way).
        for (std::size_t f = 0; f < 2; ++f)
            for (std::size_t k = 0; k < 3; ++k) {
                const std::uint32_t a = r.mesh.triangles[f][k], b = m.triangles[f][k];
                EXPECT_NEAR(norm(r.mesh.positions[a] - m.positions[b]), 0.0, 1e-7);
                if (c.uvs) {
                    ASSERT_EQ(r.mesh.uvs.size(), 6u);
                    for (int j = 0; j < 2; ++j) EXPECT_NEAR(r.mesh.uvs[a][std::size_t(j)], m.uvs[b][std::size_t(j)], c.tol);
                }
                if (c.colors) {
                    ASSERT_EQ(r.mesh.colors.size(), 6u);
                    for (int j = 0; j < (c.alpha ? 4 : 3); ++j)
                        EXPECT_NEAR(r.mesh.colors[a][std::size_t(j)], m.colors[b][std::size_t(j)], 1.0 / 255 / 2 + 1e-7);
                }
            }
        if (c.materials) {
            ASSERT_EQ(r.mesh.face_materials.size(), 2u);
            EXPECT_EQ(r.mesh.materials[r.mesh.face_materials[0]], "red");
            EXPECT_EQ(r.mesh.materials[r.mesh.face_materials[1]], "blue");
        }
        if (std::string(c.name) == "a.obj") {
            ASSERT_EQ(r.mesh.face_groups.size(), 2u);
            EXPECT_EQ(r.mesh.groups[r.mesh.face_groups[0]], "right");
            EXPECT_EQ(r.mesh.groups[r.mesh.face_groups[1]], "left part");
        }
        if (std::string(c.name) == "a.obj") {
            ASSERT_EQ(r.mesh.material_libraries.size(), 1u);  // named from the output's folder, and found again
            EXPECT_EQ(fs::path(r.mesh.material_libraries[0]), fs::path(tmp.file("lib.mtl")));
            EXPECT_NE(test::read_text(tmp.file(c.name)).find("mtllib lib.mtl\n"), std::string::npos);
        }
    }
    // An OBJ in another folder names the library by a path that resolves from there.
    fs::create_directories(tmp.path() / "sub");
    write_mesh((tmp.path() / "sub" / "b.obj").string(), with_lib, {});
    EXPECT_NE(test::read_text((tmp.path() / "sub" / "b.obj").string()).find("mtllib ../lib.mtl\n"), std::string::npos);
}

TEST(AttributeIO, EveryKindAReaderCannotKeepGetsItsLine) {
    TempDir tmp;
    test::write_text(tmp.file("g.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\ng one\nf 1 2 3\nl 1 2\np 3\n");
    const ReadResult o = read_mesh(tmp.file("g.obj"));
    ASSERT_EQ(o.report.dropped.size(), 2u);
    EXPECT_NE(o.report.dropped[0].find("polylines"), std::string::npos);
    EXPECT_NE(o.report.dropped[1].find("point"), std::string::npos);
    EXPECT_EQ(o.mesh.groups, std::vector<std::string>{"one"});  // groups are kept
    test::write_text(tmp.file("q.ply"),
                     "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                     "property float quality\nelement face 1\nproperty list uchar int vertex_indices\nelement edge 1\n"
                     "property int vertex1\nproperty int vertex2\nend_header\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n0 1\n");
    const ReadResult p = read_mesh(tmp.file("q.ply"));
    ASSERT_EQ(p.report.dropped.size(), 2u);
    EXPECT_NE(p.report.dropped[0].find("quality"), std::string::npos);
    EXPECT_NE(p.report.dropped[1].find("'edge'"), std::string::npos);
    // glTF: TANGENT, a skin, morph targets and an extension, each by name.
    tinygltf::Model model;
    model.asset.version = "2.0";
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, tan[12] = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    tinygltf::Buffer b;
    b.data.resize(sizeof pos + sizeof tan + sizeof pos);
    std::memcpy(b.data.data(), pos, sizeof pos);
    std::memcpy(b.data.data() + sizeof pos, tan, sizeof tan);
    std::memcpy(b.data.data() + sizeof pos + sizeof tan, pos, sizeof pos);
    model.buffers.push_back(b);
    auto view = [&](std::size_t off, std::size_t len) {
        tinygltf::BufferView v;
        v.buffer = 0, v.byteOffset = off, v.byteLength = len;
        model.bufferViews.push_back(v);
        tinygltf::Accessor a;
        a.bufferView = int(model.bufferViews.size() - 1);
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.count = 3;
        a.type = len == sizeof tan ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;
        if (off == 0) a.minValues = {0, 0, 0}, a.maxValues = {1, 1, 0};
        model.accessors.push_back(a);
        return int(model.accessors.size() - 1);
    };
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = view(0, sizeof pos);
    prim.attributes["TANGENT"] = view(sizeof pos, sizeof tan);
    prim.targets.push_back({{"POSITION", view(sizeof pos + sizeof tan, sizeof pos)}});
    tinygltf::Mesh mesh;
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    model.nodes.push_back(node);
    model.skins.push_back(tinygltf::Skin{});
    model.skins[0].joints = {0};
    model.extensionsUsed = {"KHR_materials_emissive_strength"};
    tinygltf::Scene scene;
    scene.nodes = {0};
    model.scenes.push_back(scene);
    tinygltf::TinyGLTF io;
    ASSERT_TRUE(io.WriteGltfSceneToFile(&model, tmp.file("s.gltf"), true, true, true, false));
    const ReadResult g = read_mesh(tmp.file("s.gltf"));
    std::string all;
    for (const std::string& d : g.report.dropped) all += d + "\n";
    for (const char* kind : {"TANGENT", "morph targets", "skins", "KHR_materials_emissive_strength"})
        EXPECT_NE(all.find(kind), std::string::npos) << kind << " in:\n" << all;
}

// A scene of three meshes under nested nodes with translation, rotation, scale and a matrix,
// two materials (one with a texture of an embedded image and a sampler).
tinygltf::Model three_mesh_scene() {
    tinygltf::Model model;
    model.asset.version = "2.0";
    tinygltf::Buffer buffer;
    auto put = [&](const void* p, std::size_t n) {
        while (buffer.data.size() % 4) buffer.data.push_back(0);
        const std::size_t at = buffer.data.size();
        buffer.data.insert(buffer.data.end(), static_cast<const unsigned char*>(p), static_cast<const unsigned char*>(p) + n);
        tinygltf::BufferView v;
        v.buffer = 0, v.byteOffset = at, v.byteLength = n;
        model.bufferViews.push_back(v);
        return int(model.bufferViews.size() - 1);
    };
    for (int k = 0; k < 3; ++k) {
        const TriangleMesh s = shapes::icosphere(2 + (k == 2));
        std::vector<float> pos, uv;
        for (const Vec3& p : s.positions) {
            pos.insert(pos.end(), {float(p.x), float(p.y), float(p.z)});
            uv.insert(uv.end(), {float(0.5 + 0.5 * p.x), float(0.5 + 0.5 * p.y)});
        }
        std::vector<std::uint32_t> idx;
        for (const Triangle& t : s.triangles) idx.insert(idx.end(), t.begin(), t.end());
        auto accessor = [&](int view, int comp, int type, std::size_t count) {
            tinygltf::Accessor a;
            a.bufferView = view, a.componentType = comp, a.type = type, a.count = count;
            model.accessors.push_back(a);
            return int(model.accessors.size() - 1);
        };
        tinygltf::Primitive prim;
        prim.attributes["POSITION"] = accessor(put(pos.data(), 4 * pos.size()), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, s.num_vertices());
        model.accessors.back().minValues = {-1, -1, -1};
        model.accessors.back().maxValues = {1, 1, 1};
        prim.attributes["TEXCOORD_0"] = accessor(put(uv.data(), 4 * uv.size()), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, s.num_vertices());
        prim.indices = accessor(put(idx.data(), 4 * idx.size()), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size());
        prim.material = k == 1 ? 1 : 0;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        tinygltf::Mesh mesh;
        mesh.name = "sphere" + std::to_string(k);
        mesh.primitives.push_back(prim);
        model.meshes.push_back(mesh);
    }
    const unsigned char png[] = {0x89, 'P', 'N', 'G', 13, 10, 26, 10, 1, 2, 3, 4, 5, 6, 7, 8, 9};  // bytes, never decoded
    tinygltf::Image image;
    image.name = "texture image";
    image.mimeType = "image/png";
    image.bufferView = put(png, sizeof png);
    model.images.push_back(image);
    model.buffers.push_back(buffer);
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_NEAREST;
    sampler.wrapS = TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT;
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = 0, texture.sampler = 0;
    model.textures.push_back(texture);
    tinygltf::Material plain, textured;
    plain.name = "plain";
    plain.pbrMetallicRoughness.baseColorFactor = {0.2, 0.4, 0.6, 1};
    textured.name = "textured";
    textured.pbrMetallicRoughness.baseColorTexture.index = 0;
    textured.doubleSided = true;
    model.materials = {plain, textured};
    tinygltf::Node root, a, b, c;
    root.name = "root", root.children = {1, 3}, root.translation = {1, 2, 3};
    a.name = "a", a.mesh = 0, a.rotation = {0, 0.7071067811865476, 0, 0.7071067811865476}, a.children = {2};
    b.name = "b", b.mesh = 1, b.scale = {2, 2, 2};
    c.name = "c", c.mesh = 2, c.matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1};
    model.nodes = {root, a, b, c};
    tinygltf::Scene scene;
    scene.nodes = {0};
    model.scenes.push_back(scene);
    model.defaultScene = 0;
    return model;
}

tinygltf::Model load(const std::string& path) {
    tinygltf::TinyGLTF io;
    io.SetImageLoader([](tinygltf::Image* img, const int, std::string*, std::string*, int, int, const unsigned char* bytes, int size, void*) {
        img->image.assign(bytes, bytes + size);
        return true;
    }, nullptr);
    tinygltf::Model m;
    std::string err, warn;
    const bool ok = path.ends_with(".glb") ? io.LoadBinaryFromFile(&m, &err, &warn, path) : io.LoadASCIIFromFile(&m, &err, &warn, path);
    EXPECT_TRUE(ok) << err;
    return m;
}

TEST(AttributeIO, AGltfSceneRoundTripsItsNodesMaterialsTexturesAndImages) {
    TempDir tmp;
    tinygltf::Model model = three_mesh_scene();
    tinygltf::TinyGLTF io;
    ASSERT_TRUE(io.WriteGltfSceneToFile(&model, tmp.file("in.glb"), true, true, false, true));
    const tinygltf::Model in = load(tmp.file("in.glb"));
    for (const char* out_name : {"out.glb", "out.gltf"}) {
        SCOPED_TRACE(out_name);
        GltfScene scene = GltfScene::read(tmp.file("in.glb"));
        ASSERT_EQ(scene.primitives.size(), 3u);
        EXPECT_TRUE(scene.not_carried.empty());
        for (auto& p : scene.primitives) {
            ASSERT_EQ(p.geometry.uvs.size(), p.geometry.num_vertices());
            test::TestOptions o;
            o.target_faces = p.geometry.num_faces() / 4;
            p.geometry = test::simplify(p.geometry, o).mesh;
            EXPECT_LE(p.geometry.num_faces(), o.target_faces);
        }
        scene.write(tmp.file(out_name));
        const tinygltf::Model out = load(tmp.file(out_name));
        ASSERT_EQ(out.nodes.size(), in.nodes.size());
        for (std::size_t i = 0; i < in.nodes.size(); ++i) {
            EXPECT_EQ(out.nodes[i].name, in.nodes[i].name);
            EXPECT_EQ(out.nodes[i].children, in.nodes[i].children);
            EXPECT_EQ(out.nodes[i].mesh, in.nodes[i].mesh);
            EXPECT_EQ(out.nodes[i].translation, in.nodes[i].translation);
            EXPECT_EQ(out.nodes[i].rotation, in.nodes[i].rotation);
            EXPECT_EQ(out.nodes[i].scale, in.nodes[i].scale);
            EXPECT_EQ(out.nodes[i].matrix, in.nodes[i].matrix);
        }
        EXPECT_EQ(out.scenes.size(), in.scenes.size());
        EXPECT_EQ(out.scenes[0].nodes, in.scenes[0].nodes);
        ASSERT_EQ(out.materials.size(), 2u);
        for (std::size_t i = 0; i < 2; ++i) EXPECT_TRUE(out.materials[i] == in.materials[i]) << "material " << i;
        ASSERT_EQ(out.textures.size(), 1u);
        EXPECT_TRUE(out.textures[0] == in.textures[0]);
        ASSERT_EQ(out.samplers.size(), 1u);
        EXPECT_TRUE(out.samplers[0] == in.samplers[0]);
        ASSERT_EQ(out.images.size(), 1u);
        EXPECT_EQ(out.images[0].image, in.images[0].image);  // the image's bytes, exactly
        EXPECT_EQ(out.images[0].mimeType, "image/png");
        ASSERT_EQ(out.meshes.size(), 3u);
        for (std::size_t k = 0; k < 3; ++k) {
            EXPECT_EQ(out.meshes[k].name, in.meshes[k].name);
            ASSERT_EQ(out.meshes[k].primitives.size(), 1u);
            EXPECT_EQ(out.meshes[k].primitives[0].material, in.meshes[k].primitives[0].material);
            EXPECT_TRUE(out.meshes[k].primitives[0].attributes.count("TEXCOORD_0"));
            EXPECT_TRUE(out.meshes[k].primitives[0].attributes.count("NORMAL"));
            const tinygltf::Accessor& idx = out.accessors[std::size_t(out.meshes[k].primitives[0].indices)];
            EXPECT_EQ(idx.count, 3 * scene.primitives[k].geometry.num_faces());
        }
        // The old geometry is gone from the file: smaller than the input.
        EXPECT_LT(fs::file_size(tmp.file(out_name)), fs::file_size(tmp.file("in.glb")) * (std::string(out_name) == "out.glb" ? 1 : 2));
    }
}

TEST(AttributeIO, SimplifyCliKeepsAGltfScene) {
    TempDir tmp;
    tinygltf::Model model = three_mesh_scene();
    tinygltf::TinyGLTF io;
    ASSERT_TRUE(io.WriteGltfSceneToFile(&model, tmp.file("in.glb"), true, true, false, true));
    const test::CliResult r = test::run_cli("simplify " + tmp.file("in.glb") + " -o " + tmp.file("out.glb") + " --ratio 0.25 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const GltfScene out = GltfScene::read(tmp.file("out.glb"));
    ASSERT_EQ(out.primitives.size(), 3u);
    EXPECT_EQ(out.counts().nodes, 4u);
    EXPECT_EQ(out.counts().materials, 2u);
    EXPECT_EQ(out.counts().images, 1u);
    std::size_t faces = 0;
    for (const auto& p : out.primitives) faces += p.geometry.num_faces();
    EXPECT_LE(faces, (320 + 320 + 1280) / 4);  // each primitive its share
    EXPECT_NE(r.out.find("\"budget\""), std::string::npos);
}

TEST(AttributeIO, SimplifySceneGivesEachPrimitiveItsShareAndReportsProgressOverTheScene) {
    TempDir tmp;
    tinygltf::Model model = three_mesh_scene();
    tinygltf::TinyGLTF io;
    ASSERT_TRUE(io.WriteGltfSceneToFile(&model, tmp.file("in.glb"), true, true, false, true));
    GltfScene scene = GltfScene::read(tmp.file("in.glb"));
    std::vector<std::size_t> before;
    for (const auto& p : scene.primitives) before.push_back(p.geometry.num_faces());
    ASSERT_EQ(before, (std::vector<std::size_t>{320, 320, 1280}));
    SimplifyOptions o;
    o.target_faces = 480;  // a quarter: 80, 80 and 320
    std::vector<double> seen;
    o.progress = [&](double f) { return seen.push_back(f), true; };
    const std::vector<ScenePrimitiveReport> r = simplify_scene(scene, o);
    ASSERT_EQ(r.size(), 3u);
    const std::size_t share[] = {80, 80, 320};
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(r[k].name, scene.primitives[k].name);
        EXPECT_EQ(r[k].input_faces, before[k]);
        EXPECT_EQ(r[k].output_faces, share[k]);
        EXPECT_EQ(scene.primitives[k].geometry.num_faces(), share[k]);
        EXPECT_FALSE(r[k].kept_as_is);
        EXPECT_TRUE(r[k].report.measured);
    }
    ASSERT_FALSE(seen.empty());
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end())) << "one fraction for the whole scene";
    EXPECT_EQ(seen.back(), 1.0);
    // A target above a primitive's faces keeps it as it is.
    GltfScene again = GltfScene::read(tmp.file("in.glb"));
    o.target_faces = 1920;
    for (const ScenePrimitiveReport& p : simplify_scene(again, o)) {
        EXPECT_TRUE(p.kept_as_is);
        EXPECT_EQ(p.output_faces, p.input_faces);
    }
}

}  // namespace
}  // namespace pnsimp

namespace pnsimp {
namespace {

TEST(AttributeIO, LodOfAGltfSceneKeepsItsMaterialsAndTexturesInEveryLevel) {
    test::TempDir tmp;
    tinygltf::Model model = three_mesh_scene();
    tinygltf::TinyGLTF io;
    ASSERT_TRUE(io.WriteGltfSceneToFile(&model, tmp.file("in.glb"), true, true, false, true));
    const std::string prefix = tmp.file("lv");
    const test::CliResult r = test::run_cli("lod " + tmp.file("in.glb") + " -o " + prefix + " --levels 50%,10% --format glb -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::size_t previous = SIZE_MAX;
    for (int i = 0; i < 2; ++i) {
        const GltfScene level = GltfScene::read(prefix + "_lod" + std::to_string(i) + ".glb");
        EXPECT_EQ(level.counts().nodes, 4u);
        EXPECT_EQ(level.counts().materials, 2u);
        EXPECT_EQ(level.counts().textures, 1u);
        EXPECT_EQ(level.counts().images, 1u);
        std::size_t faces = 0;
        for (const auto& p : level.primitives) faces += p.geometry.num_faces();
        EXPECT_LT(faces, previous);
        previous = faces;
    }
    const tinygltf::Model all = load(prefix + ".glb");
    EXPECT_EQ(all.nodes.size(), 2 * 4 + 2u);  // the scene twice, and a root per level
    EXPECT_EQ(all.meshes.size(), 2 * 3u);
    ASSERT_EQ(all.scenes.size(), 1u);
    EXPECT_EQ(all.scenes[0].nodes.size(), 2u);
    EXPECT_EQ(all.materials.size(), 2u);
    ASSERT_EQ(all.images.size(), 1u);
    EXPECT_EQ(all.images[0].image, load(tmp.file("in.glb")).images[0].image);  // the same bytes
}

}  // namespace
}  // namespace pnsimp

namespace pnsimp {
namespace {

TEST(AttributeIO, CompressedOrInstancedGltfIsRefusedByName) {
    test::TempDir tmp;
    for (const char* e : {"EXT_meshopt_compression", "KHR_draco_mesh_compression", "EXT_mesh_gpu_instancing"}) {
        tinygltf::Model model = three_mesh_scene();
        model.extensionsUsed.push_back(e);
        tinygltf::TinyGLTF io;
        ASSERT_TRUE(io.WriteGltfSceneToFile(&model, tmp.file("x.glb"), true, true, false, true));
        try {
            read_mesh(tmp.file("x.glb"));
            ADD_FAILURE() << e << " was read";
        } catch (const Error& err) {
            EXPECT_EQ(err.kind(), ErrorKind::Unsupported);
            EXPECT_NE(std::string(err.what()).find(e), std::string::npos) << err.what();
        }
    }
}

}  // namespace
}  // namespace pnsimp

namespace pnsimp {
namespace {

// An OBJ's material library becomes glTF materials: its diffuse colour and its texture, the
// image embedded in a GLB and named from the output's folder in a .gltf.
TEST(AttributeIO, ObjMaterialsAndTexturesBecomeGltfMaterials) {
    test::TempDir tmp;
    const std::string png = "\x89PNG\r\n\x1a\nnot really an image";
    test::write_text(tmp.file("tex.png"), png);
    test::write_text(tmp.file("m.mtl"), "newmtl painted\nKd 0.5 0.25 1\nd 0.75\nmap_Kd tex.png\nnewmtl plain\nKd 1 0 0\n");
    test::write_text(tmp.file("m.obj"), "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                        "usemtl painted\nf 1/1 2/2 3/3\nusemtl plain\nf 1/1 3/3 4/4\n");
    const TriangleMesh m = read_mesh(tmp.file("m.obj")).mesh;
    fs::create_directories(tmp.path() / "out");
    for (const char* name : {"out/a.glb", "out/a.gltf"}) {
        SCOPED_TRACE(name);
        const WriteReport w = write_mesh(tmp.file(name), m, {});
        EXPECT_TRUE(w.not_written.empty());
        const tinygltf::Model g = load(tmp.file(name));
        ASSERT_EQ(g.materials.size(), 2u);
        const tinygltf::Material& painted = g.materials[0].name == "painted" ? g.materials[0] : g.materials[1];
        EXPECT_EQ(painted.pbrMetallicRoughness.baseColorFactor, (std::vector<double>{0.5, 0.25, 1, 0.75}));
        EXPECT_EQ(painted.alphaMode, "BLEND");
        ASSERT_GE(painted.pbrMetallicRoughness.baseColorTexture.index, 0);
        ASSERT_EQ(g.images.size(), 1u);
        if (std::string(name).ends_with(".glb")) {
            EXPECT_EQ(std::string(g.images[0].image.begin(), g.images[0].image.end()), png);  // embedded
        } else {
            EXPECT_EQ(g.images[0].uri, "../tex.png");  // resolves from the output's folder
        }
    }
}

// read_material_looks: what a viewer draws of each material, from an OBJ's library and from
// the glTF written from it, in the order of the mesh's materials.
TEST(AttributeIO, MaterialLooksComeFromTheLibraryOrTheGltfWithTheirTextureBytes) {
    test::TempDir tmp;
    const std::string png = "\x89PNG\r\n\x1a\nnot really an image", gif = "GIF89a...";
    test::write_text(tmp.file("tex.png"), png);
    test::write_text(tmp.file("tex.gif"), gif);
    test::write_text(tmp.file("m.mtl"), "newmtl painted\nKd 0.5 0.25 1\nd 0.75\nmap_Kd tex.png\nnewmtl gif\nKd 1 0 0\nmap_Kd tex.gif\n");
    test::write_text(tmp.file("m.obj"), "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                        "usemtl gif\nf 1/1 2/2 3/3\nusemtl painted\nf 1/1 3/3 4/4\nusemtl undefined\nf 1/1 2/2 4/4\n");
    const TriangleMesh m = read_mesh(tmp.file("m.obj")).mesh;
    ASSERT_EQ(m.materials, (std::vector<std::string>{"gif", "painted", "undefined"}));
    const MaterialLooks obj = read_material_looks(tmp.file("m.obj"), m);
    ASSERT_EQ(obj.looks.size(), 3u);
    EXPECT_EQ(obj.looks[1].name, "painted");
    EXPECT_EQ(obj.looks[1].color, (std::array<double, 4>{0.5, 0.25, 1, 0.75}));
    EXPECT_EQ(obj.looks[1].image, png);
    EXPECT_EQ(obj.looks[1].mime_type, "image/png");
    EXPECT_EQ(obj.looks[0].color, (std::array<double, 4>{1, 0, 0, 1}));
    EXPECT_TRUE(obj.looks[0].image.empty()) << "a GIF is no PNG or JPEG";
    ASSERT_EQ(obj.problems.size(), 1u);
    EXPECT_NE(obj.problems[0].find("tex.gif is neither PNG nor JPEG"), std::string::npos) << obj.problems[0];
    EXPECT_EQ(obj.looks[2].color, (std::array<double, 4>{1, 1, 1, 1})) << "no definition: white";
    // The GLB written from it embeds the PNG: its look carries the same bytes.
    write_mesh(tmp.file("a.glb"), m, {});
    const TriangleMesh g = read_mesh(tmp.file("a.glb")).mesh;
    const MaterialLooks glb = read_material_looks(tmp.file("a.glb"), g);
    ASSERT_EQ(glb.looks.size(), g.materials.size());
    bool found = false;
    for (const MaterialLook& l : glb.looks)
        if (l.name == "painted") {
            found = true;
            EXPECT_EQ(l.color, (std::array<double, 4>{0.5, 0.25, 1, 0.75}));
            EXPECT_EQ(l.image, png);
            EXPECT_EQ(l.mime_type, "image/png");
        }
    EXPECT_TRUE(found);
    // A mesh format without materials gives none.
    write_mesh(tmp.file("p.ply"), shapes::icosphere(1));
    EXPECT_TRUE(read_material_looks(tmp.file("p.ply"), read_mesh(tmp.file("p.ply")).mesh).looks.empty());
}

}  // namespace
}  // namespace pnsimp
