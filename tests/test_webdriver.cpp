// The WebDriver client (webdriver.hpp) against a page served from this process: its HTTP
// client's three ways of reading a body, a click that changes a text, waiting for it, a
// screenshot, the console's errors, failures that say what failed, and nothing left behind.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "scratch_dir.hpp"
#include "webdriver.hpp"
#include "required.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hil::test::WebDriver;

namespace {

const fs::path& scratch() { return hil::test::scratch_dir("hil-webdriver"); }

// A tiny HTTP server on 127.0.0.1 (a free port), one thread per connection, for the page.
// Each route answers with Content-Length, chunked, or by closing the connection.
class TestServer {
 public:
  enum class Framing { length, chunked, close };
  struct Route {
    std::string type;
    std::string body;
    Framing framing = Framing::length;
  };

  explicit TestServer(std::map<std::string, Route> routes) : routes_(std::move(routes)) {
    fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    const int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(fd_, 16) != 0) {
      throw std::runtime_error("test server: bind/listen on 127.0.0.1 failed");
    }
    socklen_t len = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    accepter_ = std::thread([this] { accept_loop(); });
  }
  ~TestServer() {
    stop_ = true;
    accepter_.join();
    for (auto& t : connections_) t.join();
    close(fd_);
  }
  std::uint16_t port() const { return port_; }
  std::string url(const std::string& path) const { return "http://127.0.0.1:" + std::to_string(port_) + path; }
  int requests(const std::string& path) {
    std::lock_guard lock(mutex_);
    return hits_[path];
  }

 private:
  void accept_loop() {
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const int c = accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) connections_.emplace_back([this, c] { serve(c); });
    }
  }
  void serve(int c) {
    std::string req;
    char buf[4096];
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (req.find("\r\n\r\n") == std::string::npos && !stop_ && std::chrono::steady_clock::now() < deadline) {
      pollfd p{c, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = recv(c, buf, sizeof buf, 0);
      if (n <= 0) break;
      req.append(buf, static_cast<std::size_t>(n));
    }
    if (req.find("\r\n\r\n") != std::string::npos) {
      const std::size_t sp1 = req.find(' ');
      const std::size_t sp2 = req.find(' ', sp1 + 1);
      const std::string path = req.substr(sp1 + 1, sp2 - sp1 - 1);
      {
        std::lock_guard lock(mutex_);
        ++hits_[path];
      }
      std::string out;
      const auto it = routes_.find(path);
      if (it == routes_.end()) {
        out = "HTTP/1.1 404 Not Found\r\nContent-Type: text/plain\r\nContent-Length: 10\r\nConnection: close\r\n\r\nnot found\n";
      } else {
        const Route& r = it->second;
        out = "HTTP/1.1 200 OK\r\nContent-Type: " + r.type + "\r\nConnection: close\r\n";
        if (r.framing == Framing::length) {
          out += "Content-Length: " + std::to_string(r.body.size()) + "\r\n\r\n" + r.body;
        } else if (r.framing == Framing::chunked) {
          out += "Transfer-Encoding: chunked\r\n\r\n";
          for (std::size_t i = 0; i < r.body.size(); i += 7) {  // small chunks, hex sizes
            const std::string piece = r.body.substr(i, 7);
            char size[16];
            std::snprintf(size, sizeof size, "%zx", piece.size());
            out += std::string(size) + "\r\n" + piece + "\r\n";
          }
          out += "0\r\n\r\n";
        } else {
          out += "\r\n" + r.body;
        }
      }
      for (std::size_t sent = 0; sent < out.size();) {
        const ssize_t n = send(c, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) break;
        sent += static_cast<std::size_t>(n);
      }
    }
    close(c);
  }

  std::map<std::string, Route> routes_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread accepter_;
  std::vector<std::thread> connections_;  // only the accepter adds, the destructor joins
  std::mutex mutex_;
  std::map<std::string, int> hits_;
};

const char* kPage = R"html(<!doctype html>
<html><head><meta charset="utf-8"><title>webdriver test</title>
<style>body { font: 32px sans-serif; background: #fff; } #t { color: #c00; }</style></head>
<body>
<h1 id="t">not clicked</h1>
<button id="b" onclick="setTimeout(() => { document.getElementById('t').textContent = 'clicked'; }, 300)">click</button>
<script>console.error('boom from the page');</script>
</body></html>
)html";

TestServer::Route page() { return {"text/html; charset=utf-8", kPage, TestServer::Framing::length}; }

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// A port on 127.0.0.1 where nothing listens (bound, then closed).
std::uint16_t closed_port() {
  const int s = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

// The processes of group `pgid` that are alive (not zombies waiting for PID 1 to reap them).
int live_members(pid_t pgid) {
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (stat.rfind(')') == std::string::npos) continue;
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // state ppid pgrp
    char state = 0;
    long ppid = 0;
    long pgrp = 0;
    if (fields >> state >> ppid >> pgrp && pgrp == pgid && state != 'Z' && state != 'X') ++n;
  }
  return n;
}

// The pid of the chromedriver this process started (0 when there is none).
pid_t chromedriver_pid() {
  pid_t found = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (stat.find("(chromedriver)") == std::string::npos) continue;
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // state, then the parent's pid
    char state = 0;
    long ppid = 0;
    fields >> state >> ppid;
    if (ppid == getpid() && state != 'Z') found = static_cast<pid_t>(std::stoi(name));
  }
  return found;
}

#define SKIP_WITHOUT_CHROMIUM()                                                         \
  do {                                                                                  \
    std::string why;                                                                    \
    if (!WebDriver::available(why)) HIL_SKIP_UNLESS_REQUIRED("HIL_BROWSER_REQUIRED", why); \
  } while (false)

}  // namespace

// The HTTP client alone (no browser): Content-Length, chunked and close-delimited bodies, a
// 404 returned as it is, and a refused connection that names the URL.
TEST(HttpClient, ReadsEveryFramingAndNamesTheUrlOnFailure) {
  const std::string json = R"({"state":"flying","sim_time_s":6.42,"text":"a body longer than one chunk"})";
  TestServer server({{"/api/status", {"application/json", json, TestServer::Framing::length}},
                     {"/chunked", {"application/json", json, TestServer::Framing::chunked}},
                     {"/close", {"application/json", json, TestServer::Framing::close}},
                     {"/empty", {"text/plain", "", TestServer::Framing::length}}});
  for (const std::string path : {"/api/status", "/chunked", "/close"}) {
    const auto r = hil::test::http_get(server.port(), path);
    EXPECT_EQ(r.status, 200) << path;
    EXPECT_EQ(r.body, json) << path;
    EXPECT_EQ(nlohmann::json::parse(r.body)["state"], "flying") << path;
  }
  EXPECT_EQ(hil::test::http_get(server.port(), "/empty").body, "");
  const auto missing = hil::test::http_get(server.port(), "/nothing");
  EXPECT_EQ(missing.status, 404);
  EXPECT_EQ(missing.body, "not found\n");

  const std::uint16_t nobody = closed_port();
  try {
    hil::test::http_get(nobody, "/api/status", 2s);
    FAIL() << "a GET to a closed port did not throw";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    std::cout << "refused: " << msg << "\n";
    EXPECT_NE(msg.find("GET http://127.0.0.1:" + std::to_string(nobody) + "/api/status"), std::string::npos) << msg;
    EXPECT_NE(msg.find("refused"), std::string::npos) << msg;
  }
}

// A click that changes a text, waited for; a PNG screenshot; the page's console.error.
TEST(WebDriver, ClicksWaitsAndTakesAScreenshot) {
  SKIP_WITHOUT_CHROMIUM();
  TestServer server({{"/", page()}});
  const auto t0 = std::chrono::steady_clock::now();
  WebDriver wd(scratch());
  std::cout << "chromedriver and a Chromium session ready in " << ms_since(t0) << " ms (chromedriver on 127.0.0.1:"
            << wd.port() << ")\n";

  auto t = std::chrono::steady_clock::now();
  wd.navigate(server.url("/"));
  std::cout << "navigate: " << ms_since(t) << " ms\n";
  EXPECT_EQ(wd.execute("return document.title;"), "webdriver test");
  EXPECT_EQ(wd.execute("return arguments[0] + arguments[1];", {2, 3}), 5);
  EXPECT_EQ(wd.execute("return {a: arguments[0], n: null};", {"x"}), (nlohmann::json{{"a", "x"}, {"n", nullptr}}));

  EXPECT_FALSE(wd.wait_until("document.getElementById('t').textContent === 'clicked'", 200ms));
  wd.execute("document.getElementById('b').click();");
  t = std::chrono::steady_clock::now();
  ASSERT_TRUE(wd.wait_until("document.getElementById('t').textContent === 'clicked'", 5s));
  std::cout << "text changed after " << ms_since(t) << " ms (the page waits 300 ms)\n";
  // An expression that throws is false until it stops throwing, not an error.
  EXPECT_FALSE(wd.wait_until("document.getElementById('nope').textContent === 'x'", 300ms));

  const fs::path png = scratch() / "page.png";
  t = std::chrono::steady_clock::now();
  wd.screenshot_png(png);
  std::cout << "screenshot: " << ms_since(t) << " ms, " << fs::file_size(png) << " bytes\n";
  std::ifstream in(png, std::ios::binary);
  std::string magic(8, '\0');
  in.read(magic.data(), 8);
  EXPECT_EQ(magic, std::string("\x89PNG\r\n\x1a\n", 8));
  std::string ihdr(16, '\0');
  in.read(ihdr.data(), 16);  // IHDR: width and height, big-endian
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(ihdr[at]) << 24) | (static_cast<unsigned char>(ihdr[at + 1]) << 16) |
           (static_cast<unsigned char>(ihdr[at + 2]) << 8) | static_cast<unsigned char>(ihdr[at + 3]);
  };
  std::cout << "screenshot size " << be32(8) << "x" << be32(12) << "\n";
  EXPECT_GT(be32(8), 1000u);

  const auto errors = wd.console_errors();
  bool boom = false;
  for (const auto& e : errors) {
    std::cout << "console error: " << e << "\n";
    boom = boom || e.find("boom from the page") != std::string::npos;
  }
  EXPECT_TRUE(boom) << "console.error not in the browser log";
  EXPECT_TRUE(wd.console_errors().empty()) << "reading the log empties it";
}

// Failures say what failed: a script's exception, a page that cannot load, a syntax error.
TEST(WebDriver, FailuresSayWhatFailed) {
  SKIP_WITHOUT_CHROMIUM();
  WebDriver wd(scratch());
  try {
    wd.execute("throw new Error('the script failed here');");
    FAIL() << "a throwing script did not throw";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    std::cout << "script: " << msg.substr(0, msg.find('\n')) << "\n";
    EXPECT_NE(msg.find("the script failed here"), std::string::npos) << msg;
    EXPECT_NE(msg.find("execute script"), std::string::npos) << msg;
  }
  EXPECT_THROW(wd.wait_until("(((", 1s), std::runtime_error);
  const std::string url = "http://127.0.0.1:" + std::to_string(closed_port()) + "/";
  try {
    wd.navigate(url);
    FAIL() << "navigating to a closed port did not throw";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    std::cout << "navigate: " << msg.substr(0, msg.find('\n')) << "\n";
    EXPECT_NE(msg.find(url), std::string::npos) << msg;
    EXPECT_NE(msg.find("ERR_CONNECTION_REFUSED"), std::string::npos) << msg;
  }
}

// A chromedriver that dies is named with its exit and its output; one that is not ready in
// time too.
TEST(WebDriver, ADeadOrSlowChromedriverIsNamed) {
  SKIP_WITHOUT_CHROMIUM();
  try {
    WebDriver slow(scratch(), 1ms);
    FAIL() << "a 1 ms start did not throw";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    std::cout << "slow: " << msg.substr(0, msg.find('\n')) << "\n";
    EXPECT_NE(msg.find("not ready within 1 ms"), std::string::npos) << msg;
  }
  EXPECT_EQ(chromedriver_pid(), 0) << "the failed start left its chromedriver";

  WebDriver wd(scratch());
  const pid_t pid = chromedriver_pid();
  ASSERT_GT(pid, 0);
  kill(pid, SIGKILL);
  try {
    wd.execute("return 1;");
    FAIL() << "a command to a killed chromedriver did not throw";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    std::cout << "dead:\n" << msg << "\n";
    EXPECT_NE(msg.find("chromedriver exited with signal Killed"), std::string::npos) << msg;
    EXPECT_NE(msg.find("started successfully"), std::string::npos) << "its output is not in the message: " << msg;
  }
}

// The destructor ends chromedriver and every browser process, and removes the profile.
TEST(WebDriver, LeavesNoProcessOrProfileBehind) {
  SKIP_WITHOUT_CHROMIUM();
  pid_t group = 0;
  fs::path dir;
  std::optional<WebDriver> wd;
  wd.emplace(scratch());
  {
    wd->navigate("about:blank");
    dir = wd->log_path().parent_path();
    group = chromedriver_pid();  // the leader of the group
    ASSERT_GT(group, 0) << "chromedriver not found among this process' children";
    const int members = live_members(group);
    std::cout << "process group " << group << ": " << members << " processes (chromedriver and Chromium's)\n";
    EXPECT_GT(members, 2) << "Chromium's processes are not in chromedriver's group";
    EXPECT_TRUE(fs::exists(dir / "profile"));
  }
  const auto t = std::chrono::steady_clock::now();
  wd.reset();
  std::cout << "destructor: " << ms_since(t) << " ms\n";
  EXPECT_EQ(live_members(group), 0) << "processes of group " << group << " are left";
  EXPECT_FALSE(fs::exists(dir / "profile"));
  EXPECT_FALSE(fs::exists(dir / "tmp"));
}
