// The motor wiring of HIL (docs/dronecan.md, "Rotor physics in HIL"): each virtual ESC owns
// its motor and tells the plant, per physics substep, the speed its propeller turns at, over
// a local socket that stands for the three phase wires. It is not CAN: the bus carries only
// what a flight controller sees (esc.Status at 100 Hz), the plant flies on the motor itself.
//
// One SOCK_SEQPACKET connection per ESC on an abstract Unix socket named after the run's DDS
// domain (no file to clean up, unique per run as the domain is); or, when the ESCs run in the
// vcan sandbox's CAN segment and the plant on the host, one TCP connection per ESC (address
// "tcp:ADDR:PORT", in the run's own network namespace), fixed-size messages back to back. A
// killed ESC's connection closes: its motor is then unpowered and the plant lets it coast.
// Non-blocking, no allocation after construction.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hil::plant {

// One message from an ESC: the motor over (t_end_us - count * substep, t_end_us].
struct MotorWiringSample {
  static constexpr int kMaxSubsteps = 16;
  std::uint32_t magic = kMagic;
  std::uint8_t rotor = 0;  // 0-based rotor index (users read 1-based: rotor 1 = index 0)
  std::uint8_t count = 0;  // substeps in this sample (0: a clock jump, e.g. a restarted ESC)
  std::uint8_t hello = 0;  // 1: the connection's first message, names the rotor
  std::uint8_t reserved = 0;
  std::uint32_t motor_flags = 0;  // core::motor_failure_flags of the motor at t_end_us
  std::uint64_t t_end_us = 0;     // the ESC's clock (lockstep: simulation time)
  // sqrt(thrust efficiency) x produced speed at the end of each substep, oldest first: the
  // speed of a healthy rotor with the same thrust (core::MotorModel::effective_speed_radps).
  std::array<double, kMaxSubsteps> effective_speed_radps{};

  static constexpr std::uint32_t kMagic = 0x31574D48;  // "HMW1"
};

// The run's wiring address: `configured` (RunConfig::motor_wiring, "tcp:ADDR:PORT") or, when
// empty, the abstract socket name of the domain (the leading NUL is added by the library).
std::string motor_wiring_address(std::uint32_t dds_domain_id, const std::string& configured);

// Plant side: accepts the ESCs' connections and keeps each rotor's newest sample.
class MotorWiringServer {
 public:
  struct Rotor {
    bool connected = false;
    bool has_sample = false;  // since it (re)connected
    MotorWiringSample last;
    std::uint64_t samples = 0, connects = 0, disconnects = 0;
  };

  // Throws std::system_error naming the address when it cannot listen.
  MotorWiringServer(const std::string& address, int n_rotors);
  ~MotorWiringServer();
  MotorWiringServer(const MotorWiringServer&) = delete;
  MotorWiringServer& operator=(const MotorWiringServer&) = delete;

  // Accepts new connections and reads every sample that arrived, waiting at most
  // timeout_ms for the first event. Returns true when anything changed.
  bool poll(int timeout_ms);
  // Lockstep: polls until every connected rotor outside skip_mask has a sample up to
  // t_end_us, or timeout_ms passed. Returns the mask of connected rotors still missing.
  std::uint32_t wait_for(std::uint64_t t_end_us, int timeout_ms, std::uint32_t skip_mask);
  const Rotor& rotor(int i) const { return rotors_[static_cast<std::size_t>(i)]; }
  int rotor_count() const { return static_cast<int>(rotors_.size()); }
  int connected_count() const;
  // Malformed messages, unknown rotors, a second connection for a connected rotor: counted.
  std::uint64_t bad_messages() const { return bad_messages_; }

 private:
  void read_connection(std::size_t slot);
  void take(std::size_t& slot, const MotorWiringSample& s);  // may close another slot: `slot` follows
  void close_slot(std::size_t slot);

  int listen_fd_ = -1;
  bool stream_ = false;  // TCP: a message may arrive in pieces
  std::vector<Rotor> rotors_;
  // Connections, by slot, and the rotors each one named in its hellos.
  std::vector<int> fds_;
  std::vector<std::uint32_t> rotors_of_slot_;  // bit r: rotor r's hello came on that connection
  struct Partial {  // TCP: the bytes of a message not complete yet
    MotorWiringSample sample;
    std::size_t have = 0;
  };
  std::vector<Partial> partial_of_slot_;
  std::uint64_t bad_messages_ = 0;
};

// The plant's rotors in HIL: the speed of each rotor at each physics substep of a tick, from
// its ESC's samples. A rotor whose ESC is gone (connection closed, or no sample for this
// tick) is an unpowered motor: it coasts down from where it was with the seed 000 Sec. VII
// decay (thrust halves every t_1/2, so the speed every 2 t_1/2).
class WiredRotors {
 public:
  WiredRotors(int n_rotors, int substeps, double substep_s, double failure_half_life_s);
  // Speeds at t = 0 (e.g. hover), before the first sample.
  void reset(int rotor, double speed_radps);
  // The tick ending at t_end_us. Lockstep: a sample must end exactly there (its last
  // `substeps` values are the tick; fewer, e.g. an ESC that joined mid-tick, coast first).
  // Real time: the newest sample's last speed, held over the tick.
  void tick(const MotorWiringServer& wiring, std::uint64_t t_end_us, bool lockstep);
  double speed_radps(int substep, int rotor) const { return speeds_[static_cast<std::size_t>(substep * n_ + rotor)]; }
  bool coasting(int rotor) const { return coasting_[static_cast<std::size_t>(rotor)] != 0; }
  int substeps() const { return substeps_; }

 private:
  int n_, substeps_;
  double coast_factor_;         // per substep
  std::vector<double> speeds_;  // [substep][rotor]
  std::vector<double> last_radps_;
  std::vector<char> coasting_;
};

// ESC side: one connection to the plant; connect() is cheap to retry. The ESCs of one
// process (EscGroupNode) share one: each send() queues its sample, and flush() sends them all
// in one system call (in the vcan sandbox each costs ~40 us, and each packet more).
class MotorWiringClient {
 public:
  MotorWiringClient(const std::string& address, int rotor);
  MotorWiringClient(const std::string& address, std::vector<int> rotors);  // rotors.size() <= 16
  ~MotorWiringClient();
  MotorWiringClient(const MotorWiringClient&) = delete;
  MotorWiringClient& operator=(const MotorWiringClient&) = delete;

  bool connect();  // true when connected (now or already)
  bool connected() const { return fd_ >= 0; }
  // One rotor: sends `sample` (as that rotor's). Several: queues it (sample.rotor says
  // whose) until flush(). A failure closes the connection (counted), to be re-connected.
  bool send(MotorWiringSample sample);
  bool flush();
  std::uint64_t send_failures() const { return send_failures_; }

 private:
  std::string address_;
  std::vector<int> rotors_;
  int fd_ = -1;
  std::array<MotorWiringSample, 2 * MotorWiringSample::kMaxSubsteps> queue_{};  // room for a hello and a sample each
  std::size_t queued_ = 0;
  std::uint64_t send_failures_ = 0;
};

}  // namespace hil::plant
