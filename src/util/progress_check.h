// A progress callback's answer as a rule: a callback that returns false stops the work with
// Error(Cancelled), wherever the work asks it.
#pragma once
#include <functional>
#include <string>

#include "pnsimp/errors.h"

namespace pnsimp {

/// Calls `progress` (if set) with `fraction`; throws Error(Cancelled) naming `what` if it
/// returns false.
inline void report_progress(const std::function<bool(double)>& progress, double fraction, const char* what) {
    if (progress && !progress(fraction)) throw Error(ErrorKind::Cancelled, std::string(what) + " cancelled");
}

}  // namespace pnsimp
