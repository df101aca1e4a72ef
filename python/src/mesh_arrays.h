// numpy arrays in and out of a TriangleMesh: the package's Mesh, its checks on the way in and its
// views on the way out.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "pnsimp/mesh.h"

namespace pnsimp::python {

namespace py = pybind11;

/// pnsimp.Mesh: one TriangleMesh, owned. Its arrays are read-only views of that memory (no copy
/// on the way out); a new Mesh is built from new arrays.
struct Mesh {
    TriangleMesh mesh;
};

/// The arrays of Mesh(...) as one TriangleMesh, each copied once: float64 and float32 vertices,
/// any integer dtype of faces. Throws Error(InvalidMesh) naming the argument for a wrong shape or
/// dtype, a negative or out-of-range index, a NaN, or an attribute of the wrong length.
TriangleMesh mesh_from_arrays(const py::handle& vertices, const py::handle& faces, const py::handle& normals,
                              const py::handle& uvs, const py::handle& uvs1, const py::handle& colors,
                              const py::handle& face_materials, const py::handle& materials,
                              const py::handle& face_groups, const py::handle& groups);

/// The mesh a function was given: a pnsimp.Mesh, or any object with .vertices and .faces (a
/// trimesh.Trimesh, an Open3D-style wrapper) converted as Mesh(obj.vertices, obj.faces) does.
/// Throws Error(InvalidArgument) naming `where` for anything else.
/// `owned` (if given) says whether the mesh was made here, so that a call may move it into the
/// library instead of copying it again.
std::shared_ptr<const Mesh> mesh_argument(const py::handle& obj, const std::string& where, bool* owned = nullptr);

/// A read-only (rows, cols) view of `data` whose memory `owner` keeps alive; None for no rows
/// when `none_if_empty`.
template <class T>
py::object matrix_view(const T* data, std::size_t rows, std::size_t cols, std::size_t row_bytes, const py::handle& owner,
                       bool none_if_empty) {
    if (rows == 0 && none_if_empty) return py::none();
    py::array a(py::dtype::of<T>(), {rows, cols}, {row_bytes, sizeof(T)}, rows ? data : nullptr, owner);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

}  // namespace pnsimp::python
