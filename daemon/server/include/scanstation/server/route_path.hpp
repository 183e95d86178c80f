#pragma once
// A path of the API's table ("/api/v1/scans/{id}/garments/{gid}.glb") against a request's, segment
// by segment: a placeholder takes one segment's text between its prefix and suffix, never a '/' or
// a '.' (ids are hex), and the captures are the placeholders' texts in order. No regular
// expression: a long hostile path costs one linear scan (libstdc++'s std::regex recurses per
// character and overflows the stack on a long enough path).

#include <string>
#include <string_view>
#include <vector>

namespace scanstation::server {

bool matchRoutePath(std::string_view pattern, std::string_view path, std::vector<std::string>& captures);

}  // namespace scanstation::server
