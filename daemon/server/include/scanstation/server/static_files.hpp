#pragma once
// The UI's files as the kiosk's listener serves them: an allow-list made once at start from the UI
// folder (its pages, app/ scripts, styles/, assets/, and the few library files the pages import from
// node_modules), never anything else under it (tests, package files, the rest of node_modules). A
// symbolic link is never followed, neither when the list is made nor when a file is opened: each
// component of the path is opened with O_NOFOLLOW, so a link planted later opens nothing.

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "scanstation/common/error.hpp"
#include "scanstation/server/http_server.hpp"

namespace scanstation::server {

class StaticFiles {
 public:
  // NotFound when the folder has no index.html.
  static Result<StaticFiles> scan(const std::filesystem::path& uiFolder);

  // The file a URL path names ("/" is index.html, "/staff" staff.html), ready to send, or nothing
  // (not on the list, or gone or replaced by a link since).
  std::optional<HttpResponse> open(const std::string& urlPath) const;
  std::size_t size() const { return files_.size(); }

 private:
  struct Entry {
    std::filesystem::path relative;
    std::string contentType;
    std::string contentSecurityPolicy;  // pages only: their inline import map by its hash
  };
  StaticFiles(std::filesystem::path folder, std::map<std::string, Entry> files)
      : folder_(std::move(folder)), files_(std::move(files)) {}

  std::filesystem::path folder_;
  std::map<std::string, Entry> files_;  // by URL path
};

}  // namespace scanstation::server
