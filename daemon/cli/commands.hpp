#pragma once
// The subcommands of `scanstation`. Each returns the process exit code and prints its own
// one-line error ("scanstation <command>: <what is wrong>") to stderr.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace scanstation::cli {

struct SynthArguments {
  std::filesystem::path body;
  std::filesystem::path rig;
  std::filesystem::path out;
  std::uint64_t seed = 1;
  std::optional<double> noise;
  std::vector<std::string> dropHeads;
  bool darkBand = false;
  unsigned threads = 0;
};
int runSynth(const SynthArguments& args);

struct CaptureArguments {
  std::string rig;  // an address: sim:RECORDING[?faults] or hardware:STATION_WIRING
  std::filesystem::path out;
  int frameTimeoutMs = 500;
};
int runCapture(const CaptureArguments& args);

struct DevicesArguments {
  std::filesystem::path wiring;  // a station wiring (config/stations/*.toml)
};
int runDevices(const DevicesArguments& args);

struct SelftestArguments {
  std::filesystem::path wiring;
  int frameTimeoutMs = 500;
};
int runSelftest(const SelftestArguments& args);

struct ProcessArguments {
  std::filesystem::path recording;
  std::filesystem::path out;
};
int runProcess(const ProcessArguments& args);

struct InspectArguments {
  std::filesystem::path path;  // a recording folder or a rig definition (.toml)
};
int runInspect(const InspectArguments& args);

struct BodyArguments {
  std::filesystem::path input;  // cloud.ply from `process`, or a mesh (OBJ) with fromMesh
  std::filesystem::path out;
  bool fromMesh = false;
  std::optional<std::filesystem::path> lodFile;
  std::optional<float> spacing;
  std::optional<float> maxDeviation;
  std::vector<std::string> sectors;     // PART=DEGREES
  std::vector<std::string> tolerances;  // PART=TAU
  unsigned threads = 0;
};
int runBody(const BodyArguments& args);

struct GarmentsArguments {
  std::optional<std::filesystem::path> body;  // a body folder: the edges' defaults and ranges on it
};
int runGarments(const GarmentsArguments& args);

struct DressArguments {
  std::filesystem::path body;  // a body folder from `body`
  std::string garment;
  std::vector<std::string> parameters;  // NAME=VALUE
  std::vector<std::string> strokes;     // EDGE=X,Y:X,Y...
  std::optional<std::filesystem::path> layerOver;
  std::filesystem::path out;
};
int runDress(const DressArguments& args);

struct SketchArguments {
  std::filesystem::path body;
  std::optional<std::filesystem::path> strokes;  // a strokes document, or
  std::optional<std::filesystem::path> edit;     // a sketched garment's folder, with
  std::vector<std::string> moves;                // CURVE:INDEX=X,Y
  std::optional<float> tension;
  int density = 2;
  std::optional<std::filesystem::path> layerOver;
  std::filesystem::path out;
};
int runSketch(const SketchArguments& args);

// "scanstation <command>: <message>" on stderr; returns the exit code for failures.
int reportError(std::string_view command, std::string_view message);

}  // namespace scanstation::cli
