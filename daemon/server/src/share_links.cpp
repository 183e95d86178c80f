#include "scanstation/server/share_links.hpp"

#include "scanstation/server/access.hpp"

namespace scanstation::server {
namespace {

constexpr std::size_t kTokenBytes = 16;

}  // namespace

ShareLinks::ShareLinks(std::chrono::seconds lifetime, Clock now) : lifetime_(lifetime), now_(std::move(now)) {}

ShareLink ShareLinks::issue(const std::string& scanId) {
  ShareLink link{randomHex(kTokenBytes), now_() + std::chrono::milliseconds(lifetime_).count()};
  std::lock_guard lock(mutex_);
  dropExpired(now_());
  byDigest_[tokenDigest(link.token)] = {scanId, link.expiresAtMs};
  return link;
}

std::optional<ShareLinks::Opened> ShareLinks::open(std::string_view token) const {
  const std::string digest = tokenDigest(token);
  std::lock_guard lock(mutex_);
  const auto found = byDigest_.find(digest);
  if (found == byDigest_.end() || found->second.expiresAtMs <= now_()) return std::nullopt;
  return found->second;
}

void ShareLinks::dropExpired(std::int64_t nowMs) {
  std::erase_if(byDigest_, [&](const auto& entry) { return entry.second.expiresAtMs <= nowMs; });
}

}  // namespace scanstation::server
