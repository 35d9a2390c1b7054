// See webdriver.hpp.
#include "webdriver.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstring>
#include <deque>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace hil::test {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr const char* kChromium = "/usr/bin/chromium";
constexpr const char* kChromedriver = "/usr/bin/chromedriver";

std::string errno_text(int e) { return std::strerror(e); }

struct Fd {
  int fd = -1;
  explicit Fd(int f) : fd(f) {}
  ~Fd() {
    if (fd >= 0) close(fd);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
};

int ms_left(Clock::time_point deadline) {
  const auto ms = std::chrono::duration_cast<milliseconds>(deadline - Clock::now()).count();
  return static_cast<int>(std::clamp<long long>(ms, 0, INT_MAX));
}

// Waits for `events` on `fd` until `deadline`: false on timeout.
bool wait_for(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    pollfd p{fd, events, 0};
    const int n = poll(&p, 1, ms_left(deadline));
    if (n > 0) return true;
    if (n == 0) return false;
    if (errno != EINTR) return false;
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The body of a chunked message starting at `data`, once its last chunk is there; nullopt
// while more is needed. Throws on a malformed chunk size.
std::optional<std::string> dechunk(const std::string& data) {
  std::string out;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t eol = data.find("\r\n", pos);
    if (eol == std::string::npos) return std::nullopt;
    std::string size_text = data.substr(pos, eol - pos);
    size_text = trim(size_text.substr(0, size_text.find(';')));
    if (size_text.empty() || size_text.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos ||
        size_text.size() > 15) {
      throw std::runtime_error("bad chunk size line '" + data.substr(pos, std::min<std::size_t>(eol - pos, 40)) + "'");
    }
    const std::size_t size = std::stoull(size_text, nullptr, 16);
    pos = eol + 2;
    if (size == 0) {  // trailer fields, then an empty line
      if (data.compare(pos, 2, "\r\n") == 0) return out;
      if (data.find("\r\n\r\n", pos) != std::string::npos) return out;
      return std::nullopt;
    }
    if (data.size() < pos + size + 2) return std::nullopt;
    out.append(data, pos, size);
    pos += size + 2;
  }
}

std::string base64_decode(const std::string& in) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve(in.size() / 4 * 3);
  unsigned int acc = 0;
  int bits = 0;
  for (const char c : in) {
    if (c == '=') break;
    if (c == '\n' || c == '\r' || c == ' ') continue;
    const std::size_t v = alphabet.find(c);
    if (v == std::string::npos) throw std::runtime_error(std::string("not base64: character '") + c + "'");
    acc = (acc << 6) | static_cast<unsigned int>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

// The last `lines` lines of a file (at most 4000 characters).
std::string tail_of(const std::filesystem::path& file, std::size_t lines = 25) {
  std::ifstream in(file);
  std::deque<std::string> tail;
  for (std::string line; std::getline(in, line);) {
    tail.push_back(line);
    if (tail.size() > lines) tail.pop_front();
  }
  std::string out;
  for (const auto& l : tail) out += "  | " + l + "\n";
  if (out.size() > 4000) out = "  ...\n" + out.substr(out.size() - 4000);
  return out;
}

std::string status_text(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

// How many processes of group `pgid` are alive (zombies not counted: the browser's processes
// are reparented to PID 1 when chromedriver dies, and it reaps them when it does).
int live_members(pid_t pgid) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t paren = stat.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream fields(stat.substr(paren + 2));  // state ppid pgrp ...
    char state = 0;
    long ppid = 0;
    long pgrp = 0;
    if (fields >> state >> ppid >> pgrp && pgrp == pgid && state != 'Z' && state != 'X') ++n;
  }
  return n;
}

std::string short_script(const std::string& s) {
  std::string one = s.substr(0, 70);
  std::replace(one.begin(), one.end(), '\n', ' ');
  return one + (s.size() > 70 ? "..." : "");
}

}  // namespace

// ---------------------------------------------------------------------------------------
// HTTP

HttpResponse http_request(std::uint16_t port, const std::string& method, const std::string& path,
                          const std::string& body, std::chrono::milliseconds timeout) {
  const std::string what = method + " http://127.0.0.1:" + std::to_string(port) + path;
  const auto fail = [&](const std::string& why) { return std::runtime_error(what + ": " + why); };
  const auto deadline = Clock::now() + timeout;

  Fd s(socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (s.fd < 0) throw fail("socket: " + errno_text(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // 127.0.0.1 and nothing else
  if (connect(s.fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno != EINPROGRESS) throw fail("connect: " + errno_text(errno));
    if (!wait_for(s.fd, POLLOUT, deadline)) throw fail("connect timed out after " + std::to_string(timeout.count()) + " ms");
    int err = 0;
    socklen_t len = sizeof err;
    getsockopt(s.fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) throw fail("connect: " + errno_text(err));
  }

  std::string request = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                        "\r\nConnection: close\r\nAccept: */*\r\n";
  if (!body.empty() || method == "POST" || method == "PUT") {
    request += "Content-Type: application/json; charset=utf-8\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  request += "\r\n" + body;
  for (std::size_t sent = 0; sent < request.size();) {
    const ssize_t n = send(s.fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      if (!wait_for(s.fd, POLLOUT, deadline)) throw fail("sending the request timed out");
    } else {
      throw fail("send: " + errno_text(errno));
    }
  }

  std::string buf;
  HttpResponse r;
  std::size_t body_at = std::string::npos;  // where the body starts, once the headers are in
  std::optional<std::size_t> length;        // Content-Length
  bool chunked = false;
  bool eof = false;
  char chunk[16384];
  for (;;) {
    if (body_at == std::string::npos) {
      const std::size_t end = buf.find("\r\n\r\n");
      if (end != std::string::npos) {
        body_at = end + 4;
        std::istringstream head(buf.substr(0, end));
        std::string status_line;
        std::getline(head, status_line);
        if (status_line.rfind("HTTP/1.", 0) != 0 || status_line.size() < 12) {
          throw fail("not an HTTP response: '" + status_line.substr(0, 80) + "'");
        }
        r.status = std::atoi(status_line.c_str() + 9);
        for (std::string line; std::getline(head, line);) {
          if (!line.empty() && line.back() == '\r') line.pop_back();
          const std::size_t colon = line.find(':');
          if (colon == std::string::npos) continue;
          const std::string name = lower(trim(line.substr(0, colon)));
          const std::string value = trim(line.substr(colon + 1));
          if (name == "content-length") {
            if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos || value.size() > 15) {
              throw fail("bad Content-Length '" + value + "'");
            }
            length = std::stoull(value);
          }
          if (name == "transfer-encoding" && lower(value).find("chunked") != std::string::npos) chunked = true;
        }
        if (r.status == 204 || r.status == 304 || (r.status >= 100 && r.status < 200)) length = 0;
      }
    }
    if (body_at != std::string::npos) {
      if (chunked) {
        std::optional<std::string> b;
        try {
          b = dechunk(buf.substr(body_at));
        } catch (const std::runtime_error& e) {
          throw fail(std::string("chunked body: ") + e.what());
        }
        if (b) {
          r.body = std::move(*b);
          return r;
        }
      } else if (length && buf.size() >= body_at + *length) {
        r.body = buf.substr(body_at, *length);
        return r;
      } else if (!length && eof) {
        r.body = buf.substr(body_at);
        return r;
      }
    }
    if (eof) {
      if (body_at == std::string::npos) {
        throw fail("connection closed before a complete response (" + std::to_string(buf.size()) + " bytes)");
      }
      throw fail("connection closed after " + std::to_string(buf.size() - body_at) + " body bytes" +
                 (length ? " of " + std::to_string(*length) : std::string(" of a chunked body")));
    }
    if (!wait_for(s.fd, POLLIN, deadline)) {
      throw fail("no complete response within " + std::to_string(timeout.count()) + " ms (" +
                 std::to_string(buf.size()) + " bytes received)");
    }
    const ssize_t n = recv(s.fd, chunk, sizeof chunk, 0);
    if (n > 0) {
      buf.append(chunk, static_cast<std::size_t>(n));
    } else if (n == 0) {
      eof = true;
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      throw fail("recv: " + errno_text(errno));
    }
  }
}

HttpResponse http_get(std::uint16_t port, const std::string& path, std::chrono::milliseconds timeout) {
  return http_request(port, "GET", path, "", timeout);
}

// ---------------------------------------------------------------------------------------
// WebDriver

bool WebDriver::available(std::string& why) {
  why.clear();
  for (const auto& [file, package] : {std::pair{kChromium, "chromium"}, std::pair{kChromedriver, "chromium-driver"}}) {
    if (access(file, X_OK) != 0) {
      why += std::string(why.empty() ? "" : "; ") + file + " is not installed (Debian package " + package +
             ", which ./hil installs)";
    }
  }
  return why.empty();
}

WebDriver::WebDriver(const std::filesystem::path& scratch, std::chrono::milliseconds start_timeout) {
  namespace fs = std::filesystem;
  if (std::string why; !available(why)) throw std::runtime_error("WebDriver: " + why);
  static std::atomic<int> count{0};
  dir_ = scratch / ("webdriver-" + std::to_string(++count));
  fs::remove_all(dir_);
  for (const char* d : {"profile", "tmp", "home", "run"}) fs::create_directories(dir_ / d);
  fs::permissions(dir_ / "run", fs::perms::owner_all, fs::perm_options::replace);
  log_ = dir_ / "chromedriver.log";

  // Everything the child needs, made before fork (the test may have threads).
  std::vector<std::string> env;
  const std::vector<std::pair<std::string, fs::path>> own = {
      {"TMPDIR", dir_ / "tmp"},          {"HOME", dir_ / "home"},
      {"XDG_CONFIG_HOME", dir_ / "home/.config"}, {"XDG_CACHE_HOME", dir_ / "home/.cache"},
      {"XDG_DATA_HOME", dir_ / "home/.local/share"}, {"XDG_RUNTIME_DIR", dir_ / "run"}};
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e;
    const std::string name = kv.substr(0, kv.find('='));
    if (std::none_of(own.begin(), own.end(), [&](const auto& o) { return o.first == name; })) env.push_back(kv);
  }
  for (const auto& [name, path] : own) env.push_back(name + "=" + path.string());
  std::vector<char*> envp;
  for (auto& kv : env) envp.push_back(kv.data());
  envp.push_back(nullptr);
  std::string arg0 = kChromedriver;
  std::string arg1 = "--port=0";  // it picks a free port and prints it
  char* argv[] = {arg0.data(), arg1.data(), nullptr};

  const int log_fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("WebDriver: cannot create " + log_.string() + ": " + errno_text(errno));
  const int null_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);                          // its own group: the destructor kills chromium too
    prctl(PR_SET_PDEATHSIG, SIGKILL);       // a test killed by ctest takes chromedriver along
    if (getppid() != parent) _exit(127);
    if (null_fd >= 0) dup2(null_fd, 0);
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    execve(kChromedriver, argv, envp.data());
    const char msg[] = "webdriver.cpp: execve /usr/bin/chromedriver failed\n";
    [[maybe_unused]] const ssize_t w = write(2, msg, sizeof msg - 1);
    _exit(127);
  }
  const int fork_errno = errno;
  close(log_fd);
  if (null_fd >= 0) close(null_fd);
  if (pid_ < 0) throw std::runtime_error("WebDriver: fork: " + errno_text(fork_errno));
  setpgid(pid_, pid_);  // also here, so that the group exists whichever runs first

  try {
    // 1. the port it printed ("ChromeDriver was started successfully on port 41263."), then
    // 2. GET /status until {"value": {"ready": true}}.
    const auto start = Clock::now();
    const auto deadline = start + start_timeout;
    const std::regex started("started successfully on port ([0-9]+)");
    std::string last_status;
    for (;;) {
      if (reap_if_exited()) {
        throw std::runtime_error("WebDriver: " + std::string(kChromedriver) + " exited with " + status_text(exit_status_) +
                                 " before it was ready; its output (" + log_.string() + "):\n" + tail_of(log_));
      }
      if (Clock::now() >= deadline) {
        throw std::runtime_error(
            "WebDriver: " + std::string(kChromedriver) + " not ready within " + std::to_string(start_timeout.count()) +
            " ms (" + (port_ == 0 ? std::string("it printed no 'started successfully on port N'") : last_status) +
            "); its output (" + log_.string() + "):\n" + tail_of(log_));
      }
      if (port_ == 0) {
        std::ifstream in(log_);
        const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (std::smatch m; std::regex_search(text, m, started)) port_ = static_cast<std::uint16_t>(std::stoi(m[1]));
      }
      if (port_ != 0) {
        try {
          const HttpResponse r = http_get(port_, "/status", milliseconds(2000));
          const auto j = nlohmann::json::parse(r.body, nullptr, false);
          if (r.status == 200 && !j.is_discarded() && j.contains("value") && j["value"].value("ready", false)) break;
          last_status = "last GET /status: HTTP " + std::to_string(r.status) + " " + r.body.substr(0, 300);
        } catch (const std::runtime_error& e) {
          last_status = std::string("last GET /status: ") + e.what();
        }
      }
      std::this_thread::sleep_for(milliseconds(50));
    }

    const nlohmann::json caps = {
        {"capabilities",
         {{"alwaysMatch",
           {{"browserName", "chrome"},
            {"pageLoadStrategy", "normal"},
            {"timeouts", {{"pageLoad", 30000}, {"script", 30000}}},
            {"goog:loggingPrefs", {{"browser", "ALL"}}},
            {"goog:chromeOptions",
             {{"binary", kChromium},
              {"args",
               {"--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-dev-shm-usage", "--window-size=1400,900",
                // DevTools over a pipe, not a port: Chromium quits when chromedriver dies
                // (with a port it would go on, headless, for ever).
                "--remote-debugging-pipe", "--user-data-dir=" + (dir_ / "profile").string()}}}}}}}}};
    const nlohmann::json v = command("POST", "/session", caps, "new session (starting " + std::string(kChromium) + ")");
    if (!v.is_object() || !v.contains("sessionId") || !v["sessionId"].is_string()) {
      throw std::runtime_error("WebDriver new session: no sessionId in " + v.dump().substr(0, 300));
    }
    session_ = v["sessionId"].get<std::string>();
  } catch (...) {
    stop();
    throw;
  }
}

WebDriver::~WebDriver() { stop(); }

void WebDriver::stop() {
  if (!session_.empty() && pid_ > 0) {
    try {
      http_request(port_, "DELETE", "/session/" + session_, "", std::chrono::seconds(10));
    } catch (const std::runtime_error&) {  // the group is killed below anyway
    }
  }
  session_.clear();
  if (pid_ > 0) {
    // SIGTERM, then SIGKILL for whatever of the group is left. The leader is reaped only
    // after the group's kill, so that its pid (the group's id) cannot have been reused.
    kill(-pid_, SIGTERM);
    const auto deadline = Clock::now() + std::chrono::seconds(3);
    siginfo_t info{};
    for (;;) {
      info.si_pid = 0;
      if (waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid == pid_) break;
      if (Clock::now() >= deadline) break;
      std::this_thread::sleep_for(milliseconds(20));
    }
    kill(-pid_, SIGKILL);
    int status = 0;
    if (waitpid(pid_, &status, 0) == pid_) exit_status_ = status;
    // The browser's processes are not our children: wait (2 s at most) until none is alive,
    // so that they write nothing more into the profile removed below.
    for (int i = 0; i < 100 && live_members(pid_) > 0; ++i) std::this_thread::sleep_for(milliseconds(20));
    pid_ = -1;
  }
  std::error_code ec;
  for (const char* d : {"profile", "tmp", "home", "run"}) std::filesystem::remove_all(dir_ / d, ec);
}

bool WebDriver::reap_if_exited() {
  if (pid_ <= 0) return true;
  siginfo_t info{};
  if (waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid != pid_) return false;
  kill(-pid_, SIGKILL);  // its browser, if any is left (the group's id is not reused while the leader is a zombie)
  int status = 0;
  if (waitpid(pid_, &status, 0) == pid_) exit_status_ = status;
  pid_ = -1;
  return true;
}

std::string WebDriver::died_or_tail() {
  // A killed chromedriver's sockets close before it is a zombie: a failed request may come
  // first, so give it a moment (1 s at most) to be seen as exited.
  bool exited = reap_if_exited();
  for (int i = 0; i < 50 && !exited; ++i) {
    std::this_thread::sleep_for(milliseconds(20));
    exited = reap_if_exited();
  }
  const std::string state = exited ? "chromedriver exited with " + status_text(exit_status_) : "chromedriver is still running";
  return "\n" + state + "; its output (" + log_.string() + "):\n" + tail_of(log_);
}

nlohmann::json WebDriver::command(const std::string& method, const std::string& path, const nlohmann::json& body,
                                  const std::string& what, std::chrono::milliseconds timeout) {
  if (pid_ <= 0) throw std::runtime_error("WebDriver " + what + ": chromedriver is not running" + died_or_tail());
  HttpResponse r;
  try {
    r = http_request(port_, method, path, method == "POST" ? body.dump() : std::string(), timeout);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("WebDriver " + what + ": " + e.what() + died_or_tail());
  }
  const auto j = nlohmann::json::parse(r.body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    throw std::runtime_error("WebDriver " + what + ": " + method + " " + path + " answered HTTP " +
                             std::to_string(r.status) + " with no JSON: " + r.body.substr(0, 300) + died_or_tail());
  }
  nlohmann::json v = j.contains("value") ? j["value"] : nlohmann::json();
  if (r.status != 200 || (v.is_object() && v.contains("error"))) {
    // chromedriver's message starts with the error's name already ("javascript error: ...").
    std::string message = v.dump();
    if (v.is_object()) {
      const std::string error = v.value("error", "error");
      message = v.value("message", "");
      if (message.rfind(error, 0) != 0) message = error + ": " + message;
    }
    std::string msg = "WebDriver " + what + " failed (HTTP " + std::to_string(r.status) + "): " + message;
    // Only when it died: for a script's exception its log says nothing more.
    if (reap_if_exited()) msg += died_or_tail();
    throw std::runtime_error(msg);
  }
  return v;
}

void WebDriver::navigate(const std::string& url) {
  command("POST", "/session/" + session_ + "/url", {{"url", url}}, "navigate to " + url);
}

nlohmann::json WebDriver::execute(const std::string& script, const nlohmann::json& args) {
  if (!args.is_array()) throw std::invalid_argument("WebDriver::execute: args must be a JSON array, not " + args.dump());
  return command("POST", "/session/" + session_ + "/execute/sync", {{"script", script}, {"args", args}},
                 "execute script `" + short_script(script) + "`");
}

bool WebDriver::wait_until(const std::string& js_bool, std::chrono::milliseconds timeout) {
  // The newline before ')' keeps a trailing // comment in the expression from eating it.
  const std::string script = "try { return !!(" + js_bool + "\n); } catch (e) { return false; }";
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const nlohmann::json v = execute(script);
    if (v.is_boolean() && v.get<bool>()) return true;
    const auto now = Clock::now();
    if (now >= deadline) return false;
    std::this_thread::sleep_for(std::min<Clock::duration>(milliseconds(100), deadline - now));
  }
}

void WebDriver::screenshot_png(const std::filesystem::path& path) {
  const nlohmann::json v = command("GET", "/session/" + session_ + "/screenshot", nullptr, "screenshot");
  if (!v.is_string()) throw std::runtime_error("WebDriver screenshot: the value is no base64 string: " + v.dump().substr(0, 200));
  std::string png;
  try {
    png = base64_decode(v.get<std::string>());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("WebDriver screenshot: ") + e.what());
  }
  if (png.empty()) throw std::runtime_error("WebDriver screenshot: empty image");
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(png.data(), static_cast<std::streamsize>(png.size()));
  out.close();
  if (!out) throw std::runtime_error("WebDriver screenshot: cannot write " + path.string());
}

nlohmann::json WebDriver::browser_log() {
  nlohmann::json v = command("POST", "/session/" + session_ + "/se/log", {{"type", "browser"}}, "browser log");
  if (!v.is_array()) throw std::runtime_error("WebDriver browser log: not an array: " + v.dump().substr(0, 200));
  return v;
}

std::vector<std::string> WebDriver::console_errors() {
  std::vector<std::string> errors;
  for (const auto& e : browser_log()) {
    if (e.is_object() && e.value("level", "") == "SEVERE") errors.push_back(e.value("message", ""));
  }
  return errors;
}

}  // namespace hil::test
