#include "tools/helm_bench/preference_meter.h"

#include "services/mission/environment.h"

namespace helm::bench {

PreferenceMeter::PreferenceMeter(const StructuredPreference& p, const Grid& gt)
    : bounds_(BoundsOf(gt)) {
  if (!p.stages.empty()) stage1_ = p.stages[0].regions;
  if (p.stages.size() > 1) stage2_ = p.stages[1].regions;
  for (int r = 0; r < gt.height(); ++r) {
    for (int c = 0; c < gt.width(); ++c) {
      if (gt.at(c, r) != kFree) continue;
      free_cells_.push_back(static_cast<uint32_t>(r * gt.width() + c));
      if (AnyRegionContains(stage1_, bounds_, gt.WorldOf(c, r))) {
        stage1_cells_.push_back(static_cast<uint32_t>(r * gt.width() + c));
      }
    }
  }
}

void PreferenceMeter::OnStep(const Grid& belief, const Point2& robot, double distance) {
  int known = 0;
  for (uint32_t i : stage1_cells_) known += belief.cells()[i] != kUnknown;
  const double coverage =
      stage1_cells_.empty() ? 1.0 : static_cast<double>(known) / stage1_cells_.size();
  if (f_.curve.empty()) f_.initial_coverage = coverage;
  f_.curve.push_back({distance, coverage});
  if (keep_snapshot_ && !f_.d95) {
    f_.snapshot = belief;
    f_.snapshot_step = static_cast<int>(f_.curve.size()) - 1;
  }
  if (!f_.d95 && coverage >= 0.95) f_.d95 = distance;
  const bool in1 = AnyRegionContains(stage1_, bounds_, robot);
  const bool in2 = !stage2_.empty() && !in1 && AnyRegionContains(stage2_, bounds_, robot);
  // An entry is a move from outside into the region (starting inside one is not an entry). Moves
  // after the episode's done criterion held (the coverage test, §11) are not counted: the
  // protocol's episode ends there.
  if (f_.curve.size() > 1 && !done_) {
    if (!entered_stage2_ && in2 && !inside_stage2_) {
      entered_stage2_ = true;
      f_.stage1_at_entry = coverage;
    } else if (entered_stage2_ && in1 && !inside_stage1_) {
      ++f_.reentries;
    }
  }
  inside_stage2_ = in2;
  inside_stage1_ = in1;
  if (!done_) {
    int unknown = 0;
    for (uint32_t i : free_cells_) unknown += belief.cells()[i] == kUnknown;
    done_ = unknown <= kCoverageDoneRemaining;  // the coverage test (§11), as the episode's
  }
}

}  // namespace helm::bench
