#include "python_calls.h"

#include <pybind11/stl.h>

#include <memory>

namespace pnsimp::python {

std::function<bool(double)> Call::callback() {
    return [this](double fraction) {
        py::gil_scoped_acquire gil;
        if (pending_) return false;
        // Signals are handled in the main thread only; elsewhere this returns 0 at once.
        if (PyErr_CheckSignals() != 0) {
            pending_.emplace();  // takes the KeyboardInterrupt (or whatever the handler raised)
            return false;
        }
        if (progress_.is_none()) return true;
        try {
            const py::object answer = progress_(fraction);
            return !(py::isinstance<py::bool_>(answer) && !answer.cast<bool>());
        } catch (py::error_already_set& e) {
            pending_.emplace(std::move(e));
            return false;
        }
    };
}

std::function<void(const std::vector<std::string>&, const std::vector<std::string>&, const std::function<bool(double)>&)>
Call::tile_runner(const py::object& runner) {
    return [this, &runner](const std::vector<std::string>& inputs, const std::vector<std::string>& outputs,
                           const std::function<bool(double)>& progress) {
        py::gil_scoped_acquire gil;
        // The progress it is given refers to this call's frames: once the runner has returned, a
        // call of it (the runner kept it) is an error, not a dangling reference.
        const auto alive = std::make_shared<bool>(true);
        const py::cpp_function tell([alive, &progress](double f) {
            if (!*alive) throw Error(ErrorKind::InvalidArgument, "tile runner: progress called after the runner returned");
            return progress(f);
        });
        try {
            runner(inputs, outputs, tell);  // lists of str (pybind11/stl.h)
            *alive = false;
        } catch (py::error_already_set& e) {
            *alive = false;
            if (!pending_) pending_.emplace(std::move(e));  // a progress's own exception came first
            throw Error(ErrorKind::Cancelled, "the tile runner raised");
        }
    };
}

namespace {

const char* kind_name(ErrorKind k) {
    switch (k) {
        case ErrorKind::Io: return "io";
        case ErrorKind::Parse: return "parse";
        case ErrorKind::InvalidMesh: return "invalid_mesh";
        case ErrorKind::Unsupported: return "unsupported";
        case ErrorKind::InvalidArgument: return "invalid_argument";
        case ErrorKind::Cancelled: return "cancelled";
    }
    return "unknown";
}

}  // namespace

void register_error(py::module_& m) {
    static py::exception<Error> error(m, "Error");
    error.doc() =
        "What went wrong in a pnsimp call, in one line meant for a user (the command line's message; a file's\n"
        "name first when a file is involved). .kind: 'io', 'parse', 'invalid_mesh', 'unsupported',\n"
        "'invalid_argument' or 'cancelled'.";
    error.attr("kind") = py::none();
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Error& e) {
            py::object instance = py::handle(error.ptr())(e.what());
            instance.attr("kind") = kind_name(e.kind());
            PyErr_SetObject(error.ptr(), instance.ptr());
        }
    });
}

}  // namespace pnsimp::python
