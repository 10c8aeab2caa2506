#pragma once
// Where aa-sim's records go: LCM live (udpm for lcm-spy), an LCM log file
// (lcm::LogFile, readable by lcm-logplayer and our tools), and CSV.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "aa/sim/world.hpp"
#include "aa/plant/link_quality.hpp"
#include "aamsg/link_budget_t.hpp"
#include "aamsg/link_quality_t.hpp"
#include "aamsg/plant_truth_t.hpp"
#include "output_file.hpp"

namespace aa::sim {

aamsg::plant_truth_t to_lcm(const PlantTruth& truth);
aamsg::link_budget_t link_budget_record(const World& world);
aamsg::link_quality_t to_lcm(const plant::LinkQualityRecord& record);

// A bad argument found only when it is used (an LCM URL LCM cannot open): exit 2.
class ArgumentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class LcmSink {
 public:
  // Either may be empty: no live publication, or no log. A URL LCM cannot
  // open is an ArgumentError; a log write error throws (output_file.hpp).
  LcmSink(const std::optional<std::string>& url, const std::optional<std::string>& log_path);

  template <typename Message>
  void publish(const std::string& channel, const Message& message) {
    buffer_.resize(static_cast<std::size_t>(message.getEncodedSize()));
    message.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
    publish_bytes(channel, message.utime, buffer_.data(), buffer_.size());
  }
  void publish_bytes(const std::string& channel, int64_t utime, const uint8_t* data, std::size_t len);
  bool enabled() const { return live_ != nullptr || log_ != nullptr; }

  // Live only: raw bytes received on channel go to on_bytes during poll().
  // LCM's queue for it is unbounded (its default drops silently past 30
  // messages); poll() empties it, so it holds one step's arrivals at most.
  void subscribe_raw(const std::string& channel, std::function<void(const uint8_t*, std::size_t)> on_bytes);
  void poll();
  // Datagrams the kernel dropped on this process's UDP sockets because their
  // receive buffer was full, since they opened (Linux: the drops column of
  // /proc/net/udp); every channel of the group counts. 0 without live LCM.
  uint64_t datagrams_dropped() const;
  // Flushes and closes the log; throws if it could not be written.
  void close();

 private:
  std::unique_ptr<lcm::LCM> live_;
  std::unique_ptr<lcm::LogFile> log_;
  std::string log_path_;
  std::vector<uint8_t> buffer_;
  std::vector<std::unique_ptr<std::function<void(const uint8_t*, std::size_t)>>> handlers_;
};

// One row per sample; the first columns are the ones the README documents.
class CsvWriter {
 public:
  explicit CsvWriter(const std::string& path);
  void write(const PlantTruth& truth);
  void close() { file_.close(); }

 private:
  OutputFile file_;
  std::ostringstream row_;
};

}  // namespace aa::sim
