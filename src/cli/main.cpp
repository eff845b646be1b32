#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>

#include "cli.h"

namespace {

// The command line never asks for more than half the machine's memory: a damaged rawlog can
// claim billions of measurements in one record, and MRPT's reader grows its container to the
// claim piece by piece, until the machine runs out. With the bound that allocation fails, and
// the record is reported as corrupt (exit status 2). AddressSanitizer builds reserve terabytes
// of address space for their shadow memory, so they go without.
void boundAddressSpace() {
#if defined(__SANITIZE_ADDRESS__)
  return;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return;
#endif
#endif
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return;
  const uint64_t half = static_cast<uint64_t>(pages) * static_cast<uint64_t>(page) / 2;
  const uint64_t bound = std::max<uint64_t>(half, uint64_t{4} << 30);  // never below 4 GiB
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) != 0) return;
  if (limit.rlim_cur != RLIM_INFINITY && limit.rlim_cur <= bound) return;  // already tighter
  limit.rlim_cur = limit.rlim_max == RLIM_INFINITY ? bound : std::min<uint64_t>(bound, limit.rlim_max);
  setrlimit(RLIMIT_AS, &limit);
}

}  // namespace

int main(int argc, char** argv) {
  boundAddressSpace();
  return sonar_nn::cli::run(argc, argv);
}
