#include "scanstation/server/route_path.hpp"

namespace scanstation::server {

bool matchRoutePath(std::string_view pattern, std::string_view path, std::vector<std::string>& captures) {
  captures.clear();
  while (!pattern.empty() || !path.empty()) {
    if (pattern.empty() || path.empty() || pattern.front() != '/' || path.front() != '/') return false;
    pattern.remove_prefix(1);
    path.remove_prefix(1);
    const std::string_view want = pattern.substr(0, pattern.find('/'));
    const std::string_view have = path.substr(0, path.find('/'));
    pattern.remove_prefix(want.size());
    path.remove_prefix(have.size());
    const std::size_t open = want.find('{'), close = want.find('}');
    if (open == std::string_view::npos) {
      if (want != have) return false;
      continue;
    }
    const std::string_view prefix = want.substr(0, open), suffix = want.substr(close + 1);
    if (have.size() <= prefix.size() + suffix.size() || !have.starts_with(prefix) || !have.ends_with(suffix))
      return false;
    const std::string_view value = have.substr(prefix.size(), have.size() - prefix.size() - suffix.size());
    if (value.find('.') != std::string_view::npos) return false;
    captures.emplace_back(value);
  }
  return true;
}

}  // namespace scanstation::server
