#pragma once
// The semantic bodies the garment tests and benchmark dress, each built once per run: the shipped
// meshes of tests/data, and scans of them.

#include <optional>
#include <string>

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

}  // namespace scanstation::garment::test
