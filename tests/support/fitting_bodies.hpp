#pragma once
// The semantic bodies the garment tests dress, each built once per test run: the shipped meshes
// of tests/data, and scans of them; and a look at a garment mesh's openings.

#include <optional>
#include <string>
#include <vector>

#include "scanstation/body/semantic_body.hpp"
#include "scanstation/garment/dress_form.hpp"

namespace scanstation::garment::test {

struct FittingBody {
  body::SemanticBody body;
  BodyLevels levels;
  std::optional<DressForm> form;
};

// A shipped body by name, built from its mesh; "scan:NAME" from a scan of it on the quarter-
// resolution test rig (a scan's body has bridged, irregular sections).
FittingBody& fittingBody(const std::string& name);

// The boundary loops of a mesh, each as its vertices.
std::vector<std::vector<std::uint32_t>> boundaryLoops(const TriangleMesh& mesh);

}  // namespace scanstation::garment::test
