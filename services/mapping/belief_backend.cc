#include "services/mapping/belief_backend.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/utf8.h"
#include "services/mapping/grid_belief.h"
#include "services/mapping/octomap_backend.h"

namespace helm {
namespace {

class GridBackend final : public BeliefBackend {
 public:
  explicit GridBackend(const Grid& frame) : belief_(frame) {}
  std::string name() const override { return "grid"; }
  int Integrate(const Scan& scan, BeliefDelta* changes) override {
    return belief_.Integrate(scan, changes);
  }
  void Restore(const Grid& belief) override { belief_.Restore(belief); }
  Grid Belief() const override { return belief_.grid(); }
  int free_cells() const override { return belief_.free_cells(); }
  int occupied_cells() const override { return belief_.occupied_cells(); }

 private:
  GridBelief belief_;
};

}  // namespace

const std::vector<std::string>& BeliefBackendNames() {
  static const std::vector<std::string> kNames = {"grid", "octomap"};
  return kNames;
}

absl::StatusOr<BeliefBackendTraits> TraitsOfBeliefBackend(const std::string& name) {
  if (name == "grid" || name.empty()) return BeliefBackendTraits{false, true};
  if (name == "octomap") return BeliefBackendTraits{true, false};
  return absl::InvalidArgumentError(
      absl::StrCat("backend: unknown mapping backend '", Utf8Abbrev(name),
                   "'; known: ", absl::StrJoin(BeliefBackendNames(), ", ")));
}

absl::StatusOr<std::unique_ptr<BeliefBackend>> CreateBeliefBackend(const std::string& name,
                                                                   const Grid& frame) {
  if (name == "grid" || name.empty()) return std::make_unique<GridBackend>(frame);
  if (name == "octomap") return CreateOctomapBackend(frame);
  return absl::InvalidArgumentError(
      absl::StrCat("backend: unknown mapping backend '", Utf8Abbrev(name),
                   "'; known: ", absl::StrJoin(BeliefBackendNames(), ", ")));
}

}  // namespace helm
