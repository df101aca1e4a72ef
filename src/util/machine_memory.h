// This machine's physical memory: what a run that would not fit is refused against, before it
// allocates (the kernel kills a process whose pages overfill memory; an allocation does not fail).
#pragma once
#include <unistd.h>

namespace pnsimp {

/// Bytes of physical memory; 0 where the system does not say.
inline double machine_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? double(pages) * double(page) : 0;
}

}  // namespace pnsimp
