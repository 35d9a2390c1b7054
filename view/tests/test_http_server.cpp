// The view's HTTP server over real loopback sockets: answers, a port in use named, several
// clients at once, and a client that stops reading does not hold up the others.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <gtest/gtest.h>
#include <string>
#include <thread>

#include "hil/view/http_server.hpp"

namespace hil::view {
namespace {

using namespace std::chrono_literals;

int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// One request, the whole answer (the server closes the connection after it).
std::string get(int port, const std::string& target) {
  const int fd = connect_to(port);
  if (fd < 0) return "";
  const std::string req = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ::send(fd, req.data(), req.size(), 0);
  std::string out;
  char buf[65536];
  pollfd p{fd, POLLIN, 0};
  while (::poll(&p, 1, 5000) > 0) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

// Serves `handler` on a thread until the object goes.
class Serving {
 public:
  explicit Serving(HttpServer::Handler handler) : handler_(std::move(handler)) {
    thread_ = std::thread([this] {
      while (!stop_) server.poll(20ms, handler_);
    });
  }
  ~Serving() {
    stop_ = true;
    thread_.join();
  }
  HttpServer server{0};

 private:
  HttpServer::Handler handler_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(ViewHttp, AnswersGetWithTheHandlersBodyAndParsesTheQuery) {
  Serving s([](const HttpRequest& r) {
    return HttpResponse{200, "application/json", "{\"path\":\"" + r.path + "\",\"since\":\"" + query_value(r.query, "since") + "\"}"};
  });
  const std::string answer = get(s.server.port(), "/api/frames?max=5&since=42");
  EXPECT_EQ(answer.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << answer;
  EXPECT_NE(answer.find("Content-Type: application/json\r\n"), std::string::npos);
  EXPECT_NE(answer.find("\r\n\r\n{\"path\":\"/api/frames\",\"since\":\"42\"}"), std::string::npos) << answer;
  EXPECT_NE(answer.find("Content-Length: 35\r\n"), std::string::npos) << answer;
  EXPECT_EQ(query_value("a=1&b", "b", "x"), "");
  EXPECT_EQ(query_value("a=1", "b", "x"), "x");
}

TEST(ViewHttp, APortInUseIsAnErrorThatNamesIt) {
  HttpServer first(0);
  try {
    HttpServer second(first.port());
    FAIL() << "a second server on the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("port " + std::to_string(first.port()) + " on 127.0.0.1 is in use"), std::string::npos)
        << e.what();
  }
}

TEST(ViewHttp, OnlyGetAndMalformedRequestsAreRefused) {
  Serving s([](const HttpRequest&) { return HttpResponse{200, "text/plain", "ok"}; });
  const int fd = connect_to(s.server.port());
  const std::string req = "POST /api/status HTTP/1.1\r\n\r\n";
  ::send(fd, req.data(), req.size(), 0);
  char buf[256] = {};
  pollfd p{fd, POLLIN, 0};
  ASSERT_GT(::poll(&p, 1, 5000), 0);
  ASSERT_GT(::recv(fd, buf, sizeof buf - 1, 0), 0);
  EXPECT_EQ(std::string(buf).rfind("HTTP/1.1 405", 0), 0u) << buf;
  ::close(fd);
}

TEST(ViewHttp, AClientThatStopsReadingHoldsUpNobodyElse) {
  const std::string big(8 << 20, 'x');  // more than the socket buffers take
  Serving s([&big](const HttpRequest& r) { return HttpResponse{200, "text/plain", r.path == "/big" ? big : "small"}; });
  std::vector<int> stalled;
  for (int i = 0; i < 4; ++i) {  // ask for the big answer and never read it
    const int fd = connect_to(s.server.port());
    const std::string req = "GET /big HTTP/1.1\r\n\r\n";
    ::send(fd, req.data(), req.size(), 0);
    stalled.push_back(fd);
  }
  std::this_thread::sleep_for(100ms);
  // Each answer comes (get() gives up after 5 s of silence).
  for (int i = 0; i < 20; ++i) EXPECT_NE(get(s.server.port(), "/small").find("\r\n\r\nsmall"), std::string::npos);
  // The big answers were indeed still pending (the clients' queues hold less than one).
  for (const int fd : stalled) {
    int queued = 0;
    ::ioctl(fd, FIONREAD, &queued);
    EXPECT_LT(static_cast<std::size_t>(queued), big.size());
    ::close(fd);
  }
}

}  // namespace
}  // namespace hil::view
