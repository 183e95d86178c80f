#pragma once
// What a rig is: its heads (each a camera and a projector), where they stand, which of them
// fire together, and what they project. Loaded from config/rigs/*.toml, embedded in every
// recording as JSON. Millimetres, world frame of DESIGN.md (+Y up, floor at Y = 0).

#include <optional>
#include <string>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/rig/camera_model.hpp"
#include "scanstation/rig/patterns.hpp"

namespace scanstation {

struct CameraSpec {
  CameraModel model;
  double fps = 60;
  int exposureUs = 8000;
};

struct ProjectorSpec {
  CameraModel model;
  Pose cameraFromProjector;  // the projector's pose in its head's camera frame
};

struct Head {
  std::string id;
  std::string serial;  // the controller's serial; empty where the rig does not pin one
  Pose worldFromCamera;
  CameraSpec camera;
  ProjectorSpec projector;

  Pose worldFromProjector() const { return worldFromCamera * projector.cameraFromProjector; }
};

// The cylinder, standing on the floor, that the heads must see into.
struct ScanVolume {
  double radiusMm = 600;
  double heightMm = 2000;
};

struct RigDefinition {
  std::string name;
  ScanVolume volume;
  PatternSet patterns;
  std::vector<Head> heads;
  // Groups of head ids that capture at the same time, in firing order.
  std::vector<std::vector<std::string>> schedule;

  const Head* findHead(std::string_view id) const;
  // Every frame of every group, back to back, each group at the pace of its slowest camera.
  double captureDurationSeconds() const;
  double groupDurationSeconds(std::size_t group) const;
  // Index into `schedule` of the group a head fires in (nullopt for a head in no group).
  std::optional<std::size_t> groupOf(std::string_view headId) const;
};

// Checks everything a loader cannot see key by key: ids, the schedule, that each head sees
// the scan volume, that the pattern set suits the projectors. The message names the place
// as a key path ("heads[3] (left-low).camera: ...").
Status validate(const RigDefinition& rig);

}  // namespace scanstation
