#include "arguments.h"

#include <cmath>
#include <vector>

#include "pnsimp/errors.h"

namespace pnsimp::python {
namespace {

[[noreturn]] void refuse(const std::string& where, const char* name, const std::string& what, const py::handle& got) {
    throw Error(ErrorKind::InvalidArgument,
                where + ": " + name + " must be " + what + ", got " + std::string(py::repr(got)));
}

// Python ints and numpy integers, not bools (True is an int to Python, never a count here).
bool is_integer(const py::handle& v) {
    if (py::isinstance<py::bool_>(v)) return false;
    return py::isinstance<py::int_>(v) || py::hasattr(v, "__index__");
}

bool is_real(const py::handle& v) { return !py::isinstance<py::bool_>(v) && (is_integer(v) || py::isinstance<py::float_>(v) || py::hasattr(v, "__float__")); }

long long as_integer(const py::handle& v, const std::string& where, const char* name, const char* what) {
    if (!is_integer(v)) refuse(where, name, what, v);
    try {
        return py::int_(py::reinterpret_borrow<py::object>(v)).cast<long long>();
    } catch (const py::cast_error&) {
        refuse(where, name, what, v);
    }
}

}  // namespace

std::size_t count_argument(const py::handle& value, const std::string& where, const char* name) {
    if (value.is_none()) return 0;
    const long long n = as_integer(value, where, name, "a positive integer");
    if (n < 1) refuse(where, name, "a positive integer", value);
    return std::size_t(n);
}

int int_argument(const py::handle& value, const std::string& where, const char* name, int fallback, int lo, int hi) {
    if (value.is_none()) return fallback;
    const std::string what = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    const long long n = as_integer(value, where, name, what.c_str());
    if (n < lo || n > hi) refuse(where, name, what, value);
    return int(n);
}

double real_argument(const py::handle& value, const std::string& where, const char* name, double fallback, double lo, bool open) {
    if (value.is_none()) return fallback;
    const std::string what = std::string("a number ") + (open ? "> " : ">= ") + py::repr(py::float_(lo)).cast<std::string>();
    if (!is_real(value)) refuse(where, name, what, value);
    const double x = py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
    if (!std::isfinite(x) || x < lo || (open && x == lo)) refuse(where, name, what, value);
    return x;
}

std::string choice_argument(const py::handle& value, const std::string& where, const char* name,
                            std::initializer_list<const char*> choices, const char* fallback) {
    if (value.is_none()) return fallback;
    std::string list;
    for (const char* c : choices) list += std::string(list.empty() ? "" : ", ") + "'" + c + "'";
    if (py::isinstance<py::str>(value)) {
        const std::string s = value.cast<std::string>();
        for (const char* c : choices)
            if (s == c) return s;
    }
    refuse(where, name, "one of " + list, value);
}

bool bool_argument(const py::handle& value, const std::string& where, const char* name, bool fallback) {
    if (value.is_none()) return fallback;
    if (!py::isinstance<py::bool_>(value)) refuse(where, name, "True or False", value);
    return value.cast<bool>();
}

std::string path_argument(const py::handle& value, const std::string& where) {
    if (py::isinstance<py::str>(value)) return value.cast<std::string>();
    try {
        const py::object p = py::module_::import("os").attr("fspath")(value);
        if (py::isinstance<py::str>(p)) return p.cast<std::string>();
    } catch (const py::error_already_set&) {
    }
    throw Error(ErrorKind::InvalidArgument, where + ": path must be a str or os.PathLike, got " + std::string(py::repr(value)));
}

std::vector<double> reals_argument(const py::handle& value, const std::string& where, const char* name) {
    std::vector<double> out;
    if (py::isinstance<py::str>(value) || !py::hasattr(value, "__iter__")) refuse(where, name, "a list of numbers", value);
    for (const py::handle& x : py::iter(value)) {
        const double d = is_real(x) ? py::float_(py::reinterpret_borrow<py::object>(x)).cast<double>() : NAN;
        if (!std::isfinite(d)) refuse(where, name, "a list of finite numbers", value);
        out.push_back(d);
    }
    return out;
}

}  // namespace pnsimp::python
