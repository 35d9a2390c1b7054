// A small HTTP/1.1 server for the view: GET only, on 127.0.0.1 only, one thread, non-blocking
// sockets under poll(2). Each connection gets one answer and is closed. A client that stops
// reading holds only its own connection (closed after kIdleTimeout); at most kMaxConnections
// are open, further clients wait in the listen queue.
#pragma once

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::view {

struct HttpRequest {
  std::string method;  // "GET"
  std::string path;    // "/api/frames"
  std::string query;   // "since=10&max=100" (without '?')
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

// The value of `key` in a query string ("since=10&max=5", "since") -> "10"; `fallback` if absent.
std::string query_value(const std::string& query, const std::string& key, const std::string& fallback = "");

class HttpServer {
 public:
  static constexpr int kMaxConnections = 32;
  static constexpr std::chrono::seconds kIdleTimeout{10};
  static constexpr std::size_t kMaxRequestBytes = 16 * 1024;

  using Handler = std::function<HttpResponse(const HttpRequest&)>;

  // Listens on 127.0.0.1:`port` (0: a free port). Throws std::runtime_error naming the port
  // ("port 8765 on 127.0.0.1 is in use ...").
  explicit HttpServer(int port);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const { return port_; }
  // Accepts, reads, answers and writes for at most `timeout` (returns earlier after activity).
  void poll(std::chrono::milliseconds timeout, const Handler& handler);

 private:
  struct Connection {
    int fd = -1;
    std::string in;
    std::string out;
    std::size_t sent = 0;
    bool answered = false;
    std::chrono::steady_clock::time_point last_activity;
  };
  void accept_all();
  void read_from(Connection& c, const Handler& handler);
  static void write_to(Connection& c);

  int listen_fd_ = -1;
  int port_ = 0;
  std::vector<Connection> connections_;
};

}  // namespace hil::view
