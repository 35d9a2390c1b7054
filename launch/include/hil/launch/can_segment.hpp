// HIL on a kernel without SocketCAN: only the CAN segment (the bridge, the virtual ESCs and a
// drill's babbling node) runs inside the user-mode-Linux vcan sandbox, where one CPU carries
// every process and a context switch costs about 100 us; plant, controller and ground station
// run on the host at native speed. DDS crosses into the sandbox over a veth pair in a network
// namespace the run makes (RunNetns), so no traffic leaves the namespaces of the run. The
// launcher starts, signals and stops the processes inside through an agent in the sandbox
// (run_segment_agent), over TCP on that veth.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hil/launch/process.hpp"

namespace hil::launch {

// A network namespace of the run's own, held by a file descriptor: it vanishes with the last
// process in it, also when the launcher is killed. It holds lo (up) and a veth pair: the host
// end has kHostAddr/30, the other end (kSandboxVeth) is handed to user-mode Linux, whose
// vec0 takes kSandboxAddr/30. Nothing is routed out of it.
class RunNetns {
 public:
  static constexpr const char* kHostAddr = "10.200.0.1";
  static constexpr const char* kSandboxAddr = "10.200.0.2";
  static constexpr const char* kSandboxVeth = "hil-uml";
  static constexpr int kMotorWiringPort = 7390;  // the plant's, on kHostAddr (below every DDS port)

  RunNetns();  // throws std::runtime_error saying which step failed
  ~RunNetns();
  RunNetns(const RunNetns&) = delete;
  RunNetns& operator=(const RunNetns&) = delete;

  int fd() const { return fd_; }
  // A TCP socket listening on kHostAddr inside the namespace; `port` is the one it got.
  int listen_on_host_addr(std::uint16_t& port) const;

 private:
  int fd_ = -1;
};

// Whether this process may make a network namespace (tried once) and has ip(8) for the veth
// pair, which the CAN segment needs; else HIL runs wholly inside the sandbox, as before.
bool can_make_run_netns();

// The Fast DDS profile of one side: UDPv4 on `own_addr` only (and shared memory between the
// host's processes when `shm`), discovery by unicast to both sides' addresses.
std::string segment_dds_profile(const std::string& own_addr, bool shm);

class CanSegment {
 public:
  // Makes the namespace, writes RUN/dds-host.xml and RUN/dds-sandbox.xml, boots the sandbox
  // (its output in RUN/sandbox.log) and waits for its agent; throws when it does not come.
  CanSegment(const std::string& run_dir, const std::string& can_iface, std::chrono::seconds boot_timeout);
  ~CanSegment();  // shut_down()
  CanSegment(const CanSegment&) = delete;
  CanSegment& operator=(const CanSegment&) = delete;

  // How the host's nodes of this run are spawned: in the namespace, with the host profile.
  SpawnOptions host_side() const;

  // Starts `exe args...` inside the sandbox (its output in log_path; SCHED_BATCH if `batch`);
  // throws when it cannot.
  Child spawn(const std::string& name, const std::string& exe, const std::vector<std::string>& args, const std::string& log_path,
              bool batch);
  void signal(const Child& c, int sig);
  bool poll(Child& c);                                   // true when `c` is no longer running, as launch::poll
  void stop(Child& c, std::chrono::milliseconds grace);  // SIGTERM, then SIGKILL
  // Stops whatever still runs inside, then the sandbox itself.
  void shut_down();

 private:
  void send(const std::string& line);
  // Reads what the agent reported, waiting at most `wait`; false when the agent is gone.
  bool receive(std::chrono::milliseconds wait);
  void on_line(const std::string& line);

  std::string run_dir_;
  RunNetns netns_;
  Child sandbox_;
  int sock_ = -1;
  std::string inbox_;
  struct Remote {
    int pid = -1;
    bool running = false;
    int exit_status = -1, signal = 0;
    std::string error;  // a spawn the agent could not carry out
  };
  std::map<std::string, Remote> remote_;  // by name, as the agent last reported
  bool agent_gone_ = false;
};

// The agent, inside the sandbox: connects to host:port, then starts, signals and reports the
// processes the launcher asks for until told to quit or the connection drops (the launcher
// died), and then stops them all. Returns the exit status.
int run_segment_agent(const std::string& host, std::uint16_t port, std::ostream& log);

}  // namespace hil::launch
