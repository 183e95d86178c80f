#pragma once
// The semantic body's mesh as glb, each part a material of its own colour, for the UI.

#include <string>

#include "scanstation/body/body_surface.hpp"

namespace scanstation::server {

Result<std::string> bodyToGlb(const body::BodySurface& surface);

}  // namespace scanstation::server
