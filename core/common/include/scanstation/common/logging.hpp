#pragma once
// Loggers by category ("rig", "synth", "daemon", ...), each with its own level.

#include <memory>
#include <string_view>

namespace spdlog { class logger; }

namespace scanstation {

// The logger of one category, created on first use; thread-safe.
std::shared_ptr<spdlog::logger> logger(std::string_view category);

}  // namespace scanstation
