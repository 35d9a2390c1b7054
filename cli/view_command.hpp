// `hil view RUN`: a recorded run in the browser; `--view [PORT]` of `hil fly` and `hil drill`:
// the same page live while the run flies (docs/view.md).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "hil/view/view_server.hpp"

namespace hil::cli {

inline constexpr int kDefaultViewPort = 8765;

// --view [PORT] of a run command.
struct ViewRequest {
  bool on = false;
  int port = kDefaultViewPort;
  bool linger = true;  // after the run, serve until Ctrl-C (not in `hil bench loop --view`)
};
void add_view_option(CLI::App* cmd, ViewRequest& v);

// Serves the live view of `run_dir` and prints its URL; nullptr after printing why not
// (e.g. the port is in use).
std::unique_ptr<view::ViewServer> start_live_view(const ViewRequest& v, const std::string& run_dir, const char* who);

// After the run: the page stays up (with the verdict) until Ctrl-C or SIGTERM.
void serve_until_interrupted(view::ViewServer& server, const char* who);

// A HIL run where this kernel has no SocketCAN: the same command line inside the vcan
// sandbox. Without --view this process is replaced by it. With --view the run directory is
// made here (`requested`, or ROOT/<time>-<stem>), the run flies inside the sandbox (`argv`
// without --view, with --run-dir) and the view is served from here, following the run
// directory the sandbox writes. Returns the run's exit status (2 when it could not start).
int run_in_vcan_sandbox(const ViewRequest& v, const std::vector<std::string>& argv, const std::string& iface,
                        const std::string& requested, const std::string& root, const std::string& stem, const char* who);

struct ViewOptions {
  std::string run;  // run directory (or its run.hlog)
  int port = kDefaultViewPort;
};
void add_view_command(CLI::App& app, ViewOptions& o);
int run_view(const ViewOptions& o);

}  // namespace hil::cli
