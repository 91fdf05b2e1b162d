// The mapping backends behind one interface, chosen by name: "grid" (the protocol's exact 2D
// semantics) and "octomap" (an OcTree with rays, projected to 2D).
#ifndef HELM_SERVICES_MAPPING_BELIEF_BACKEND_H_
#define HELM_SERVICES_MAPPING_BELIEF_BACKEND_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/grid.h"
#include "common/scan.h"

namespace helm {

class BeliefBackend {
 public:
  virtual ~BeliefBackend() = default;
  BeliefBackend(const BeliefBackend&) = delete;
  BeliefBackend& operator=(const BeliefBackend&) = delete;

  virtual std::string name() const = 0;
  // Integrates one scan; returns the number of cells of Belief() that changed and appends them to
  // `changes` if given.
  virtual int Integrate(const Scan& scan, BeliefDelta* changes) = 0;
  // Starts from a known belief (same size as the frame): recovery of a session after a restart.
  virtual void Restore(const Grid& belief) = 0;
  // The belief as a 2D grid in the world frame (kFree / kOccupied / kUnknown).
  virtual Grid Belief() const = 0;
  virtual int free_cells() const = 0;
  virtual int occupied_cells() const = 0;

 protected:
  BeliefBackend() = default;
};

// The names CreateBeliefBackend accepts.
const std::vector<std::string>& BeliefBackendNames();

// What a client of the mapping service may rely on for a backend.
struct BeliefBackendTraits {
  // It reads the per-ray fields of a scan (without them it cannot integrate).
  bool needs_rays = false;
  // Its belief changes by IntegrateFirstSeen exactly (grid_belief.h): a client holding a copy of
  // the belief can compute a scan's change itself instead of waiting for it.
  bool first_seen_rule = false;
};
// INVALID_ARGUMENT (as CreateBeliefBackend) for an unknown name.
absl::StatusOr<BeliefBackendTraits> TraitsOfBeliefBackend(const std::string& name);

// An all-unknown belief with the size and frame of `frame`. INVALID_ARGUMENT naming the backend
// if it is unknown (listing the known ones).
absl::StatusOr<std::unique_ptr<BeliefBackend>> CreateBeliefBackend(const std::string& name,
                                                                   const Grid& frame);

}  // namespace helm

#endif  // HELM_SERVICES_MAPPING_BELIEF_BACKEND_H_
