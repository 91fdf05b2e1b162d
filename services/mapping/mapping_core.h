// The mapping service's core: one belief backend per session. No gRPC. Thread-safe.
#ifndef HELM_SERVICES_MAPPING_MAPPING_CORE_H_
#define HELM_SERVICES_MAPPING_MAPPING_CORE_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/sequenced.h"
#include "common/session_map.h"
#include "services/mapping/belief_backend.h"

namespace helm {

struct MapCounts {
  int changed_cells = 0;
  int free_cells = 0;
  int occupied_cells = 0;
};

// The most cells the rays of one Integrate may walk: about 100 LiDAR scans (720 rays of at most
// 51 cells), a fraction of a second for OctoMap — so one call cannot hold its session (and a
// thread) for minutes.
inline constexpr uint64_t kMaxRayCellsPerIntegrate = 4'000'000;

class MappingCore {
 public:
  // At most this many maps, idle ones dropped (SessionMap).
  void SetSessionLimits(const SessionLimits& limits) { sessions_.set_limits(limits); }
  // INVALID_ARGUMENT for an unknown backend or a size outside 1..100000 cells per side;
  // ALREADY_EXISTS if the session has a map.
  // With `initial`, the map starts from that belief (recovery after a restart); it must have the
  // given size (INVALID_ARGUMENT otherwise).
  absl::Status CreateMap(const std::string& session, const std::string& backend, int width,
                         int height, double origin_x, double origin_y,
                         const Grid* initial = nullptr);
  // INVALID_ARGUMENT if a scan cell or origin lies outside the map, a value is not a cell value
  // (an unknown one changes nothing), a ray_hit not 0 or 1, or the rays walk more than
  // kMaxRayCellsPerIntegrate cells (nothing is integrated then). With `changes`, the changed cells
  // are appended to it. `sequence` (common/sequenced.h): a repeat of the last number applied
  // answers that call's counts and changes again and integrates nothing.
  absl::StatusOr<MapCounts> Integrate(const std::string& session, const std::vector<Scan>& scans,
                                      BeliefDelta* changes = nullptr, uint64_t sequence = 0);
  absl::StatusOr<Grid> Belief(const std::string& session);
  // Width and height of the session's map.
  absl::StatusOr<Cell> Size(const std::string& session);
  bool DropMap(const std::string& session);

 private:
  struct Integrated {
    MapCounts counts;
    BeliefDelta changes;
  };
  struct Session {
    std::unique_ptr<BeliefBackend> backend;
    int width = 0;
    int height = 0;
    LastSequenced<Integrated> last_integrate;
  };
  SessionMap<Session> sessions_{"map", "MappingService.CreateMap"};
};

}  // namespace helm

#endif  // HELM_SERVICES_MAPPING_MAPPING_CORE_H_
