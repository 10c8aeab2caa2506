#pragma once
// What the world does to the mount and the path over time, from the scenario's
// events: base rotation (slip, drift, wind sway and gusts) and rain rate.
//
// Time only moves forward. advance_to() takes the events that are due from a
// time-ordered queue, once each; the readings add up only what is under way
// (steps already taken are one running sum), so a step costs the events in
// progress, not the events the scenario lists.
//
// Gusts are drawn as the wind blows, one random stream per gusty wind event
// (seeded from the seed and the event's rank), so memory follows the gusts
// under way, not the event's length, and the gusts of the first minute do
// not depend on how long the run or the event is. Deterministic for a seed.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "aa/sim/scenario.hpp"

namespace aa::sim {

// A rotation of a dish's support: our base, or the far end's dish.
struct BaseRotation {
  double az_deg = 0.0;  // about the vertical
  double el_deg = 0.0;  // about the horizontal
};

class Disturbances {
 public:
  Disturbances(const std::vector<Event>& events, uint64_t seed);

  // Moves on to t_s (>= the previous call's; an earlier t_s is taken as the
  // previous one): starts the events due by then, ends the finished ones.
  void advance_to(double t_s);

  // At the time of the last advance_to():
  BaseRotation base_rotation() const;
  // How far the far_slip events have turned the far-end dish (sum of steps).
  BaseRotation far_rotation() const { return far_steps_; }
  double rain_rate_mm_h() const;

  // Gusts drawn so far, all wind events together.
  std::size_t gusts_drawn() const { return gusts_drawn_; }
  // Events started and not yet over: drift, wind, rain.
  std::size_t events_under_way() const { return drifts_.size() + winds_.size() + rains_.size(); }

 private:
  struct Gust {
    double start_s;
    double duration_s;
    double amplitude_deg;
    double direction_rad;
  };
  // The gusts of one wind event, drawn one at a time (Poisson arrivals).
  struct GustStream {
    GustStream(const Event& wind, uint64_t seed);
    std::size_t wind;  // index into queue_
    std::mt19937_64 rng;
    std::exponential_distribution<double> gap_s;
    std::uniform_real_distribution<double> strength;
    std::normal_distribution<double> spread_rad;
    double next_start_s;  // the coming gust's start
  };

  void start(std::size_t index);
  void draw_gusts(double t_s);

  std::vector<Event> queue_;             // the disturbance events, by start time
  std::vector<uint64_t> gust_seed_;      // per queue_ entry: the seed of its gust stream
  std::size_t next_ = 0;                 // queue_[next_] is the next to start
  double now_s_ = 0.0;

  BaseRotation steps_;                   // slips, and drifts that are over
  BaseRotation far_steps_;               // far slips
  // Under way, as indices into queue_ (so by start time).
  std::vector<std::size_t> drifts_;
  std::vector<std::size_t> winds_;       // swaying
  std::vector<std::size_t> rains_;
  std::vector<GustStream> streams_;      // winds with gusts still to come
  std::vector<Gust> gusts_;              // blowing, by start
  std::size_t gusts_drawn_ = 0;
  // Until these, advance_to() has nothing to start, end or draw (issue 14:
  // the lists were scanned every step): quiet while now < before_s_ (the
  // next start, the next gust's draw) and now <= until_s_ (the first end of
  // anything under way), exactly the tests the full pass makes.
  double quiet_before_s_ = -std::numeric_limits<double>::infinity();
  double quiet_until_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace aa::sim
