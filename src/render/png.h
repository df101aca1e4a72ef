// PNG reading for the tests (internal): pictures are written by pnsimp::write_png (render.h).
#pragma once
#include <string>

#include "pnsimp/render.h"

namespace pnsimp {

/// Reads a PNG written by write_png. Throws Error(Io/Parse).
Image read_png(const std::string& path);

}  // namespace pnsimp
