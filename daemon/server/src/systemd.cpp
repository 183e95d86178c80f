#include "scanstation/server/systemd.hpp"

#include <spdlog/sinks/systemd_sink.h>
#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <string>

#include "scanstation/common/logging.hpp"

namespace scanstation::server {

bool loggingToJournal() { return std::getenv("JOURNAL_STREAM") != nullptr; }

void useJournalForLogs() {
  // The journal stamps time and priority itself; the line keeps the category.
  auto sink = std::make_shared<spdlog::sinks::systemd_sink_mt>("scanstationd", true);
  sink->set_pattern("[%n] %v");
  setLogSink(std::move(sink));
}

void notifyReady(std::string_view status) {
  const std::string message = "READY=1\nSTATUS=" + std::string(status);
  sd_notify(0, message.c_str());
}

void notifyStopping() { sd_notify(0, "STOPPING=1"); }

void notifyWatchdog() { sd_notify(0, "WATCHDOG=1"); }

std::optional<std::chrono::microseconds> watchdogInterval() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) <= 0) return std::nullopt;
  return std::chrono::microseconds(usec);
}

}  // namespace scanstation::server
