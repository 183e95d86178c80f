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

// What the customer agreed to when their scan began, kept with it. An operator's test scan
// records kOperatorTestConsent instead: it is no customer's data.
struct Consent {
  std::string version;  // of the consent text the UI showed ("2026-12"); empty: not recorded (a scan from before)
  std::int64_t retentionSeconds = 0;  // how long they were told their data is kept; 0: none told
  std::int64_t atMs = 0;              // when they agreed, Unix time, milliseconds; 0: not recorded
  bool fieldRecording = false;        // the separate consent to keep the raw frames as a field recording
};
inline constexpr std::string_view kOperatorTestConsent = "operator-test";

struct ScanRecord {
  std::string id;  // 32 lower-case hex digits
  ScanKind kind = ScanKind::Customer;
  ScanState state = ScanState::ConsentGiven;
  std::string stage;             // the stage working or last worked on; empty before the capture
  double progress = 0;           // of that stage, 0..1
  std::string failure;           // why it failed; empty unless failed
  std::int64_t createdAtMs = 0;  // Unix time, milliseconds
  std::int64_t updatedAtMs = 0;
  Consent consent;
  // Whether the raw frames stay in the scan's folder (recording/) after its body is built: an
  // operator's test scan asked so, or a customer gave the field-recording consent on a station
  // that keeps field recordings. Otherwise they are deleted as soon as the body is built.
  bool keepFrames = false;
};

// The scan as the API and the event stream show it: id, kind, state, stage, progress,
// failure (when failed), created_at and updated_at (RFC 3339, UTC), consent (version,
// retention_seconds, at, field_recording; null where not recorded) and keep_frames.
nlohmann::json scanToJson(const ScanRecord& scan);
std::string rfc3339(std::int64_t unixMs);

}  // namespace scanstation::server
