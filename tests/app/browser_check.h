// Opens a report in headless Chromium (Debian's `chromium`, scripts/install-deps.sh) as a reader
// would: every <img> must decode, every <video> must load its data, and the console must stay
// free of errors. The report itself has no scripts; the check loads a copy of it with one inline
// script appended, in the same folder so that relative paths resolve the same.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace anicoat::test {

struct BrowserResult {
    bool ran = false;  // chromium started and printed the DOM
    int images = 0, videos = 0, broken = 0;
    std::string brokenList;     // the broken elements' sources
    std::string consoleErrors;  // console lines at error level, and failed resource loads
    std::string log;
};

inline std::string runShell(const std::string& cmd) {
    std::string out;
    if (FILE* p = ::popen((cmd + " 2>&1").c_str(), "r")) {
        char buf[4096];
        while (std::fgets(buf, sizeof buf, p)) out += buf;
        ::pclose(p);
    }
    return out;
}

inline BrowserResult checkInBrowser(const std::filesystem::path& index, const std::filesystem::path& screenshot) {
    namespace fs = std::filesystem;
    const fs::path dir = index.parent_path();
    std::ifstream in(index);
    std::string html((std::istreambuf_iterator<char>(in)), {});
    const std::string script = R"(<script>
(function () {
  var reported = false;
  function done() {
    if (reported) return;
    reported = true;
    var imgs = document.images, vids = document.getElementsByTagName('video'), bad = [];
    for (var i = 0; i < imgs.length; ++i)
      if (!imgs[i].complete || imgs[i].naturalWidth === 0) bad.push(imgs[i].getAttribute('src'));
    for (var j = 0; j < vids.length; ++j)
      if (vids[j].error || vids[j].networkState === 3 || vids[j].readyState < 2 || vids[j].videoWidth === 0)
        bad.push(vids[j].querySelector('source').getAttribute('src'));
    var r = document.createElement('pre');
    r.id = 'anicoat-check';
    r.textContent = 'ANICOAT-CHECK images=' + imgs.length + ' videos=' + vids.length + ' broken=' + bad.length +
                    ' list=' + bad.join(',') + ' errors=' + window.anicoatErrors.join(' | ') + ' END';
    document.body.appendChild(r);
  }
  window.addEventListener('load', function () {
    var vids = document.getElementsByTagName('video'), left = vids.length;
    if (!left) return done();
    setTimeout(done, 15000);  // a video that never settles counts as broken
    for (var k = 0; k < vids.length; ++k) {
      var v = vids[k];
      if (v.readyState >= 2 || v.error || v.networkState === 3) { if (--left === 0) done(); continue; }
      var once = function () { if (--left === 0) done(); };
      v.addEventListener('loadeddata', once, {once: true});
      v.addEventListener('error', once, {once: true});
      var s = v.querySelector('source');
      if (s) s.addEventListener('error', once, {once: true});
    }
  });
})();
</script>)";
    // First thing in <head>: record console errors and failed loads (error events do not bubble, so
    // the capture phase on window sees every element's).
    const std::string capture = R"(<script>
window.anicoatErrors = [];
(function () {
  var orig = console.error;
  console.error = function () { window.anicoatErrors.push('console.error: ' + Array.prototype.join.call(arguments, ' ')); orig.apply(console, arguments); };
  window.addEventListener('error', function (e) {
    var t = e.target;
    window.anicoatErrors.push(t && t !== window ? 'load failed: ' + (t.src || t.getAttribute('src') || t.tagName) : 'error: ' + e.message);
  }, true);
})();
</script>)";
    const auto head = html.find("<head>");
    if (head != std::string::npos) html.insert(head + 6, capture);
    const auto end = html.rfind("</body>");
    html.insert(end == std::string::npos ? html.size() : end, script);
    const fs::path check = dir / ".anicoat-browser-check.html";
    std::ofstream(check) << html;

    const std::string common =
        "chromium --headless --disable-gpu --no-sandbox --mute-audio --hide-scrollbars "
        "--allow-file-access-from-files --autoplay-policy=no-user-gesture-required "
        "--virtual-time-budget=20000 --user-data-dir=" +
        (dir / ".chromium-profile").string() + " ";
    BrowserResult r;
    r.log = runShell("timeout 180 " + common + "--enable-logging=stderr --v=0 --dump-dom file://" + check.string());
    const std::regex re("ANICOAT-CHECK images=(\\d+) videos=(\\d+) broken=(\\d+) list=(.*?) errors=(.*?) END");
    std::smatch m;
    if (std::regex_search(r.log, m, re)) {
        r.ran = true;
        r.images = std::stoi(m[1]);
        r.videos = std::stoi(m[2]);
        r.broken = std::stoi(m[3]);
        r.brokenList = m[4];
        if (!std::string(m[5]).empty()) r.consoleErrors += std::string(m[5]) + "\n";
    }
    std::istringstream lines(r.log);
    std::string line;
    while (std::getline(lines, line))
        if ((line.find(":CONSOLE") != std::string::npos &&
             (line.find("ERROR") != std::string::npos || line.find("Uncaught") != std::string::npos)) ||
            line.find("Failed to load resource") != std::string::npos || line.find("net::ERR_") != std::string::npos)
            r.consoleErrors += line + "\n";
    // The screenshot of the report itself (not the copy), the whole length of a long page.
    runShell("timeout 180 " + common + "--window-size=1280,6000 --screenshot=" + screenshot.string() + " file://" +
             index.string());
    std::error_code ec;
    fs::remove(check, ec);
    fs::remove_all(dir / ".chromium-profile", ec);
    return r;
}

}  // namespace anicoat::test
