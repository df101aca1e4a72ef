// A long library call from Python: the GIL released while it runs, the caller's progress
// callable and Ctrl-C reached through the library's progress callback, and pnsimp::Error raised
// as pnsimp.Error.
#pragma once
#include <pybind11/pybind11.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pnsimp/errors.h"

namespace pnsimp::python {

namespace py = pybind11;

/// The bridge between one call and Python. The library calls callback() from its threads a few
/// times a second; each time it takes the GIL, lets Python handle pending signals (Ctrl-C raises
/// KeyboardInterrupt there) and calls `progress(fraction)`; an exception, or a progress that
/// returns False, cancels the call. run() then raises that exception instead of Error(Cancelled).
class Call {
public:
    explicit Call(py::object progress) : progress_(std::move(progress)) {}

    /// For the library's options (SimplifyOptions::progress, MeasureOptions::progress).
    std::function<bool(double)> callback();

    /// For TileRunner::run: calls runner(inputs, outputs, progress) with the GIL, two lists of str
    /// and a callable(fraction) -> bool valid while the runner runs; what it raises stops the
    /// call and run() raises it. `runner` must outlive the call.
    std::function<void(const std::vector<std::string>&, const std::vector<std::string>&, const std::function<bool(double)>&)>
    tile_runner(const py::object& runner);

    /// f() with the GIL released; rethrows what stopped it from Python.
    template <class F>
    auto run(F&& f) {
        try {
            py::gil_scoped_release released;
            return f();
        } catch (const Error& e) {
            if (e.kind() == ErrorKind::Cancelled && pending_) {
                py::error_already_set raised = std::move(*pending_);
                pending_.reset();
                throw raised;
            }
            throw;
        }
    }

private:
    py::object progress_;
    std::optional<py::error_already_set> pending_;
};

/// pnsimp.Error, with .kind ("io", "parse", "invalid_mesh", "unsupported", "invalid_argument",
/// "cancelled"), registered in `m`.
void register_error(py::module_& m);

}  // namespace pnsimp::python
