#include "aa/sim/disturbances.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aa::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Fraction of the way through [start, start + duration], clamped to 0..1.
double progress(double t_s, double start_s, double duration_s) {
  return std::clamp((t_s - start_s) / duration_s, 0.0, 1.0);
}

double end_s(const Event& e) { return e.t_s + e.duration_s; }

bool has_gusts(const Event& e) {
  return e.kind == EventKind::wind && e.gust_rate_per_min > 0.0 && e.gust_amplitude_deg > 0.0;
}

// The stream of the gusty wind of this rank (file order): the first one's is
// the stream all gusts used to share, so a scenario with one gusty wind keeps
// its gusts; the others are spread apart by an odd constant.
uint64_t gust_stream_seed(uint64_t seed, uint64_t rank) {
  return (seed ^ 0x9e3779b97f4a7c15ULL) + rank * 0xd1b54a32d192ed03ULL;  // own streams: adding noise elsewhere keeps gusts
}

}  // namespace

Disturbances::GustStream::GustStream(const Event& e, uint64_t seed)
    : rng(seed),
      gap_s(e.gust_rate_per_min / 60.0),
      strength(0.5, 1.0),
      spread_rad(0.0, 20.0 * kDegToRad),  // gusts vary around the mean wind
      next_start_s(e.t_s + gap_s(rng)) {}

Disturbances::Disturbances(const std::vector<Event>& events, uint64_t seed) {
  struct Entry {
    const Event* event;
    uint64_t gust_seed;
  };
  std::vector<Entry> entries;
  uint64_t gust_rank = 0;
  for (const Event& e : events) {
    if (e.kind == EventKind::power_loss || e.kind == EventKind::fault) continue;  // the board's and the plant's
    entries.push_back({&e, has_gusts(e) ? gust_stream_seed(seed, gust_rank++) : 0});
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.event->t_s < b.event->t_s; });
  queue_.reserve(entries.size());
  gust_seed_.reserve(entries.size());
  std::size_t counts[4] = {0, 0, 0, 0};  // drift, wind, rain, gusty wind
  for (const Entry& entry : entries) {
    queue_.push_back(*entry.event);
    gust_seed_.push_back(entry.gust_seed);
    const EventKind kind = entry.event->kind;
    if (kind == EventKind::drift) ++counts[0];
    if (kind == EventKind::wind) ++counts[1];
    if (kind == EventKind::rain) ++counts[2];
    if (kind == EventKind::wind && has_gusts(*entry.event)) ++counts[3];
  }
  // Everything a run can have under way at once is allocated now, not when
  // events first overlap: a long run's heap must not step up in its second
  // half (aa-bench soak checks it) because two winds blew at once for the
  // first time (a gust stream carries a 2.5 kB generator). Gusts overlap
  // within a stream as a Poisson count of mean rate x gust duration (0.3 at
  // 2/min and 8 s); 16 per stream is never reached in practice. The streams
  // are capped at 64 at once (160 kB): a scenario of 10^5 gusty winds
  // (issue 10's huge event lists) must not reserve 250 MB for overlaps it
  // never has.
  constexpr std::size_t kMaxStreamsReserved = 64;
  const std::size_t streams = std::min(counts[3], kMaxStreamsReserved);
  drifts_.reserve(counts[0]);
  winds_.reserve(counts[1]);
  rains_.reserve(counts[2]);
  streams_.reserve(streams);
  gusts_.reserve(16 * streams);
}

void Disturbances::start(std::size_t index) {
  const Event& e = queue_[index];
  switch (e.kind) {
    case EventKind::slip:
      steps_.az_deg += e.az_deg;
      steps_.el_deg += e.el_deg;
      break;
    case EventKind::far_slip:
      far_steps_.az_deg += e.az_deg;
      far_steps_.el_deg += e.el_deg;
      break;
    case EventKind::drift: drifts_.push_back(index); break;
    case EventKind::wind:
      winds_.push_back(index);
      if (has_gusts(e)) {
        GustStream stream(e, gust_seed_[index]);
        stream.wind = index;
        if (stream.next_start_s < end_s(e)) streams_.push_back(std::move(stream));
      }
      break;
    case EventKind::rain: rains_.push_back(index); break;
    case EventKind::power_loss:
    case EventKind::fault: break;
  }
}

void Disturbances::draw_gusts(double t_s) {
  for (auto it = streams_.begin(); it != streams_.end();) {
    const Event& wind = queue_[it->wind];
    while (it->next_start_s <= t_s && it->next_start_s < end_s(wind)) {
      const Gust gust{it->next_start_s, wind.gust_duration_s, wind.gust_amplitude_deg * it->strength(it->rng),
                      wind.direction_deg * kDegToRad + it->spread_rad(it->rng)};
      const auto at = std::upper_bound(gusts_.begin(), gusts_.end(), gust.start_s,
                                       [](double start_s, const Gust& g) { return start_s < g.start_s; });
      gusts_.insert(at, gust);
      ++gusts_drawn_;
      it->next_start_s += it->gap_s(it->rng);
    }
    // A gust that would start after the wind has stopped is not drawn: the stream is done.
    it = it->next_start_s < end_s(wind) ? it + 1 : streams_.erase(it);
  }
}

void Disturbances::advance_to(double t_s) {
  now_s_ = std::max(now_s_, t_s);
  if (now_s_ < quiet_before_s_ && now_s_ <= quiet_until_s_) return;
  while (next_ < queue_.size() && queue_[next_].t_s <= now_s_) start(next_++);
  const auto over = [&](std::vector<std::size_t>& under_way, auto&& on_end) {
    std::erase_if(under_way, [&](std::size_t i) {
      if (now_s_ <= end_s(queue_[i])) return false;
      on_end(queue_[i]);
      return true;
    });
  };
  // A drift that is over leaves its whole turn behind.
  over(drifts_, [&](const Event& e) {
    steps_.az_deg += e.az_dps * e.duration_s;
    steps_.el_deg += e.el_dps * e.duration_s;
  });
  over(winds_, [](const Event&) {});
  over(rains_, [](const Event&) {});
  draw_gusts(now_s_);
  std::erase_if(gusts_, [&](const Gust& g) { return now_s_ > g.start_s + g.duration_s; });
  // The next time any of the tests above can pass.
  double before_s = next_ < queue_.size() ? queue_[next_].t_s : std::numeric_limits<double>::infinity();
  for (const GustStream& stream : streams_) before_s = std::min(before_s, stream.next_start_s);
  double until_s = std::numeric_limits<double>::infinity();
  for (const auto* under_way : {&drifts_, &winds_, &rains_}) {
    for (const std::size_t i : *under_way) until_s = std::min(until_s, end_s(queue_[i]));
  }
  for (const Gust& g : gusts_) until_s = std::min(until_s, g.start_s + g.duration_s);
  quiet_before_s_ = before_s;
  quiet_until_s_ = until_s;
}

BaseRotation Disturbances::base_rotation() const {
  BaseRotation r = steps_;
  for (const std::size_t i : drifts_) {
    const Event& e = queue_[i];
    const double elapsed_s = std::min(now_s_ - e.t_s, e.duration_s);
    r.az_deg += e.az_dps * elapsed_s;
    r.el_deg += e.el_dps * elapsed_s;
  }
  for (const std::size_t i : winds_) {
    const Event& e = queue_[i];
    const double sway_deg = e.amplitude_deg * std::sin(2.0 * std::numbers::pi * e.frequency_hz * (now_s_ - e.t_s));
    r.az_deg += sway_deg * std::cos(e.direction_deg * kDegToRad);
    r.el_deg += sway_deg * std::sin(e.direction_deg * kDegToRad);
  }
  for (const Gust& g : gusts_) {
    const double shape = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * (now_s_ - g.start_s) / g.duration_s));
    r.az_deg += g.amplitude_deg * shape * std::cos(g.direction_rad);
    r.el_deg += g.amplitude_deg * shape * std::sin(g.direction_rad);
  }
  return r;
}

double Disturbances::rain_rate_mm_h() const {
  double rate = 0.0;
  for (const std::size_t i : rains_) {
    const Event& e = queue_[i];
    const double ramp_s = std::min(e.ramp_s, 0.5 * e.duration_s);
    double level = 1.0;
    if (ramp_s > 0.0) {
      level = std::min(progress(now_s_, e.t_s, ramp_s), 1.0 - progress(now_s_, end_s(e) - ramp_s, ramp_s));
    }
    rate += e.rate_mm_h * level;
  }
  return rate;
}

}  // namespace aa::sim
