#include "scanstation/server/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <functional>
#include <map>

#include "scanstation/common/files.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
constexpr std::string_view kLogLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};

Status checkRigBackend(const std::string& backend) {
  if ((backend.starts_with("sim:") || backend.starts_with("hardware:")) && backend.find(':') + 1 < backend.size())
    return {};
  return fail(ErrorCode::InvalidInput,
              "'" + backend +
                  "': expected sim:RECORDING_FOLDER[?faults] or hardware:STATION_WIRING (a config/stations/*.toml)");
}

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
  Result<std::int64_t> integer(const toml::node& node, const std::string& key, std::int64_t min,
                               std::int64_t max) const {
    auto v = node.value<std::int64_t>();
    if (!v || !node.is_integer()) return fail(wrong(node, key, "expected an integer"));
    if (*v < min || *v > max)
      return fail(
          wrong(node, key,
                std::to_string(*v) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]"));
    return *v;
  }
  Result<fs::path> path(const toml::node& node, const std::string& key) const {
    auto v = text(node, key);
    if (!v) return fail(v.error());
    return resolve(*v);
  }
  fs::path resolve(const fs::path& p) const { return p.is_absolute() ? p : (base_ / p).lexically_normal(); }
  Result<ListenAddress> listen(const toml::node& node, const std::string& key) const {
    auto v = text(node, key);
    if (!v) return fail(v.error());
    auto address = parseListenAddress(*v);
    if (!address) return fail(wrong(node, key, address.error().message));
    return address;
  }
  Result<std::string> rigBackend(const toml::node& node, const std::string& key) const {
    auto v = text(node, key);
    if (!v) return fail(v.error());
    if (auto ok = checkRigBackend(*v); !ok) return fail(wrong(node, key, ok.error().message));
    return resolveRigBackend(*v);
  }
  Result<bool> boolean(const toml::node& node, const std::string& key) const {
    if (auto v = node.value<bool>(); v && node.is_boolean()) return *v;
    return fail(wrong(node, key, "expected true or false"));
  }
  // https://HOST[:PORT], as a phone opens it: the base of the download links.
  Result<std::string> httpsUrl(const toml::node& node, const std::string& key) const {
    auto v = text(node, key);
    if (!v) return fail(v.error());
    constexpr std::string_view kScheme = "https://";
    const std::string authority = v->starts_with(kScheme) ? v->substr(kScheme.size()) : "";
    const bool plain = std::ranges::all_of(authority, [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == ':' || c == '[' || c == ']';
    });
    if (authority.empty() || !plain || authority.size() > 260)
      return fail(wrong(
          node, key,
          "'" + *v +
              "': expected https://HOST or https://HOST:PORT (no path): download links are served over HTTPS only"));
    return v;
  }
  Result<std::string> logLevel(const toml::node& node, const std::string& key) const {
    auto v = text(node, key);
    if (!v) return fail(v.error());
    if (std::ranges::find(kLogLevels, *v) == std::end(kLogLevels))
      return fail(wrong(node, key, "'" + *v + "': expected trace, debug, info, warn, error, critical or off"));
    return v;
  }

 private:
  // sim:PATH?faults and hardware:PATH with a relative PATH are taken relative to the file's folder.
  std::string resolveRigBackend(const std::string& backend) const {
    const std::size_t colon = backend.find(':');
    const std::size_t query = backend.find('?');
    const std::string path =
        backend.substr(colon + 1, query == std::string::npos ? std::string::npos : query - colon - 1);
    return backend.substr(0, colon + 1) + resolve(path).string() +
           (query == std::string::npos ? "" : backend.substr(query));
  }

  std::string source_;
  fs::path base_;
};

using KeyReader = std::function<Status(const toml::node&, const std::string& key)>;

// Keys earlier versions took, and what replaced them: a station's old config says what to change.
const std::map<std::string, std::string> kRemovedKeys = {
    {"server.api_from_network",
     "removed: the kiosk's listener answers the station's own screen only; download links have a listener of their own "
     "([downloads] listen)"},
    {"access.operator_token",
     "removed: the token is a secret, not config: put it in a file of mode 0600 named by access.operator_token_file, "
     "or in the "
     "systemd credential operator-token"},
    {"downloads.share_host",
     "removed: set [downloads] listen and public_url (https://HOST:PORT, as phones reach the station)"},
};

Status readSections(const toml::table& root, const std::map<std::string, std::map<std::string, KeyReader>>& sections,
                    const SectionReader& reader) {
  for (const auto& [sectionKey, sectionNode] : root) {
    const std::string section(sectionKey.str());
    const auto known = sections.find(section);
    if (known == sections.end() || !sectionNode.is_table())
      return fail(reader.wrong(sectionNode, section,
                               "unknown section ([server], [store], [rig], [access], [downloads], [log])"));
    for (const auto& [key, node] : *sectionNode.as_table()) {
      const std::string name = section + "." + std::string(key.str());
      const auto keyReader = known->second.find(std::string(key.str()));
      if (const auto removed = kRemovedKeys.find(name); removed != kRemovedKeys.end())
        return fail(reader.wrong(node, name, removed->second));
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

Status checkDownloads(const DownloadsConfig& downloads, const std::string& source) {
  auto wrong = [&](const std::string& key, const std::string& what) {
    return fail(ErrorCode::InvalidInput, source + ": downloads." + key + ": " + what);
  };
  if (!downloads.listen) {
    if (!downloads.publicUrl.empty() || downloads.tlsCertificate || downloads.tlsKey)
      return wrong("listen", "missing: public_url and TLS are set, but no listener for the links");
    return {};
  }
  if (downloads.publicUrl.empty())
    return wrong("public_url", "missing: the https:// address phones reach the links at");
  if (downloads.tlsCertificate.has_value() != downloads.tlsKey.has_value())
    return wrong(downloads.tlsKey ? "tls_certificate" : "tls_key",
                 "missing: TLS needs both the certificate and its key");
  // Without TLS of its own, the links reach phones only through an HTTPS proxy on this machine.
  if (!downloads.tlsCertificate && !isLoopback(downloads.listen->host))
    return wrong("listen", downloads.listen->host +
                               " without TLS: set tls_certificate and tls_key, or listen on loopback behind an "
                               "HTTPS reverse proxy (download links are never plain HTTP on the network)");
  return {};
}

Status checkComplete(const DaemonConfig& config, const std::string& source) {
  auto missing = [&](const std::string& key) {
    return fail(ErrorCode::InvalidInput, source + ": " + key + ": missing");
  };
  if (config.dataFolder.empty()) return missing("store.data");
  if (config.rigBackend.empty()) return missing("rig.backend");
  if (config.uiFolder.empty()) return missing("server.ui");
  // The kiosk's listener takes scans and deletes them: the station's own browser only.
  if (!isLoopback(config.listen.host))
    return fail(ErrorCode::InvalidInput,
                source + ": server.listen: " + config.listen.host +
                    " is not a loopback address: this listener serves the station's own screen only; "
                    "download links have a listener of their own ([downloads] listen)");
  return checkDownloads(config.downloads, source);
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

bool isLoopback(std::string_view host) {
  if (host.starts_with('[') && host.ends_with(']'))
    host = host.substr(1, host.size() - 2);  // [::1], as a listen address writes it
  if (host.starts_with("::ffff:")) host.remove_prefix(7);
  return host == "localhost" || host.starts_with("127.") || host == "::1";
}

Result<DaemonConfig> parseConfig(std::string_view text, const fs::path& source) {
  const std::string name = source.string();
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    return fail(ErrorCode::InvalidInput,
                name + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  const SectionReader reader(name, source.parent_path());
  DaemonConfig config;
  // Each key: where it goes, and the reader that checks its value.
  auto key = [](auto& target, auto read) -> KeyReader {
    return [&target, read](const toml::node& node, const std::string& keyName) -> Status {
      auto value = read(node, keyName);
      if (!value) return fail(value.error());
      target = std::decay_t<decltype(target)>(*value);
      return {};
    };
  };
  auto path = [&](const toml::node& n, const std::string& k) { return reader.path(n, k); };
  auto integer = [&](std::int64_t min, std::int64_t max) {
    return [&reader, min, max](const toml::node& n, const std::string& k) { return reader.integer(n, k, min, max); };
  };
  auto method = [&](auto member) {
    return [&reader, member](const toml::node& n, const std::string& k) { return (reader.*member)(n, k); };
  };
  const std::map<std::string, std::map<std::string, KeyReader>> sections = {
      {"server",
       {{"listen", key(config.listen, method(&SectionReader::listen))},
        {"max_request_bytes", key(config.maxRequestBytes, integer(1024, 64 << 20))},
        {"ui", key(config.uiFolder, path)}}},
      {"store",
       {{"data", key(config.dataFolder, path)},
        {"retention_seconds", key(config.retention, integer(1, 10LL * 365 * 24 * 3600))},
        {"audit_retention_seconds", key(config.auditRetention, integer(3600, 10LL * 365 * 24 * 3600))},
        {"station_key_file", key(config.stationKeyFile, path)},
        {"work", key(config.workFolder, path)}}},
      {"rig",
       {{"backend", key(config.rigBackend, method(&SectionReader::rigBackend))},
        {"definition", key(config.rigDefinition, path)},
        {"field_recordings", key(config.fieldRecordings, method(&SectionReader::boolean))},
        {"frame_timeout_ms", key(config.frameTimeout, integer(1, 60'000))}}},
      {"access", {{"operator_token_file", key(config.operatorTokenFile, path)}}},
      {"downloads",
       {{"listen", key(config.downloads.listen, method(&SectionReader::listen))},
        {"public_url", key(config.downloads.publicUrl, method(&SectionReader::httpsUrl))},
        {"tls_certificate", key(config.downloads.tlsCertificate, path)},
        {"tls_key", key(config.downloads.tlsKey, path)},
        // Short: a link is as good as the files it opens, for whoever holds it.
        {"link_seconds", key(config.downloads.linkLifetime, integer(30, 3600))},
        {"links_per_scan", key(config.downloads.linksPerScan, integer(1, 10))}}},
      {"log", {{"level", key(config.logLevel, method(&SectionReader::logLevel))}}},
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
    if (auto ok = checkRigBackend(*overrides.rigBackend); !ok) return fail(ok.error().context("--rig"));
    config->rigBackend = *overrides.rigBackend;
  }
  if (auto ok = checkComplete(*config, file.string()); !ok) return fail(ok.error());
  return config;
}

}  // namespace scanstation::server
