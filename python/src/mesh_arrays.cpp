// numpy → TriangleMesh: every array checked for shape, dtype and values before the library sees
// it, so that a wrong input is a pnsimp.Error naming the argument, never garbage or a crash.
#include "mesh_arrays.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "pnsimp/errors.h"

namespace pnsimp::python {
namespace {

[[noreturn]] void refuse(const std::string& message) { throw Error(ErrorKind::InvalidMesh, "Mesh: " + message); }

std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

// Any array-like as an array (lists become one; arrays pass as they are, uncopied).
py::array as_array(const py::handle& obj, const char* name) {
    try {
        return py::array::ensure(obj);
    } catch (const py::error_already_set&) {
    }
    refuse(std::string(name) + " is not an array");
}

// An (n, cols) array of reals row by row through put(row, values): float64 and float32 are read
// in place (any strides); other real dtypes (integers) are converted first.
template <class Put>
std::size_t read_reals(const py::array& a, const char* name, std::size_t cols, Put&& put) {
    if (a.ndim() != 2 || std::size_t(a.shape(1)) != cols)
        refuse(std::string(name) + " must have shape (n, " + std::to_string(cols) + "), got " + shape_of(a));
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') refuse(std::string(name) + " must be a float array, got dtype " + std::string(py::str(a.dtype())));
    auto rows = [&](auto view) {
        double v[4];
        for (py::ssize_t i = 0; i < view.shape(0); ++i) {
            for (std::size_t c = 0; c < cols; ++c) {
                v[c] = double(view(i, py::ssize_t(c)));
                if (!std::isfinite(v[c]))
                    refuse(std::string(name) + "[" + std::to_string(i) + ", " + std::to_string(c) + "] is " +
                           (std::isnan(v[c]) ? "NaN" : "infinite"));
            }
            put(std::size_t(i), v);
        }
        return std::size_t(view.shape(0));
    };
    if (py::isinstance<py::array_t<double>>(a)) return rows(a.unchecked<double, 2>());
    if (py::isinstance<py::array_t<float>>(a)) return rows(a.unchecked<float, 2>());
    return rows(py::array_t<double, py::array::forcecast>::ensure(a).unchecked<2>());
}

// An integer array of indices, each checked against [0, bound) (bound 0: unchecked), into
// put(flat index, value).
template <class Put>
void read_indices(const py::array& a, const char* name, std::size_t bound, Put&& put) {
    const char kind = a.dtype().kind();
    if (kind != 'i' && kind != 'u') refuse(std::string(name) + " must be an integer array, got dtype " + std::string(py::str(a.dtype())));
    auto check = [&](auto x, std::size_t k) {
        bool bad = false;
        if constexpr (std::is_signed_v<decltype(x)>) bad = x < 0;
        if (bad || (bound && std::uint64_t(x) >= bound) || std::uint64_t(x) > std::numeric_limits<std::uint32_t>::max()) {
            std::string where = std::string(name) + "[";
            where += a.ndim() == 2 ? std::to_string(k / std::size_t(a.shape(1))) + ", " + std::to_string(k % std::size_t(a.shape(1)))
                                   : std::to_string(k);
            refuse(where + "] = " + std::to_string(x) + " is out of range [0, " + std::to_string(bound) + ")");
        }
        put(k, std::uint32_t(x));
    };
    // Typed reads in place for the common dtypes; any other integer dtype converted first.
    auto each = [&](const py::array& typed, auto tag) {
        using T = typename decltype(tag)::type;
        std::size_t k = 0;
        if (typed.ndim() == 1) {
            auto v = typed.unchecked<T, 1>();
            for (py::ssize_t i = 0; i < v.shape(0); ++i) check(v(i), k++);
        } else {
            auto v = typed.unchecked<T, 2>();
            for (py::ssize_t i = 0; i < v.shape(0); ++i)
                for (py::ssize_t j = 0; j < v.shape(1); ++j) check(v(i, j), k++);
        }
    };
    if (py::isinstance<py::array_t<std::int32_t>>(a)) return each(a, std::type_identity<std::int32_t>{});
    if (py::isinstance<py::array_t<std::uint32_t>>(a)) return each(a, std::type_identity<std::uint32_t>{});
    if (py::isinstance<py::array_t<std::int64_t>>(a)) return each(a, std::type_identity<std::int64_t>{});
    if (kind == 'u') return each(py::array_t<std::uint64_t, py::array::forcecast>::ensure(a), std::type_identity<std::uint64_t>{});
    each(py::array_t<std::int64_t, py::array::forcecast>::ensure(a), std::type_identity<std::int64_t>{});
}

std::vector<std::string> names(const py::handle& obj, const char* name) {
    std::vector<std::string> out;
    if (obj.is_none()) return out;
    if (py::isinstance<py::str>(obj)) refuse(std::string(name) + " must be a list of names, not one string");
    try {
        for (const py::handle& x : py::iter(obj)) {
            if (!py::isinstance<py::str>(x)) refuse(std::string(name) + " must hold strings, got " + std::string(py::str(py::type::of(x))));
            out.push_back(x.cast<std::string>());
        }
    } catch (const py::error_already_set&) {
        refuse(std::string(name) + " must be a list of names");
    }
    return out;
}

// A per-face index list (face_materials, face_groups) and the names it indexes.
void per_face(const py::handle& obj, const char* name, const std::vector<std::string>& of, const char* of_name,
              std::size_t faces, std::vector<std::uint32_t>& out) {
    if (obj.is_none()) return;
    py::array a = as_array(obj, name);
    if (a.ndim() != 1 || std::size_t(a.shape(0)) != faces)
        refuse(std::string(name) + " must have shape (" + std::to_string(faces) + ",) (one per face), got " + shape_of(a));
    if (of.empty()) refuse(std::string(name) + " needs " + of_name + " (the names it indexes)");
    out.resize(faces);
    read_indices(a, name, of.size(), [&](std::size_t k, std::uint32_t v) { out[k] = v; });
}

template <class Vec>
void per_vertex(const py::handle& obj, const char* name, std::size_t n, std::vector<Vec>& out) {
    if (obj.is_none()) return;
    using Scalar = typename Vec::value_type;
    std::vector<Vec> values;
    const std::size_t rows = read_reals(as_array(obj, name), name, std::tuple_size<Vec>::value, [&](std::size_t, const double* v) {
        Vec x{};
        for (std::size_t c = 0; c < x.size(); ++c) x[c] = Scalar(v[c]);
        values.push_back(x);
    });
    if (rows != n) refuse(std::string(name) + " must have one row per vertex (" + std::to_string(n) + "), got " + std::to_string(rows));
    out = std::move(values);
}

}  // namespace

TriangleMesh mesh_from_arrays(const py::handle& vertices, const py::handle& faces, const py::handle& normals,
                              const py::handle& uvs, const py::handle& uvs1, const py::handle& colors,
                              const py::handle& face_materials, const py::handle& materials,
                              const py::handle& face_groups, const py::handle& groups) {
    TriangleMesh m;
    const py::array va = as_array(vertices, "vertices");
    if (va.ndim() == 2) m.positions.reserve(std::size_t(va.shape(0)));
    read_reals(va, "vertices", 3, [&](std::size_t, const double* v) { m.positions.push_back({v[0], v[1], v[2]}); });
    const py::array f = as_array(faces, "faces");
    if (f.ndim() != 2 || f.shape(1) != 3) refuse("faces must have shape (m, 3), got " + shape_of(f));
    m.triangles.resize(std::size_t(f.shape(0)));
    if (m.positions.empty() && !m.triangles.empty()) refuse("faces index vertices, but there are none");
    read_indices(f, "faces", m.positions.size(), [&](std::size_t k, std::uint32_t v) { m.triangles[k / 3][k % 3] = v; });
    if (!normals.is_none()) {
        std::vector<Vec3> n;
        const std::size_t rows = read_reals(as_array(normals, "normals"), "normals", 3, [&](std::size_t, const double* v) { n.push_back(normalized({v[0], v[1], v[2]})); });
        if (rows != m.positions.size())
            refuse("normals must have one row per vertex (" + std::to_string(m.positions.size()) + "), got " + std::to_string(rows));
        for (std::size_t i = 0; i < n.size(); ++i)
            if (n[i] == Vec3{}) refuse("normals[" + std::to_string(i) + "] is the zero vector");
        m.normals = std::move(n);
    }
    per_vertex(uvs, "uvs", m.positions.size(), m.uvs);
    per_vertex(uvs1, "uvs1", m.positions.size(), m.uvs1);
    per_vertex(colors, "colors", m.positions.size(), m.colors);
    m.materials = names(materials, "materials");
    m.groups = names(groups, "groups");
    per_face(face_materials, "face_materials", m.materials, "materials", m.triangles.size(), m.face_materials);
    per_face(face_groups, "face_groups", m.groups, "groups", m.triangles.size(), m.face_groups);
    validate(m, "Mesh");
    return m;
}

std::shared_ptr<const Mesh> mesh_argument(const py::handle& obj, const std::string& where, bool* owned) {
    if (owned) *owned = !py::isinstance<Mesh>(obj);
    if (py::isinstance<Mesh>(obj)) return obj.cast<std::shared_ptr<Mesh>>();
    if (py::hasattr(obj, "vertices") && py::hasattr(obj, "faces")) {
        auto m = std::make_shared<Mesh>();
        const py::none none;
        m->mesh = mesh_from_arrays(obj.attr("vertices"), obj.attr("faces"), none, none, none, none, none, none, none, none);
        return m;
    }
    throw Error(ErrorKind::InvalidArgument,
                where + ": expected a pnsimp.Mesh (or an object with .vertices and .faces), got " +
                    std::string(py::str(py::type::of(obj).attr("__name__"))));
}

}  // namespace pnsimp::python
