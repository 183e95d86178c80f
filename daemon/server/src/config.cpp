#include "scanstation/server/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <functional>
#include <map>

#include "scanstation/common/files.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
constexpr std::size_t kMinimumTokenLength = 16;
constexpr std::string_view kLogLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};

// Reads one section's keys into the config; each key's reader checks its own value.
class SectionReader {
 public:
  SectionReader(std::string source, fs::path base) : source_(std::move(source)), base_(std::move(base)) {}

  Error wrong(const toml::node& node, const std::string& key, const std::string& what) const {
    const auto line = node.source().begin.line;
    return Error{ErrorCode::InvalidInput,
                 source_ + (line ? ":" + std::to_string(line) : std::string()) + ": " + key + ": " + what};
  }
  Result<std::string> text(const toml::node& node, const std::string& key) const {
    if (auto v = node.value<std::string>(); v && !v->empty()) return *v;
    return fail(wrong(node, key, "expected a non-empty string"));
  }
  Result<std::int64_t> integer(const toml::node& node, const std::string& key, std::int64_t min, std::int64_t max) const {
    auto v = node.value<std::int64_t>();
    if (!v || !node.is_integer()) return fail(wrong(node, key, "expected an integer"));
    if (*v < min || *v > max)
      return fail(wrong(node, key, std::to_string(*v) + " is out of range [" + std::to_string(min) + ", " +
                                       std::to_string(max) + "]"));
    return *v;
  }
  Result<fs::path> path(const toml::node& node, const std::string& key) const {
    auto v = text(node, key);
    if (!v) return fail(v.error());
    return resolve(*v);
  }
  fs::path resolve(const fs::path& p) const { return p.is_absolute() ? p : (base_ / p).lexically_normal(); }

 private:
  std::string source_;
  fs::path base_;
};

// sim:PATH?faults with a relative PATH is taken relative to `base`.
std::string resolveRigBackend(const std::string& backend, const SectionReader& reader) {
  if (!backend.starts_with("sim:")) return backend;
  const std::size_t query = backend.find('?');
  const std::string folder = backend.substr(4, query == std::string::npos ? std::string::npos : query - 4);
  if (folder.empty()) return backend;
  return "sim:" + reader.resolve(folder).string() + (query == std::string::npos ? "" : backend.substr(query));
}

using KeyReader = std::function<Status(const toml::node&, const std::string& key)>;

Status readSections(const toml::table& root, const std::map<std::string, std::map<std::string, KeyReader>>& sections,
                    const SectionReader& reader) {
  for (const auto& [sectionKey, sectionNode] : root) {
    const std::string section(sectionKey.str());
    const auto known = sections.find(section);
    if (known == sections.end() || !sectionNode.is_table())
      return fail(reader.wrong(sectionNode, section, "unknown section ([server], [store], [rig], [access], [log])"));
    for (const auto& [key, node] : *sectionNode.as_table()) {
      const std::string name = section + "." + std::string(key.str());
      const auto keyReader = known->second.find(std::string(key.str()));
      if (keyReader == known->second.end()) {
        std::string names;
        for (const auto& [k, unused] : known->second) names += (names.empty() ? "" : ", ") + k;
        return fail(reader.wrong(node, name, "unknown key (" + section + " has " + names + ")"));
      }
      if (auto ok = keyReader->second(node, name); !ok) return ok;
    }
  }
  return {};
}

Status checkComplete(const DaemonConfig& config, const std::string& source) {
  auto missing = [&](const std::string& key) { return fail(ErrorCode::InvalidInput, source + ": " + key + ": missing"); };
  if (config.dataFolder.empty()) return missing("store.data");
  if (config.rigBackend.empty()) return missing("rig.backend");
  if (config.uiFolder.empty()) return missing("server.ui");
  if (config.operatorToken.empty()) return missing("access.operator_token");
  return {};
}

}  // namespace

Result<ListenAddress> parseListenAddress(std::string_view text) {
  const std::size_t colon = text.rfind(':');
  auto wrong = [&](const std::string& what) {
    return fail(ErrorCode::InvalidInput, "listen address '" + std::string(text) + "': " + what);
  };
  if (colon == std::string_view::npos || colon == 0) return wrong("expected HOST:PORT, e.g. 127.0.0.1:8080");
  ListenAddress address;
  address.host = std::string(text.substr(0, colon));
  const std::string_view port = text.substr(colon + 1);
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), address.port);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || address.port < 0 || address.port > 65535)
    return wrong("the port must be a number from 0 to 65535 (0: any free port)");
  return address;
}

Result<DaemonConfig> parseConfig(std::string_view text, const fs::path& source) {
  const std::string name = source.string();
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    return fail(ErrorCode::InvalidInput, name + ":" + std::to_string(e.source().begin.line) + ": " +
                                             std::string(e.description()));
  }
  const SectionReader reader(name, source.parent_path());
  DaemonConfig config;
  auto assign = [](auto& target) {
    return [&target](auto value) -> Status {
      if (!value) return fail(value.error());
      target = std::decay_t<decltype(target)>(*value);
      return {};
    };
  };
  const std::map<std::string, std::map<std::string, KeyReader>> sections = {
      {"server",
       {{"listen",
         [&](const toml::node& n, const std::string& k) -> Status {
           auto v = reader.text(n, k);
           if (!v) return fail(v.error());
           auto address = parseListenAddress(*v);
           if (!address) return fail(reader.wrong(n, k, address.error().message));
           config.listen = *address;
           return {};
         }},
        {"max_request_bytes",
         [&](const toml::node& n, const std::string& k) {
           return assign(config.maxRequestBytes)(reader.integer(n, k, 1024, 64 << 20));
         }},
        {"ui", [&](const toml::node& n, const std::string& k) { return assign(config.uiFolder)(reader.path(n, k)); }}}},
      {"store",
       {{"data", [&](const toml::node& n, const std::string& k) { return assign(config.dataFolder)(reader.path(n, k)); }},
        {"retention_seconds",
         [&](const toml::node& n, const std::string& k) -> Status {
           auto v = reader.integer(n, k, 1, 10LL * 365 * 24 * 3600);
           if (!v) return fail(v.error());
           config.retention = std::chrono::seconds(*v);
           return {};
         }}}},
      {"rig",
       {{"backend",
         [&](const toml::node& n, const std::string& k) -> Status {
           auto v = reader.text(n, k);
           if (!v) return fail(v.error());
           if (!v->starts_with("sim:") && *v != "hardware")
             return fail(reader.wrong(n, k, "'" + *v + "': expected sim:RECORDING_FOLDER[?faults] or hardware"));
           config.rigBackend = resolveRigBackend(*v, reader);
           return {};
         }},
        {"definition",
         [&](const toml::node& n, const std::string& k) -> Status {
           auto v = reader.path(n, k);
           if (!v) return fail(v.error());
           config.rigDefinition = *v;
           return {};
         }},
        {"frame_timeout_ms",
         [&](const toml::node& n, const std::string& k) -> Status {
           auto v = reader.integer(n, k, 1, 60'000);
           if (!v) return fail(v.error());
           config.frameTimeout = std::chrono::milliseconds(*v);
           return {};
         }}}},
      {"access",
       {{"operator_token",
         [&](const toml::node& n, const std::string& k) -> Status {
           auto v = reader.text(n, k);
           if (!v) return fail(v.error());
           // The message never repeats the token: it may end up in a log.
           if (v->size() < kMinimumTokenLength)
             return fail(reader.wrong(n, k, "too short: at least " + std::to_string(kMinimumTokenLength) + " characters"));
           config.operatorToken = *v;
           return {};
         }}}},
      {"log",
       {{"level",
         [&](const toml::node& n, const std::string& k) -> Status {
           auto v = reader.text(n, k);
           if (!v) return fail(v.error());
           if (std::ranges::find(kLogLevels, *v) == std::end(kLogLevels))
             return fail(reader.wrong(n, k, "'" + *v + "': expected trace, debug, info, warn, error, critical or off"));
           config.logLevel = *v;
           return {};
         }}}},
  };
  if (auto ok = readSections(root, sections, reader); !ok) return fail(ok.error());
  return config;
}

Result<DaemonConfig> loadConfig(const fs::path& file, const ConfigOverrides& overrides) {
  auto text = readFile(file);
  if (!text) return fail(text.error().context("config"));
  auto config = parseConfig(*text, fs::absolute(file));
  if (!config) return fail(config.error());
  if (overrides.listen) {
    auto address = parseListenAddress(*overrides.listen);
    if (!address) return fail(address.error().context("--listen"));
    config->listen = *address;
  }
  if (overrides.dataFolder) config->dataFolder = fs::absolute(*overrides.dataFolder);
  if (overrides.rigBackend) {
    if (!overrides.rigBackend->starts_with("sim:") && *overrides.rigBackend != "hardware")
      return fail(ErrorCode::InvalidInput,
                  "--rig '" + *overrides.rigBackend + "': expected sim:RECORDING_FOLDER[?faults] or hardware");
    config->rigBackend = *overrides.rigBackend;
  }
  if (auto ok = checkComplete(*config, file.string()); !ok) return fail(ok.error());
  return config;
}

}  // namespace scanstation::server
