#include "scanstation/common/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace scanstation {

std::shared_ptr<spdlog::logger> logger(std::string_view category) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  const std::string name(category);
  if (auto existing = spdlog::get(name)) return existing;
  // stderr, so that a command's own output on stdout stays clean for scripts.
  return spdlog::stderr_color_mt(name);
}

}  // namespace scanstation
