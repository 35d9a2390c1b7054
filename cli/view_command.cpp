#include "view_command.hpp"

#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "hil/launch/prepare.hpp"

namespace hil::cli {

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop_serving{false};

void on_stop_signal() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stop_serving = true; };
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void wait_for_interrupt() {
  on_stop_signal();
  while (!g_stop_serving) std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

// `argv` without --view [PORT] and --run-dir DIR, with --run-dir `run_dir`.
std::vector<std::string> without_view(const std::vector<std::string>& argv, const std::string& run_dir) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.rfind("--view=", 0) == 0 || a.rfind("--run-dir=", 0) == 0) continue;
    if (a == "--run-dir") {
      ++i;
      continue;
    }
    if (a == "--view") {
      if (i + 1 < argv.size() && !argv[i + 1].empty() && argv[i + 1].find_first_not_of("0123456789") == std::string::npos) ++i;
      continue;
    }
    out.push_back(a);
  }
  out.push_back("--run-dir");
  out.push_back(run_dir);
  return out;
}

}  // namespace

void add_view_option(CLI::App* cmd, ViewRequest& v) {
  // Given alone, CLI11 passes one empty value: the default port.
  cmd->add_option_function<std::vector<std::string>>(
         "--view",
         [&v](const std::vector<std::string>& port) {
           v.on = true;
           if (!port.empty() && !port.front().empty()) v.port = std::stoi(port.front());
         },
         "Watch the run live in the browser: serves a page on http://127.0.0.1:PORT/ (default " +
             std::to_string(kDefaultViewPort) + "; 0: any free port) and keeps it up after the run until Ctrl-C (docs/view.md)")
      ->expected(0, 1)
      ->check(CLI::Validator(
          [](std::string& port) {
            if (port.empty()) return std::string();
            const bool digits = port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
            return digits && std::stoi(port) <= 65535 ? std::string() : "a port 0-65535 (0: any free one), not '" + port + "'";
          },
          "PORT"));
}

std::unique_ptr<view::ViewServer> start_live_view(const ViewRequest& v, const std::string& run_dir, const char* who) {
  try {
    auto server = std::make_unique<view::ViewServer>(run_dir, view::FeedMode::kLive, v.port);
    std::cerr << who << ": view: " << server->url() << std::endl;
    return server;
  } catch (const std::exception& e) {
    std::cerr << who << ": error: --view: " << e.what() << "\n";
    return nullptr;
  }
}

void serve_until_interrupted(view::ViewServer& server, const char* who) {
  std::cerr << who << ": view: the run has ended; still serving " << server.url() << " (Ctrl-C to stop)" << std::endl;
  wait_for_interrupt();
}

int run_in_vcan_sandbox(const ViewRequest& v, const std::vector<std::string>& argv, const std::string& iface,
                        const std::string& requested, const std::string& root, const std::string& stem, const char* who) {
  if (!v.on) return launch::reexec_in_vcan_sandbox(argv, iface) ? 2 : 0;
  std::string run_dir;
  if (const std::string e = launch::make_run_dir(requested, root, stem, run_dir); !e.empty()) {
    std::cerr << who << ": error: " << e << "\n";
    return 2;
  }
  const std::unique_ptr<view::ViewServer> server = start_live_view(v, run_dir, who);
  if (!server) {
    fs::remove(run_dir);  // still empty
    return 2;
  }
  g_stop_serving = false;
  on_stop_signal();  // Ctrl-C ends the sandboxed run (its process group) and then the view, not this process at once
  const int status = launch::run_in_vcan_sandbox(without_view(argv, run_dir), iface);
  if (!g_stop_serving) serve_until_interrupted(*server, who);
  return status;
}

void add_view_command(CLI::App& app, ViewOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Open a recorded run in the browser: the page of --view (3D vehicle, errors, attitude, rates, rotor\n"
      "speeds commanded and ESC-reported, saturation, CAN bus load, events, the verdict) with play,\n"
      "pause, seek and speed, and the drill report beside it. Served on 127.0.0.1 until Ctrl-C.\n"
      "The JSON endpoints (/api/status, ...) are in docs/view.md.");
  cmd->add_option("run", o.run, "Run directory (or its run.hlog)")->required();
  cmd->add_option("--port", o.port, "Port on 127.0.0.1 (default " + std::to_string(kDefaultViewPort) + "; 0: any free port)")
      ->check(CLI::Range(0, 65535));
}

int run_view(const ViewOptions& o) {
  std::string dir = o.run;
  if (fs::is_regular_file(dir)) dir = fs::path(dir).parent_path().string();
  if (!fs::is_directory(dir)) {
    std::cerr << "hil view: error: " << o.run << ": no such run directory\n";
    return 2;
  }
  if (!fs::exists(fs::path(dir) / "config.yaml")) {
    std::cerr << "hil view: error: " << dir << " has no config.yaml: hil view needs the run directory (a lone run.hlog: "
              << "hil replay LOG --rerun flies it again into a run directory)\n";
    return 2;
  }
  if (!fs::exists(fs::path(dir) / "run.hlog")) {
    std::cerr << "hil view: error: " << dir << " has no run.hlog (a run flown with --no-record has no log to view)\n";
    return 2;
  }
  try {
    view::ViewServer server(fs::absolute(dir).lexically_normal().string(), view::FeedMode::kRecorded, o.port);
    std::cerr << "hil view: " << dir << ": " << server.url() << " (Ctrl-C to stop)" << std::endl;
    std::cout << server.url() << std::endl;
    wait_for_interrupt();
  } catch (const std::exception& e) {
    std::cerr << "hil view: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace hil::cli
