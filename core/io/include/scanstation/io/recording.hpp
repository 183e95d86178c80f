#pragma once
// A recording is a folder: manifest.json plus one PNG per frame, <head id>/<NN>-<pattern>.png.
//
// manifest.json (version 1):
//   format        "scanstation-recording"
//   version       1
//   created_by    the program that wrote it
//   rig           the rig definition (rig_json.hpp), with its pattern set
//   heads[]       per head that delivered frames: id, serial, width, height and frames[] in
//                 the pattern set's order: file, pattern, exposure_us, timestamp_us (from the
//                 start of the scan), bytes, sha256
//   events[]      what happened during the capture: timestamp_us, kind, head (may be ""), message
//   ground_truth  optional: the mesh the scan was synthesised from (mesh, sha256)
// A head of the rig that has no entry in heads[] delivered nothing (it dropped out).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/common/gray_image.hpp"
#include "scanstation/rig/rig_definition.hpp"

namespace scanstation {

inline constexpr int kRecordingVersion = 1;

struct FrameRecord {
  std::string file;  // relative to the recording's folder
  PatternFrame pattern;
  int exposureUs = 0;
  std::int64_t timestampUs = 0;
  std::uint64_t bytes = 0;
  std::string sha256;
};

struct HeadRecording {
  std::string headId;
  std::string serial;
  int width = 0;
  int height = 0;
  std::vector<FrameRecord> frames;
};

struct RecordedEvent {
  std::int64_t timestampUs = 0;
  std::string kind;    // "interlock-open", "head-disconnected", ...
  std::string headId;  // empty when the event is not about one head
  std::string message;
};

struct GroundTruth {
  std::string mesh;  // the source mesh's file name
  std::string sha256;
};

struct RecordingManifest {
  std::string createdBy;
  RigDefinition rig;
  std::vector<HeadRecording> heads;
  std::vector<RecordedEvent> events;
  std::optional<GroundTruth> groundTruth;

  const HeadRecording* findHead(std::string_view id) const;
};

// Fills a new recording folder. Frames may be added from several threads at once and in any
// order; the folder appears under its final name only when finish() succeeds, and an
// unfinished writer leaves nothing behind.
class RecordingWriter {
 public:
  static Result<RecordingWriter> create(const std::filesystem::path& folder, const RigDefinition& rig,
                                        std::string createdBy);
  RecordingWriter(RecordingWriter&&) noexcept;
  ~RecordingWriter();

  struct FrameInfo {
    std::string headId;
    std::size_t index = 0;  // position in the rig's pattern set
    int exposureUs = 0;
    std::int64_t timestampUs = 0;
  };
  // Encodes and writes one frame. Thread-safe.
  Status addFrame(const FrameInfo& info, const GrayImage& image);
  void addEvent(RecordedEvent event);
  void setGroundTruth(GroundTruth truth);
  // Checks that each head that has frames has all of them, writes the manifest, publishes.
  Status finish();

 private:
  struct State;
  explicit RecordingWriter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// A recording opened for reading: the manifest is parsed and checked against its rig, and
// every frame file is known to exist with its recorded size. Frames are checked again
// (size, checksum, dimensions) each time one is loaded.
class Recording {
 public:
  static Result<Recording> open(const std::filesystem::path& folder);

  const RecordingManifest& manifest() const { return manifest_; }
  const std::filesystem::path& folder() const { return folder_; }
  Result<GrayImage> loadFrame(const HeadRecording& head, std::size_t index) const;
  // Loads every frame once; the first failure is returned.
  Status verify() const;

 private:
  Recording(std::filesystem::path folder, RecordingManifest manifest)
      : folder_(std::move(folder)), manifest_(std::move(manifest)) {}
  std::filesystem::path folder_;
  RecordingManifest manifest_;
};

// The manifest's JSON text, and its parser with every check that needs no frame file.
std::string manifestToJsonText(const RecordingManifest& manifest);
Result<RecordingManifest> parseManifest(std::string_view text, std::string_view source);

}  // namespace scanstation
