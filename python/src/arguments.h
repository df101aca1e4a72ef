// Python arguments checked as the command line checks its options: a wrong type or value is a
// pnsimp.Error naming the function and the argument, never a TypeError from deep inside.
#pragma once
#include <pybind11/pybind11.h>

#include <initializer_list>
#include <string>

namespace pnsimp::python {

namespace py = pybind11;

/// A count ≥ 1, or 0 for None.
std::size_t count_argument(const py::handle& value, const std::string& where, const char* name);
/// An int in [lo, hi], `fallback` for None.
int int_argument(const py::handle& value, const std::string& where, const char* name, int fallback, int lo, int hi);
/// A finite real ≥ lo (> lo when `open`), `fallback` for None.
double real_argument(const py::handle& value, const std::string& where, const char* name, double fallback, double lo,
                     bool open = false);
/// One of `choices`, `fallback` for None.
std::string choice_argument(const py::handle& value, const std::string& where, const char* name,
                            std::initializer_list<const char*> choices, const char* fallback);
/// True or False (None: `fallback`).
bool bool_argument(const py::handle& value, const std::string& where, const char* name, bool fallback);
/// A str or os.PathLike as a path.
std::string path_argument(const py::handle& value, const std::string& where);
/// A sequence of reals (a list, a tuple, a numpy array), each finite.
std::vector<double> reals_argument(const py::handle& value, const std::string& where, const char* name);

}  // namespace pnsimp::python
