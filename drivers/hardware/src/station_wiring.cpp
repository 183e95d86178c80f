#include "scanstation/drivers/hardware/station_wiring.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "scanstation/common/files.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;

// Reads the keys of one table, each through a reader that checks its own value; unknown keys
// are refused, so that a misspelt one is never silently ignored.
class WiringReader {
 public:
  explicit WiringReader(std::string source) : source_(std::move(source)) {}

  Error wrong(const toml::node& node, const std::string& key, const std::string& what) const {
    const auto line = node.source().begin.line;
    return Error{ErrorCode::InvalidInput, source_ + (line ? ":" + std::to_string(line) : std::string()) + ": " + key + ": " + what};
  }

  using KeyReader = std::function<Status(const toml::node&, const std::string& key)>;

  Status readTable(const toml::node& node, const std::string& path, const std::map<std::string, KeyReader>& keys) const {
    const toml::table* table = node.as_table();
    if (table == nullptr) return fail(wrong(node, path, "must be a table"));
    for (const auto& [key, value] : *table) {
      const std::string name = (path.empty() ? "" : path + ".") + std::string(key.str());
      const auto reader = keys.find(std::string(key.str()));
      if (reader == keys.end()) return fail(wrong(value, name, "unknown key"));
      if (auto ok = reader->second(value, name); !ok) return ok;
    }
    return {};
  }

  KeyReader text(std::string& target) const {
    return [this, &target](const toml::node& node, const std::string& key) -> Status {
      const auto v = node.value<std::string>();
      if (!v || !node.is_string() || v->empty()) return fail(wrong(node, key, "expected a non-empty string"));
      target = *v;
      return {};
    };
  }

  KeyReader integer(std::function<void(int)> store, int min, int max) const {
    return [this, store = std::move(store), min, max](const toml::node& node, const std::string& key) -> Status {
      const auto v = node.value<std::int64_t>();
      if (!v || !node.is_integer()) return fail(wrong(node, key, "expected a whole number"));
      if (*v < min || *v > max)
        return fail(wrong(node, key, std::to_string(*v) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]"));
      store(static_cast<int>(*v));
      return {};
    };
  }

 private:
  std::string source_;
};

// What no single key shows: every head of the rig wired once, to a camera of its own, with a
// controller serial to find its projector by; no line used twice.
Status checkWiring(const StationWiring& wiring, const std::string& source) {
  auto wrong = [&](const std::string& what) { return fail(ErrorCode::InvalidInput, source + ": " + what); };
  std::set<std::string> cameras;
  for (std::size_t i = 0; i < wiring.heads.size(); ++i) {
    const HeadWiring& head = wiring.heads[i];
    const std::string where = "heads[" + std::to_string(i) + "] (" + head.headId + ")";
    const Head* rigHead = wiring.rig.findHead(head.headId);
    if (rigHead == nullptr) return wrong(where + ": rig " + wiring.rig.name + " has no head '" + head.headId + "'");
    if (rigHead->serial.empty())
      return wrong(where + ": the rig definition (" + wiring.rigFile.string() +
                   ") gives this head no serial, which is how its projector controller is found");
    if (!cameras.insert(head.camera).second) return wrong(where + ".camera: '" + head.camera + "' is wired to two heads");
    if (std::count_if(wiring.heads.begin(), wiring.heads.end(), [&](const HeadWiring& h) { return h.headId == head.headId; }) > 1)
      return wrong(where + ": head '" + head.headId + "' is wired twice");
  }
  for (const Head& head : wiring.rig.heads) {
    if (wiring.findHead(head.id) == nullptr) return wrong("heads: head '" + head.id + "' of rig " + wiring.rig.name + " is not wired");
  }
  std::map<std::string, std::string> lines;
  const StationLineNames& g = wiring.lines;
  std::vector<std::pair<std::string, std::string>> named = {
      {"lines.trigger", g.trigger},     {"lines.door_interlock", g.doorInterlock}, {"lines.emergency_stop", g.emergencyStop},
      {"lines.lamp_idle", g.lampIdle},  {"lines.lamp_capturing", g.lampCapturing}, {"lines.lamp_fault", g.lampFault}};
  for (const HeadWiring& head : wiring.heads)
    if (!head.strobe.empty()) named.emplace_back("heads (" + head.headId + ").strobe", head.strobe);
  for (const auto& [key, line] : named) {
    if (auto [it, inserted] = lines.emplace(line, key); !inserted)
      return wrong(key + ": line '" + line + "' is already " + it->second);
  }
  return {};
}

}  // namespace

const HeadWiring* StationWiring::findHead(std::string_view id) const {
  const auto it = std::ranges::find(heads, id, &HeadWiring::headId);
  return it == heads.end() ? nullptr : &*it;
}

Result<StationWiring> parseStationWiring(std::string_view text, const fs::path& source) {
  const std::string name = source.string();
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    return fail(ErrorCode::InvalidInput, name + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  const WiringReader reader(name);
  StationWiring wiring;
  std::string format, rigFile;
  int version = 0;
  const toml::node* headsNode = nullptr;
  StationLineNames& g = wiring.lines;
  const std::map<std::string, WiringReader::KeyReader> lineKeys = {
      {"chip", reader.text(g.chip)},
      {"trigger", reader.text(g.trigger)},
      {"trigger_pulse_us", reader.integer([&](int v) { wiring.triggerPulse = Microseconds(v); }, 1, 10'000)},
      {"door_interlock", reader.text(g.doorInterlock)},
      {"emergency_stop", reader.text(g.emergencyStop)},
      {"lamp_idle", reader.text(g.lampIdle)},
      {"lamp_capturing", reader.text(g.lampCapturing)},
      {"lamp_fault", reader.text(g.lampFault)}};
  const std::map<std::string, WiringReader::KeyReader> projectorKeys = {
      {"intensity_per_mille", reader.integer([&](int v) { wiring.projectorPerMille = v; }, 1, 1000)},
      {"strobe_delay_us", reader.integer([&](int v) { wiring.strobeDelayUs = v; }, 0, 10'000)}};
  const std::map<std::string, WiringReader::KeyReader> cameraKeys = {
      {"gain", reader.integer([&](int v) { wiring.cameraGain = v; }, 0, 1'000'000)}};
  const std::map<std::string, WiringReader::KeyReader> topKeys = {
      {"format", reader.text(format)},
      {"version", reader.integer([&](int v) { version = v; }, 0, 1'000'000)},
      {"rig", reader.text(rigFile)},
      {"lines", [&](const toml::node& n, const std::string& k) { return reader.readTable(n, k, lineKeys); }},
      {"projectors", [&](const toml::node& n, const std::string& k) { return reader.readTable(n, k, projectorKeys); }},
      {"cameras", [&](const toml::node& n, const std::string& k) { return reader.readTable(n, k, cameraKeys); }},
      {"heads", [&](const toml::node& n, const std::string&) { headsNode = &n; return Status{}; }}};
  if (auto ok = reader.readTable(root, "", topKeys); !ok) return fail(ok.error());
  if (!format.empty() && format != "scanstation-wiring")
    return fail(ErrorCode::InvalidInput, name + ": format: '" + format + "' is not a station wiring (\"scanstation-wiring\")");
  if (version != 1)
    return fail(version == 0 ? ErrorCode::InvalidInput : ErrorCode::Unsupported,
                name + ": version: " + (version == 0 ? "missing" : "version " + std::to_string(version) + " is unsupported (this build reads 1)"));
  if (rigFile.empty()) return fail(ErrorCode::InvalidInput, name + ": rig: missing (the rig definition's file)");
  if (g.chip.empty()) return fail(ErrorCode::InvalidInput, name + ": lines.chip: missing (the GPIO board's chip: name, label or path)");
  wiring.rigFile = fs::path(rigFile).is_absolute() ? fs::path(rigFile) : (source.parent_path() / rigFile).lexically_normal();
  auto rig = loadRigToml(wiring.rigFile);
  if (!rig) return fail(rig.error().context(name + ": rig"));
  wiring.rig = std::move(*rig);

  const toml::array* heads = headsNode != nullptr ? headsNode->as_array() : nullptr;
  if (heads == nullptr) return fail(ErrorCode::InvalidInput, name + ": heads: missing (one [[heads]] table per head of the rig)");
  for (std::size_t i = 0; i < heads->size(); ++i) {
    HeadWiring head;
    const std::string path = "heads[" + std::to_string(i) + "]";
    const std::map<std::string, WiringReader::KeyReader> headKeys = {
        {"id", reader.text(head.headId)}, {"camera", reader.text(head.camera)}, {"strobe", reader.text(head.strobe)}};
    if (auto ok = reader.readTable(*heads->get(i), path, headKeys); !ok) return fail(ok.error());
    if (head.headId.empty() || head.camera.empty())
      return fail(reader.wrong(*heads->get(i), path, std::string(head.headId.empty() ? "id" : "camera") + ": missing"));
    wiring.heads.push_back(std::move(head));
  }
  if (auto ok = checkWiring(wiring, name); !ok) return fail(ok.error());
  std::ranges::sort(wiring.heads, {}, [&](const HeadWiring& h) { return wiring.rig.findHead(h.headId) - wiring.rig.heads.data(); });
  for (const HeadWiring& head : wiring.heads)
    if (!head.strobe.empty()) g.strobes[head.headId] = head.strobe;
  return wiring;
}

Result<StationWiring> loadStationWiring(const fs::path& file) {
  auto text = readFile(file);
  if (!text) return fail(text.error().context("station wiring"));
  return parseStationWiring(*text, file);
}

}  // namespace scanstation
