// docs/api/openapi.json and the daemon's endpoint table (http_api.hpp) describe the same API.

#include <gtest/gtest.h>

#include <cctype>

#include "openapi_schema.hpp"
#include "scanstation/server/http_api.hpp"

namespace scanstation::test {
namespace {

using nlohmann::json;

TEST(OpenApi, DocumentsEveryEndpointOfTheTableAndNoOther) {
  const json& paths = OpenApiDocument::get().json()["paths"];
  std::size_t documented = 0;
  for (const auto& [path, operations] : paths.items()) documented += operations.size();
  for (const server::EndpointInfo& endpoint : server::apiEndpoints()) {
    std::string method = endpoint.method;
    for (char& ch : method) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    ASSERT_TRUE(paths.contains(endpoint.path)) << endpoint.path;
    ASSERT_TRUE(paths[endpoint.path].contains(method)) << endpoint.method << " " << endpoint.path;
    const json& operation = paths[endpoint.path][method];
    // Public endpoints say so (no security), as do a share link's, whose secret is in the path and
    // which answer 404 where it opens nothing; the others name the token they take.
    const bool bearer = endpoint.access != server::Access::Public && endpoint.access != server::Access::ShareLink;
    EXPECT_EQ(operation["security"].empty(), !bearer) << endpoint.path;
    if (bearer) {
      EXPECT_TRUE(operation["responses"].contains("401")) << endpoint.method << " " << endpoint.path;
    }
    if (endpoint.access == server::Access::ShareLink) {
      EXPECT_TRUE(operation["responses"].contains("404")) << endpoint.path;
    }
  }
  EXPECT_EQ(documented, server::apiEndpoints().size()) << "the document has an endpoint the daemon does not";
}

}  // namespace
}  // namespace scanstation::test
