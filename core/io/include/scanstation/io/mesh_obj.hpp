#pragma once
// Wavefront OBJ for the project's triangle mesh, in millimetres (+Y up, as everywhere).
//
// Reading understands what mesh tools commonly write: `v x y z [w ...]` (anything after z is
// ignored, so vertex colours pass), `f` with `i`, `i/j`, `i/j/k` and `i//k` corners, negative
// (relative) indices, and polygons of more than three corners (fan-triangulated from the first
// corner). `vn vt vp o g s usemtl mtllib l`, comments (`#`, also after a statement), blank lines
// and CRLF line ends are ignored. An index refers to the vertices defined above its line.
//
// Anything else is rejected with a message "SOURCE:LINE: what is wrong" (ErrorCode::InvalidInput):
// a coordinate that is not a finite number, a vertex with fewer than three coordinates, a face
// with fewer than three corners or one that repeats a vertex, an index of 0 or out of range, an
// unknown statement, and a file without a single triangle.
//
// OBJ has no version field of its own; what the product writes is plain OBJ that any tool and
// this reader load back exactly (floats in their shortest round-trip form).

#include <filesystem>
#include <string_view>

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation {

// A missing file is ErrorCode::NotFound; messages start with the path.
Result<TriangleMesh> readObj(const std::filesystem::path& path);

// Parses OBJ text; `source` names it in messages (a path, "upload", ...).
Result<TriangleMesh> parseObj(std::string_view text, std::string_view source);

// Writes `v` and 1-based `f` lines, atomically. The mesh must pass validate() and be something
// readObj accepts (at least one triangle, no triangle repeating a vertex). Each line of
// `headerComment` becomes a `#` comment line at the top.
Status writeObj(const std::filesystem::path& path, const TriangleMesh& mesh, std::string_view headerComment = {});

}  // namespace scanstation
