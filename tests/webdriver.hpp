// A small WebDriver client for tests that look at a page as a person would: it starts
// /usr/bin/chromedriver, which drives a headless /usr/bin/chromium (Debian's chromium and
// chromium-driver, which ./hil installs), and a minimal HTTP/1.1 client for loopback servers.
// Everything talks to 127.0.0.1 only. Every failure throws std::runtime_error naming what
// failed: the URL, WebDriver's error and "message", and chromedriver's last output lines.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hil::test {

struct HttpResponse {
  int status = 0;     // the status line's code
  std::string body;   // the whole body (Content-Length, chunked or up to the close)
};

// One blocking HTTP/1.1 request to http://127.0.0.1:PORT/PATH (a non-empty `body` is sent as
// application/json with its Content-Length), the connection closed after it. Throws
// std::runtime_error naming the method and URL when the server cannot be reached, does not
// answer within `timeout` (the whole exchange) or answers something that is not HTTP.
// A 4xx or 5xx status is returned, not thrown.
HttpResponse http_request(std::uint16_t port, const std::string& method, const std::string& path,
                          const std::string& body = "",
                          std::chrono::milliseconds timeout = std::chrono::seconds(10));

// GET http://127.0.0.1:PORT/PATH: for tests that poll the product's JSON endpoints.
HttpResponse http_get(std::uint16_t port, const std::string& path,
                      std::chrono::milliseconds timeout = std::chrono::seconds(10));

// One chromedriver and one session of a headless Chromium, both ended by the destructor.
//
//   std::string why;
//   if (!WebDriver::available(why)) GTEST_SKIP() << why;
//   WebDriver wd(hil::test::scratch_dir("hil-view"));
//   wd.navigate("http://127.0.0.1:" + std::to_string(port) + "/");
//   ASSERT_TRUE(wd.wait_until("document.querySelector('#verdict').textContent !== ''", 10s));
//
// chromedriver runs in its own process group with stdout and stderr sent to a file in
// `scratch` (its tail is in the messages of errors), and with TMPDIR, HOME and the XDG
// directories inside `scratch`, so that Chromium writes nothing to /tmp or the real home.
// The destructor deletes the session, kills the group (SIGTERM, then SIGKILL after 3 s) and
// removes the browser's profile and temporary files; the log stays in `scratch`. A test
// process that is killed (a ctest timeout) takes chromedriver along (PR_SET_PDEATHSIG: so
// make the WebDriver in a thread that outlives it, the test's own), and Chromium, which talks
// to it over a pipe, quits with it.
class WebDriver {
 public:
  // Whether /usr/bin/chromium and /usr/bin/chromedriver are there; if not, `why` says which is
  // missing and how to install it (for GTEST_SKIP).
  static bool available(std::string& why);

  // Starts chromedriver (on a port it picks itself, --port=0), waits up to `start_timeout`
  // for GET /status to say ready, and creates a session whose --user-data-dir is a fresh
  // directory in `scratch` (which must exist). Browser console messages are recorded
  // (goog:loggingPrefs browser ALL) for console_errors().
  explicit WebDriver(const std::filesystem::path& scratch,
                     std::chrono::milliseconds start_timeout = std::chrono::seconds(20));
  ~WebDriver();
  WebDriver(const WebDriver&) = delete;
  WebDriver& operator=(const WebDriver&) = delete;

  // Loads URL and returns when the page has loaded (WebDriver's "normal" page load strategy).
  void navigate(const std::string& url);

  // Runs `script` as the body of a function in the page (`return` gives the result;
  // `arguments[i]` are the elements of `args`, a JSON array) and returns its value.
  // A script that throws throws std::runtime_error with the JavaScript error's message.
  nlohmann::json execute(const std::string& script, const nlohmann::json& args = nlohmann::json::array());

  // Evaluates the JavaScript expression `js_bool` every 100 ms until it is truthy (true) or
  // `timeout` has passed (false). An expression that throws counts as false (the element is
  // not there yet); one that does not parse throws.
  bool wait_until(const std::string& js_bool, std::chrono::milliseconds timeout);

  // Writes a PNG screenshot of the viewport to `path`: 1400x757 here, the 1400x900 window
  // less the space headless Chromium keeps for its (absent) toolbars.
  void screenshot_png(const std::filesystem::path& path);

  // The browser console entries logged since the last call (chromedriver's legacy
  // POST /session/{id}/se/log, type "browser"; reading them empties the log): each a JSON
  // object with "level" (SEVERE, WARNING, INFO, DEBUG), "message", "source", "timestamp".
  nlohmann::json browser_log();
  // The messages of the SEVERE entries of browser_log(): console.error, uncaught exceptions,
  // failed loads (a 404 for a script, an image). Empties the log as browser_log() does.
  std::vector<std::string> console_errors();

  std::uint16_t port() const { return port_; }                 // chromedriver's
  const std::string& session_id() const { return session_; }
  const std::filesystem::path& log_path() const { return log_; }  // chromedriver's output

 private:
  nlohmann::json command(const std::string& method, const std::string& path, const nlohmann::json& body,
                         const std::string& what, std::chrono::milliseconds timeout = std::chrono::seconds(60));
  bool reap_if_exited();       // true (and its group killed) when chromedriver is gone
  std::string died_or_tail();  // whether chromedriver is running, and its output's last lines
  void stop();                 // delete the session, kill the group, remove the profile

  std::filesystem::path dir_;  // scratch/webdriver-N: log, profile, tmp, home
  std::filesystem::path log_;
  pid_t pid_ = -1;             // chromedriver, leader of its process group
  int exit_status_ = -1;       // its waitpid() status once reaped
  std::uint16_t port_ = 0;
  std::string session_;
};

}  // namespace hil::test
