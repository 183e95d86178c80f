#include "scanstation/server/share_page.hpp"

#include <algorithm>

#include "scanstation/server/web_security.hpp"

namespace scanstation::server {
namespace {

constexpr std::string_view kStyle =
    "body{font:18px/1.5 system-ui,sans-serif;margin:0 auto;max-width:32em;padding:1.5em;color:#1d1d1f}"
    "h1{font-size:1.6em;margin:0 0 .5em}"
    "a.file{display:block;margin:.75em 0;padding:1em;border-radius:.6em;background:#0a5cc2;color:#fff;"
    "text-decoration:none;font-size:1.1em;min-height:48px;box-sizing:border-box}"
    "a.file small{display:block;opacity:.85;font-size:.8em}";

SharePageText page(const std::string& title, const std::string& body) {
  // No script at all; the one style by its hash; links to this link's own files only.
  static const std::string policy = "default-src 'none'; style-src " + cspHashSource(kStyle) +
                                    "; img-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'";
  return {
      "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
      "<title>" +
          escapeHtml(title) + "</title><style>" + std::string(kStyle) + "</style></head><body><h1>" +
          escapeHtml(title) + "</h1>\n" + body + "</body></html>\n",
      policy};
}

std::string fileLink(const std::string& base, const std::string& file, const std::string& what,
                     const std::string& detail) {
  return "<a class=\"file\" href=\"" + escapeHtml(base + "/" + file) + "\" download=\"" + escapeHtml(file) + "\">" +
         escapeHtml(what) + "<small>" + escapeHtml(file + " · " + detail) + "</small></a>\n";
}

}  // namespace

std::string escapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string durationText(std::chrono::seconds duration) {
  const long long seconds = std::max<long long>(0, duration.count());
  if (seconds < 60) return std::to_string(seconds) + (seconds == 1 ? " second" : " seconds");
  const long long minutes = (seconds + 30) / 60;
  return std::to_string(minutes) + (minutes == 1 ? " minute" : " minutes");
}

SharePageText sharePage(const std::string& base, std::chrono::seconds left) {
  return page("Your body scan",
              "<p>Save these files on your phone. This link works for " + durationText(left) +
                  " more, on this shop's network only.</p>\n" +
                  fileLink(base, "scene.glb", "Your body and garments in 3D", "glTF, for 3D viewers and AR") +
                  fileLink(base, "scene.obj", "The same in OBJ", "for 3D software; its colours are in scene.mtl") +
                  fileLink(base, "scene.mtl", "The OBJ's colours", "save it beside scene.obj") +
                  fileLink(base, "measurements.json", "Your measurements", "JSON, in millimetres") +
                  "<p>To delete your scan, use \"Delete my data\" on the station's screen, or ask the staff.</p>\n");
}

SharePageText shareProblemPage(const std::string& title, const std::string& message) {
  return page(title, "<p>" + escapeHtml(message) + "</p>\n<p>Ask the station's screen for a new code.</p>\n");
}

}  // namespace scanstation::server
