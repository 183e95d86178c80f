#include "scanstation/rig/rig_toml.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <toml++/toml.h>

#include "scanstation/common/files.hpp"

namespace scanstation {
namespace {

// validate() begins its messages with the place of the problem as a key path, the head's id
// repeated in parentheses for people: "heads[3] (left-low).position_mm: ...",
// "capture.schedule[2]: ...", "patterns.gray_bits: ...". Returns the deepest node of `root` on
// that path, so that the message can name a line too (nullptr where not even the first key is
// there). What is said of a head's camera or projector ("heads[0] (x).camera.exposure_us") is
// looked up in the model table the head names ([cameras.<name>].exposure_us).
const toml::node* nodeNamedBy(const toml::table& root, std::string_view message) {
  std::string_view path = message.substr(0, message.find(": "));
  const toml::node* node = &root;
  const toml::node* deepest = nullptr;
  std::string_view previousKey;
  while (!path.empty() && node != nullptr) {
    if (path.front() == '[') {
      const std::size_t close = path.find(']');
      std::size_t index = 0;
      if (close == std::string_view::npos ||
          std::from_chars(path.data() + 1, path.data() + close, index).ptr != path.data() + close)
        break;
      path.remove_prefix(close + 1);
      const toml::array* array = node->as_array();
      node = array != nullptr ? array->get(index) : nullptr;
    } else if (path.starts_with(" (")) {
      const std::size_t close = path.find(").");
      path = close == std::string_view::npos ? std::string_view{} : path.substr(close + 1);
      continue;
    } else {
      if (path.front() == '.') path.remove_prefix(1);
      const std::string_view key = path.substr(0, path.find_first_of(".[ "));
      if (key.empty()) break;
      path.remove_prefix(key.size());
      if (const auto model = node->value<std::string>(); model && (previousKey == "camera" || previousKey == "projector")) {
        const toml::node* models = root.get(previousKey == "camera" ? "cameras" : "projectors");
        node = models != nullptr && models->is_table() ? models->as_table()->get(*model) : nullptr;
      }
      const toml::table* table = node != nullptr ? node->as_table() : nullptr;
      node = table != nullptr ? table->get(key) : nullptr;
      previousKey = key;
    }
    if (node != nullptr) deepest = node;
  }
  return deepest;
}

// Reads one rig file; remembers its name so that every message can say where.
class RigTomlReader {
 public:
  explicit RigTomlReader(std::string source) : source_(std::move(source)) {}

  Result<RigDefinition> read(const toml::table& root);

 private:
  std::string source_;
  std::map<std::string, CameraSpec> cameras_;
  std::map<std::string, CameraModel> projectors_;

  // "file:line", or "file" where the node is unknown or has no line.
  std::string location(const toml::node* node) const {
    if (node == nullptr || node->source().begin.line == 0) return source_;
    return source_ + ":" + std::to_string(node->source().begin.line);
  }

  Error error(const toml::node* node, const std::string& path, const std::string& what) const {
    return Error{ErrorCode::InvalidInput, location(node) + ": " + path + ": " + what};
  }

  Status checkKeys(const toml::table& table, const std::string& path, const std::set<std::string>& allowed) const {
    for (auto&& [key, value] : table) {
      if (!allowed.contains(std::string(key.str())))
        return fail(error(&value, path.empty() ? std::string(key.str()) : path + "." + std::string(key.str()),
                          "unknown key"));
    }
    return {};
  }

  Result<const toml::table*> table(const toml::table& parent, const std::string& key, const std::string& path) const {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return fail(error(&parent, join(path, key), "missing table"));
    if (!node->is_table()) return fail(error(node, join(path, key), "must be a table"));
    return node->as_table();
  }

  Result<double> number(const toml::table& parent, const std::string& key, const std::string& path) const {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return fail(error(&parent, join(path, key), "missing value"));
    if (!node->is_number()) return fail(error(node, join(path, key), "must be a number"));
    // TOML spells inf and nan; no length, angle or rate of a rig may be either.
    const double v = *node->value<double>();
    if (!std::isfinite(v)) return fail(error(node, join(path, key), "must be a finite number"));
    return v;
  }

  Result<int> integer(const toml::table& parent, const std::string& key, const std::string& path) const {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return fail(error(&parent, join(path, key), "missing value"));
    if (!node->is_integer()) return fail(error(node, join(path, key), "must be a whole number"));
    const auto v = node->value<std::int64_t>().value();
    if (v < -1'000'000'000 || v > 1'000'000'000) return fail(error(node, join(path, key), "out of range"));
    return static_cast<int>(v);
  }

  Result<std::string> string(const toml::table& parent, const std::string& key, const std::string& path) const {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return fail(error(&parent, join(path, key), "missing value"));
    if (!node->is_string()) return fail(error(node, join(path, key), "must be a string"));
    return *node->value<std::string>();
  }

  template <std::size_t N>
  Result<std::array<double, N>> numbers(const toml::table& parent, const std::string& key, const std::string& path) const {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return fail(error(&parent, join(path, key), "missing value"));
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != N)
      return fail(error(node, join(path, key), "must be an array of " + std::to_string(N) + " numbers"));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      const toml::node& item = *array->get(i);
      if (!item.is_number()) return fail(error(&item, join(path, key), "must be an array of " + std::to_string(N) + " numbers"));
      out[i] = *item.value<double>();
      if (!std::isfinite(out[i])) return fail(error(&item, join(path, key), "must hold finite numbers"));
    }
    return out;
  }

  Result<Eigen::Vector3d> vector3(const toml::table& parent, const std::string& key, const std::string& path) const {
    auto v = numbers<3>(parent, key, path);
    if (!v) return fail(v.error());
    return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  }

  static std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

  Result<CameraModel> readModel(const toml::table& t, const std::string& path) const;
  Status readModels(const toml::table& root);
  Result<Head> readHead(const toml::table& t, const std::string& path) const;
  Result<std::vector<std::vector<std::string>>> readSchedule(const toml::table& root) const;
};

Result<CameraModel> RigTomlReader::readModel(const toml::table& t, const std::string& path) const {
  CameraModel m;
  auto width = integer(t, "width", path);
  if (!width) return fail(width.error());
  auto height = integer(t, "height", path);
  if (!height) return fail(height.error());
  m.width = *width;
  m.height = *height;
  for (auto [key, field] : {std::pair{"fx", &m.fx}, {"fy", &m.fy}, {"cx", &m.cx}, {"cy", &m.cy}}) {
    auto v = number(t, key, path);
    if (!v) return fail(v.error());
    *field = *v;
  }
  if (t.contains("distortion")) {
    auto d = numbers<5>(t, "distortion", path);
    if (!d) return fail(d.error());
    m.distortion = *d;
  }
  return m;
}

Status RigTomlReader::readModels(const toml::table& root) {
  auto cameras = table(root, "cameras", "");
  if (!cameras) return fail(cameras.error());
  for (auto&& [key, node] : **cameras) {
    const std::string path = "cameras." + std::string(key.str());
    if (!node.is_table()) return fail(error(&node, path, "must be a table"));
    const toml::table& t = *node.as_table();
    if (auto ok = checkKeys(t, path, {"width", "height", "fx", "fy", "cx", "cy", "distortion", "fps", "exposure_us"}); !ok)
      return ok;
    CameraSpec spec;
    auto model = readModel(t, path);
    if (!model) return fail(model.error());
    spec.model = *model;
    auto fps = number(t, "fps", path);
    if (!fps) return fail(fps.error());
    spec.fps = *fps;
    auto exposure = integer(t, "exposure_us", path);
    if (!exposure) return fail(exposure.error());
    spec.exposureUs = *exposure;
    cameras_.emplace(std::string(key.str()), spec);
  }
  auto projectors = table(root, "projectors", "");
  if (!projectors) return fail(projectors.error());
  for (auto&& [key, node] : **projectors) {
    const std::string path = "projectors." + std::string(key.str());
    if (!node.is_table()) return fail(error(&node, path, "must be a table"));
    const toml::table& t = *node.as_table();
    if (auto ok = checkKeys(t, path, {"width", "height", "fx", "fy", "cx", "cy", "distortion"}); !ok) return ok;
    auto model = readModel(t, path);
    if (!model) return fail(model.error());
    projectors_.emplace(std::string(key.str()), *model);
  }
  return {};
}

Result<Head> RigTomlReader::readHead(const toml::table& t, const std::string& path) const {
  if (auto ok = checkKeys(t, path, {"id", "serial", "camera", "projector", "position_mm", "look_at_mm",
                                    "projector_position_mm", "projector_converge_mm"});
      !ok)
    return fail(ok.error());
  Head head;
  auto id = string(t, "id", path);
  if (!id) return fail(id.error());
  head.id = *id;
  if (t.contains("serial")) {
    auto serial = string(t, "serial", path);
    if (!serial) return fail(serial.error());
    head.serial = *serial;
  }
  auto cameraName = string(t, "camera", path);
  if (!cameraName) return fail(cameraName.error());
  const auto camera = cameras_.find(*cameraName);
  if (camera == cameras_.end()) return fail(error(t.get("camera"), path + ".camera", "no camera model '" + *cameraName + "' in [cameras]"));
  head.camera = camera->second;
  auto projectorName = string(t, "projector", path);
  if (!projectorName) return fail(projectorName.error());
  const auto projector = projectors_.find(*projectorName);
  if (projector == projectors_.end())
    return fail(error(t.get("projector"), path + ".projector", "no projector model '" + *projectorName + "' in [projectors]"));
  head.projector.model = projector->second;

  auto position = vector3(t, "position_mm", path);
  if (!position) return fail(position.error());
  auto lookAt = vector3(t, "look_at_mm", path);
  if (!lookAt) return fail(lookAt.error());
  auto pose = Pose::lookAt(*position, *lookAt, Eigen::Vector3d::UnitY());
  if (!pose) return fail(error(t.get("look_at_mm"), path + ".look_at_mm", "must differ from position_mm and not be straight above or below it"));
  head.worldFromCamera = *pose;

  // The projector sits beside the camera and is toed in to meet the camera's optical axis at
  // the converge distance, as the heads are assembled.
  auto offset = vector3(t, "projector_position_mm", path);
  if (!offset) return fail(offset.error());
  auto converge = number(t, "projector_converge_mm", path);
  if (!converge) return fail(converge.error());
  if (!(*converge > 0)) return fail(error(t.get("projector_converge_mm"), path + ".projector_converge_mm", "must be positive"));
  auto projectorPose = Pose::lookAt(*offset, Eigen::Vector3d(0, 0, *converge), -Eigen::Vector3d::UnitY());
  if (!projectorPose) return fail(error(t.get("projector_position_mm"), path + ".projector_position_mm", "cannot aim the projector from there"));
  head.projector.cameraFromProjector = *projectorPose;
  return head;
}

Result<std::vector<std::vector<std::string>>> RigTomlReader::readSchedule(const toml::table& root) const {
  auto capture = table(root, "capture", "");
  if (!capture) return fail(capture.error());
  if (auto ok = checkKeys(**capture, "capture", {"schedule"}); !ok) return fail(ok.error());
  const toml::node* node = (*capture)->get("schedule");
  if (node == nullptr) return fail(error(*capture, "capture.schedule", "missing value"));
  const toml::array* groups = node->as_array();
  if (groups == nullptr) return fail(error(node, "capture.schedule", "must be an array of arrays of head ids"));
  std::vector<std::vector<std::string>> schedule;
  for (std::size_t g = 0; g < groups->size(); ++g) {
    const toml::node& groupNode = *groups->get(g);
    const std::string path = "capture.schedule[" + std::to_string(g) + "]";
    const toml::array* group = groupNode.as_array();
    if (group == nullptr) return fail(error(&groupNode, path, "must be an array of head ids"));
    auto& ids = schedule.emplace_back();
    for (const auto& item : *group) {
      if (!item.is_string()) return fail(error(&item, path, "head ids must be strings"));
      ids.push_back(*item.value<std::string>());
    }
  }
  return schedule;
}

Result<RigDefinition> RigTomlReader::read(const toml::table& root) {
  if (auto ok = checkKeys(root, "", {"format", "version", "name", "volume", "patterns", "cameras", "projectors", "heads", "capture"}); !ok)
    return fail(ok.error());
  if (root.contains("format")) {
    auto format = string(root, "format", "");
    if (!format) return fail(format.error());
    if (*format != "scanstation-rig") return fail(error(root.get("format"), "format", "must be \"scanstation-rig\""));
  }
  auto version = integer(root, "version", "");
  if (!version) return fail(version.error());
  if (*version != 1)
    return fail(Error{ErrorCode::Unsupported, error(root.get("version"), "version", "version " + std::to_string(*version) + " is not supported (this build reads 1)").message});

  RigDefinition rig;
  auto name = string(root, "name", "");
  if (!name) return fail(name.error());
  rig.name = *name;

  auto volume = table(root, "volume", "");
  if (!volume) return fail(volume.error());
  if (auto ok = checkKeys(**volume, "volume", {"radius_mm", "height_mm"}); !ok) return fail(ok.error());
  auto radius = number(**volume, "radius_mm", "volume");
  if (!radius) return fail(radius.error());
  auto height = number(**volume, "height_mm", "volume");
  if (!height) return fail(height.error());
  rig.volume = {*radius, *height};

  auto patterns = table(root, "patterns", "");
  if (!patterns) return fail(patterns.error());
  if (auto ok = checkKeys(**patterns, "patterns", {"gray_bits", "phase_steps", "phase_period_px"}); !ok) return fail(ok.error());
  auto bits = integer(**patterns, "gray_bits", "patterns");
  if (!bits) return fail(bits.error());
  auto steps = integer(**patterns, "phase_steps", "patterns");
  if (!steps) return fail(steps.error());
  auto period = number(**patterns, "phase_period_px", "patterns");
  if (!period) return fail(period.error());
  rig.patterns = {*bits, *steps, *period};

  if (auto ok = readModels(root); !ok) return fail(ok.error());

  const toml::node* headsNode = root.get("heads");
  if (headsNode == nullptr) return fail(error(&root, "heads", "missing: the rig needs [[heads]] entries"));
  const toml::array* heads = headsNode->as_array();
  if (heads == nullptr) return fail(error(headsNode, "heads", "must be an array of tables ([[heads]])"));
  for (std::size_t i = 0; i < heads->size(); ++i) {
    const toml::node& node = *heads->get(i);
    const std::string path = "heads[" + std::to_string(i) + "]";
    if (!node.is_table()) return fail(error(&node, path, "must be a table"));
    auto head = readHead(*node.as_table(), path);
    if (!head) return fail(head.error());
    rig.heads.push_back(std::move(*head));
  }

  auto schedule = readSchedule(root);
  if (!schedule) return fail(schedule.error());
  rig.schedule = std::move(*schedule);

  if (auto ok = validate(rig); !ok) return fail(ok.error().context(location(nodeNamedBy(root, ok.error().message))));
  return rig;
}

}  // namespace

Result<RigDefinition> parseRigToml(std::string_view text, std::string_view source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return fail(ErrorCode::InvalidInput, std::string(source) + ":" + std::to_string(e.source().begin.line) + ": " +
                                             std::string(e.description()));
  }
  return RigTomlReader(std::string(source)).read(root);
}

Result<RigDefinition> loadRigToml(const std::filesystem::path& path) {
  auto text = readFile(path);
  if (!text) return fail(text.error());
  return parseRigToml(*text, path.string());
}

}  // namespace scanstation
