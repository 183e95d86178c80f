#include "scanstation/server/share_links.hpp"

#include <algorithm>
#include <vector>

#include "scanstation/server/access.hpp"

namespace scanstation::server {
namespace {

constexpr std::size_t kTokenBytes = 16;

}  // namespace

ShareLinks::ShareLinks(std::chrono::seconds lifetime, std::size_t perScan, Clock now)
    : lifetime_(lifetime), perScan_(std::max<std::size_t>(1, perScan)), now_(std::move(now)) {}

ShareLink ShareLinks::issue(const std::string& scanId) {
  ShareLink link{randomHex(kTokenBytes), now_() + std::chrono::milliseconds(lifetime_).count()};
  std::lock_guard lock(mutex_);
  dropExpired(now_());
  // The scan's live links, oldest first: make room for the new one.
  std::vector<std::pair<std::uint64_t, std::string>> live;
  for (const auto& [digest, opened] : byDigest_)
    if (opened.scanId == scanId) live.emplace_back(issueOrder_[digest], digest);
  std::ranges::sort(live);
  for (std::size_t i = 0; i + perScan_ <= live.size(); ++i) {
    byDigest_.erase(live[i].second);
    issueOrder_.erase(live[i].second);
  }
  const std::string digest = tokenDigest(link.token);
  byDigest_[digest] = {scanId, link.expiresAtMs};
  issueOrder_[digest] = ++issued_;
  return link;
}

std::size_t ShareLinks::revoke(const std::string& scanId) {
  std::lock_guard lock(mutex_);
  dropExpired(now_());
  std::size_t revoked = 0;
  for (auto it = byDigest_.begin(); it != byDigest_.end();) {
    if (it->second.scanId != scanId) {
      ++it;
      continue;
    }
    issueOrder_.erase(it->first);
    it = byDigest_.erase(it);
    ++revoked;
  }
  return revoked;
}

std::optional<ShareLinks::Opened> ShareLinks::open(std::string_view token) const {
  const std::string digest = tokenDigest(token);
  std::lock_guard lock(mutex_);
  const auto found = byDigest_.find(digest);
  if (found == byDigest_.end() || found->second.expiresAtMs <= now_()) return std::nullopt;
  return found->second;
}

void ShareLinks::dropExpired(std::int64_t nowMs) {
  for (auto it = byDigest_.begin(); it != byDigest_.end();) {
    if (it->second.expiresAtMs > nowMs) {
      ++it;
      continue;
    }
    issueOrder_.erase(it->first);
    it = byDigest_.erase(it);
  }
}

}  // namespace scanstation::server
