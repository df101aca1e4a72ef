// The interruption thread: sigwait in an ordinary thread, so that cleaning up may use the
// filesystem library (a signal handler could not).
#include "interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "pnsimp/io.h"
#include "util/whole_file.h"

namespace pnsimp::cli {
namespace {

struct Outputs {
    std::mutex mutex;
    std::vector<std::string> prefixes;
};
Outputs& outputs() {
    static Outputs o;  // the CLI's one piece of process state: what to clean up on a signal
    return o;
}

void remove_temporaries() {
    namespace fs = std::filesystem;
    std::lock_guard<std::mutex> lock(outputs().mutex);
    for (const std::string& prefix : outputs().prefixes) {
        const fs::path p(prefix);
        const std::string stem = p.filename().string();
        std::error_code ec;
        for (fs::directory_iterator it(p.parent_path(), ec), end; !ec && it != end; it.increment(ec))
            if (it->path().filename().string().rfind(stem, 0) == 0) fs::remove(it->path(), ec);
    }
}

}  // namespace

void register_output(const std::string& path) {
    std::lock_guard<std::mutex> lock(outputs().mutex);
    outputs().prefixes.push_back(temporary_path_prefix(path));
}

void install_interrupt_handler() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
        int sig = 0;
        if (sigwait(&set, &sig) != 0) return;
        remove_temporaries();
        std::fflush(stdout);
        std::fprintf(stderr, "\npnsimp: interrupted (%s); no partial output left behind\n",
                     sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP");
        std::fflush(stderr);
        ::_exit(128 + sig);
    }).detach();
}

}  // namespace pnsimp::cli
