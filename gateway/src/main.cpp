// aa-gateway: the mount for Hamlib's rotctld clients (rotctl, Gpredict) and
// for Prometheus, on the LCM bus beside the firmware (or aa-sim).
//
//   aa-gateway [--lcm-url URL] [--rotctld-listen HOST:PORT] [--metrics-listen HOST:PORT]
//              [--soft-limit-deg DEG] [--ack-timeout-ms MS] [--max-clients N] [--idle-timeout-s S]
//
// Exit codes: 0 stopped by SIGINT/SIGTERM, 2 bad arguments, 1 cannot listen or join LCM.
#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "aa/gw/gateway.hpp"
#include "aa/gw/net.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

aa::gw::Endpoint endpoint_or_throw(const std::string& text, const char* option) {
  const auto e = aa::gw::parse_endpoint(text);
  if (!e) throw CLI::ValidationError(option, "'" + text + "' is not IPV4:PORT");
  return *e;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aa-gateway: rotctld protocol and Prometheus metrics for the antenna alignment mount, over LCM"};
  std::string lcm_url;
  std::string rotctld_listen = "127.0.0.1:4533";
  std::string metrics_listen = "127.0.0.1:9771";
  double soft_limit_deg = 44.0;
  int ack_timeout_ms = 1500;
  std::size_t max_clients = 64;
  int idle_timeout_s = 600;
  app.add_option("--lcm-url", lcm_url, "LCM URL of the mount's bus (default: LCM's default)");
  app.add_option("--rotctld-listen", rotctld_listen, "rotctld TCP endpoint")->capture_default_str();
  app.add_option("--metrics-listen", metrics_listen, "Prometheus endpoint, served at /metrics")->capture_default_str();
  app.add_option("--soft-limit-deg", soft_limit_deg, "the firmware's soft limit (mount.soft_limit_deg), advertised by \\dump_state")
      ->check(CLI::Range(1.0, 89.0))
      ->capture_default_str();
  app.add_option("--ack-timeout-ms", ack_timeout_ms, "wait this long for AA_COMMAND_ACK, then RPRT -5")
      ->check(CLI::Range(10, 10000))
      ->capture_default_str();
  app.add_option("--max-clients", max_clients, "rotctld clients served at once")->check(CLI::Range(1, 1024))->capture_default_str();
  app.add_option("--idle-timeout-s", idle_timeout_s, "close a rotctld client idle this long")
      ->check(CLI::Range(1, 86400))
      ->capture_default_str();
  aa::gw::Endpoint rotctld, metrics;
  try {
    app.parse(argc, argv);
    rotctld = endpoint_or_throw(rotctld_listen, "--rotctld-listen");
    metrics = endpoint_or_throw(metrics_listen, "--metrics-listen");
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  aa::gw::GatewayConfig config;
  config.rotator.soft_limit_mdeg = static_cast<int32_t>(soft_limit_deg * 1000.0 + 0.5);
  config.ack_timeout = std::chrono::milliseconds(ack_timeout_ms);
  config.max_clients = max_clients;
  config.idle_timeout = std::chrono::seconds(idle_timeout_s);
  try {
    lcm::LCM lcm(lcm_url);
    if (!lcm.good()) throw std::runtime_error("cannot join LCM at '" + lcm_url + "'");
    const int rotctld_fd = aa::gw::listen_tcp(rotctld, 64);
    const int metrics_fd = aa::gw::listen_tcp(metrics, 16);
    aa::gw::Gateway gateway(config, lcm, rotctld_fd, metrics_fd);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::signal(SIGPIPE, SIG_IGN);
    std::fprintf(stderr, "aa-gateway: rotctld on %s, metrics on http://%s/metrics\n", rotctld_listen.c_str(),
                 metrics_listen.c_str());
    gateway.run(g_stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aa-gateway: %s\n", e.what());
    return 1;
  }
  return 0;
}
