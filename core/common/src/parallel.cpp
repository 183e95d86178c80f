#include "scanstation/common/parallel.hpp"

#include <atomic>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace scanstation {

unsigned defaultThreadCount() { return std::max(1u, std::thread::hardware_concurrency()); }

Status parallelFor(std::size_t n, unsigned threads, const std::function<Status(std::size_t)>& fn) {
  if (threads == 0) threads = defaultThreadCount();
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::optional<Error> firstError;
  std::mutex errorMutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < n && !failed; i = next++) {
      if (auto ok = fn(i); !ok) {
        std::lock_guard lock(errorMutex);
        if (!firstError) firstError = ok.error();
        failed = true;
      }
    }
  };
  std::vector<std::jthread> pool;
  for (unsigned t = 1; t < threads && t < n; ++t) pool.emplace_back(worker);
  worker();
  pool.clear();
  if (firstError) return fail(*firstError);
  return {};
}

}  // namespace scanstation
