#pragma once
// The semantic body and its garments as scene meshes for export (core/io's glb, OBJ, PLY): the
// body with each part a material of its own colour, so that the segmentation reads at a glance;
// a garment in its colour. The command-line tool's `dress` and the daemon both use these.

#include <string>

#include "scanstation/body/body_surface.hpp"
#include "scanstation/garment/pattern.hpp"
#include "scanstation/io/scene_export.hpp"

namespace scanstation::server {

// Both refer to the surface's (the garment's) mesh, which must outlive the scene mesh.
SceneMesh bodySceneMesh(const body::BodySurface& surface);
SceneMesh garmentSceneMesh(const garment::Garment& garment);

Result<std::string> bodyToGlb(const body::BodySurface& surface);

}  // namespace scanstation::server
