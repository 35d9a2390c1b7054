#include "hil/view/http_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace hil::view {

namespace {

const char* reason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 413:
      return "Payload Too Large";
    default:
      return "Error";
  }
}

std::string serialize(const HttpResponse& r) {
  std::string out = "HTTP/1.1 " + std::to_string(r.status) + " " + reason(r.status) + "\r\nContent-Type: " + r.content_type +
                    "\r\nContent-Length: " + std::to_string(r.body.size()) +
                    "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
  out += r.body;
  return out;
}

HttpResponse plain(int status, const std::string& text) { return {status, "text/plain; charset=utf-8", text + "\n"}; }

// "GET /api/frames?since=3 HTTP/1.1\r\n..." -> the request; false when it is not one.
bool parse_request_line(const std::string& in, HttpRequest& req) {
  const std::size_t eol = in.find("\r\n");
  const std::size_t sp1 = in.find(' ');
  const std::size_t sp2 = sp1 == std::string::npos ? std::string::npos : in.find(' ', sp1 + 1);
  if (eol == std::string::npos || sp2 == std::string::npos || sp2 > eol) return false;
  req.method = in.substr(0, sp1);
  const std::string target = in.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::size_t q = target.find('?');
  req.path = target.substr(0, q);
  req.query = q == std::string::npos ? "" : target.substr(q + 1);
  return !req.path.empty() && req.path[0] == '/';
}

}  // namespace

std::string query_value(const std::string& query, const std::string& key, const std::string& fallback) {
  std::size_t at = 0;
  while (at <= query.size()) {
    const std::size_t amp = std::min(query.find('&', at), query.size());
    const std::string pair = query.substr(at, amp - at);
    const std::size_t eq = pair.find('=');
    if (pair.substr(0, eq) == key) return eq == std::string::npos ? "" : pair.substr(eq + 1);
    at = amp + 1;
  }
  return fallback;
}

HttpServer::HttpServer(int port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("cannot open a socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // 127.0.0.1 only: the view is never on another address
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd_, 64) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    if (err == EADDRINUSE)
      throw std::runtime_error("port " + std::to_string(port) + " on 127.0.0.1 is in use (another view or program has it); " +
                               "give another port, or 0 for any free one");
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(err));
  }
  socklen_t len = sizeof addr;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

HttpServer::~HttpServer() {
  for (const Connection& c : connections_) ::close(c.fd);
  ::close(listen_fd_);
}

void HttpServer::poll(std::chrono::milliseconds timeout, const Handler& handler) {
  std::vector<pollfd> fds;
  const bool can_accept = connections_.size() < static_cast<std::size_t>(kMaxConnections);
  fds.push_back({can_accept ? listen_fd_ : -1, POLLIN, 0});
  for (const Connection& c : connections_) fds.push_back({c.fd, static_cast<short>(c.answered ? POLLOUT : POLLIN), 0});
  ::poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
  const auto now = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < connections_.size(); ++i) {
    Connection& c = connections_[i];
    const short ev = fds[i + 1].revents;
    if (ev & (POLLIN | POLLHUP | POLLERR)) read_from(c, handler);
    if (c.answered && c.fd >= 0 && (ev & (POLLOUT | POLLERR))) write_to(c);
    if (ev != 0) c.last_activity = now;
    if (c.fd >= 0 && now - c.last_activity > kIdleTimeout) {  // a client that stopped reading
      ::close(c.fd);
      c.fd = -1;
    }
  }
  std::erase_if(connections_, [](const Connection& c) { return c.fd < 0; });
  if (fds[0].revents & POLLIN) accept_all();
}

void HttpServer::accept_all() {
  while (connections_.size() < static_cast<std::size_t>(kMaxConnections)) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    connections_.push_back({fd, "", "", 0, false, std::chrono::steady_clock::now()});
  }
}

void HttpServer::read_from(Connection& c, const Handler& handler) {
  if (c.answered) return;
  char buf[4096];
  const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
  if (n <= 0) {
    if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      ::close(c.fd);
      c.fd = -1;
    }
    return;
  }
  c.in.append(buf, static_cast<std::size_t>(n));
  HttpResponse response;
  if (c.in.size() > kMaxRequestBytes) {
    response = plain(413, "request too large");
  } else if (c.in.find("\r\n\r\n") == std::string::npos) {
    return;  // the headers are not complete yet
  } else if (HttpRequest req; !parse_request_line(c.in, req)) {
    response = plain(400, "not an HTTP request");
  } else if (req.method != "GET" && req.method != "HEAD") {
    response = plain(405, "only GET");
  } else {
    response = handler(req);
    if (req.method == "HEAD") response.body.clear();
  }
  c.out = serialize(response);
  c.answered = true;
  write_to(c);
}

void HttpServer::write_to(Connection& c) {
  while (c.sent < c.out.size()) {
    const ssize_t n = ::send(c.fd, c.out.data() + c.sent, c.out.size() - c.sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) return;  // the client reads slowly: later
      break;
    }
    c.sent += static_cast<std::size_t>(n);
  }
  ::close(c.fd);  // all sent, or the client is gone
  c.fd = -1;
}

}  // namespace hil::view
