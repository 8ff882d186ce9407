// A limit on TBB's worker threads for as long as it is held: how every entry point applies
// --threads (the answer does not depend on the number; it bounds what a run may take).
#pragma once

#include <tbb/global_control.h>

#include <cstddef>
#include <memory>

namespace hrad {

// At most `threads` workers while the result lives; threads <= 0: no limit (null).
inline std::unique_ptr<tbb::global_control> thread_limit(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               static_cast<std::size_t>(threads));
}

}  // namespace hrad
