#include <cstdio>
#include <mutex>

#include "scanstation/io/png_image.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/io/sha256.hpp"

namespace scanstation {
namespace fs = std::filesystem;
namespace {

Error finishedError(const fs::path& folder) {
  return Error{ErrorCode::InvalidState, folder.string() + ": the recording is already finished"};
}

}  // namespace

struct RecordingWriter::State {
  StagingDirectory staging;
  RecordingManifest manifest;
  std::vector<PatternFrame> patterns;
  // Per head of the rig: its frames by pattern index, std::nullopt until written.
  std::vector<std::vector<std::optional<FrameRecord>>> frames;
  // Per head and pattern index: an addFrame has taken the slot (it may still be writing), so
  // that a second frame for it is refused before it can overwrite the first one's file.
  std::vector<std::vector<bool>> claimed;
  bool finished = false;
  std::mutex mutex;
};

RecordingWriter::RecordingWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}
RecordingWriter::RecordingWriter(RecordingWriter&&) noexcept = default;
RecordingWriter::~RecordingWriter() = default;

Result<RecordingWriter> RecordingWriter::create(const fs::path& folder, const RigDefinition& rig, std::string createdBy) {
  if (auto ok = validate(rig); !ok) return fail(ok.error().context("rig"));
  auto staging = StagingDirectory::create(folder);
  if (!staging) return fail(staging.error());
  for (const auto& head : rig.heads) {
    std::error_code ec;
    if (!fs::create_directory(staging->path() / head.id, ec))
      return fail(ErrorCode::Io, (staging->path() / head.id).string() + ": cannot create: " + ec.message());
  }
  auto state = std::unique_ptr<State>(new State{std::move(*staging), {}, rig.patterns.frames(), {}, {}, false, {}});
  state->manifest.createdBy = std::move(createdBy);
  state->manifest.rig = rig;
  state->frames.assign(rig.heads.size(), std::vector<std::optional<FrameRecord>>(state->patterns.size()));
  state->claimed.assign(rig.heads.size(), std::vector<bool>(state->patterns.size(), false));
  return RecordingWriter(std::move(state));
}

Status RecordingWriter::addFrame(const FrameInfo& info, const GrayImage& image) {
  const RigDefinition& rig = state_->manifest.rig;
  const auto headIt = std::ranges::find(rig.heads, info.headId, &Head::id);
  if (headIt == rig.heads.end()) return fail(ErrorCode::InvalidInput, "head '" + info.headId + "' is not in the rig");
  const std::size_t headIndex = std::size_t(headIt - rig.heads.begin());
  if (info.index >= state_->patterns.size())
    return fail(ErrorCode::InvalidInput, info.headId + ": frame index " + std::to_string(info.index) + " is past the pattern set");
  if (image.width != headIt->camera.model.width || image.height != headIt->camera.model.height)
    return fail(ErrorCode::InvalidInput, info.headId + ": frame is " + std::to_string(image.width) + "x" +
                                             std::to_string(image.height) + ", the camera is " +
                                             std::to_string(headIt->camera.model.width) + "x" +
                                             std::to_string(headIt->camera.model.height));
  const PatternFrame& pattern = state_->patterns[info.index];
  char name[64];
  std::snprintf(name, sizeof name, "%02zu-%s.png", info.index, pattern.name().c_str());
  const std::string file = info.headId + "/" + name;
  {
    std::lock_guard lock(state_->mutex);
    if (state_->finished) return fail(finishedError(state_->staging.finalPath()));
    if (state_->claimed[headIndex][info.index]) return fail(ErrorCode::InvalidInput, file + ": written twice");
    state_->claimed[headIndex][info.index] = true;
  }

  // Encoding, hashing and writing run outside the lock: they are what several threads share.
  auto record = [&]() -> Result<FrameRecord> {
    auto png = encodePng(image);
    if (!png) return fail(png.error().context(file));
    if (auto ok = writeFile(state_->staging.path() / file, *png); !ok) return fail(ok.error());
    return FrameRecord{file, pattern, info.exposureUs, info.timestampUs, png->size(), sha256Hex(*png)};
  }();

  std::lock_guard lock(state_->mutex);
  if (!record) {
    state_->claimed[headIndex][info.index] = false;  // the frame may be given again
    return fail(record.error());
  }
  state_->frames[headIndex][info.index] = std::move(*record);
  return {};
}

void RecordingWriter::addEvent(RecordedEvent event) {
  std::lock_guard lock(state_->mutex);
  state_->manifest.events.push_back(std::move(event));
}

void RecordingWriter::setGroundTruth(GroundTruth truth) {
  std::lock_guard lock(state_->mutex);
  state_->manifest.groundTruth = std::move(truth);
}

Status RecordingWriter::finish() {
  std::lock_guard lock(state_->mutex);
  if (state_->finished) return fail(finishedError(state_->staging.finalPath()));
  RecordingManifest& manifest = state_->manifest;
  manifest.heads.clear();
  for (std::size_t h = 0; h < manifest.rig.heads.size(); ++h) {
    const Head& head = manifest.rig.heads[h];
    const auto& slots = state_->frames[h];
    const auto written = std::ranges::count_if(slots, [](const auto& s) { return s.has_value(); });
    if (written == 0) {  // the head delivered nothing: it dropped out, and leaves no folder
      std::error_code ec;
      fs::remove(state_->staging.path() / head.id, ec);
      continue;
    }
    if (written != std::ssize(slots)) {
      const auto missing = std::ranges::find_if(slots, [](const auto& s) { return !s.has_value(); }) - slots.begin();
      return fail(ErrorCode::InvalidInput, head.id + ": has " + std::to_string(written) + " of " +
                                               std::to_string(slots.size()) + " frames (first missing: " +
                                               state_->patterns[std::size_t(missing)].name() + ")");
    }
    HeadRecording& out = manifest.heads.emplace_back();
    out.headId = head.id;
    out.serial = head.serial;
    out.width = head.camera.model.width;
    out.height = head.camera.model.height;
    for (const auto& slot : slots) out.frames.push_back(*slot);
  }
  std::ranges::stable_sort(manifest.events, {}, &RecordedEvent::timestampUs);
  if (auto ok = writeFileAtomically(state_->staging.path() / "manifest.json", manifestToJsonText(manifest)); !ok) return ok;
  if (auto ok = state_->staging.commit(); !ok) return ok;
  state_->finished = true;
  return {};
}

}  // namespace scanstation
