#pragma once
// The processing stage's output folder: cloud.ply (binary PLY: x y z nx ny nz confidence head)
// and report.json, as `scanstation process` writes it and `scanstation body` reads it.

#include <filesystem>

#include "scanstation/fusion/scan_processor.hpp"

namespace scanstation {

// DIR appears complete or not at all; it must not exist yet.
Status writeProcessedScan(const ProcessedScan& scan, const std::filesystem::path& dir);

}  // namespace scanstation
