#pragma once
// Download links for a customer's files, for the phone in their hand: the booth's screen shows one
// as a QR code. A link opens only that scan's downloads -- the scene as glb and OBJ, and the
// measurements -- never its garments' edits or its deletion, and only for a while (lifetime, from
// [downloads] link_seconds). At most `perScan` links of a scan work at once: asking for another
// ends the oldest. The customer's Finish and the scan's deletion end them all. Like the customers'
// tokens, only digests of the links' secrets are kept, and only in memory: a restart ends every
// link, and the customer asks the screen again.

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace scanstation::server {

struct ShareLink {
  std::string token;             // the secret in the link's path: 32 hex digits
  std::int64_t expiresAtMs = 0;  // Unix time
};

class ShareLinks {
 public:
  using Clock = std::function<std::int64_t()>;  // Unix milliseconds now

  ShareLinks(std::chrono::seconds lifetime, std::size_t perScan, Clock now);

  struct Opened {
    std::string scanId;
    std::int64_t expiresAtMs = 0;
  };

  ShareLink issue(const std::string& scanId);
  // Ends every link of the scan; how many still worked.
  std::size_t revoke(const std::string& scanId);
  // The scan a link's token opens, and until when; nothing once it has expired. (Whether the scan
  // still exists is the store's to say.)
  std::optional<Opened> open(std::string_view token) const;
  std::chrono::seconds lifetime() const { return lifetime_; }

 private:
  void dropExpired(std::int64_t nowMs);

  std::chrono::seconds lifetime_;
  std::size_t perScan_;
  Clock now_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Opened> byDigest_;           // by the token's digest
  std::uint64_t issued_ = 0;                                   // orders a scan's links, to end the oldest
  std::unordered_map<std::string, std::uint64_t> issueOrder_;  // by the token's digest
};

}  // namespace scanstation::server
