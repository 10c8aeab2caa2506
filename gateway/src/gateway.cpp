#include "aa/gw/gateway.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <ctime>

#include "aa/gw/http.hpp"
#include "aa/gw/metrics.hpp"
#include "aa/gw/net.hpp"

namespace aa::gw {
namespace {

constexpr std::size_t kLineBufferBytes = 4096;
constexpr std::size_t kOutputHighWater = 8192;  // stop reading a client whose replies pile up
constexpr std::size_t kMaxHttpClients = 16;
constexpr auto kHttpTimeout = std::chrono::seconds(10);

int64_t unix_now_s() { return static_cast<int64_t>(std::time(nullptr)); }

int64_t utime_now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

Gateway::Gateway(const GatewayConfig& config, lcm::LCM& lcm, int rotctld_fd, int metrics_fd)
    : config_(config),
      lcm_(lcm),
      rotctld_fd_(rotctld_fd),
      metrics_fd_(metrics_fd),
      // Another sender's acks must not answer ours: start where no other
      // gateway instance likely is.
      next_seq_(static_cast<int32_t>(utime_now() % 1'000'000'000) + 1) {
  lcm_.subscribe("AA_SERVO", &Gateway::on_servo, this);
  lcm_.subscribe("AA_ALIGN", &Gateway::on_align, this);
  lcm_.subscribe("AA_ALIGN_EVENT", &Gateway::on_align_event, this);
  lcm_.subscribe("AA_FAULT", &Gateway::on_fault, this);
  lcm_.subscribe("AA_LINK_QUALITY", &Gateway::on_link, this);
  lcm_.subscribe("AA_COMMAND_ACK", &Gateway::on_ack, this);
}

Gateway::~Gateway() {
  for (Client& c : clients_) close(c.fd);
  for (HttpClient& h : http_clients_) close(h.fd);
  close(rotctld_fd_);
  close(metrics_fd_);
}

void Gateway::on_servo(const lcm::ReceiveBuffer*, const std::string&, const aamsg::servo_status_t* m) {
  mount_.servo.set(*m, SteadyClock::now());
}
void Gateway::on_align(const lcm::ReceiveBuffer*, const std::string&, const aamsg::align_status_t* m) {
  mount_.align.set(*m, SteadyClock::now());
}
void Gateway::on_align_event(const lcm::ReceiveBuffer*, const std::string&, const aamsg::align_event_t* m) {
  mount_.on_align_event(*m);
}
void Gateway::on_fault(const lcm::ReceiveBuffer*, const std::string&, const aamsg::fault_status_t* m) {
  mount_.fault.set(*m, SteadyClock::now());
}
void Gateway::on_link(const lcm::ReceiveBuffer*, const std::string&, const aamsg::link_quality_t* m) {
  mount_.link.set(*m, SteadyClock::now());
  mount_.g826.on_sample(*m, unix_now_s());
}

void Gateway::on_ack(const lcm::ReceiveBuffer*, const std::string&, const aamsg::command_ack_t* ack) {
  const bool accepted = ack->result == aamsg::command_ack_t::RESULT_ACCEPTED;
  for (Client& c : clients_) {
    if (c.pending && c.pending->seq == ack->seq && c.pending->kind == ack->kind) {
      c.out += render_reply(c.pending->request, reply_to_ack(*ack));
      c.pending.reset();
      c.last_progress = SteadyClock::now();
      note_motion(ack->kind, accepted, c.id);
      return;  // served again in the loop
    }
  }
  const auto orphan = std::find_if(orphans_.begin(), orphans_.end(),
                                   [&](const Orphan& o) { return o.seq == ack->seq && o.kind == ack->kind; });
  if (orphan == orphans_.end()) return;  // not ours, or too late
  const bool stop = orphan->stop_if_accepted && accepted;
  orphans_.erase(orphan);
  note_motion(ack->kind, accepted, 0);
  if (stop) {
    orphans_.push_back({send_command(stop_command()), aamsg::command_t::KIND_STOP, false, SteadyClock::now() + config_.ack_timeout});
  }
}

void Gateway::note_motion(int8_t kind, bool accepted, uint64_t client_id) {
  if (!accepted) return;
  if (kind == aamsg::command_t::KIND_JOG) {
    mover_id_ = client_id;
  } else if (kind == aamsg::command_t::KIND_GOTO || kind == aamsg::command_t::KIND_STOP) {
    mover_id_.reset();
  }
}

int32_t Gateway::send_command(aamsg::command_t command) {
  command.seq = next_seq_;
  next_seq_ = next_seq_ == INT32_MAX ? 1 : next_seq_ + 1;
  command.utime = utime_now();
  lcm_.publish("AA_COMMAND", &command);
  ++mount_.commands_sent;
  return command.seq;
}

void Gateway::accept_rotctld() {
  for (;;) {
    const int fd = accept_client(rotctld_fd_);
    if (fd < 0) return;
    if (clients_.size() >= config_.max_clients) {
      close(fd);  // full: the client sees the connection close at once rather than hang
      continue;
    }
    clients_.push_back(Client{fd, next_client_id_++, LineFramer(config_.max_line_bytes, kLineBufferBytes), {}, false,
                              false, false, false, std::nullopt, now_});
  }
}

void Gateway::accept_http() {
  for (;;) {
    const int fd = accept_client(metrics_fd_);
    if (fd < 0) return;
    if (http_clients_.size() >= kMaxHttpClients) {
      close(fd);
      continue;
    }
    http_clients_.push_back(HttpClient{fd, {}, {}, false, false, now_});
  }
}

void Gateway::read_client(Client& c) {
  char buffer[kLineBufferBytes];
  const ssize_t n = recv(c.fd, buffer, std::min(sizeof buffer, c.in.space()), 0);
  if (n > 0) {
    c.in.feed(std::string_view(buffer, static_cast<std::size_t>(n)));
    c.last_progress = now_;
  } else if (n == 0) {
    c.peer_closed = true;  // half-closed or gone: the complete lines still get answers
  } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
    c.failed = true;
  }
}

void Gateway::serve(Client& c) {
  c.drained = false;
  while (!c.pending && !c.quitting && !c.failed && c.out.size() < kOutputHighWater) {
    const auto line = c.in.next();
    if (!line) {
      c.drained = true;
      return;
    }
    if (line->overlong) {
      c.out += render_overlong_reply();
      continue;
    }
    const ParseResult parsed = parse_request(line->text);
    if (parsed.status == ParseStatus::empty || parsed.status == ParseStatus::unknown) continue;  // rotctld is silent too
    if (parsed.status == ParseStatus::bad_argument) {
      c.out += render_reply(parsed.request, Reply{Rprt::invalid_parameter, {}});
      continue;
    }
    Plan plan = plan_request(parsed.request, mount_, config_.rotator, now_);
    if (plan.close) {
      c.quitting = true;
    } else if (plan.reply) {
      c.out += render_reply(parsed.request, *plan.reply);
    } else if (plan.command) {
      const int8_t kind = plan.command->kind;
      c.pending = Pending{parsed.request, send_command(*plan.command), kind, now_ + config_.ack_timeout};
    }
  }
}

void Gateway::flush(Client& c) {
  while (!c.out.empty() && !c.failed) {
    const ssize_t n = send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      c.last_progress = now_;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      return;
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      c.failed = true;
    }
  }
}

bool Gateway::finished(Client& c) {
  if (c.failed) return true;
  const bool idle = !c.pending && now_ - c.last_progress > config_.idle_timeout;
  if (idle) return true;
  if (!c.out.empty() || c.pending) return false;
  if (c.quitting) return true;
  // Half-closed: once every complete line it sent is answered.
  return c.peer_closed && c.drained;
}

void Gateway::close_client(Client& c) {
  if (c.pending) {
    orphans_.push_back({c.pending->seq, c.pending->kind, c.pending->kind == aamsg::command_t::KIND_JOG, c.pending->deadline});
  }
  if (mover_id_ == c.id) {
    // Its move runs to the soft limit unless someone stops it: nobody will.
    orphans_.push_back({send_command(stop_command()), aamsg::command_t::KIND_STOP, false, now_ + config_.ack_timeout});
    mover_id_.reset();
  }
  close(c.fd);
}

void Gateway::serve_http(HttpClient& h) {
  if (!h.answered) {
    const auto response = http_response(h.in, [&] {
      return render_metrics(mount_, GatewayStats{static_cast<int>(clients_.size())}, now_, unix_now_s());
    });
    if (response) {
      h.out = *response;
      h.answered = true;
    }
  }
  while (!h.out.empty()) {
    const ssize_t n = send(h.fd, h.out.data(), h.out.size(), MSG_NOSIGNAL);
    if (n > 0) {
      h.out.erase(0, static_cast<std::size_t>(n));
    } else {
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) h.failed = true;
      return;
    }
  }
}

void Gateway::expire(SteadyClock::time_point now) {
  for (Client& c : clients_) {
    if (c.pending && now >= c.pending->deadline) {
      ++mount_.commands_dropped;
      c.out += render_reply(c.pending->request, Reply{Rprt::timeout, {}});
      if (c.pending->kind == aamsg::command_t::KIND_JOG) {
        // It may still arrive and run to the limit: make the end state defined.
        orphans_.push_back({send_command(stop_command()), aamsg::command_t::KIND_STOP, false, now + config_.ack_timeout});
      }
      c.pending.reset();
    }
  }
  const auto expired = [&](const Orphan& o) { return now >= o.deadline; };
  mount_.commands_dropped += static_cast<uint64_t>(std::count_if(orphans_.begin(), orphans_.end(), expired));
  orphans_.erase(std::remove_if(orphans_.begin(), orphans_.end(), expired), orphans_.end());
}

int Gateway::poll_timeout_ms(SteadyClock::time_point now) const {
  SteadyClock::time_point next = now + std::chrono::milliseconds(250);
  for (const Client& c : clients_) {
    if (c.pending) next = std::min(next, c.pending->deadline);
  }
  for (const Orphan& o : orphans_) next = std::min(next, o.deadline);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count();
  return static_cast<int>(std::clamp<int64_t>(ms + 1, 0, 250));
}

void Gateway::run(const volatile std::sig_atomic_t& stop) {
  std::vector<pollfd> fds;
  while (stop == 0) {
    now_ = SteadyClock::now();
    fds.clear();
    fds.push_back({rotctld_fd_, POLLIN, 0});
    fds.push_back({metrics_fd_, POLLIN, 0});
    fds.push_back({lcm_.getFileno(), POLLIN, 0});
    for (const Client& c : clients_) {
      const bool wants_input = !c.pending && !c.quitting && !c.peer_closed && c.in.space() > 0 && c.out.size() < kOutputHighWater;
      fds.push_back({c.fd, static_cast<short>((wants_input ? POLLIN : 0) | (c.out.empty() ? 0 : POLLOUT)), 0});
    }
    for (const HttpClient& h : http_clients_) {
      fds.push_back({h.fd, static_cast<short>(h.answered ? POLLOUT : POLLIN), 0});
    }
    const int ready = poll(fds.data(), fds.size(), poll_timeout_ms(now_));
    if (ready < 0 && errno != EINTR) break;
    now_ = SteadyClock::now();
    if (ready > 0) {
      if (fds[2].revents & POLLIN) {
        while (lcm_.handleTimeout(0) > 0) {
        }
      }
      std::size_t i = 3;
      for (Client& c : clients_) {
        const short revents = fds[i++].revents;
        if (revents & (POLLIN | POLLHUP | POLLERR)) read_client(c);
      }
      for (HttpClient& h : http_clients_) {
        if (fds[i++].revents & (POLLIN | POLLHUP | POLLERR) && !h.answered) {
          char buffer[2048];
          const ssize_t n = recv(h.fd, buffer, sizeof buffer, 0);
          if (n > 0) {
            h.in.append(buffer, static_cast<std::size_t>(n));
          } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
            h.failed = true;
          }
        }
      }
      if (fds[0].revents & POLLIN) accept_rotctld();
      if (fds[1].revents & POLLIN) accept_http();
    }
    expire(now_);
    for (auto it = clients_.begin(); it != clients_.end();) {
      serve(*it);
      flush(*it);
      if (finished(*it)) {
        close_client(*it);
        it = clients_.erase(it);
      } else {
        ++it;
      }
    }
    for (auto it = http_clients_.begin(); it != http_clients_.end();) {
      serve_http(*it);
      const bool done = it->failed || (it->answered && it->out.empty()) || now_ - it->opened > kHttpTimeout;
      if (done) {
        close(it->fd);
        it = http_clients_.erase(it);
      } else {
        ++it;
      }
    }
  }
  // Leaving: a move nobody can stop any more is stopped.
  if (mover_id_) send_command(stop_command());
}

}  // namespace aa::gw
