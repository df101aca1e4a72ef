// Reports and the progress line of the CLI.
#pragma once
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "pnsimp/simplify.h"

namespace pnsimp::cli {

/// A progress line on stderr, updated in place, shown only when stderr is a terminal and the
/// work has run for more than a second.
class ProgressLine {
public:
    ProgressLine(bool enabled, std::string what);
    bool update(double fraction);  ///< always true (never cancels)
    void finish();

private:
    bool enabled_, shown_ = false;
    std::string what_;
    std::chrono::steady_clock::time_point start_;
};

void print_report(std::FILE* out, const nlohmann::json& j);

}  // namespace pnsimp::cli
