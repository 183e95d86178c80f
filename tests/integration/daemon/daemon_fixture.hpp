#pragma once
// What every daemon test starts from: the recording synthesised at build time on the fast
// test rig (tests/integration/daemon/CMakeLists.txt), a temporary data folder, and helpers for
// the requests a kiosk makes.

#include <sqlite3.h>

#include <filesystem>
#include <memory>
#include <string>

// Before httplib: its <resolv.h> defines a macro _res, which breaks Eigen's headers after it.
#include "test_recording.hpp"
//
#include "daemon_process.hpp"
#include "openapi_schema.hpp"

namespace scanstation::test {

inline const std::filesystem::path kRecording = SCANSTATION_DAEMON_RECORDING;

struct StartedScanResponse {
  std::string id;
  std::string token;
};

class DaemonTest : public ::testing::Test {
 protected:
  std::filesystem::path dataFolder() const { return temp_.path() / "data"; }
  DaemonSettings settings(const std::string& rigQuery = "") const {
    DaemonSettings s;
    s.dataFolder = dataFolder();
    s.rigBackend = "sim:" + kRecording.string() + rigQuery;
    return s;
  }
  std::unique_ptr<DaemonProcess> start(const DaemonSettings& s) { return std::make_unique<DaemonProcess>(s); }

  // POST /api/v1/scans with consent; checks the 202 against the API document.
  static StartedScanResponse postScan(const DaemonProcess& daemon);
  // Rows of the scan in the store's tables (scans, sessions, garments), read straight from scans.db.
  std::size_t rowsOfScan(const std::string& id) const;
  // Entries under DATA/scans/ that are staging leftovers or temp files, anywhere below.
  std::vector<std::filesystem::path> halfWritten() const;

  TempFolder temp_;
};

// A daemon (started with daemonSettings()) with one customer scan, ready.
class DaemonWithAScan : public DaemonTest {
 protected:
  void SetUp() override;
  virtual DaemonSettings daemonSettings() const { return settings(); }
  httplib::Headers customer() const { return authorization(scan_.token); }

  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<EventStream> events_;
  StartedScanResponse scan_;
};

// A response's body as JSON (discarded, not thrown, where it is none; null without a response).
nlohmann::json parse(const httplib::Result& response);

}  // namespace scanstation::test
