// Loading a generated HTML page in headless Chromium (Debian's `chromium`)
// for tests: `chromium --headless --dump-dom` prints the DOM after the page's
// scripts ran and its load event fired; the page's verification block
// (report/html_page.h) and Chromium's console log (--enable-logging=stderr)
// are what the tests read. A fresh profile folder per call; no network use
// (the flags turn off every background fetch, the page's CSP forbids fetches).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace omnimapper::testing {

/// The Chromium binary: $OMNIMAPPER_CHROMIUM, else /usr/bin/chromium; empty when neither exists.
inline std::string chromiumPath() {
  if (const char* env = std::getenv("OMNIMAPPER_CHROMIUM"); env != nullptr && *env != '\0') {
    return ::access(env, X_OK) == 0 ? std::string(env) : std::string();
  }
  return ::access("/usr/bin/chromium", X_OK) == 0 ? std::string("/usr/bin/chromium")
                                                  : std::string();
}

struct BrowserPage {
  int exit_code = -1;
  std::string dom;  ///< the serialised DOM after load
  std::string log;  ///< Chromium's log, console messages included
  /// The JSON of <pre id="omnimapper-verification">; null when absent or not JSON.
  nlohmann::json verification;
};

/// Loads `html` (a file) in headless Chromium; `scratch` receives the profile and logs.
inline BrowserPage loadInChromium(const std::string& chromium, const std::filesystem::path& html,
                                  const std::filesystem::path& scratch) {
  namespace fs = std::filesystem;
  const fs::path profile = scratch / "chromium_profile";
  fs::remove_all(profile);
  fs::create_directories(profile);
  const fs::path dom = scratch / "dom.html", log = scratch / "chromium.log";
  const std::string cmd =
      "timeout 120 '" + chromium +
      "' --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--enable-logging=stderr --v=0 --user-data-dir='" +
      profile.string() + "' --dump-dom 'file://" + fs::absolute(html).string() + "' > '" +
      dom.string() + "' 2> '" + log.string() + "'";
  const int status = std::system(cmd.c_str());
  BrowserPage page;
  page.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurpFile = [](const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  page.dom = slurpFile(dom);
  page.log = slurpFile(log);
  const std::string open = "<pre id=\"omnimapper-verification\">";
  const std::size_t a = page.dom.find(open);
  const std::size_t b = a == std::string::npos ? a : page.dom.find("</pre>", a);
  if (b != std::string::npos) {
    std::string text = page.dom.substr(a + open.size(), b - a - open.size());
    // The DOM serialiser escapes &, < and > in text.
    for (const auto& [entity, c] : {std::pair<std::string, std::string>{"&lt;", "<"},
                                    {"&gt;", ">"},
                                    {"&quot;", "\""},
                                    {"&amp;", "&"}}) {
      for (std::size_t k = text.find(entity); k != std::string::npos;
           k = text.find(entity, k + c.size())) {
        text.replace(k, entity.size(), c);
      }
    }
    page.verification = nlohmann::json::parse(text, nullptr, false);
    if (page.verification.is_discarded()) page.verification = nullptr;
  }
  return page;
}

/// Lines of Chromium's log that report a script error (uncaught exceptions,
/// console.error / console.assert show as CONSOLE lines with these words).
inline std::string consoleErrors(const std::string& log) {
  std::istringstream in(log);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    if (line.find("CONSOLE") == std::string::npos) continue;
    if (line.find("Uncaught") != std::string::npos || line.find("Error") != std::string::npos ||
        line.find("Refused") != std::string::npos) {
      out += line + "\n";
    }
  }
  return out;
}

}  // namespace omnimapper::testing
