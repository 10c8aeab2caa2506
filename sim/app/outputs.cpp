#include "outputs.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_set>
#include <unistd.h>

#include <cstdio>

#include "aa/sim/printable.hpp"

namespace aa::sim {

aamsg::plant_truth_t to_lcm(const PlantTruth& t) {
  aamsg::plant_truth_t m{};
  m.utime = static_cast<int64_t>(t.t_s * 1e6 + 0.5);
  for (int i = 0; i < 2; ++i) {
    m.q_deg[i] = t.q_deg[i];
    m.rate_dps[i] = t.rate_dps[i];
  }
  m.motor_voltage_v[0] = m.motor_voltage_v[1] = t.motor_voltage_v[0];
  m.motor_voltage_v[2] = t.motor_voltage_v[1];
  for (int i = 0; i < 3; ++i) m.motor_current_a[i] = t.motor_current_a[i];
  m.drive_v = t.drive_v;
  m.relay_coil = t.relay_coil ? 1 : 0;
  m.relay_contact = static_cast<int8_t>(t.relay_contact);
  m.relay_transfers = t.relay_transfers;
  m.hot_switches = t.hot_switches;
  m.hard_stop_contacts = t.hard_stop_contacts;
  m.limit_switches = static_cast<int8_t>(t.limit_switches);
  m.base_az_deg = t.base.az_deg;
  m.base_el_deg = t.base.el_deg;
  m.pointing_error_deg = t.pointing_error_deg;
  m.rsl_true_dbm = t.rsl_true_dbm;
  m.rsl_meas_dbm = t.rsl_meas_dbm;
  m.rain_rate_mm_h = t.rain_rate_mm_h;
  m.rain_loss_db = t.rain_loss_db;
  return m;
}

aamsg::link_budget_t link_budget_record(const World& world) {
  const auto& t = world.truth();
  const auto& link = world.link();
  aamsg::link_budget_t m{};
  m.utime = static_cast<int64_t>(t.t_s * 1e6 + 0.5);
  m.frequency_ghz = world.config().link.frequency_ghz;
  m.distance_km = world.config().link.distance_km;
  m.tx_power_dbm = world.config().link.tx_power_dbm;
  m.tx_gain_dbi = link.remote_gain_dbi();
  m.rx_peak_gain_dbi = world.antenna().peak_gain_dbi();
  m.rx_gain_dbi = t.rx_gain_dbi;
  m.free_space_loss_db = link.fsl_db();
  m.gas_loss_db = link.gas_db();
  m.rain_loss_db = t.rain_loss_db;
  m.rsl_nominal_dbm = link.nominal_rsl_dbm();
  m.rsl_true_dbm = t.rsl_true_dbm;
  m.rx_threshold_dbm = world.config().link.rx_threshold_dbm;
  m.fade_margin_db = t.rsl_true_dbm - m.rx_threshold_dbm;
  return m;
}

aamsg::link_quality_t to_lcm(const plant::LinkQualityRecord& r) {
  aamsg::link_quality_t m{};
  m.utime = r.utime;
  m.rsl_dbm = r.rsl_dbm;
  m.block_error_ratio = r.block_error_ratio;
  m.second_es = r.second_es;
  m.second_ses = r.second_ses;
  m.available = r.available;
  m.es = r.es;
  m.ses = r.ses;
  m.bbe = r.bbe;
  m.uas = r.uas;
  m.available_s = r.available_s;
  m.esr = r.esr;
  m.sesr = r.sesr;
  m.bber = r.bber;
  return m;
}

namespace {

// LCM prints why it cannot open a URL on stderr itself, a second line beside
// ours: what it says while opening is caught and handed back.
std::unique_ptr<lcm::LCM> open_lcm(const std::string& url, std::string& said) {
  std::fflush(stderr);
  std::FILE* capture = std::tmpfile();
  const int saved = capture != nullptr ? dup(STDERR_FILENO) : -1;
  if (saved >= 0) dup2(fileno(capture), STDERR_FILENO);
  auto live = std::make_unique<lcm::LCM>(url);
  if (saved >= 0) {
    std::fflush(stderr);
    dup2(saved, STDERR_FILENO);
    ::close(saved);
    std::rewind(capture);
    char buffer[512];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, capture)) > 0) said.append(buffer, n);
  }
  if (capture != nullptr) std::fclose(capture);
  return live;
}

}  // namespace

LcmSink::LcmSink(const std::optional<std::string>& url, const std::optional<std::string>& log_path) {
  if (url) {
    std::string said;
    live_ = open_lcm(*url, said);
    if (!live_->good()) {
      while (!said.empty() && (said.back() == '\n' || said.back() == ' ')) said.pop_back();
      const std::string name = url->empty() ? "LCM's default URL (--realtime)" : "--lcm-url " + echo(*url);
      throw ArgumentError(printable(name + ": LCM cannot open it" + (said.empty() ? "" : " (" + echo(said, 200) + ")")));
    }
    std::fputs(said.c_str(), stderr);  // what LCM said about a URL that works (a warning) is not ours to hide
  }
  if (log_path) {
    log_path_ = *log_path;
    log_ = std::make_unique<lcm::LogFile>(*log_path, "w");
    if (!log_->good()) throw_write_error(log_path_, "the LCM log", errno);
  }
}

void LcmSink::close() {
  if (!log_) return;
  // The LogFile's destructor closes without a check: flush and check here first.
  std::FILE* file = log_->getFilePtr();
  const bool ok = std::fflush(file) == 0 && std::ferror(file) == 0;
  const int error = errno;
  log_.reset();
  if (!ok) throw_write_error(log_path_, "the LCM log", error);
}

void LcmSink::publish_bytes(const std::string& channel, int64_t utime, const uint8_t* data, std::size_t len) {
  if (live_) live_->publish(channel, data, static_cast<unsigned>(len));
  if (log_) {
    lcm::LogEvent event;
    event.eventnum = 0;  // assigned by the log writer
    event.timestamp = utime;
    event.channel = channel;
    event.datalen = static_cast<int32_t>(len);
    event.data = const_cast<uint8_t*>(data);  // LogEvent's field is not const; writeEvent only reads it
    if (log_->writeEvent(&event) != 0) throw_write_error(log_path_, "the LCM log", errno);
  }
}

void LcmSink::subscribe_raw(const std::string& channel, std::function<void(const uint8_t*, std::size_t)> on_bytes) {
  if (!live_) return;
  using Handler = std::function<void(const uint8_t*, std::size_t)>;
  handlers_.push_back(std::make_unique<Handler>(std::move(on_bytes)));
  lcm::Subscription* subscription = live_->subscribeFunction(
      channel,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string&, Handler* handler) {
        (*handler)(static_cast<const uint8_t*>(rbuf->data), rbuf->data_size);
      },
      handlers_.back().get());
  subscription->setQueueCapacity(0);  // 0: no limit
}

uint64_t LcmSink::datagrams_dropped() const {
  if (!live_) return 0;
  // The inodes of our sockets, then their rows in the kernel's UDP table.
  std::unordered_set<std::string> inodes;
  std::error_code error;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/self/fd", error)) {
    const std::string target = std::filesystem::read_symlink(fd.path(), error).string();
    if (target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
  }
  uint64_t drops = 0;
  std::ifstream table("/proc/net/udp");
  std::string line;
  std::getline(table, line);  // the header
  while (std::getline(table, line)) {
    // sl local rem st tx:rx tr:when retrnsmt uid timeout inode ref pointer drops
    std::istringstream row(line);
    std::string field[13];
    for (std::string& f : field) row >> f;
    if (row && inodes.count(field[9]) != 0) drops += std::stoull(field[12]);
  }
  return drops;
}

void LcmSink::poll() {
  if (live_ && !handlers_.empty()) {
    while (live_->handleTimeout(0) > 0) {
    }
  }
}

CsvWriter::CsvWriter(const std::string& path) : file_(path, "the CSV file") {
  file_.write("t_s,q1_deg,q2_deg,q1_rate_dps,q2_rate_dps,drive_v,relay,pointing_error_deg,rsl_true_dbm,"
          "rsl_meas_dbm,motor_h_v,motor_v_v,current_m1_a,current_m2_a,current_m3_a,relay_contact,"
          "hot_switches,hard_stop_contacts,limit_switches,base_az_deg,base_el_deg,rain_mm_h,rain_loss_db,far_loss_db\n");
  row_.precision(9);
}

void CsvWriter::write(const PlantTruth& t) {
  row_.str("");
  row_ << t.t_s << ',' << t.q_deg[0] << ',' << t.q_deg[1] << ',' << t.rate_dps[0] << ',' << t.rate_dps[1]
       << ',' << t.drive_v << ',' << (t.relay_coil ? 1 : 0) << ',' << t.pointing_error_deg << ','
       << t.rsl_true_dbm << ',' << t.rsl_meas_dbm << ',' << t.motor_voltage_v[0] << ','
       << t.motor_voltage_v[1] << ',' << t.motor_current_a[0] << ',' << t.motor_current_a[1] << ','
       << t.motor_current_a[2] << ',' << static_cast<int>(t.relay_contact) << ',' << t.hot_switches << ','
       << t.hard_stop_contacts << ',' << static_cast<int>(t.limit_switches) << ',' << t.base.az_deg << ','
       << t.base.el_deg << ',' << t.rain_rate_mm_h << ',' << t.rain_loss_db << ',' << t.far_loss_db << '\n';
  file_.write(row_.view());
}

}  // namespace aa::sim
