// pnsimp — the one exception type thrown at the library boundary.
#pragma once
#include <stdexcept>
#include <string>

namespace pnsimp {

/// What went wrong, coarse enough for a caller to branch on.
enum class ErrorKind {
    Io,           ///< a path could not be opened, read, written or renamed
    Parse,        ///< a file is truncated or malformed (message names file and line/element)
    InvalidMesh,  ///< the data parsed but is not a usable mesh (NaN, index out of range, empty)
    Unsupported,  ///< unknown extension, or a feature of a format pnsimp does not read
    InvalidArgument,  ///< an option is out of range or contradicts another (e.g. impossible target)
    Cancelled,    ///< the progress callback asked to stop
};

/// Thrown by every public function on failure. `what()` is one line meant for a user:
/// "<file>: <where>: <problem>" whenever a file is involved.
class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    ErrorKind kind() const noexcept { return kind_; }

private:
    ErrorKind kind_;
};

}  // namespace pnsimp
