#pragma once
// Loggers by category ("rig", "synth", "daemon", ...), each with its own level.

#include <memory>
#include <string_view>

namespace spdlog {
class logger;
namespace sinks { class sink; }
}  // namespace spdlog

namespace scanstation {

// The logger of one category, created on first use; thread-safe.
std::shared_ptr<spdlog::logger> logger(std::string_view category);

// Where every logger writes from now on (stderr until this is called): the daemon sends its
// logs to the journal when systemd runs it. Call it at start, before other threads log.
void setLogSink(std::shared_ptr<spdlog::sinks::sink> sink);

}  // namespace scanstation
