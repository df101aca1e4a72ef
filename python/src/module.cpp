// The Python module pnsimp._pnsimp: the library's public calls on numpy arrays, with the command
// line's checks, messages and report keys. Every long call releases the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <memory>
#include <string>

#include "arguments.h"
#include "mesh_arrays.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/scene.h"
#include "pnsimp/simplify.h"
#include "python_calls.h"

namespace pnsimp::python {
namespace {

py::object wrap(TriangleMesh&& m) {
    auto out = std::make_shared<Mesh>();
    out->mesh = std::move(m);
    return py::cast(out);
}

py::dict from_json(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// What a reader or writer could not keep, as Python warnings (the command line's warning: lines).
void warn_each(const std::vector<std::string>& lines, const std::string& path, const char* verb) {
    const py::object warn = py::module_::import("warnings").attr("warn");
    for (const std::string& d : lines) warn(path + ": " + verb + ": " + d, py::module_::import("builtins").attr("UserWarning"), 2);
}

const Mesh& self_mesh(const py::handle& self) { return self.cast<const Mesh&>(); }

// A per-vertex array of the mesh (rows of Cols scalars) as a read-only view owned by `self`.
template <class Scalar, std::size_t Cols, class Row>
py::object rows_view(const py::object& self, const std::vector<Row>& rows, bool none_if_empty) {
    static_assert(sizeof(Row) == Cols * sizeof(Scalar));
    return matrix_view(reinterpret_cast<const Scalar*>(rows.data()), rows.size(), Cols, sizeof(Row), self, none_if_empty);
}

template <class T>
py::object vector_view(const std::vector<T>& v, const py::handle& owner) {
    if (v.empty()) return py::none();
    py::array a(py::dtype::of<T>(), {v.size()}, {sizeof(T)}, v.data(), owner);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

SimplifyOptions common_options(const std::string& fn, const py::object& metric, const py::object& quality,
                               const py::object& crease_angle, const py::object& repair, const py::object& error_samples,
                               const py::object& error_factor, const py::object& threads) {
    SimplifyOptions s;
    const std::string m = choice_argument(metric, fn, "metric", {"pn", "qem"}, "pn");
    const std::string q = choice_argument(quality, fn, "quality", {"fast", "default", "best"}, "default");
    s.metric = m == "qem" ? Metric::QEM : Metric::PN;
    s.quality = q == "fast" ? Quality::Fast : q == "best" ? Quality::Best : Quality::Default;
    if (s.metric == Metric::QEM && s.quality != Quality::Default)
        throw Error(ErrorKind::InvalidArgument, fn + ": quality applies to a PN base; metric='qem' is flat QEM");
    if (!crease_angle.is_none()) {
        s.crease_angle_deg = real_argument(crease_angle, fn, "crease_angle", 0, 0);
        if (*s.crease_angle_deg > 180) throw Error(ErrorKind::InvalidArgument, fn + ": crease_angle must be in [0, 180] degrees");
    }
    if (!bool_argument(repair, fn, "repair", true)) s.repair.reset();
    s.error_samples = count_argument(error_samples, fn, "error_samples");
    s.error_factor = int_argument(error_factor, fn, "error_factor", 4, 1, 64);
    s.threads = int_argument(threads, fn, "threads", 0, 0, 4096);
    return s;
}

// The target, the measurement and the budget of simplify() and simplify_scene(), checked alike.
void target_options(SimplifyOptions& s, const std::string& fn, const py::object& faces, const py::object& ratio,
                    const py::object& vertices, const py::object& max_error, const py::object& absolute_error,
                    const py::object& measure, const py::object& max_memory) {
    s.target_faces = count_argument(faces, fn, "faces");
    s.target_vertices = count_argument(vertices, fn, "vertices");
    s.target_ratio = real_argument(ratio, fn, "ratio", 0, 0, true);
    s.max_error = real_argument(max_error, fn, "max_error", 0, 0, true);
    s.max_error_relative = !bool_argument(absolute_error, fn, "absolute_error", false);
    s.measure = bool_argument(measure, fn, "measure", true);
    s.max_memory_mib = real_argument(max_memory, fn, "max_memory", 0, 0, true);
    if (int(!faces.is_none()) + int(!ratio.is_none()) + int(!vertices.is_none()) > 1)
        throw Error(ErrorKind::InvalidArgument, fn + ": give one of faces=, ratio= or vertices=");
    if (faces.is_none() && ratio.is_none() && vertices.is_none() && max_error.is_none())
        throw Error(ErrorKind::InvalidArgument, fn + ": give faces=N, ratio=R, vertices=N or max_error=E");
    if (s.max_error > 0 && !s.measure)
        throw Error(ErrorKind::InvalidArgument, fn + ": max_error measures the output; drop measure=False");
}

void require_callable(const py::object& f, const std::string& fn, const char* name = "progress", const char* takes = "a fraction") {
    if (!f.is_none() && !PyCallable_Check(f.ptr()))
        throw Error(ErrorKind::InvalidArgument, fn + ": " + name + " must be a callable taking " + takes + ", got " + std::string(py::repr(f)));
}

struct Result {
    py::object mesh;
    py::dict report;
};

const char* kModuleDoc = R"(pnsimp: simplify dense triangle meshes into coarse meshes of curved PN triangles.

    import pnsimp
    m = pnsimp.read("scan.ply")
    r = pnsimp.simplify(m, faces=2000)          # r.mesh: the base, r.report: what it did
    print(r.report["measured"]["rms_rel"])      # its error against the input, as used
    pnsimp.write("base.obj", r.mesh)
    smooth = pnsimp.tessellate(r.mesh, 4)       # its PN surface, 16 triangles per face

Meshes are numpy arrays as trimesh holds them: Mesh.vertices (n, 3) float64, Mesh.faces
(m, 3) integer, so trimesh.Trimesh(m.vertices, m.faces) works, and every function taking a
Mesh also takes an object with .vertices and .faces. Failures raise pnsimp.Error with the
command line's message. Long calls release the GIL and stop on Ctrl-C.)";

}  // namespace
}  // namespace pnsimp::python

// At global scope: the macro defines the module's C entry point, PyInit__pnsimp.
PYBIND11_MODULE(_pnsimp, m) {
    using namespace pnsimp;
    using namespace pnsimp::python;
    m.doc() = kModuleDoc;
    m.attr("__version__") = PNSIMP_VERSION;
    register_error(m);

    py::class_<Mesh, std::shared_ptr<Mesh>>(m, "Mesh", R"(An indexed triangle mesh.

Mesh(vertices, faces, normals=None, uvs=None, uvs1=None, colors=None,
     face_materials=None, materials=None, face_groups=None, groups=None)

vertices: (n, 3) float64 or float32 (other real dtypes are converted); faces: (m, 3) of any
integer dtype, each index in [0, n); normals: (n, 3), normalised here; uvs, uvs1: (n, 2)
texture coordinates (v up, as OBJ); colors: (n, 4) RGBA in [0, 1]; face_materials: (m,)
indices into the list of names `materials`; face_groups: the same into `groups`.
Each array is copied once into the mesh; a wrong shape or dtype, a NaN or an index out of
range raises pnsimp.Error naming the argument. The arrays the properties return are read-only
views of the mesh's memory, not copies.)")
        .def(py::init([](const py::object& vertices, const py::object& faces, const py::object& normals, const py::object& uvs,
                         const py::object& uvs1, const py::object& colors, const py::object& face_materials,
                         const py::object& materials, const py::object& face_groups, const py::object& groups) {
                 auto out = std::make_shared<Mesh>();
                 out->mesh = mesh_from_arrays(vertices, faces, normals, uvs, uvs1, colors, face_materials, materials,
                                              face_groups, groups);
                 return out;
             }),
             py::arg("vertices"), py::arg("faces"), py::arg("normals") = py::none(), py::arg("uvs") = py::none(),
             py::arg("uvs1") = py::none(), py::arg("colors") = py::none(), py::arg("face_materials") = py::none(),
             py::arg("materials") = py::none(), py::arg("face_groups") = py::none(), py::arg("groups") = py::none())
        .def_property_readonly("vertices", [](const py::object& self) { return rows_view<double, 3>(self, self_mesh(self).mesh.positions, false); }, "(n, 3) float64, read-only")
        .def_property_readonly("faces", [](const py::object& self) { return rows_view<std::uint32_t, 3>(self, self_mesh(self).mesh.triangles, false); }, "(m, 3) uint32, read-only; counter-clockwise faces are outward")
        .def_property_readonly("normals", [](const py::object& self) { return rows_view<double, 3>(self, self_mesh(self).mesh.normals, true); }, "(n, 3) float64 unit normals, or None. A base's normals define its PN surface.")
        .def_property_readonly("uvs", [](const py::object& self) { return rows_view<double, 2>(self, self_mesh(self).mesh.uvs, true); }, "(n, 2) float64 texture coordinates (v up), or None")
        .def_property_readonly("uvs1", [](const py::object& self) { return rows_view<double, 2>(self, self_mesh(self).mesh.uvs1, true); }, "(n, 2) float64 second texture coordinates, or None")
        .def_property_readonly("colors", [](const py::object& self) { return rows_view<float, 4>(self, self_mesh(self).mesh.colors, true); }, "(n, 4) float32 RGBA in [0, 1], or None")
        .def_property_readonly("face_materials", [](const py::object& self) { return vector_view(self_mesh(self).mesh.face_materials, self); },
                               "(m,) uint32 indices into .materials, or None")
        .def_property_readonly("materials", [](const Mesh& s) { return s.mesh.materials; }, "material names (a copy)")
        .def_property_readonly("face_groups", [](const py::object& self) { return vector_view(self_mesh(self).mesh.face_groups, self); },
                               "(m,) uint32 indices into .groups, or None")
        .def_property_readonly("groups", [](const Mesh& s) { return s.mesh.groups; }, "group names (OBJ g/o; a copy)")
        .def_property_readonly("material_libraries", [](const Mesh& s) { return s.mesh.material_libraries; },
                               "OBJ: the .mtl files the mesh was read with (absolute paths); write() names them from the output's folder")
        .def_property_readonly("num_vertices", [](const Mesh& s) { return s.mesh.num_vertices(); })
        .def_property_readonly("num_faces", [](const Mesh& s) { return s.mesh.num_faces(); })
        .def("info", [](const Mesh& s) {
                const MeshInfo i = compute_info(s.mesh);
                py::dict d;
                d["vertices"] = i.vertices, d["faces"] = i.faces, d["edges"] = i.edges;
                d["boundary_edges"] = i.boundary_edges, d["boundary_loops"] = i.boundary_loops;
                d["non_manifold_edges"] = i.non_manifold_edges, d["non_manifold_vertices"] = i.non_manifold_vertices;
                d["components"] = i.components, d["genus"] = i.genus, d["euler_characteristic"] = i.euler_characteristic;
                d["manifold"] = i.manifold(), d["closed"] = i.closed(), d["closed_up_to_creases"] = i.closed_up_to_creases();
                d["degenerate_faces"] = i.degenerate_faces, d["duplicate_positions"] = i.duplicate_positions;
                d["split_crease_edges"] = i.split_crease_edges, d["diagonal"] = i.bbox.diagonal();
                d["attributes"] = describe_attributes(s.mesh);
                return d;
            }, "Topology and hygiene figures, as `pnsimp info` prints them (a dict).")
        // Pickled as its arrays (multiprocessing, Dask): a copy each way, checked again on loading.
        .def(py::pickle(
            [](const py::object& self) {
                const Mesh& s = self_mesh(self);
                const py::object copy = py::module_::import("copy").attr("copy");
                py::list arrays;
                for (const char* name : {"vertices", "faces", "normals", "uvs", "uvs1", "colors", "face_materials"})
                    arrays.append(copy(self.attr(name)));
                return py::make_tuple(arrays, s.mesh.materials, self.attr("face_groups").is_none() ? py::none() : copy(self.attr("face_groups")),
                                      s.mesh.groups, s.mesh.material_libraries);
            },
            [](const py::tuple& t) {
                if (t.size() != 5) throw Error(ErrorKind::InvalidArgument, "Mesh: not a pickled pnsimp.Mesh");
                const py::list a = t[0];
                auto out = std::make_shared<Mesh>();
                out->mesh = mesh_from_arrays(a[0], a[1], a[2], a[3], a[4], a[5], a[6], t[1], t[2], t[3]);
                out->mesh.material_libraries = t[4].cast<std::vector<std::string>>();
                return out;
            }))
        .def("__repr__", [](const Mesh& s) {
            const std::string a = describe_attributes(s.mesh);
            return "<pnsimp.Mesh " + std::to_string(s.mesh.num_vertices()) + " vertices, " + std::to_string(s.mesh.num_faces()) +
                   " faces" + (a == "none" ? "" : ", " + a) + ">";
        });

    py::class_<Result>(m, "Result", "What simplify() returns: .mesh (the base Mesh) and .report (a dict, the keys of `pnsimp simplify --json`). Unpacks as (mesh, report).")
        .def_readonly("mesh", &Result::mesh)
        .def_readonly("report", &Result::report)
        .def("__iter__", [](const Result& r) { return py::iter(py::make_tuple(r.mesh, r.report)); })
        .def(py::pickle([](const Result& r) { return py::make_tuple(r.mesh, r.report); },
                        [](const py::tuple& t) {
                            if (t.size() != 2) throw Error(ErrorKind::InvalidArgument, "Result: not a pickled pnsimp.Result");
                            return Result{t[0], t[1].cast<py::dict>()};
                        }))
        .def("__repr__", [](const Result& r) { return "<pnsimp.Result " + std::string(py::repr(r.mesh)) + ">"; });

    m.def("read", [](const py::object& path, const py::object& progress) {
            const std::string p = path_argument(path, "read");
            require_callable(progress, "read");
            Call call(progress);
            const auto callback = call.callback();
            ReadResult r = call.run([&] { return read_mesh(p, callback); });
            warn_each(r.report.dropped, p, "not kept");
            return wrap(std::move(r.mesh));
        }, py::arg("path"), py::arg("progress") = py::none(),
        R"(Reads a mesh: .obj .ply .off .stl .gltf .glb, each optionally .gz (by extension).

Keeps normals, uvs, colours, materials and groups the file carries; what it cannot keep is named
in a UserWarning. A glTF gives every triangle of its default scene in one mesh, node transforms
applied. Raises pnsimp.Error naming the file (and the line or element) for a missing, malformed
or unsupported file. progress=callable(fraction): the share of the file parsed, every 65,536
lines or records; returning False cancels (pnsimp.Error, kind 'cancelled'). Ctrl-C raises
KeyboardInterrupt there.)");

    m.def("write", [](const py::object& path, const py::object& mesh, const py::object& ascii, const py::object& progress) {
            const std::string p = path_argument(path, "write");
            const auto mh = mesh_argument(mesh, "write");
            WriteOptions w;
            w.ascii = bool_argument(ascii, "write", "ascii", false);
            require_callable(progress, "write");
            Call call(progress);
            w.progress = call.callback();
            const WriteReport r = call.run([&] { return write_mesh(p, mh->mesh, w); });
            warn_each(r.not_written, p, "not written");
        }, py::arg("path"), py::arg("mesh"), py::arg("ascii") = false, py::arg("progress") = py::none(),
        R"(Writes a mesh by extension: .obj .ply .off .stl .gltf .glb, each optionally .gz.

What the format cannot hold (uv in STL, ...) is named in a UserWarning. The file is written to a
temporary name and renamed when complete: a failure leaves no partial file and the old file
as it was. ascii: PLY and STL as text. Raises pnsimp.Error naming the file.
progress=callable(fraction): the share of the records formatted, every 65,536 of them; returning
False cancels before anything is written. Ctrl-C raises KeyboardInterrupt there.)");

    m.def("simplify", [](const py::object& mesh, const py::object& faces, const py::object& ratio, const py::object& vertices,
                         const py::object& max_error, const py::object& metric, const py::object& quality,
                         const py::object& crease_angle, const py::object& repair, const py::object& measure,
                         const py::object& error_samples, const py::object& error_factor, const py::object& absolute_error,
                         const py::object& threads, const py::object& progress, const py::object& tile_runner,
                         const py::object& tile_folder, const py::object& max_memory) {
            const std::string fn = "simplify";
            SimplifyOptions s = common_options(fn, metric, quality, crease_angle, repair, error_samples, error_factor, threads);
            target_options(s, fn, faces, ratio, vertices, max_error, absolute_error, measure, max_memory);
            require_callable(progress, fn);
            bool owned = false;
            auto mh = mesh_argument(mesh, fn, &owned);
            Call call(progress);
            s.progress = call.callback();
            if (tile_runner.is_none() != tile_folder.is_none())
                throw Error(ErrorKind::InvalidArgument, "simplify: give tile_runner= and tile_folder= together");
            if (!tile_runner.is_none()) {
                require_callable(tile_runner, fn, "tile_runner", "two lists of paths and a progress");
                s.tile_runner = TileRunner{path_argument(tile_folder, fn), call.tile_runner(tile_runner)};
            }
            // A mesh converted here (a trimesh.Trimesh) is the library's working copy as it is.
            SimplifyResult r = call.run([&] {
                return owned ? pnsimp::simplify(std::move(std::const_pointer_cast<Mesh>(mh)->mesh), s) : pnsimp::simplify(mh->mesh, s);
            });
            if (s.max_error > 0 && !r.report.max_error_met)
                throw Error(ErrorKind::InvalidArgument,
                            "simplify: no simplification is within max_error: even the input itself measures " +
                                std::to_string(r.report.measured_max) + " (bound " + std::to_string(r.report.max_error) + ")");
            py::dict report = from_json(report_json(r.report));
            report["input"] = py::none();   // the command line's file names: none here
            report["output"] = py::none();
            return Result{wrap(std::move(r.mesh)), report};
        },
        py::arg("mesh"), py::arg("faces") = py::none(), py::arg("ratio") = py::none(), py::arg("vertices") = py::none(),
        py::arg("max_error") = py::none(), py::arg("metric") = "pn", py::arg("quality") = "default",
        py::arg("crease_angle") = py::none(), py::arg("repair") = true, py::arg("measure") = true,
        py::arg("error_samples") = py::none(), py::arg("error_factor") = 4, py::arg("absolute_error") = false,
        py::arg("threads") = 0, py::arg("progress") = py::none(), py::arg("tile_runner") = py::none(),
        py::arg("tile_folder") = py::none(), py::arg("max_memory") = py::none(),
        R"(Simplifies a mesh into a base of curved PN triangles (metric='pn') or a flat mesh ('qem').

Give one target: faces (stop at ≤ this many), ratio (of the input's faces, (0, 1], rounded) or vertices;
and/or max_error, a bound on the measured Hausdorff distance of the output as used (a fraction of
the bounding-box diagonal; absolute_error=True: model units), whichever stops first.
quality: 'fast', 'default' or 'best' (about 3x the time). crease_angle: degrees (None: the
quality's own choice; 0: no creases). repair: weld, drop degenerate faces, orient, ... first
(False: the input as given). measure: measure the output against the input (error_samples
area samples per direction; PN at error_factor). threads: 0 = all cores; the result does not
depend on it. progress: called with the fraction of the collapses done, then 1 through the later
stages; returning False cancels (pnsimp.Error, kind 'cancelled'). Ctrl-C raises
KeyboardInterrupt within a fraction of a second. The GIL is released throughout.
tile_runner, tile_folder: run the tiles of an input of 2**18 faces or more elsewhere (pnsimp.dask
does it on a Dask cluster): tile files are written into a new subfolder of tile_folder, and
tile_runner(inputs, outputs, progress) must return once run_tile_file(inputs[k], outputs[k]) has
run for every k, in any process; it may call progress(fraction of the tiles done), which returns
False to ask it to stop. The output is the same as without.
max_memory: MiB the run stays within (None: this machine's physical memory): a smaller closest-point tree where the
fastest would not fit (the same output), then (quality='default') no candidate bases, and
pnsimp.Error before any work where nothing would; report["memory"] says which.

Returns Result: .mesh, the base (its normals define the PN surface; tessellate() draws it), and
.report, a dict with the keys of `pnsimp simplify --json` ("measured" holds the error).
The input is not modified (the library works on its own copy of it).)");

    m.def("simplify_scene", [](const py::object& input, const py::object& output, const py::object& faces, const py::object& ratio,
                               const py::object& vertices, const py::object& max_error, const py::object& metric,
                               const py::object& quality, const py::object& crease_angle, const py::object& repair,
                               const py::object& measure, const py::object& error_samples, const py::object& error_factor,
                               const py::object& absolute_error, const py::object& threads, const py::object& progress,
                               const py::object& max_memory) {
            const std::string fn = "simplify_scene";
            const std::string in = path_argument(input, fn), out = path_argument(output, fn);
            require_outputs({in}, {out});  // before any work: never the input replaced by its result
            SimplifyOptions s = common_options(fn, metric, quality, crease_angle, repair, error_samples, error_factor, threads);
            target_options(s, fn, faces, ratio, vertices, max_error, absolute_error, measure, max_memory);
            require_callable(progress, fn);
            Call call(progress);
            s.progress = call.callback();
            std::vector<std::string> not_kept;
            const std::vector<ScenePrimitiveReport> reports = call.run([&] {
                GltfScene scene = GltfScene::read(in);
                not_kept = scene.not_carried;
                std::vector<ScenePrimitiveReport> r = simplify_scene(scene, s);
                scene.write(out);
                return r;
            });
            warn_each(not_kept, in, "not kept");
            py::list primitives;
            for (const ScenePrimitiveReport& p : reports) {
                py::dict d = p.kept_as_is ? py::dict() : from_json(report_json(p.report));
                d["primitive"] = p.name;
                d["input_faces"] = p.input_faces;
                d["output_faces"] = p.output_faces;
                d["instances"] = p.instances;
                d["kept_as_is"] = p.kept_as_is;
                primitives.append(d);
            }
            py::dict report;
            report["input"] = in;
            report["output"] = out;
            report["primitives"] = primitives;
            report["not_kept"] = not_kept;
            return report;
        },
        py::arg("input"), py::arg("output"), py::arg("faces") = py::none(), py::arg("ratio") = py::none(),
        py::arg("vertices") = py::none(), py::arg("max_error") = py::none(), py::arg("metric") = "pn",
        py::arg("quality") = "default", py::arg("crease_angle") = py::none(), py::arg("repair") = true,
        py::arg("measure") = true, py::arg("error_samples") = py::none(), py::arg("error_factor") = 4,
        py::arg("absolute_error") = false, py::arg("threads") = 0, py::arg("progress") = py::none(),
        py::arg("max_memory") = py::none(),
        R"(Simplifies a glTF scene (.gltf or .glb) into the same scene, as `pnsimp simplify IN.glb -o OUT.glb` does.

Nodes, transforms, materials, textures, images and animations stay as read; each triangle
primitive is simplified in its mesh's own frame to its share of the target (faces= and
vertices= split by the primitives' faces; ratio= and max_error= apply to each as they are).
The other arguments are simplify()'s; progress sees the fraction of the scene's faces done.
What the asset holds that pnsimp does not keep (skins, morph targets, ...) is named in a
UserWarning. The output is written to a temporary name and renamed when complete.
Returns a dict: input, output, not_kept, and primitives: per primitive its name, input_faces,
output_faces, instances, kept_as_is (at or below its share already) and, where simplified, the
keys of simplify()'s report.)");

    m.def("_require_outputs", [](const std::vector<std::string>& inputs, const std::vector<std::string>& outputs) {
            require_outputs(inputs, outputs);
        }, py::arg("inputs"), py::arg("outputs"),
        R"(pnsimp.dask's check of its outputs before any task (the C++ library's require_outputs): raises
pnsimp.Error where an output's folder is missing, or an output names an input or another output.)");

    m.def("run_tile_file", [](const py::object& input, const py::object& output) {
            const std::string in = path_argument(input, "run_tile_file"), out = path_argument(output, "run_tile_file");
            Call call{py::none()};
            call.run([&] { run_tile_file(in, out); });
        }, py::arg("input"), py::arg("output"),
        R"(Runs one tile that simplify() gave its tile_runner, on one thread, and writes its result to
output (whole or not at all). Raises pnsimp.Error for a file that cannot be read or written, or
that another version of pnsimp wrote. The GIL is released while it runs.)");

    m.def("tessellate", [](const py::object& mesh, const py::object& factor, const py::object& crease_angle, const py::object& threads,
                           const py::object& progress) {
            const std::string fn = "tessellate";
            const auto mh = mesh_argument(mesh, fn);
            const int n = int_argument(factor, fn, "factor", 4, 1, 1024);
            const double crease = real_argument(crease_angle, fn, "crease_angle", 0, 0);
            const int t = int_argument(threads, fn, "threads", 0, 0, 4096);
            if (!mh->mesh.has_normals())
                throw Error(ErrorKind::InvalidArgument, "tessellate: the mesh has no normals (they define its PN surface)");
            require_callable(progress, fn);
            Call call(progress);
            const auto watch = call.callback();
            return wrap(call.run([&] { return pnsimp::tessellate(mh->mesh, n, t, crease, watch); }));
        }, py::arg("mesh"), py::arg("factor"), py::arg("crease_angle") = 0.0, py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        R"(The PN surface of a base mesh (it needs normals), with `factor` N segments per edge: N²
triangles per face, watertight, unit normals from the normal patch; uvs and colours interpolated,
materials kept. A base from simplify() draws its creases with no angle; crease_angle (degrees)
adds the crease rule for other meshes. progress: called with the share of the output written;
False cancels. Ctrl-C raises KeyboardInterrupt within a fraction of a second; the GIL is released.
Raises pnsimp.Error before any work where the output would not fit 32-bit indices or this
machine's memory.)");

    m.def("measure", [](const py::object& a, const py::object& b, const py::object& samples, const py::object& pn_factor_a,
                        const py::object& pn_factor_b, const py::object& crease_angle, const py::object& seed,
                        const py::object& threads, const py::object& texture_size, const py::object& progress) {
            const std::string fn = "measure";
            const auto ma = mesh_argument(a, fn), mb = mesh_argument(b, fn);
            MeasureOptions mo;
            mo.samples = count_argument(samples, fn, "samples");
            mo.seed = std::uint64_t(int_argument(seed, fn, "seed", 1, 0, 2147483647));
            mo.threads = int_argument(threads, fn, "threads", 0, 0, 4096);
            const int fa = int_argument(pn_factor_a, fn, "pn_factor_a", 1, 1, 64);
            const int fb = int_argument(pn_factor_b, fn, "pn_factor_b", 1, 1, 64);
            const double crease = real_argument(crease_angle, fn, "crease_angle", 0, 0);
            const double tex = real_argument(texture_size, fn, "texture_size", 0, 0, true);
            for (auto [f, mm, name] : {std::tuple{fa, ma.get(), "a"}, std::tuple{fb, mb.get(), "b"}})
                if (f > 1 && !mm->mesh.has_normals())
                    throw Error(ErrorKind::InvalidArgument,
                                std::string("measure: pn_factor_") + name + " needs normals in " + name + " (they define the PN surface)");
            require_callable(progress, fn);
            Call call(progress);
            mo.progress = call.callback();
            auto [distance, deviation] = call.run([&] {
                // The tessellations come before any sample: they report 0.
                std::function<bool(double)> before;
                if (mo.progress) before = [&](double) { return mo.progress(0.0); };
                const TriangleMesh ta = fa > 1 ? pnsimp::tessellate(ma->mesh, fa, mo.threads, crease, before) : TriangleMesh{};
                const TriangleMesh tb = fb > 1 ? pnsimp::tessellate(mb->mesh, fb, mo.threads, crease, before) : TriangleMesh{};
                const TriangleMesh& A = fa > 1 ? ta : ma->mesh;
                const TriangleMesh& B = fb > 1 ? tb : mb->mesh;
                return std::pair{measure_distance(A, B, mo), measure_attribute_deviation(A, B, mo)};
            });
            py::dict d = from_json(measure_json(distance, &deviation, tex));
            d["a"] = py::none();  // the command line's file names: none here
            d["b"] = py::none();
            d["pn_factor_a"] = fa;
            d["pn_factor_b"] = fb;
            return d;
        },
        py::arg("a"), py::arg("b"), py::arg("samples") = py::none(), py::arg("pn_factor_a") = py::none(),
        py::arg("pn_factor_b") = py::none(), py::arg("crease_angle") = 0.0, py::arg("seed") = 1, py::arg("threads") = 0,
        py::arg("texture_size") = py::none(), py::arg("progress") = py::none(),
        R"(Metro-style distance between two surfaces: area, edge and vertex samples of each, both directions.

Returns a dict with the keys of `pnsimp measure --json`: "symmetric", "a_to_b", "b_to_a" (max,
mean, rms and each _rel to a's bounding-box diagonal), "diagonal", and "uv", "colour" (max, mean,
rms, p90) where both meshes carry them ("uv_pixels" with texture_size). samples: area samples
per direction (None: max(1e6, 10 x the larger face count)). pn_factor_a/b: measure that mesh's PN
surface tessellated at this factor (it needs normals). The same seed gives the same figures.
progress: called with the fraction of the samples measured; False cancels.)");

    m.def("lod", [](const py::object& mesh, const py::object& levels, const py::object& errors, const py::object& metric,
                    const py::object& quality, const py::object& crease_angle, const py::object& repair,
                    const py::object& error_samples, const py::object& error_factor, const py::object& threads,
                    const py::object& progress) {
            const std::string fn = "lod";
            LodOptions lo;
            lo.simplify = common_options(fn, metric, quality, crease_angle, repair, error_samples, error_factor, threads);
            if (levels.is_none() == errors.is_none())
                throw Error(ErrorKind::InvalidArgument, "lod: give levels= (face fractions) or errors= (bounds), one of them");
            if (!levels.is_none()) lo.face_fractions = reals_argument(levels, fn, "levels");
            else lo.error_bounds = reals_argument(errors, fn, "errors");
            require_callable(progress, fn);
            const auto mh = mesh_argument(mesh, fn);
            Call call(progress);
            lo.simplify.progress = call.callback();
            std::vector<LodLevel> out = call.run([&] { return pnsimp::lod(mh->mesh, lo); });
            py::list list;
            for (LodLevel& l : out) {
                py::dict report = from_json(report_json(l.report));
                report["requested"] = l.requested;
                list.append(py::make_tuple(wrap(std::move(l.mesh)), report));
            }
            return list;
        },
        py::arg("mesh"), py::arg("levels") = py::none(), py::arg("errors") = py::none(), py::arg("metric") = "pn",
        py::arg("quality") = "default", py::arg("crease_angle") = py::none(), py::arg("repair") = true,
        py::arg("error_samples") = py::none(), py::arg("error_factor") = 4, py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        R"(A chain of levels of detail, finest first, each simplified from the one before (their
vertices nest) and measured against the input.

levels: face fractions in (0, 1], e.g. [0.2, 0.05, 0.01]; or errors: bounds on each level's
measured Hausdorff distance as fractions of the diagonal. The other arguments as for
simplify(); progress restarts for each level. Returns a list of (Mesh, report) with the report
keys of simplify() plus "requested", the fraction or bound the level was made for.)");

    // Sizes bounded so that a typo is an error, not a run out of memory.
    py::module_ sh = m.def_submodule("shapes", "Generated meshes for tests and demos (closed unless named otherwise).");
    sh.def("icosphere", [](const py::object& level, const py::object& radius) {
            return wrap(shapes::icosphere(int_argument(level, "icosphere", "level", 0, 0, 10),
                                          real_argument(radius, "icosphere", "radius", 1, 0, true)));
        }, py::arg("level"), py::arg("radius") = 1.0, "Icosahedron subdivided `level` (0-10) times on the sphere: 20·4^level faces, exact normals.");
    sh.def("torus", [](const py::object& nu, const py::object& nv, const py::object& major, const py::object& minor) {
            return wrap(shapes::torus(int_argument(nu, "torus", "nu", 0, 3, 8192), int_argument(nv, "torus", "nv", 0, 3, 8192),
                                      real_argument(major, "torus", "major_radius", 1, 0, true),
                                      real_argument(minor, "torus", "minor_radius", 0.35, 0, true)));
        }, py::arg("nu"), py::arg("nv"), py::arg("major_radius") = 1.0, py::arg("minor_radius") = 0.35,
        "Torus around z: nu × nv quads (3-8192 each), 2·nu·nv faces, genus 1, exact normals.");
    sh.def("cube_grid", [](const py::object& n, const py::object& size) {
            return wrap(shapes::cube_grid(int_argument(n, "cube_grid", "n", 0, 1, 2048), real_argument(size, "cube_grid", "size", 1, 0, true)));
        }, py::arg("n"), py::arg("size") = 1.0, "Cube with each side an n × n grid (1-2048): 12·n² faces.");
    sh.def("plane_grid", [](const py::object& n, const py::object& size) {
            return wrap(shapes::plane_grid(int_argument(n, "plane_grid", "n", 0, 1, 4096), real_argument(size, "plane_grid", "size", 1, 0, true)));
        }, py::arg("n"), py::arg("size") = 1.0, "Flat open square of 2·n² faces (n 1-4096), one boundary loop.");
    sh.def("dome_cylinder", [](const py::object& segments) {
            return wrap(shapes::dome_cylinder(int_argument(segments, "dome_cylinder", "segments", 0, 8, 4096)));
        }, py::arg("segments"), "The demo shape: a flat-bottomed cylinder with a sharp rim and a dome (8-4096 segments around).");
}
