#pragma once
// A scan as the store keeps it and the API shows it.
//
// States: consent_given -> capturing -> processing -> ready, or failed (with a reason) from any
// of the first three. A deleted scan has no row at all (the event stream and the audit log say
// it was deleted). Stages of the work, each with its progress: capture, process, body, export.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace scanstation::server {

enum class ScanState { ConsentGiven, Capturing, Processing, Ready, Failed };
enum class ScanKind {
  Customer,  // a customer's own scan, given with consent; deleted after the retention period
  Test,      // an operator's test scan of the rig; not customer data
};

std::string_view toString(ScanState state);
std::optional<ScanState> scanStateFromString(std::string_view text);
std::string_view toString(ScanKind kind);
std::optional<ScanKind> scanKindFromString(std::string_view text);
// Whether the work on a scan in this state is still going on.
inline bool isRunning(ScanState state) { return state != ScanState::Ready && state != ScanState::Failed; }

struct ScanRecord {
  std::string id;  // 32 lower-case hex digits
  ScanKind kind = ScanKind::Customer;
  ScanState state = ScanState::ConsentGiven;
  std::string stage;      // the stage working or last worked on; empty before the capture
  double progress = 0;    // of that stage, 0..1
  std::string failure;    // why it failed; empty unless failed
  std::int64_t createdAtMs = 0;  // Unix time, milliseconds
  std::int64_t updatedAtMs = 0;
};

// The scan as the API and the event stream show it: id, kind, state, stage, progress,
// failure (when failed), created_at and updated_at (RFC 3339, UTC).
nlohmann::json scanToJson(const ScanRecord& scan);
std::string rfc3339(std::int64_t unixMs);

}  // namespace scanstation::server
