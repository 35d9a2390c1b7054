// Child processes of a run: started with their output in the run directory, stopped
// cleanly (SIGTERM, then SIGKILL), never left behind (they die with the launcher).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace hil::launch {

struct Child {
  std::string name;
  pid_t pid = -1;
  int progress_fd = -1;  // read end of the child's progress pipe (node/progress.hpp), else -1
  bool running = false;
  int exit_status = -1;     // valid when !running and signal == 0
  int signal = 0;           // the signal that ended it, 0 if it exited
  bool in_sandbox = false;  // runs in the vcan sandbox's CAN segment (pid -1 here)

  std::string describe() const;  // "exited with status 3", "killed by signal 9 (Killed)"
};

// Where a child runs beyond its command line: variables added to this process's environment
// (NAME=VALUE), the network namespace it enters (an open /proc/.../ns/net, or -1: ours),
// the one CPU it runs on (-1: any of ours) and its nice value; the threads it starts inherit
// both.
struct SpawnOptions {
  std::vector<std::string> env;
  int netns_fd = -1;
  int cpu = -1;
  int nice = 0;
  bool batch = false;  // SCHED_BATCH: its threads, when woken, wait for the running one's turn to end
};

// The CPUs this process may run on (its affinity mask), lowest first.
std::vector<int> allowed_cpus();

// The child's end of its progress pipe: pass `--progress-fd 3` to a node spawned with one.
inline constexpr int kChildProgressFd = 3;

// Starts `exe args...`; stdout and stderr go to log_path. With `progress_pipe`, the child's
// fd kChildProgressFd is the write end of a pipe whose read end is Child::progress_fd.
Child spawn(const std::string& name, const std::string& exe, const std::vector<std::string>& args, const std::string& log_path,
            bool progress_pipe, const SpawnOptions& where = {});

// Non-blocking: updates `c` if it has ended. Returns true when it is no longer running.
bool poll(Child& c);

// SIGTERM, wait up to `grace`, then SIGKILL; always reaps.
void stop(Child& c, std::chrono::milliseconds grace);

// Directory of the running executable (the node binaries sit beside `hil`).
std::string executable_dir();

}  // namespace hil::launch
