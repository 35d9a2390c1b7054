#include "hil/launch/process.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <thread>

namespace hil::launch {

std::string Child::describe() const {
  if (running) return "running";
  if (signal != 0) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  return "exited with status " + std::to_string(exit_status);
}

Child spawn(const std::string& name, const std::string& exe, const std::vector<std::string>& args, const std::string& log_path,
            bool progress_pipe, const SpawnOptions& where) {
  // Built before fork(): the child of a threaded launcher must not allocate.
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view var(*e);
    const bool replaced = std::any_of(where.env.begin(), where.env.end(), [&](const std::string& x) {
      return var.substr(0, var.find('=') + 1) == std::string_view(x).substr(0, x.find('=') + 1);
    });
    if (!replaced) envp.push_back(*e);
  }
  for (const auto& e : where.env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  int progress[2] = {-1, -1};
  if (progress_pipe && pipe2(progress, O_CLOEXEC) != 0) throw std::runtime_error("pipe: " + std::string(strerror(errno)));
  const int log_fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("cannot write " + log_path + ": " + strerror(errno));
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork: " + std::string(strerror(errno)));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);     // no orphan if the launcher dies
    if (getppid() != parent) _exit(127);  // it died before prctl took effect
    dup2(log_fd, STDOUT_FILENO);
    dup2(log_fd, STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    if (progress_pipe) {  // dup2 onto itself would keep close-on-exec
      if (progress[1] == kChildProgressFd) fcntl(kChildProgressFd, F_SETFD, 0);
      else dup2(progress[1], kChildProgressFd);
    }
    if (where.cpu >= 0) {
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(where.cpu, &one);
      if (sched_setaffinity(0, sizeof one, &one) != 0)
        dprintf(STDERR_FILENO, "cannot pin to CPU %d: %s\n", where.cpu, strerror(errno));
    }
    const sched_param batch_param{};  // SCHED_BATCH takes priority 0; inherited by every thread and across exec
    if (where.batch && sched_setscheduler(0, SCHED_BATCH, &batch_param) != 0)
      dprintf(STDERR_FILENO, "cannot set SCHED_BATCH: %s\n", strerror(errno));
    if (where.nice != 0 && setpriority(PRIO_PROCESS, 0, where.nice) != 0)
      dprintf(STDERR_FILENO, "cannot set nice %d: %s\n", where.nice, strerror(errno));
    if (where.netns_fd >= 0 && setns(where.netns_fd, CLONE_NEWNET) != 0) {
      dprintf(STDERR_FILENO, "cannot enter the run's network namespace: %s\n", strerror(errno));
      _exit(127);
    }
    execve(exe.c_str(), argv.data(), envp.data());
    dprintf(STDERR_FILENO, "cannot start %s: %s\n", exe.c_str(), strerror(errno));
    _exit(127);
  }
  close(log_fd);
  Child c;
  c.name = name;
  c.pid = pid;
  c.running = true;
  if (progress_pipe) {
    close(progress[1]);
    c.progress_fd = progress[0];
    fcntl(c.progress_fd, F_SETFL, fcntl(c.progress_fd, F_GETFL) | O_NONBLOCK);
  }
  return c;
}

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

bool poll(Child& c) {
  if (!c.running || c.pid <= 0) return true;
  int status = 0;
  const pid_t r = waitpid(c.pid, &status, WNOHANG);
  if (r == c.pid) {
    c.running = false;
    if (WIFSIGNALED(status))
      c.signal = WTERMSIG(status);
    else
      c.exit_status = WEXITSTATUS(status);
  }
  return !c.running;
}

void stop(Child& c, std::chrono::milliseconds grace) {
  if (!c.running || c.pid <= 0) return;
  kill(c.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (std::chrono::steady_clock::now() < deadline) {
    if (poll(c)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(c.pid, SIGKILL);
  int status = 0;
  waitpid(c.pid, &status, 0);
  c.running = false;
  c.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  c.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string executable_dir() { return std::filesystem::canonical("/proc/self/exe").parent_path().string(); }

}  // namespace hil::launch
