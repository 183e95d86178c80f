#pragma once
// Every parser of outside input as "feed these bytes to it": what each fuzzer in fuzz/ calls, and
// what the regression test (tests/unit/fuzz_regressions) replays the seed corpora and the crash
// inputs through, so that both exercise exactly the same code.
//
// A feed function returns whether the parser accepted the bytes. A refusal is a normal outcome;
// what fuzzing looks for is a crash, a sanitizer report, a hang or an exception escaping the
// parser, so nothing here catches exceptions.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace scanstation::fuzz {

using Bytes = std::span<const std::uint8_t>;

// The strokes document of a sketch from the touch screen (garment::parseSketch).
bool feedSketch(Bytes input);
// A recording's manifest.json (parseManifest), with the rig definition it embeds.
bool feedRecordingManifest(Bytes input);
// A point cloud in PLY, ascii or binary (parseCloudPly).
bool feedCloudPly(Bytes input);
// A Wavefront OBJ mesh (parseObj).
bool feedObj(Bytes input);
// A recorded frame (decodePng).
bool feedPng(Bytes input);
// A rig definition, config/rigs/*.toml (parseRigToml).
bool feedRigToml(Bytes input);
// A station's wiring, config/stations/*.toml (parseStationWiring); its `rig` names the rig files
// of config/rigs/ as the shipped wirings do ("../rigs/tc2-12-test.toml").
bool feedStationWiring(Bytes input);
// scanstationd's config, config/scanstation.toml (server::parseConfig).
bool feedDaemonConfig(Bytes input);
// A head controller's replies over USB: the identity and the status report (head_protocol).
bool feedHeadControllerReply(Bytes input);
// A body's or a garment's labelled mesh, body.ply / garment.ply (body::parseLabelledMeshPly).
bool feedLabelledMeshPly(Bytes input);
// A body folder's semantic.json, read back beside a valid body.ply and measurements.json
// (body::readSemanticBody).
bool feedSemanticJson(Bytes input);
// A body folder's measurements.json, read back beside a valid body.ply and semantic.json.
bool feedMeasurementsJson(Bytes input);
// A garment folder's garment.json, beside a valid garment.ply (garment::readGarment and
// garment::readGarmentRecord, what `dress --layer-over` reads).
bool feedGarmentJson(Bytes input);
// The semantic body's level of detail, config/body-lod.toml (body::parseLevelOfDetail).
bool feedLevelOfDetail(Bytes input);
// The simulated rig's address, sim:PATH?faults (parseSimulatedRigAddress).
bool feedSimRigAddress(Bytes input);

struct Target {
  std::string_view name;  // its fuzzer is <name>_fuzzer, its seeds fuzz/corpus/<name>/
  bool (*feed)(Bytes input);
};

// Every target above, by name.
std::span<const Target> targets();

}  // namespace scanstation::fuzz
