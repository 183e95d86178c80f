#pragma once

#include <cstddef>
#include <span>
#include <string>

namespace scanstation {

// Lower-case hex SHA-256 of `bytes`, as written in recording manifests.
std::string sha256Hex(std::span<const std::byte> bytes);

}  // namespace scanstation
