#pragma once
// Worker-thread count of the scan module: `requested` > 0 as given, 0 = all cores.
#include <algorithm>
#include <thread>

namespace anamorph::scan {

inline int ResolveThreads(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace anamorph::scan
