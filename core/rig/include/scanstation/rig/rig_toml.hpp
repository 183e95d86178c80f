#pragma once
// Loads a rig definition written in TOML (config/rigs/*.toml, documented in
// config/rigs/README.md). Every error names the file, the line and the key.

#include <filesystem>
#include <string_view>

#include "scanstation/rig/rig_definition.hpp"

namespace scanstation {

Result<RigDefinition> loadRigToml(const std::filesystem::path& path);
// `source` names the text in messages (a file name, "<string>").
Result<RigDefinition> parseRigToml(std::string_view text, std::string_view source);

}  // namespace scanstation
