// The mission service's own Prometheus figures, fed by the manager's event hook: decision latency,
// steps, explored ratio and travel distance per mission, and missions ending by final state.
#ifndef HELM_SERVICES_MISSION_MISSION_METRICS_H_
#define HELM_SERVICES_MISSION_MISSION_METRICS_H_

#include <functional>
#include <string>

#include "prometheus/registry.h"
#include "services/mission/mission_manager.h"

namespace helm {

// An on_event hook that records into `registry` (which must outlive the hook). Thread-safe.
std::function<void(const std::string&, const MissionEvent&)> MissionMetrics(
    prometheus::Registry& registry);

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_MISSION_METRICS_H_
