// How far a preference steered an episode: the coverage of the preferred regions (ground-truth free
// cells in stage 1's regions — its heaviest, where their weights differ — that the belief knows)
// against travel distance, D95 (the distance at which stage 1 is 95 % covered), and for staged
// preferences the stage-1 coverage when the robot first enters a stage-2 region and how often it
// enters stage 1 again afterwards.
#ifndef HELM_TOOLS_HELM_BENCH_PREFERENCE_METER_H_
#define HELM_TOOLS_HELM_BENCH_PREFERENCE_METER_H_

#include <optional>
#include <utility>
#include <vector>

#include "common/grid.h"
#include "services/preference/preference.h"

namespace helm::bench {

struct PreferenceFigures {
  double initial_coverage = 0;            // of stage 1, at the start
  std::optional<double> d95;              // metres; none if stage 1 never reached 95 %
  std::optional<double> stage1_at_entry;  // staged preferences, once the robot entered stage 2
  int reentries = 0;  // entries into stage-1 regions after that, until the coverage test held
  // Staged preferences: the parts stage 1's and stage 2's free space falls into (4-connected
  // ground-truth free cells inside the stage's regions; parts of at least 2 % of them count). A
  // robot gets from one part of a stage to another only through other space, so where stage 1
  // or stage 2 has several parts, re-entries into stage 1 are forced by the map.
  int stage1_parts = 0;
  int stage2_parts = 0;
  // The re-entries during which stage 1's coverage grew by more than kExploringGain (0.5
  // percentage points, from the step before the move in): returns to explore it, where the
  // others pass through.
  int exploring_reentries = 0;
  // The fewest re-entries any planner could make on this map (ReentryLowerBound; set by the
  // bench, none where the bound does not apply).
  std::optional<int> reentries_bound;
  std::vector<std::pair<double, double>> curve;  // (distance, stage-1 coverage) per step
  // With KeepSnapshot: the belief when stage 1 first reached 95 % (or at the last step if it
  // never did), and that step.
  std::optional<Grid> snapshot;
  int snapshot_step = 0;
};

class PreferenceMeter {
 public:
  // `preference` must have at least one stage (the meter measures nothing otherwise).
  PreferenceMeter(const StructuredPreference& preference, const Grid& ground_truth);
  void OnStep(const Grid& belief, const Point2& robot, double distance);
  // Keep a copy of the belief at D95 (for the preference figure).
  void KeepSnapshot() { keep_snapshot_ = true; }
  const PreferenceFigures& figures() const { return f_; }

 private:
  std::vector<uint32_t> stage1_cells_;  // ground-truth free cells inside stage 1's regions
  std::vector<uint32_t> free_cells_;    // all ground-truth free cells
  bool done_ = false;                   // the coverage test held at an earlier step
  std::vector<PreferenceRegion> stage1_, stage2_;  // stage 1: its heaviest regions
  MapBounds bounds_;
  bool entered_stage2_ = false;
  bool inside_stage1_ = false;
  bool inside_stage2_ = false;
  PreferenceFigures f_;
  bool keep_snapshot_ = false;
  static constexpr double kExploringGain = 0.005;
  std::optional<double> reentry_coverage_;  // inside stage 1 after a re-entry not yet exploring
};

}  // namespace helm::bench

#endif  // HELM_TOOLS_HELM_BENCH_PREFERENCE_METER_H_
