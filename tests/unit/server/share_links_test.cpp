// Download links: each opens its own scan until it expires, is revoked, or is pushed out by newer
// links of its scan, and nothing after; an unknown or altered secret opens nothing. The pages a
// phone is shown: a link per file, the time left, every piece of text made safe for HTML, and a
// policy that lets nothing but their own style apply.

#include <gtest/gtest.h>

#include "scanstation/server/share_links.hpp"
#include "scanstation/server/share_page.hpp"
#include "scanstation/server/web_security.hpp"

namespace scanstation::server {
namespace {

TEST(ShareLinks, ALinkOpensItsScanUntilItExpires) {
  std::int64_t now = 1'000'000;
  ShareLinks links(std::chrono::seconds(900), 3, [&] { return now; });
  const ShareLink a = links.issue("scan-a");
  const ShareLink b = links.issue("scan-b");
  EXPECT_EQ(a.token.size(), 32u);
  EXPECT_NE(a.token, b.token);
  EXPECT_EQ(a.expiresAtMs, now + 900'000);
  ASSERT_TRUE(links.open(a.token));
  EXPECT_EQ(links.open(a.token)->scanId, "scan-a");
  EXPECT_EQ(links.open(a.token)->expiresAtMs, a.expiresAtMs);
  EXPECT_EQ(links.open(b.token)->scanId, "scan-b");

  now = a.expiresAtMs - 1;
  EXPECT_TRUE(links.open(a.token));
  now = a.expiresAtMs;
  EXPECT_FALSE(links.open(a.token)) << "expired";
  const ShareLink c = links.issue("scan-a");  // asked for again: a new link, the old one stays ended
  EXPECT_FALSE(links.open(a.token));
  EXPECT_EQ(links.open(c.token)->scanId, "scan-a");
}

TEST(ShareLinks, AnUnknownOrAlteredSecretOpensNothing) {
  ShareLinks links(std::chrono::seconds(60), 3, [] { return std::int64_t(0); });
  const ShareLink link = links.issue("scan-a");
  std::string altered = link.token;
  altered[0] = altered[0] == '0' ? '1' : '0';
  for (const std::string& token :
       {altered, link.token.substr(1), link.token + "0", std::string(), std::string("../scan-a")})
    EXPECT_FALSE(links.open(token)) << "'" << token << "'";
}

TEST(ShareLinks, AScansLinksAreBoundedAndEndTogether) {
  ShareLinks links(std::chrono::seconds(60), 2, [] { return std::int64_t(0); });
  const ShareLink first = links.issue("scan-a");
  const ShareLink second = links.issue("scan-a");
  const ShareLink other = links.issue("scan-b");
  const ShareLink third = links.issue("scan-a");
  EXPECT_FALSE(links.open(first.token)) << "the oldest of the scan's links made room for the newest";
  EXPECT_TRUE(links.open(second.token));
  EXPECT_TRUE(links.open(third.token));
  EXPECT_EQ(links.revoke("scan-a"), 2u);
  EXPECT_FALSE(links.open(second.token));
  EXPECT_FALSE(links.open(third.token));
  EXPECT_TRUE(links.open(other.token)) << "another scan's link is not touched";
  EXPECT_EQ(links.revoke("scan-a"), 0u);
}

TEST(SharePage, LinksEachFileAndSaysHowLongTheLinkStillWorks) {
  const std::string page = sharePage("/share/abc", std::chrono::seconds(899)).html;
  for (const char* file : {"scene.glb", "scene.obj", "scene.mtl", "measurements.json"})
    EXPECT_NE(page.find(std::string("href=\"/share/abc/") + file + "\""), std::string::npos) << file;
  EXPECT_NE(page.find("works for 15 minutes more,"), std::string::npos) << page;
  EXPECT_NE(sharePage("/share/abc", std::chrono::seconds(5)).html.find("works for 5 seconds more,"), std::string::npos);
  EXPECT_NE(page.find("name=\"viewport\""), std::string::npos) << "laid out for a phone";
}

TEST(SharePage, ItsPolicyAllowsItsOwnStyleAndNoScript) {
  const SharePageText page = sharePage("/share/abc", std::chrono::seconds(60));
  const std::size_t open = page.html.find("<style>") + 7;
  const std::string style = page.html.substr(open, page.html.find("</style>") - open);
  EXPECT_NE(page.contentSecurityPolicy.find("style-src " + cspHashSource(style)), std::string::npos)
      << page.contentSecurityPolicy;
  EXPECT_NE(page.contentSecurityPolicy.find("default-src 'none'"), std::string::npos);
  EXPECT_EQ(page.contentSecurityPolicy.find("script-src"), std::string::npos) << "no script, so none allowed";
  EXPECT_EQ(page.html.find("<script"), std::string::npos);
}

TEST(CspHash, IsTheBase64OfTheSha256) {
  // sha256("") = e3b0c442...b855, as CSP writes it in base64.
  EXPECT_EQ(cspHashSource(""), "'sha256-47DEQpj8HBSa+/TImW+5JCeuQeRkm5NMpJWZG3hSuFU='");
  EXPECT_EQ(cspHashSource("abc"), "'sha256-ungWv48Bz+pBQUDeXa4iI7ADYaOWF3qctBD/YfIAFa0='");
}

TEST(SharePage, DurationsReadAsAPersonSaysThem) {
  EXPECT_EQ(durationText(std::chrono::seconds(900)), "15 minutes");
  EXPECT_EQ(durationText(std::chrono::seconds(60)), "1 minute");
  EXPECT_EQ(durationText(std::chrono::seconds(89)), "1 minute");
  EXPECT_EQ(durationText(std::chrono::seconds(30)), "30 seconds");
  EXPECT_EQ(durationText(std::chrono::seconds(1)), "1 second");
  EXPECT_EQ(durationText(std::chrono::seconds(-3)), "0 seconds") << "a link that ended while its page was made";
}

TEST(SharePage, TextIsMadeSafeForHtml) {
  EXPECT_EQ(escapeHtml(R"(<a href="x">'&'</a>)"), "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
  const std::string problem = shareProblemPage("Ended <now>", "scan <script>alert(1)</script> is gone").html;
  EXPECT_EQ(problem.find("<script>"), std::string::npos);
  EXPECT_NE(problem.find("Ended &lt;now&gt;"), std::string::npos);
  EXPECT_NE(problem.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
}

}  // namespace
}  // namespace scanstation::server
