// The pnsimp subcommands: each registers its options on the CLI11 app and returns the function
// that runs it. Errors propagate as pnsimp::Error and are mapped to exit codes in main.cpp.
#pragma once
#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "pnsimp/io.h"

namespace pnsimp {
struct MeshInfo;
struct ReadReport;
struct ReadResult;
struct TriangleMesh;
struct WriteOptions;
}  // namespace pnsimp

namespace pnsimp::cli {

using Command = std::function<int()>;

/// read_mesh, with a warning line on stderr for everything the file carried that is not kept;
/// `progress`: a "reading" line on a terminal, for a read of more than a second.
ReadResult read_input(const std::string& path, bool progress = false);
/// write_mesh, with a warning line on stderr for everything the format cannot hold.
void write_output(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options);
/// A .gltf or .glb path (not compressed): a scene in and out.
bool is_gltf(const std::string& path);

/// Option checks whose messages name the rule (CLI11's own NonNegativeNumber and PositiveNumber
/// print the largest double as the range's top).
inline CLI::Validator number_at_least(double low, bool strict) {
    return CLI::Validator(
        [low, strict](std::string& text) -> std::string {
            double v = 0;
            if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v)) return "must be a number, got '" + text + "'";
            if (strict ? !(v > low) : !(v >= low))
                return "must be " + std::string(strict ? "> " : "≥ ") + CLI::detail::to_string(low) + ", got " + text;
            return {};
        },
        strict ? "POSITIVE" : "NONNEGATIVE");
}
inline CLI::Validator non_negative_number() { return number_at_least(0, false); }
inline CLI::Validator positive_number() { return number_at_least(0, true); }

/// A base for `pnsimp view`: its name, its mesh (with normals) and its materials' looks (one per
/// entry of its `materials`, or none).
struct ViewBase {
    std::string name;
    const TriangleMesh* mesh = nullptr;
    std::vector<MaterialLook> looks;
};
/// Writes `pnsimp view`'s page to `path`: `input` (drawn as it is, with its uv, colours and
/// looks) and the bases, each base's PN surface (with
/// `crease_angle_deg`'s rule) evaluated by the page with its attributes and looks, and its heat
/// map (the input's vertices against the base tessellated at `heat_factor`). Returns its bytes.
std::size_t write_view_page(const ViewBase& input, const std::vector<ViewBase>& bases, const std::string& path,
                            double crease_angle_deg, int heat_factor, int threads);

/// Each adds its subcommand to `app`. With `all` (--help-all), the research options are listed
/// in their own group; otherwise they are accepted but not shown by --help.
Command add_info(CLI::App& app, bool all);
Command add_simplify(CLI::App& app, bool all);
Command add_lod(CLI::App& app, bool all);
Command add_tessellate(CLI::App& app, bool all);
Command add_measure(CLI::App& app, bool all);
Command add_features(CLI::App& app, bool all);
Command add_render(CLI::App& app, bool all);
Command add_figure(CLI::App& app, bool all);
Command add_demo(CLI::App& app, bool all);
Command add_view(CLI::App& app, bool all);

/// The group of an option shown only by --help-all.
inline std::string research_group(bool all) { return all ? "Research options" : ""; }

/// What `pnsimp info` prints of a mesh (and of its file, if `report` is given).
void print_info(const std::string& name, const MeshInfo& info, const ReadReport* report);

}  // namespace pnsimp::cli
