#pragma once
// Cleaning one head's organised cloud, where neighbours cost nothing: the platform, what lies
// outside the scan volume, flying pixels at depth discontinuities, points seen at grazing
// angles; and normals from the grid, oriented towards the head (out of the body).

#include <string>
#include <vector>

#include "scanstation/fusion/floor.hpp"
#include "scanstation/rig/rig_definition.hpp"
#include "scanstation/scan/triangulate.hpp"

namespace scanstation {

struct CleaningOptions {
  float floorMarginMm = 10;      // points less than this above the floor plane are platform
  float platformBandMm = 25;     // ... and so are points below this that face up:
  float platformNormalCosine = 0.5f;
  // Neighbours farther apart than this many pixel footprints are not connected. On a surface
  // turned theta from the view they lie footprint / cos(theta) apart, so this also ends the
  // surface at about 66 degrees, where depth noise grows fast.
  float edgeFactor = 2.5f;
  int minConnected = 4;          // of the 4 grid neighbours, a point must be connected to this many
  float minViewCosine = 0.4f;    // normal vs view direction: below it (beyond ~66 deg) the point is dropped
};

// A cleaned point with what fusion needs to weigh it.
struct Surfel {
  Eigen::Vector3f position;
  Eigen::Vector3f normal;
  float confidence;
  float weight;  // confidence x view cosine
  std::uint8_t head;
};

struct HeadCleaningReport {
  std::size_t triangulated = 0;
  std::size_t floor = 0;
  std::size_t outsideVolume = 0;
  std::size_t flying = 0;
  std::size_t grazing = 0;
  std::size_t kept = 0;
};

// Appends the head's surviving points to `out`, tagged with `headIndex`.
HeadCleaningReport cleanHead(const OrganisedCloud& cloud, std::uint8_t headIndex, const Plane& floor,
                             const ScanVolume& volume, float focalLengthPx, const CleaningOptions& options,
                             std::vector<Surfel>& out);

}  // namespace scanstation
