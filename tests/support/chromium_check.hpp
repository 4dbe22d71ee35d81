// Checking a self-contained HTML page in headless Chromium: no page error, every image decodes
// (report.html and benchmark.html).
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

namespace unstuck::testing {

inline std::string chromium_binary() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return name;
  }
  return "";
}

struct Chromium {
  std::string binary;
  std::string run(const std::string& args, const std::filesystem::path& profile) const {
    const std::string cmd =
        "timeout 60 " + binary +
        " --headless --no-sandbox --disable-gpu --disable-background-networking "
        "--disable-component-update --disable-sync --no-first-run --disable-extensions "
        "--disable-dev-shm-usage --hide-scrollbars "
        "--user-data-dir='" +
        profile.string() + "' " + args + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf{};
    while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
    if (p) pclose(p);
    return out;
  }
};

// Prepended to the page: records every error event (script errors and resources that fail to
// load, in the capture phase) and, once loaded, writes how many images decoded into the DOM.
inline const char* kChecker = R"(<script>
window.__errors = [];
window.addEventListener('error', function (e) {
  window.__errors.push(String(e.message || (e.target && e.target.tagName) || 'error'));
}, true);
window.addEventListener('load', function () {
  var n = 0, broken = 0;
  for (var i = 0; i < document.images.length; ++i) {
    var im = document.images[i];
    ++n;
    if (!im.complete || im.naturalWidth === 0) ++broken;
  }
  var d = document.createElement('pre');
  d.textContent = 'UNSTUCK-CHECK images=' + n + ' broken=' + broken + ' errors=' +
                  window.__errors.length + ' END';
  document.body.appendChild(d);
});
</script>)";

struct Check {
  int images = -1, broken = -1, errors = -1;
};
inline Check check_page(const Chromium& chrome, const std::filesystem::path& page,
                        const std::filesystem::path& profile) {
  const std::string dom =
      chrome.run("--virtual-time-budget=10000 --dump-dom 'file://" + page.string() + "'", profile);
  std::smatch m;
  Check c;
  if (std::regex_search(
          dom, m, std::regex("UNSTUCK-CHECK images=(\\d+) broken=(\\d+) errors=(\\d+) END"))) {
    c.images = std::stoi(m[1]);
    c.broken = std::stoi(m[2]);
    c.errors = std::stoi(m[3]);
  } else {
    ADD_FAILURE() << "the checker did not run; DOM starts: " << dom.substr(0, 500);
  }
  return c;
}

}  // namespace unstuck::testing
