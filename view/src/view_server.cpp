#include "hil/view/view_server.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hil/config/airframe_file.hpp"

namespace hil::view {

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The page's libraries, from Debian's packages (./hil installs them).
const std::map<std::string, std::string>& libraries() {
  static const std::map<std::string, std::string> files = {
      {"/lib/three.min.js", "/usr/share/javascript/three/three.min.js"},           // libjs-three
      {"/lib/dygraph.min.js", "/usr/share/javascript/dygraphs/dygraph.min.js"},    // libjs-dygraphs
      {"/lib/dygraph.min.css", "/usr/share/javascript/dygraphs/dygraph.min.css"},  // libjs-dygraphs
  };
  return files;
}

std::string content_type(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".png") return "image/png";
  return "application/octet-stream";
}

HttpResponse file_response(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) return {404, "text/plain; charset=utf-8", path + " cannot be read (is its Debian package installed?)\n"};
  std::ostringstream s;
  s << in.rdbuf();
  return {200, content_type(path), s.str()};
}

std::uint64_t number(const std::string& text, std::uint64_t fallback) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  return end != text.c_str() && *end == '\0' ? v : fallback;
}

std::string waiting_status(const std::string& run_dir, const std::string& why) {
  nlohmann::json j = {{"run", run_dir}, {"mode", "live"}, {"state", "waiting"}, {"sim_time_s", 0.0},
                      {"position_error_m", nullptr}, {"controller_mode", nullptr}, {"verdict", nullptr}, {"frames", 0},
                      {"events", 0}};
  if (!why.empty()) j["waiting_for"] = why;
  return j.dump();
}

}  // namespace

std::string web_dir() {
  const char* home = std::getenv("HIL_HOME");
  return std::string(home != nullptr && *home ? home : HIL_SOURCE_DIR) + "/view/web";
}

HttpResponse route(const HttpRequest& req, RunFeed* feed, const std::string& run_dir, const std::string& web,
                   const std::string& waiting_for) {
  const std::string& p = req.path;
  if (p == "/" || p == "/index.html") return file_response(web + "/index.html");
  if (p == "/view.js" || p == "/view.css") return file_response(web + p);
  if (const auto lib = libraries().find(p); lib != libraries().end()) return file_response(lib->second);
  if (p == "/api/status") return {200, "application/json", feed ? feed->status_json() : waiting_status(run_dir, waiting_for)};
  if (feed == nullptr && p.rfind("/api/", 0) == 0)
    return {503, "text/plain; charset=utf-8", "the run is not configured yet (no " + run_dir + "/config.yaml)\n"};
  if (p == "/api/run") return {200, "application/json", feed->run_json()};
  if (p == "/api/frames")
    return {200, "application/json", feed->frames_json(number(query_value(req.query, "since"), 0), number(query_value(req.query, "max"), 2000))};
  if (p == "/api/events") return {200, "application/json", feed->events_json(number(query_value(req.query, "since"), 0))};
  if (p == "/api/report") {
    if (std::optional<std::string> r = feed->report_json()) return {200, "application/json", *r};
    return {404, "text/plain; charset=utf-8", "no report (yet): " + run_dir + "/report.json\n"};
  }
  return {404, "text/plain; charset=utf-8", "not found: " + p + "\n"};
}

ViewServer::ViewServer(const std::string& run_dir, FeedMode mode, int port)
    : run_dir_(run_dir), mode_(mode), web_(web_dir()), http_(port) {
  if (mode_ == FeedMode::kRecorded) {
    feed_ = std::make_unique<RunFeed>(run_dir_, mode_);
    feed_->poll();
  }
  thread_ = std::thread([this] { serve(); });
}

ViewServer::~ViewServer() {
  stop_ = true;
  thread_.join();
}

void ViewServer::serve() {
  auto next_poll = std::chrono::steady_clock::now();
  const HttpServer::Handler handler = [this](const HttpRequest& req) { return route(req, feed_.get(), run_dir_, web_, feed_error_); };
  while (!stop_) {
    http_.poll(50ms, handler);
    if (mode_ == FeedMode::kRecorded || std::chrono::steady_clock::now() < next_poll) continue;
    next_poll = std::chrono::steady_clock::now() + 100ms;  // the log is flushed every 100 ms
    if (!feed_ && fs::exists(run_dir_ + "/config.yaml")) {
      try {
        feed_ = std::make_unique<RunFeed>(run_dir_, mode_);
      } catch (const config::ConfigError& e) {
        feed_error_ = e.what();  // a config.yaml still being written: again at the next poll
      }
    }
    if (feed_) feed_->poll();
  }
}

}  // namespace hil::view
