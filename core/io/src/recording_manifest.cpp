#include <nlohmann/json.hpp>

#include "scanstation/common/json_fields.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/rig/rig_json.hpp"

namespace scanstation {
namespace {

using nlohmann::json;

constexpr std::string_view kFormat = "scanstation-recording";

bool isSha256Hex(const std::string& s) {
  return s.size() == 64 &&
         std::ranges::all_of(s, [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

// A frame file must stay inside the recording's folder.
bool isSafeRelativePath(const std::string& file) {
  const std::filesystem::path p(file);
  if (file.empty() || p.is_absolute()) return false;
  return std::ranges::none_of(p, [](const std::filesystem::path& part) { return part == ".." || part == "."; });
}

Error invalid(const std::string& path, const std::string& what) {
  return Error{ErrorCode::InvalidInput, path + ": " + what};
}

Result<FrameRecord> frameFromJson(const JsonFields& f, const PatternFrame& expected) {
  FrameRecord frame;
  auto file = f.string("file");
  if (!file) return fail(file.error());
  if (!isSafeRelativePath(*file))
    return fail(invalid(f.pathOf("file"), "'" + *file + "' is not a relative path inside the recording"));
  frame.file = *file;
  auto pattern = f.string("pattern");
  if (!pattern) return fail(pattern.error());
  if (*pattern != expected.name())
    return fail(invalid(f.pathOf("pattern"),
                        "is '" + *pattern + "' but the rig's pattern set has '" + expected.name() + "' here"));
  frame.pattern = expected;
  auto exposure = f.integer("exposure_us", 1, 10'000'000);
  if (!exposure) return fail(exposure.error());
  frame.exposureUs = int(*exposure);
  auto timestamp = f.integer("timestamp_us", 0, INT64_MAX);
  if (!timestamp) return fail(timestamp.error());
  frame.timestampUs = *timestamp;
  auto bytes = f.integer("bytes", 1, INT64_MAX);
  if (!bytes) return fail(bytes.error());
  frame.bytes = std::uint64_t(*bytes);
  auto sha = f.string("sha256");
  if (!sha) return fail(sha.error());
  if (!isSha256Hex(*sha)) return fail(invalid(f.pathOf("sha256"), "must be 64 lower-case hex digits"));
  frame.sha256 = *sha;
  return frame;
}

Result<HeadRecording> headFromJson(const JsonFields& f, const RigDefinition& rig) {
  HeadRecording head;
  auto id = f.string("id");
  if (!id) return fail(id.error());
  const Head* rigHead = rig.findHead(*id);
  if (rigHead == nullptr) return fail(invalid(f.pathOf("id"), "head '" + *id + "' is not in the rig"));
  head.headId = *id;
  auto serial = f.string("serial");
  if (!serial) return fail(serial.error());
  head.serial = *serial;
  auto width = f.integer("width", 1, 16384);
  if (!width) return fail(width.error());
  auto height = f.integer("height", 1, 16384);
  if (!height) return fail(height.error());
  head.width = int(*width);
  head.height = int(*height);
  if (head.width != rigHead->camera.model.width || head.height != rigHead->camera.model.height)
    return fail(invalid(f.path(), std::to_string(head.width) + "x" + std::to_string(head.height) +
                                      " frames, but the rig's camera is " +
                                      std::to_string(rigHead->camera.model.width) + "x" +
                                      std::to_string(rigHead->camera.model.height)));
  auto frames = f.array("frames");
  if (!frames) return fail(frames.error());
  const auto expected = rig.patterns.frames();
  if (frames->size() != expected.size())
    return fail(invalid(f.pathOf("frames"), "has " + std::to_string(frames->size()) + " frames, the pattern set " +
                                                std::to_string(expected.size())));
  for (std::size_t i = 0; i < frames->size(); ++i) {
    auto fields = JsonFields::of(*(*frames)[i], f.pathOf("frames") + "[" + std::to_string(i) + "]");
    if (!fields) return fail(fields.error());
    auto frame = frameFromJson(*fields, expected[i]);
    if (!frame) return fail(frame.error());
    if (i > 0 && frame->timestampUs < head.frames.back().timestampUs)
      return fail(invalid(fields->pathOf("timestamp_us"), "goes back in time"));
    head.frames.push_back(std::move(*frame));
  }
  return head;
}

Result<RecordedEvent> eventFromJson(const JsonFields& f) {
  RecordedEvent event;
  auto t = f.integer("timestamp_us", 0, INT64_MAX);
  if (!t) return fail(t.error());
  event.timestampUs = *t;
  for (auto [key, field] : {std::pair{"kind", &event.kind}, {"head", &event.headId}, {"message", &event.message}}) {
    auto v = f.string(key);
    if (!v) return fail(v.error());
    *field = *v;
  }
  return event;
}

Result<RecordingManifest> manifestFromJson(const json& root) {
  auto f = JsonFields::of(root, "");
  if (!f) return fail(f.error());
  auto format = f->string("format");
  if (!format) return fail(format.error());
  if (*format != kFormat)
    return fail(invalid("format", "is '" + *format + "', expected '" + std::string(kFormat) + "'"));
  auto version = f->integer("version", INT64_MIN, INT64_MAX);
  if (!version) return fail(version.error());
  if (*version != kRecordingVersion)
    return fail(ErrorCode::Unsupported, "version: " + std::to_string(*version) +
                                            " is not supported (this build reads " + std::to_string(kRecordingVersion) +
                                            ")");
  RecordingManifest manifest;
  auto createdBy = f->string("created_by");
  if (!createdBy) return fail(createdBy.error());
  manifest.createdBy = *createdBy;
  if (!f->has("rig")) return fail(invalid("rig", "missing"));
  auto rig = rigFromJson(root["rig"], "rig");
  if (!rig) return fail(rig.error());
  manifest.rig = std::move(*rig);

  auto heads = f->array("heads");
  if (!heads) return fail(heads.error());
  for (std::size_t i = 0; i < heads->size(); ++i) {
    auto fields = JsonFields::of(*(*heads)[i], "heads[" + std::to_string(i) + "]");
    if (!fields) return fail(fields.error());
    auto head = headFromJson(*fields, manifest.rig);
    if (!head) return fail(head.error());
    if (manifest.findHead(head->headId) != nullptr)
      return fail(invalid(fields->pathOf("id"), "head '" + head->headId + "' appears twice"));
    manifest.heads.push_back(std::move(*head));
  }
  auto events = f->array("events");
  if (!events) return fail(events.error());
  for (std::size_t i = 0; i < events->size(); ++i) {
    auto fields = JsonFields::of(*(*events)[i], "events[" + std::to_string(i) + "]");
    if (!fields) return fail(fields.error());
    auto event = eventFromJson(*fields);
    if (!event) return fail(event.error());
    manifest.events.push_back(std::move(*event));
  }
  if (f->has("ground_truth")) {
    auto truth = f->object("ground_truth");
    if (!truth) return fail(truth.error());
    auto mesh = truth->string("mesh");
    if (!mesh) return fail(mesh.error());
    auto sha = truth->string("sha256");
    if (!sha) return fail(sha.error());
    if (!isSha256Hex(*sha)) return fail(invalid("ground_truth.sha256", "must be 64 lower-case hex digits"));
    manifest.groundTruth = GroundTruth{*mesh, *sha};
  }
  return manifest;
}

}  // namespace

const HeadRecording* RecordingManifest::findHead(std::string_view id) const {
  const auto it = std::ranges::find(heads, id, &HeadRecording::headId);
  return it == heads.end() ? nullptr : &*it;
}

std::string manifestToJsonText(const RecordingManifest& manifest) {
  json heads = json::array();
  for (const auto& head : manifest.heads) {
    json frames = json::array();
    for (const auto& frame : head.frames) {
      frames.push_back({{"file", frame.file},
                        {"pattern", frame.pattern.name()},
                        {"exposure_us", frame.exposureUs},
                        {"timestamp_us", frame.timestampUs},
                        {"bytes", frame.bytes},
                        {"sha256", frame.sha256}});
    }
    heads.push_back({{"id", head.headId},
                     {"serial", head.serial},
                     {"width", head.width},
                     {"height", head.height},
                     {"frames", std::move(frames)}});
  }
  json events = json::array();
  for (const auto& e : manifest.events)
    events.push_back({{"timestamp_us", e.timestampUs}, {"kind", e.kind}, {"head", e.headId}, {"message", e.message}});
  json root = {{"format", kFormat},
               {"version", kRecordingVersion},
               {"created_by", manifest.createdBy},
               {"rig", rigToJson(manifest.rig)},
               {"heads", std::move(heads)},
               {"events", std::move(events)}};
  if (manifest.groundTruth)
    root["ground_truth"] = {{"mesh", manifest.groundTruth->mesh}, {"sha256", manifest.groundTruth->sha256}};
  return root.dump(1) + "\n";
}

Result<RecordingManifest> parseManifest(std::string_view text, std::string_view source) {
  // Said plainly: an empty manifest is what an interrupted copy or a full disk leaves.
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
    return fail(ErrorCode::InvalidInput, std::string(source) + ": malformed JSON: the file is empty");
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    return fail(ErrorCode::InvalidInput,
                std::string(source) + ": malformed JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  } catch (const json::exception& e) {
    // Not every failure of json::parse is a parse_error: a number beyond a double ("1e999") is
    // out_of_range (fuzz/regressions/recording_manifest).
    return fail(ErrorCode::InvalidInput, std::string(source) + ": malformed JSON: " + e.what());
  }
  auto manifest = manifestFromJson(root);
  if (!manifest) return fail(manifest.error().context(source));
  return manifest;
}

}  // namespace scanstation
