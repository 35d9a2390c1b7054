#include "hil/node/progress.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <climits>
#include <cstring>

namespace hil::node {

static_assert(sizeof(ProgressReport) == 16 && sizeof(ProgressReport) <= PIPE_BUF, "one write, never split");

ProgressWriter::ProgressWriter(int fd) : fd_(fd) {
  if (fd_ >= 0) fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
}

void ProgressWriter::report(const ProgressReport& r) noexcept {
  if (fd_ < 0) return;
  // A write of at most PIPE_BUF bytes to a pipe is whole or not at all.
  if (::write(fd_, &r, sizeof r) != static_cast<ssize_t>(sizeof r)) ++dropped_;
}

const std::optional<ProgressReport>& ProgressReader::poll() {
  while (true) {
    const ssize_t got = ::read(fd_, partial_ + have_, sizeof partial_ - have_);
    if (got <= 0) break;  // nothing more now (EAGAIN), the writer has gone (0), or an error
    have_ += static_cast<std::size_t>(got);
    if (have_ < sizeof partial_) continue;
    ProgressReport r;
    std::memcpy(&r, partial_, sizeof r);
    latest_ = r;
    have_ = 0;
  }
  return latest_;
}

}  // namespace hil::node
