// A progress callback's answer as a rule: a callback that returns false stops the work with
// Error(Cancelled), wherever the work asks it.
#pragma once
#include <cstddef>
#include <functional>
#include <string>

#include "pnsimp/errors.h"

namespace pnsimp {

/// Loops over records (lines, vertices, faces) ask for progress once every this many items: some
/// 20 ms of parsing or formatting.
inline constexpr std::size_t kItemsPerCheckpoint = std::size_t(1) << 16;
/// Whether item i (from 0) is the last of a run of kItemsPerCheckpoint: where such a loop asks.
constexpr bool is_checkpoint_item(std::size_t i) { return (i & (kItemsPerCheckpoint - 1)) == kItemsPerCheckpoint - 1; }

/// Calls `progress` (if set) with `fraction`; throws Error(Cancelled) naming `what` if it
/// returns false.
inline void report_progress(const std::function<bool(double)>& progress, double fraction, const char* what) {
    if (progress && !progress(fraction)) throw Error(ErrorKind::Cancelled, std::string(what) + " cancelled");
}

/// A callback for a step inside a stage whose progress stays at `fraction` (e.g. 0 while a
/// tree is built before the samples): `progress` called with that fraction; empty if it is.
inline std::function<bool(double)> progress_held_at(const std::function<bool(double)>& progress, double fraction) {
    if (!progress) return {};
    return [&progress, fraction](double) { return progress(fraction); };
}

}  // namespace pnsimp
