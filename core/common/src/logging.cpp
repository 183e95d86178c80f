#include "scanstation/common/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <mutex>

namespace scanstation {

namespace {

std::mutex mutex;
std::shared_ptr<spdlog::sinks::sink> chosenSink;  // none: each logger its own stderr sink

}  // namespace

std::shared_ptr<spdlog::logger> logger(std::string_view category) {
  std::lock_guard lock(mutex);
  const std::string name(category);
  if (auto existing = spdlog::get(name)) return existing;
  if (chosenSink) {
    auto created = std::make_shared<spdlog::logger>(name, chosenSink);
    created->set_level(spdlog::get_level());
    spdlog::register_logger(created);
    return created;
  }
  // stderr, so that a command's own output on stdout stays clean for scripts.
  return spdlog::stderr_color_mt(name);
}

void setLogSink(std::shared_ptr<spdlog::sinks::sink> sink) {
  std::lock_guard lock(mutex);
  chosenSink = sink;
  spdlog::apply_all([&](const std::shared_ptr<spdlog::logger>& existing) { existing->sinks() = {sink}; });
}

}  // namespace scanstation
