#include "scanstation/server/static_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <string_view>
#include <vector>

#include "scanstation/common/files.hpp"
#include "scanstation/server/web_security.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;

struct Root {
  std::string_view folder;                   // relative to the UI folder
  std::vector<std::string_view> extensions;  // the kinds of file served from it
};

// What the pages load. node_modules holds far more (package files, sources, tests): only these.
const std::array<Root, 6> kRoots = {{
    {"app", {".js"}},
    {"styles", {".css"}},
    {"assets", {".png", ".svg", ".woff2"}},
    {"node_modules/three/build", {".js"}},
    {"node_modules/three/examples/jsm", {".js"}},
    {"node_modules/qrcode-generator/dist", {".mjs"}},
}};
constexpr std::array<std::string_view, 2> kPages = {"index.html", "staff.html"};

std::string contentTypeOf(const fs::path& file) {
  const std::string extension = file.extension().string();
  if (extension == ".html") return "text/html; charset=utf-8";
  if (extension == ".js" || extension == ".mjs") return "text/javascript; charset=utf-8";
  if (extension == ".css") return "text/css; charset=utf-8";
  if (extension == ".svg") return "image/svg+xml";
  if (extension == ".png") return "image/png";
  if (extension == ".woff2") return "font/woff2";
  return "application/octet-stream";
}

// The page's policy: its own scripts and styles, and its one inline script, the import map, by hash.
std::string pagePolicy(const std::string& html) {
  std::string scripts = "'self'";
  constexpr std::string_view kOpen = "<script type=\"importmap\">", kClose = "</script>";
  for (std::size_t at = html.find(kOpen); at != std::string::npos; at = html.find(kOpen, at + 1)) {
    const std::size_t begin = at + kOpen.size();
    const std::size_t end = html.find(kClose, begin);
    if (end == std::string::npos) break;
    scripts += " " + cspHashSource(std::string_view(html).substr(begin, end - begin));
  }
  return "default-src 'self'; script-src " + scripts +
         "; style-src 'self'; img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; base-uri 'none'; "
         "frame-ancestors 'none'; form-action 'self'";
}

// Opens `relative` under `folder` one component at a time, none of them a symbolic link.
int openWithoutLinks(const fs::path& folder, const fs::path& relative) {
  int directory = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (directory < 0) return -1;
  const std::vector<fs::path> parts(relative.begin(), relative.end());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const bool last = i + 1 == parts.size();
    const int next =
        ::openat(directory, parts[i].c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | (last ? 0 : O_DIRECTORY));
    ::close(directory);
    if (next < 0) return -1;
    directory = next;
  }
  return directory;
}

}  // namespace

Result<StaticFiles> StaticFiles::scan(const fs::path& uiFolder) {
  std::map<std::string, Entry> files;
  for (const std::string_view page : kPages) {
    const fs::path file = uiFolder / page;
    std::error_code ec;
    if (fs::is_symlink(file, ec) || !fs::is_regular_file(file, ec)) continue;
    auto html = readFile(file);
    if (!html) return fail(html.error());
    files["/" + std::string(page)] = {fs::path(page), contentTypeOf(file), pagePolicy(*html)};
  }
  if (!files.contains("/index.html"))
    return fail(ErrorCode::NotFound, "server.ui: " + uiFolder.string() + ": no index.html");
  files["/"] = files["/index.html"];
  if (files.contains("/staff.html")) files["/staff"] = files["/staff.html"];
  for (const Root& root : kRoots) {
    std::error_code ec;
    const fs::path folder = uiFolder / root.folder;
    if (fs::is_symlink(folder, ec) || !fs::is_directory(folder, ec)) continue;
    // The iterator does not descend into linked folders; linked files are skipped below.
    for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (it->is_symlink(ec) || !it->is_regular_file(ec)) continue;
      const std::string extension = it->path().extension().string();
      if (std::ranges::find(root.extensions, extension) == root.extensions.end()) continue;
      const fs::path relative = fs::relative(it->path(), uiFolder, ec);
      if (ec) continue;
      files["/" + relative.generic_string()] = {relative, contentTypeOf(relative), ""};
    }
  }
  return StaticFiles(uiFolder, std::move(files));
}

std::optional<HttpResponse> StaticFiles::open(const std::string& urlPath) const {
  const auto found = files_.find(urlPath);
  if (found == files_.end()) return std::nullopt;
  const int fd = openWithoutLinks(folder_, found->second.relative);
  if (fd < 0) return std::nullopt;
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    return std::nullopt;
  }
  HttpResponse response;
  response.fileDescriptor = fd;
  response.fileSize = std::uint64_t(info.st_size);
  response.setHeader("Content-Type", found->second.contentType);
  // Not personal: the browser may keep them, asking each time whether they changed.
  response.setHeader("Cache-Control", "no-cache");
  if (!found->second.contentSecurityPolicy.empty())
    response.setHeader("Content-Security-Policy", found->second.contentSecurityPolicy);
  return response;
}

}  // namespace scanstation::server
