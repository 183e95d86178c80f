#pragma once
// The pages a share link opens on a customer's phone: the downloads, or why there are none. Plain
// HTML, no script, large links: they are read once, on a small screen, by someone who has just
// stepped out of the booth.

#include <chrono>
#include <string>

namespace scanstation::server {

// A page and the Content-Security-Policy that lets its one inline style, and nothing else, apply.
struct SharePageText {
  std::string html;
  std::string contentSecurityPolicy;
};

// The page of a live link: each file as a link under `base` (the link's own path), and how long
// the link still works.
SharePageText sharePage(const std::string& base, std::chrono::seconds left);
// The page of a link that opens nothing (any more): what happened, and what to do.
SharePageText shareProblemPage(const std::string& title, const std::string& message);

// "15 minutes", "1 minute", "30 seconds": how long a link works, as a person says it.
std::string durationText(std::chrono::seconds duration);

// Text made safe inside HTML.
std::string escapeHtml(const std::string& text);

}  // namespace scanstation::server
