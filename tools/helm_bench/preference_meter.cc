#include "tools/helm_bench/preference_meter.h"

#include <algorithm>
#include <cmath>

#include "services/mission/environment.h"

namespace helm::bench {

namespace {

// The 4-connected parts of `cells` (indices into a grid `width` × `height`), counting parts of at
// least `min_share` of them.
int Parts(const std::vector<uint32_t>& cells, int width, int height, double min_share) {
  if (cells.empty()) return 0;
  std::vector<char> left(static_cast<size_t>(width) * height, 0);
  for (uint32_t i : cells) left[i] = 1;
  const size_t min_size = static_cast<size_t>(std::ceil(min_share * cells.size()));
  int parts = 0;
  std::vector<uint32_t> queue;
  for (uint32_t seed : cells) {
    if (!left[seed]) continue;
    left[seed] = 0;
    queue.assign(1, seed);
    for (size_t head = 0; head < queue.size(); ++head) {
      const uint32_t i = queue[head];
      const int c = static_cast<int>(i % width), r = static_cast<int>(i / width);
      auto visit = [&](uint32_t j) {
        if (left[j]) {
          left[j] = 0;
          queue.push_back(j);
        }
      };
      if (c > 0) visit(i - 1);
      if (c + 1 < width) visit(i + 1);
      if (r > 0) visit(i - width);
      if (r + 1 < height) visit(i + width);
    }
    parts += queue.size() >= min_size;
  }
  return parts;
}

}  // namespace

PreferenceMeter::PreferenceMeter(const StructuredPreference& p, const Grid& gt)
    : bounds_(BoundsOf(gt)) {
  std::vector<uint32_t> stage2_cells;  // ground-truth free cells in stage 2's regions only
  if (!p.stages.empty()) {
    // The preferred region: stage 1's heaviest regions ("mostly the left half, a bit of the right
    // half": the left half).
    double heaviest = 0;
    for (const PreferenceRegion& r : p.stages[0].regions) heaviest = std::max(heaviest, r.weight);
    for (const PreferenceRegion& r : p.stages[0].regions) {
      if (r.weight == heaviest) stage1_.push_back(r);
    }
  }
  if (p.stages.size() > 1) stage2_ = p.stages[1].regions;
  for (int r = 0; r < gt.height(); ++r) {
    for (int c = 0; c < gt.width(); ++c) {
      if (gt.at(c, r) != kFree) continue;
      const uint32_t i = static_cast<uint32_t>(r * gt.width() + c);
      free_cells_.push_back(i);
      if (AnyRegionContains(stage1_, bounds_, gt.WorldOf(c, r))) {
        stage1_cells_.push_back(i);
      } else if (AnyRegionContains(stage2_, bounds_, gt.WorldOf(c, r))) {
        stage2_cells.push_back(i);
      }
    }
  }
  if (!stage2_.empty()) {
    constexpr double kMinPartShare = 0.02;
    f_.stage1_parts = Parts(stage1_cells_, gt.width(), gt.height(), kMinPartShare);
    f_.stage2_parts = Parts(stage2_cells, gt.width(), gt.height(), kMinPartShare);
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
      // Stage 1's coverage before the move in, to tell a return to explore it from a transit.
      reentry_coverage_ = f_.curve[f_.curve.size() - 2].second;
    }
    if (in1 && reentry_coverage_ && coverage - *reentry_coverage_ > kExploringGain) {
      ++f_.exploring_reentries;
      reentry_coverage_.reset();
    }
  }
  if (!in1) reentry_coverage_.reset();
  inside_stage2_ = in2;
  inside_stage1_ = in1;
  if (!done_) {
    int unknown = 0;
    for (uint32_t i : free_cells_) unknown += belief.cells()[i] == kUnknown;
    done_ = unknown <= kCoverageDoneRemaining;  // the coverage test (§11), as the episode's
  }
}

}  // namespace helm::bench
