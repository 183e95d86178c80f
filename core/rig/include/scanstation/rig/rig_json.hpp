#pragma once
// The rig definition as JSON, the form a recording embeds: poses fully resolved (rotation
// matrices and translations), so that a recording never depends on how its rig was authored.

#include <nlohmann/json_fwd.hpp>

#include "scanstation/rig/rig_definition.hpp"

namespace scanstation {

nlohmann::json rigToJson(const RigDefinition& rig);
// Checks types and then validate(); messages name the field by its path under `path`.
Result<RigDefinition> rigFromJson(const nlohmann::json& json, const std::string& path);

}  // namespace scanstation
