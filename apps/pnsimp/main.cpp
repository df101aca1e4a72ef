// pnsimp command-line tool: dispatch and the one place where errors become messages and exit
// codes (0 success, 2 usage error, 1 any other failure).
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <malloc.h>
#include <map>
#include <string>
#include <vector>

#include "commands.h"
#include "interrupt.h"
#include "pnsimp/errors.h"

int main(int argc, char** argv) {
    // A fixed mmap threshold: glibc otherwise raises it to the size of each large block freed
    // (up to 32 MiB), so the buffers of reading end up inside the heap and stay resident through
    // the simplification (dragon, 871k faces, qem --no-measure: peak 269 -> 227 MB resident).
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
    pnsimp::cli::install_interrupt_handler();  // before any thread starts, so all inherit the mask
    // --help-all is --help with the research options listed too.
    std::vector<std::string> args(argv, argv + argc);
    bool all = false;
    for (std::string& a : args)
        if (a == "--help-all") {
            a = "--help";
            all = true;
        }
    CLI::App app{"pnsimp — simplify dense triangle meshes into curved PN triangles, and tessellate them back.\n"
                 "Method: Wu, Zheng, Yang, Cai, 'Simplification of Meshes into Curved PN Triangles', APSIPA 2010.\n"
                 "'pnsimp CMD --help' lists a command's options, '--help-all' its research options too."};
    app.require_subcommand(1);
    app.set_version_flag("--version", "pnsimp 0.1.0");
    std::map<const CLI::App*, pnsimp::cli::Command> commands;
    auto reg = [&](pnsimp::cli::Command (*add)(CLI::App&, bool)) {
        const std::size_t before = app.get_subcommands({}).size();
        pnsimp::cli::Command run = add(app, all);
        CLI::App* sub = app.get_subcommands({})[before];
        static const std::string help_all = "Print every option, the research ones too, and exit";
        sub->add_flag("--help-all", help_all);
        commands[sub] = std::move(run);
    };
    reg(pnsimp::cli::add_info);
    reg(pnsimp::cli::add_simplify);
    reg(pnsimp::cli::add_lod);
    reg(pnsimp::cli::add_tessellate);
    reg(pnsimp::cli::add_measure);
    reg(pnsimp::cli::add_features);
    reg(pnsimp::cli::add_render);
    reg(pnsimp::cli::add_figure);
    reg(pnsimp::cli::add_view);
    reg(pnsimp::cli::add_demo);
    std::vector<const char*> cargs;
    for (const std::string& a : args) cargs.push_back(a.c_str());
    try {
        app.parse(int(cargs.size()), cargs.data());
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    for (const CLI::App* sub : app.get_subcommands())
        for (const CLI::Option* opt : sub->get_options())
            if (opt->check_lname("output") || opt->check_lname("tessellated-output") || opt->check_lname("per-vertex") ||
                opt->check_lname("pn-export"))
                for (const std::string& path : opt->results()) pnsimp::cli::register_output(path);
    try {
        for (const CLI::App* sub : app.get_subcommands())
            if (auto it = commands.find(sub); it != commands.end()) return it->second();
        return 2;
    } catch (const pnsimp::Error& e) {
        std::fflush(stdout);
        fmt::print(stderr, "pnsimp: error: {}\n", e.what());
        return e.kind() == pnsimp::ErrorKind::InvalidArgument ? 2 : 1;
    } catch (const std::bad_alloc&) {
        fmt::print(stderr, "pnsimp: error: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        fmt::print(stderr, "pnsimp: error: {}\n", e.what());
        return 1;
    }
}
