#pragma once
// aa-gateway's event loop: one thread, poll() over the rotctld listener and
// clients, the metrics listener and its connections, and the LCM socket.
// Memory is bounded: at most max_clients rotctld clients, each with a line
// buffer of 4 KiB and at most ~8 KiB of pending output (a client that does
// not read its replies is not read from), one command in flight per client.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "aa/gw/line_framer.hpp"
#include "aa/gw/mount_view.hpp"
#include "aa/gw/rotator.hpp"
#include "aamsg/align_event_t.hpp"
#include "aamsg/command_ack_t.hpp"

namespace aa::gw {

struct GatewayConfig {
  RotatorConfig rotator;
  std::chrono::milliseconds ack_timeout{1500};   // below rotctl's 2 s, so the client hears RPRT -5 first
  std::size_t max_clients = 64;
  std::size_t max_line_bytes = 1024;
  std::chrono::seconds idle_timeout{600};       // a client that neither sends nor reads for this long is closed
};

class Gateway {
 public:
  // Takes the listening sockets (non-blocking) and closes them at the end.
  Gateway(const GatewayConfig& config, lcm::LCM& lcm, int rotctld_fd, int metrics_fd);
  ~Gateway();
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;

  // Serves until stop becomes non-zero (set by a signal handler).
  void run(const volatile std::sig_atomic_t& stop);

 private:
  struct Pending {
    RotRequest request;
    int32_t seq = 0;
    int8_t kind = 0;
    SteadyClock::time_point deadline{};
  };
  struct Client {
    int fd = -1;
    uint64_t id = 0;
    LineFramer in;
    std::string out;
    bool peer_closed = false;  // read returned 0: answer what is there, then close
    bool quitting = false;     // sent q: close once the output is out
    bool failed = false;       // a socket error: close now
    bool drained = false;      // serve() found no complete line left
    std::optional<Pending> pending;
    SteadyClock::time_point last_progress{};
  };
  struct HttpClient {
    int fd = -1;
    std::string in;
    std::string out;
    bool answered = false;
    bool failed = false;
    SteadyClock::time_point opened{};
  };
  // A command whose client went away before its ack: counted as dropped if
  // it is never acked; a move accepted with nobody left to stop it is stopped.
  struct Orphan {
    int32_t seq = 0;
    int8_t kind = 0;
    bool stop_if_accepted = false;
    SteadyClock::time_point deadline{};
  };

  void on_servo(const lcm::ReceiveBuffer*, const std::string&, const aamsg::servo_status_t* m);
  void on_align(const lcm::ReceiveBuffer*, const std::string&, const aamsg::align_status_t* m);
  void on_align_event(const lcm::ReceiveBuffer*, const std::string&, const aamsg::align_event_t* m);
  void on_fault(const lcm::ReceiveBuffer*, const std::string&, const aamsg::fault_status_t* m);
  void on_link(const lcm::ReceiveBuffer*, const std::string&, const aamsg::link_quality_t* m);
  void on_ack(const lcm::ReceiveBuffer*, const std::string&, const aamsg::command_ack_t* m);

  void accept_rotctld();
  void accept_http();
  void read_client(Client& client);
  void serve(Client& client);
  void flush(Client& client);
  bool finished(Client& client);
  void close_client(Client& client);
  void serve_http(HttpClient& http);
  void expire(SteadyClock::time_point now);
  int32_t send_command(aamsg::command_t command);
  void note_motion(int8_t kind, bool accepted, uint64_t client_id);
  int poll_timeout_ms(SteadyClock::time_point now) const;

  GatewayConfig config_;
  lcm::LCM& lcm_;
  int rotctld_fd_;
  int metrics_fd_;
  MountView mount_;
  std::list<Client> clients_;
  std::list<HttpClient> http_clients_;
  std::vector<Orphan> orphans_;
  uint64_t next_client_id_ = 1;
  int32_t next_seq_;
  std::optional<uint64_t> mover_id_;  // the client whose move is the mount's last motion command
  SteadyClock::time_point now_{};
};

}  // namespace aa::gw
