#pragma once
// The Prometheus text exposition (format 0.0.4) of the mount, named after
// RFC 8561 (ietf-microwave-radio-link) where it has a name: docs/metrics.md
// lists every metric with its unit and source.
#include <cstdint>
#include <string>

#include "aa/gw/mount_view.hpp"

namespace aa::gw {

struct GatewayStats {
  int rotctld_clients = 0;
};

// unix_s rolls the G.826 bins to now first (a quiet link still closes its intervals).
std::string render_metrics(MountView& mount, const GatewayStats& stats, SteadyClock::time_point now, int64_t unix_s);

}  // namespace aa::gw
