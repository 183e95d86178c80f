#pragma once
// PLY for the fused body cloud (PointCloud), in millimetres (+Y up, as everywhere).
//
// What the product writes: binary_little_endian PLY 1.0, one 29-byte record per point, and the
// head ids of the cloud as comments, in index order:
//
//   ply
//   format binary_little_endian 1.0
//   comment scanstation-cloud version 1
//   comment head 0 front-low
//   comment head 1 front-mid
//   element vertex N
//   property float x          property float nx          property float confidence
//   property float y          property float ny          property uchar head
//   property float z          property float nz
//   end_header
//
// (one `property` line each, in the order x y z nx ny nz confidence head).
//
// Reading understands that, and the general PLY that mesh and point-cloud tools write:
// `format ascii 1.0` (one record per line) and `format binary_little_endian 1.0`; a vertex
// element whose properties come in any order, of any scalar type (char uchar short ushort int
// uint float double and their int8 ... float64 names; converted to float), with extra properties
// that are skipped; other elements before and after it (`face` with list properties), skipped.
// x y z are required; nx ny nz are 0 when absent, confidence 1, head 0. The head ids come from
// the `comment head I ID` lines (I counting up from 0); a file without any, and without the
// scanstation-cloud comment, gets one head "unknown".
//
// Anything else is rejected; messages start with the source, then the header line for problems
// of the header ("SOURCE:LINE: ...") or the vertex for problems of the data ("SOURCE: vertex 12:
// ..."; ascii data also names its line). ErrorCode::Unsupported: binary_big_endian, a PLY version
// other than 1.0, a scanstation-cloud version other than 1. ErrorCode::Corrupt: truncated data
// ("truncated: vertex 1234 of 5000"), an element count larger than the file could hold, bytes after
// the last element. ErrorCode::InvalidInput: not a PLY file, an unknown format or property type,
// a missing end_header, malformed header lines, a vertex element without x y z or with a list
// property, ascii rows that are not numbers or do not match the header, values that are not
// finite floats, and a head index out of range of the head comments. Nothing is allocated before
// the header's counts are checked against the size of the data.

#include <filesystem>
#include <string_view>

#include "scanstation/common/error.hpp"
#include "scanstation/mesh/point_cloud.hpp"

namespace scanstation {

// A missing file is ErrorCode::NotFound; messages start with the path.
Result<PointCloud> readCloudPly(const std::filesystem::path& path);

// Parses the bytes of a PLY file; `source` names it in messages (a path, "upload", ...).
Result<PointCloud> parseCloudPly(std::string_view bytes, std::string_view source);

// Writes the product's binary PLY, atomically. Refuses (ErrorCode::InvalidInput, nothing written)
// a cloud that could not be read back as it is: more than 256 heads, a head id that is empty or
// holds white space or control characters, a point whose head is not an index into `heads`, a
// position, normal or confidence that is not finite. A cloud without points is fine.
Status writeCloudPly(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace scanstation
