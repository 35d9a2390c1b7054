// The view of one run (docs/view.md): the page, its libraries and the JSON endpoints, served
// on 127.0.0.1 by one background thread that also follows the run (run_feed.hpp). Live, the
// run directory may not hold its configuration yet (a HIL run in the sandbox writes it): the
// feed starts once RUN/config.yaml is there, and the status says "waiting" until then.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "hil/view/http_server.hpp"
#include "hil/view/run_feed.hpp"

namespace hil::view {

// Where the page's files are: view/web of $HIL_HOME, else of the source tree.
std::string web_dir();

// The answer to one request of the view; `feed` nullptr while the run is not configured yet
// (`waiting_for`: why, if known).
HttpResponse route(const HttpRequest& req, RunFeed* feed, const std::string& run_dir, const std::string& web,
                   const std::string& waiting_for = "");

class ViewServer {
 public:
  // Listens at once (throws std::runtime_error naming a port in use) and starts serving.
  // Recorded: reads the whole log first (throws config::ConfigError for a run directory
  // without its configuration).
  ViewServer(const std::string& run_dir, FeedMode mode, int port);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  std::string url() const { return "http://127.0.0.1:" + std::to_string(http_.port()) + "/"; }

 private:
  void serve();

  std::string run_dir_;
  FeedMode mode_;
  std::string web_;
  HttpServer http_;
  std::unique_ptr<RunFeed> feed_;  // owned by the thread once it runs
  std::string feed_error_;         // why the feed could not start (live: retried)
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace hil::view
