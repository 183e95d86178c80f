#include "targets.hpp"

#include <stdlib.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scanstation/body/body_files.hpp"
#include "scanstation/body/level_of_detail.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/drivers/hardware/station_wiring.hpp"
#include "scanstation/drivers/usb/head_controller_protocol.hpp"
#include "scanstation/garment/garment_files.hpp"
#include "scanstation/garment/sketch_strokes.hpp"
#include "scanstation/io/cloud_ply.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/io/png_image.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/rig/rig_toml.hpp"
#include "scanstation/server/config.hpp"
#include "scanstation/simulators/simulated_rig.hpp"

namespace scanstation::fuzz {
namespace {

namespace fs = std::filesystem;

std::string_view text(Bytes input) { return {reinterpret_cast<const char*>(input.data()), input.size()}; }

// The harness itself cannot go on (no scratch folder): that is no finding, so say so and stop.
[[noreturn]] void harnessFailed(const std::string& what) {
  std::fprintf(stderr, "fuzz harness: %s\n", what.c_str());
  std::abort();
}

void writeOrStop(const fs::path& path, std::string_view bytes) {
  if (Status written = writeFile(path, std::as_bytes(std::span(bytes.data(), bytes.size()))); !written)
    harnessFailed(written.error().message);
}

// A folder of this process's own for the readers that take a folder, not bytes: under $TMPDIR if
// set, else on /dev/shm (writing an input there costs no disk I/O); removed when the process ends
// normally (scripts/fuzz.sh points TMPDIR at a folder it removes, for runs that end in a crash).
class ScratchFolder {
 public:
  ScratchFolder() {
    const char* tmp = std::getenv("TMPDIR");
    const fs::path base = tmp && *tmp                    ? fs::path(tmp)
                          : fs::is_directory("/dev/shm") ? fs::path("/dev/shm")
                                                         : fs::temp_directory_path();
    std::string pattern = (base / "scanstation-fuzz-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) harnessFailed("cannot create a scratch folder " + pattern);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  // A new subfolder holding `files` (name, content).
  fs::path folderWith(const std::string& name, const std::vector<std::pair<std::string, std::string>>& files) const {
    const fs::path folder = path_ / name;
    std::error_code error;
    fs::create_directory(folder, error);
    if (error) harnessFailed("cannot create " + folder.string() + ": " + error.message());
    for (const auto& [file, content] : files) writeOrStop(folder / file, content);
    return folder;
  }

 private:
  fs::path path_;
};

const ScratchFolder& scratch() {
  static const ScratchFolder folder;
  return folder;
}

// The smallest closed mesh, as the labelled PLY of `kind`: a valid companion for the documents.
std::string tetrahedronPly(std::string_view kind) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {0, 0, 100}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return body::labelledMeshToPly(mesh, std::vector<body::BodyPart>(4, body::BodyPart::Torso), kind);
}

// Minimal valid documents of a body folder, so that a reader gets as far as the file fuzzed.
constexpr std::string_view kSemanticJson =
    R"({"format": "scanstation-semantic-body", "version": 1, "levels": {"floor": 0, "crotch": 800, "neck": 1450,)"
    R"( "crown": 1700, "left_armpit": 1300, "right_armpit": 1300}})";
constexpr std::string_view kMeasurementsJson =
    R"({"format": "scanstation-measurements", "version": 1, "stature": {"value": 1700}, "girths": {}, "landmarks": {}})";

// `folder` with the input written as its `file`.
const fs::path& withInput(const fs::path& folder, std::string_view file, Bytes input) {
  writeOrStop(folder / file, text(input));
  return folder;
}

}  // namespace

bool feedSketch(Bytes input) { return garment::parseSketch(text(input)).has_value(); }

bool feedRecordingManifest(Bytes input) { return parseManifest(text(input), "manifest.json").has_value(); }

bool feedCloudPly(Bytes input) { return parseCloudPly(text(input), "cloud.ply").has_value(); }

bool feedObj(Bytes input) { return parseObj(text(input), "mesh.obj").has_value(); }

bool feedPng(Bytes input) { return decodePng(std::as_bytes(input), "frame.png").has_value(); }

bool feedRigToml(Bytes input) { return parseRigToml(text(input), "rig.toml").has_value(); }

bool feedStationWiring(Bytes input) {
  // Only the folder of the source is used: the rig files beside config/stations/.
  static const fs::path source = fs::path(SCANSTATION_SOURCE_DIR) / "config/stations/fuzz-input.toml";
  return parseStationWiring(text(input), source).has_value();
}

bool feedDaemonConfig(Bytes input) {
  return server::parseConfig(text(input), "/etc/scanstation/scanstation.toml").has_value();
}

bool feedHeadControllerReply(Bytes input) {
  // Each reply decoded as the driver takes it, then worded as its logs and events word it.
  const auto identity = head_protocol::decodeIdentity(input);
  if (identity) (void)describe(*identity);
  const auto status = head_protocol::decodeStatusReport(input);
  if (status) (void)faultText(status->faults);
  return identity || status;
}

bool feedLabelledMeshPly(Bytes input) {
  const bool body = body::parseLabelledMeshPly(text(input), "body.ply", "scanstation-body").has_value();
  const bool garment = body::parseLabelledMeshPly(text(input), "garment.ply", "scanstation-garment").has_value();
  return body || garment;
}

bool feedSemanticJson(Bytes input) {
  static const fs::path folder = scratch().folderWith(
      "semantic",
      {{"body.ply", tetrahedronPly("scanstation-body")}, {"measurements.json", std::string(kMeasurementsJson)}});
  return body::readSemanticBody(withInput(folder, "semantic.json", input)).has_value();
}

bool feedMeasurementsJson(Bytes input) {
  static const fs::path folder = scratch().folderWith("measurements", {{"body.ply", tetrahedronPly("scanstation-body")},
                                                                       {"semantic.json", std::string(kSemanticJson)}});
  return body::readSemanticBody(withInput(folder, "measurements.json", input)).has_value();
}

bool feedGarmentJson(Bytes input) {
  static const fs::path folder =
      scratch().folderWith("garment", {{"garment.ply", tetrahedronPly("scanstation-garment")}});
  withInput(folder, "garment.json", input);
  const bool garment = garment::readGarment(folder).has_value();
  const bool record = garment::readGarmentRecord(folder).has_value();
  return garment || record;
}

bool feedLevelOfDetail(Bytes input) { return body::parseLevelOfDetail(text(input), "body-lod.toml").has_value(); }

bool feedSimRigAddress(Bytes input) { return parseSimulatedRigAddress(text(input)).has_value(); }

std::span<const Target> targets() {
  static constexpr std::array<Target, 15> all{{
      {"sketch", feedSketch},
      {"recording_manifest", feedRecordingManifest},
      {"cloud_ply", feedCloudPly},
      {"obj", feedObj},
      {"png", feedPng},
      {"rig_toml", feedRigToml},
      {"station_wiring", feedStationWiring},
      {"daemon_config", feedDaemonConfig},
      {"head_controller_reply", feedHeadControllerReply},
      {"labelled_mesh_ply", feedLabelledMeshPly},
      {"semantic_json", feedSemanticJson},
      {"measurements_json", feedMeasurementsJson},
      {"garment_json", feedGarmentJson},
      {"level_of_detail", feedLevelOfDetail},
      {"sim_rig_address", feedSimRigAddress},
  }};
  return all;
}

}  // namespace scanstation::fuzz
