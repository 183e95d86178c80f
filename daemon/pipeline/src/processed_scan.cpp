#include "scanstation/pipeline/processed_scan.hpp"

#include "scanstation/common/files.hpp"
#include "scanstation/io/cloud_ply.hpp"

namespace scanstation {

Status writeProcessedScan(const ProcessedScan& scan, const std::filesystem::path& dir) {
  auto out = StagingDirectory::create(dir);
  if (!out) return fail(out.error());
  if (auto ok = writeCloudPly(out->path() / "cloud.ply", scan.cloud); !ok) return ok;
  if (auto ok = writeFileAtomically(out->path() / "report.json", scanReportToJson(scan.report)); !ok)
    return ok;
  return out->commit();
}

}  // namespace scanstation
