#pragma once
// The one way this project spreads work over the cores: fn(i) for i in [0, n) on a few
// threads; the first error wins and the remaining items are skipped.

#include <cstddef>
#include <functional>

#include "scanstation/common/error.hpp"

namespace scanstation {

// threads == 0: one per core.
Status parallelFor(std::size_t n, unsigned threads, const std::function<Status(std::size_t)>& fn);
unsigned defaultThreadCount();

}  // namespace scanstation
