#include "device_nodes.hpp"

#include <algorithm>
#include <charconv>

namespace scanstation {
namespace {

constexpr std::string_view kUsbPrefix = "usb-";
constexpr std::string_view kCaptureSuffix = "-video-index0";

}  // namespace

std::string serialFromByIdName(std::string_view name) {
  if (!name.starts_with(kUsbPrefix) || !name.ends_with(kCaptureSuffix)) return {};
  name.remove_prefix(kUsbPrefix.size());
  name.remove_suffix(kCaptureSuffix.size());
  const auto vendorEnd = name.find('_');
  const auto serialStart = name.rfind('_');
  // vendor_product_serial: at least two separators.
  if (vendorEnd == std::string_view::npos || serialStart == vendorEnd) return {};
  return std::string(name.substr(serialStart + 1));
}

std::vector<ByIdLink> byIdLinks(V4l2Io& io) {
  std::vector<ByIdLink> links;
  const std::string directory(kByIdDirectory);
  for (const auto& name : io.listDirectory(directory)) {
    if (!name.ends_with(kCaptureSuffix)) continue;
    const std::string path = directory + "/" + name;
    const auto node = io.realPath(path);
    if (!node) continue;  // a dangling link: the camera is going away
    links.push_back({path, *node, serialFromByIdName(name)});
  }
  std::ranges::sort(links, {}, &ByIdLink::path);
  return links;
}

Result<std::string> findBySerial(V4l2Io& io, const std::string& serial) {
  const auto links = byIdLinks(io);
  std::vector<std::string> matches;
  std::string present;
  for (const auto& link : links) {
    if (link.serial == serial) matches.push_back(link.path);
    present += (present.empty() ? "" : ", ") + link.path;
  }
  if (matches.size() == 1) return matches.front();
  if (matches.empty())
    return fail(ErrorCode::NotFound, "no camera with serial " + serial + " under " + std::string(kByIdDirectory) +
                                         " (present: " + (present.empty() ? std::string("none") : present) +
                                         "; is it plugged in?)");
  std::string both;
  for (const auto& path : matches) both += (both.empty() ? "" : ", ") + path;
  return fail(ErrorCode::InvalidInput,
              "serial " + serial + " is carried by several cameras (" + both + "): open one by its path instead");
}

std::vector<std::string> videoNodes(V4l2Io& io) {
  constexpr std::string_view kPrefix = "video";
  std::vector<std::pair<int, std::string>> numbered;
  for (const auto& name : io.listDirectory("/dev")) {
    if (!name.starts_with(kPrefix)) continue;
    int number = 0;
    const char* first = name.data() + kPrefix.size();
    const char* last = name.data() + name.size();
    const auto [end, error] = std::from_chars(first, last, number);
    if (error != std::errc{} || end != last) continue;
    numbered.emplace_back(number, "/dev/" + name);
  }
  std::ranges::sort(numbered);
  std::vector<std::string> nodes;
  for (auto& [number, path] : numbered) nodes.push_back(std::move(path));
  return nodes;
}

}  // namespace scanstation
