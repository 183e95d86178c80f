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
    // Public endpoints say so (no security); the others name the token they take.
    EXPECT_EQ(operation["security"].empty(), endpoint.access == server::Access::Public) << endpoint.path;
    if (endpoint.access != server::Access::Public) {
      EXPECT_TRUE(operation["responses"].contains("401")) << endpoint.method << " " << endpoint.path;
    }
  }
  EXPECT_EQ(documented, server::apiEndpoints().size()) << "the document has an endpoint the daemon does not";
}

}  // namespace
}  // namespace scanstation::test
