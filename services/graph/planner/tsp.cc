#include "services/graph/planner/tsp.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace helm::planner {
namespace {

constexpr int64_t kUnset = std::numeric_limits<int64_t>::max();

bool IsWellFormed(const CostMatrix& m) {
  if (m.empty()) return false;
  for (const auto& row : m) {
    if (row.size() != m.size()) return false;
  }
  return true;
}

int64_t ClampArc(int64_t v) { return std::clamp<int64_t>(v, 0, kMaxArcCost); }

// Row-major copy of a well-formed matrix with entries clamped and column 0 zeroed.
class FlatMatrix {
 public:
  explicit FlatMatrix(const CostMatrix& m) : n_(static_cast<int>(m.size())), d_(n_ * n_) {
    for (int i = 0; i < n_; ++i) {
      for (int j = 1; j < n_; ++j) d_[i * n_ + j] = ClampArc(m[i][j]);
    }
  }
  int size() const { return n_; }
  int64_t operator()(int i, int j) const { return d_[i * n_ + j]; }

 private:
  int n_;
  std::vector<int64_t> d_;
};

TspResult Infeasible() {
  TspResult r;
  r.feasible = false;
  r.cost = kInfeasibleTourCost;
  return r;
}

TspResult Trivial() {
  TspResult r;
  r.feasible = true;
  r.cost = 0;
  r.order = {0};
  return r;
}

int64_t PathCost(const FlatMatrix& d, const std::vector<int>& order) {
  int64_t cost = 0;
  for (size_t t = 0; t + 1 < order.size(); ++t) cost += d(order[t], order[t + 1]);
  return cost;
}

bool IsRootedPermutation(const std::vector<int>& order, int n) {
  if (static_cast<int>(order.size()) != n || order[0] != 0) return false;
  std::vector<bool> seen(n, false);
  for (int v : order) {
    if (v < 0 || v >= n || seen[v]) return false;
    seen[v] = true;
  }
  return true;
}

}  // namespace

int64_t OpenPathCost(const CostMatrix& m, const std::vector<int>& order) {
  if (!IsWellFormed(m) || order.empty()) return std::numeric_limits<int64_t>::max();
  const int n = static_cast<int>(m.size());
  for (int v : order) {
    if (v < 0 || v >= n) return std::numeric_limits<int64_t>::max();
  }
  int64_t cost = 0;
  for (size_t t = 0; t + 1 < order.size(); ++t) {
    if (order[t + 1] != 0) cost += ClampArc(m[order[t]][order[t + 1]]);
  }
  return cost;
}

TspResult HeldKarpOpenPath(const CostMatrix& m) {
  if (!IsWellFormed(m)) return Infeasible();
  const int n = static_cast<int>(m.size());
  if (n > kMaxHeldKarpStops) return Infeasible();
  if (n == 1) return Trivial();

  // Stops 1..n-1 are renumbered 0..k-1 (bit s of a mask = stop s+1).
  const int k = n - 1;
  std::vector<int64_t> c(static_cast<size_t>(k) * k);  // c[a*k+b] = M[a+1][b+1]
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) c[a * k + b] = ClampArc(m[a + 1][b + 1]);
  }
  // g[S*k + j], j not in S: cheapest path that starts at j and visits every stop of S.
  const uint32_t full = (uint32_t{1} << k) - 1;
  std::vector<int64_t> g(static_cast<size_t>(full + 1) * k, kUnset);
  for (int j = 0; j < k; ++j) g[j] = 0;  // S = empty
  int members[kMaxHeldKarpStops];
  int64_t tail[kMaxHeldKarpStops];
  for (uint32_t s = 1; s < full; ++s) {
    // tail[t]: cost of finishing S from its member members[t] (= g[S \ {i}][i]).
    int count = 0;
    for (uint32_t rest = s; rest != 0; rest &= rest - 1) {
      const int i = __builtin_ctz(rest);
      members[count] = i;
      tail[count] = g[static_cast<size_t>(s ^ (uint32_t{1} << i)) * k + i];
      ++count;
    }
    int64_t* row = &g[static_cast<size_t>(s) * k];
    for (uint32_t out = full & ~s; out != 0; out &= out - 1) {
      const int j = __builtin_ctz(out);
      const int64_t* cj = &c[j * k];
      int64_t best = kUnset;
      for (int t = 0; t < count; ++t) best = std::min(best, cj[members[t]] + tail[t]);
      row[j] = best;
    }
  }

  // First hop from the robot; rebuild forwards taking the lowest index that is still optimal.
  auto finish = [&](uint32_t s, int j) { return g[static_cast<size_t>(s & ~(1u << j)) * k + j]; };
  int64_t best = kUnset;
  for (int j = 0; j < k; ++j) best = std::min(best, ClampArc(m[0][j + 1]) + finish(full, j));

  TspResult r;
  r.feasible = true;
  r.cost = best;
  r.order.reserve(n);
  r.order.push_back(0);
  uint32_t remaining = full;
  int64_t left = best;
  int cur = -1;  // -1 = robot
  while (remaining != 0) {
    int next = -1;
    for (uint32_t rest = remaining; rest != 0; rest &= rest - 1) {
      const int j = __builtin_ctz(rest);
      const int64_t arc = cur < 0 ? ClampArc(m[0][j + 1]) : c[cur * k + j];
      if (arc + finish(remaining, j) == left) {
        next = j;
        left -= arc;
        break;
      }
    }
    // `next` always exists: `left` is the optimum over exactly these choices.
    remaining &= ~(1u << next);
    r.order.push_back(next + 1);
    cur = next;
  }
  return r;
}

TspResult NearestNeighbourOpenPath(const CostMatrix& m) {
  if (!IsWellFormed(m)) return Infeasible();
  const int n = static_cast<int>(m.size());
  const FlatMatrix d(m);
  std::vector<bool> visited(n, false);
  visited[0] = true;
  TspResult r;
  r.feasible = true;
  r.cost = 0;
  r.order.reserve(n);
  r.order.push_back(0);
  int cur = 0;
  for (int step = 1; step < n; ++step) {
    int next = -1;
    for (int j = 1; j < n; ++j) {
      if (!visited[j] && (next < 0 || d(cur, j) < d(cur, next))) next = j;
    }
    visited[next] = true;
    r.cost += d(cur, next);
    r.order.push_back(next);
    cur = next;
  }
  return r;
}

void ImproveOpenPath(const CostMatrix& m, std::vector<int>* order) {
  if (order == nullptr || !IsWellFormed(m)) return;
  const int n = static_cast<int>(m.size());
  if (!IsRootedPermutation(*order, n) || n <= 2) return;
  const FlatMatrix d(m);
  std::vector<int>& p = *order;
  std::vector<int64_t> fwd(n), bwd(n);  // prefix sums of forward / reversed arcs along p
  std::vector<int> next_order;
  next_order.reserve(n);

  enum class Kind { kNone, kTwoOpt, kOrOpt };
  while (true) {
    fwd[0] = bwd[0] = 0;
    for (int t = 0; t + 1 < n; ++t) {
      fwd[t + 1] = fwd[t] + d(p[t], p[t + 1]);
      bwd[t + 1] = bwd[t] + d(p[t + 1], p[t]);
    }
    int64_t best_delta = 0;
    Kind kind = Kind::kNone;
    int bi = 0, bj = 0, blen = 0, bq = 0;
    bool brev = false;

    // 2-opt: reverse p[i..j].
    for (int i = 1; i + 1 < n; ++i) {
      const int64_t head_old = d(p[i - 1], p[i]);
      for (int j = i + 1; j < n; ++j) {
        int64_t delta = d(p[i - 1], p[j]) - head_old + (bwd[j] - bwd[i]) - (fwd[j] - fwd[i]);
        if (j + 1 < n) delta += d(p[i], p[j + 1]) - d(p[j], p[j + 1]);
        if (delta < best_delta) {
          best_delta = delta;
          kind = Kind::kTwoOpt;
          bi = i;
          bj = j;
        }
      }
    }

    // Or-opt: move p[i..i+len-1] to just after p[q] (q outside the segment), maybe reversed.
    for (int len = 1; len <= 3; ++len) {
      for (int i = 1; i + len - 1 < n; ++i) {
        const int last = i + len - 1;
        const int before = p[i - 1];
        const int after = last + 1 < n ? p[last + 1] : -1;
        int64_t removal = -d(before, p[i]);
        if (after >= 0) removal += d(before, after) - d(p[last], after);
        for (int rev = 0; rev <= (len > 1 ? 1 : 0); ++rev) {
          const int first = rev ? p[last] : p[i];
          const int tail = rev ? p[i] : p[last];
          const int64_t interior = rev ? (bwd[last] - bwd[i]) - (fwd[last] - fwd[i]) : 0;
          const int64_t base = removal + interior;
          for (int q = 0; q < n; ++q) {
            if (q >= i && q <= last) continue;
            if (q == i - 1 && !rev) continue;  // identity
            const int a = p[q];
            const int b = q == i - 1 ? after : (q + 1 < n ? p[q + 1] : -1);
            int64_t delta = base + d(a, first);
            if (b >= 0) delta += d(tail, b) - d(a, b);
            if (delta < best_delta) {
              best_delta = delta;
              kind = Kind::kOrOpt;
              bi = i;
              blen = len;
              bq = q;
              brev = rev != 0;
            }
          }
        }
      }
    }

    if (kind == Kind::kNone) return;
    next_order.clear();
    if (kind == Kind::kTwoOpt) {
      next_order = p;
      std::reverse(next_order.begin() + bi, next_order.begin() + bj + 1);
    } else {
      const int last = bi + blen - 1;
      for (int t = 0; t < n; ++t) {
        if (t >= bi && t <= last) continue;
        next_order.push_back(p[t]);
        if (t == bq) {
          if (brev) {
            for (int u = last; u >= bi; --u) next_order.push_back(p[u]);
          } else {
            for (int u = bi; u <= last; ++u) next_order.push_back(p[u]);
          }
        }
      }
    }
    // Safety net: accept the move only if the exact recomputed cost really drops, so the cost
    // can never increase and the loop cannot cycle even if a delta were wrong.
    if (PathCost(d, next_order) >= fwd[n - 1]) return;
    p.swap(next_order);
  }
}

TspResult SolveOpenPathTsp(const CostMatrix& m, int64_t route_cap, int exact_max_stops) {
  if (!IsWellFormed(m)) return Infeasible();
  const int n = static_cast<int>(m.size());
  if (n == 1) return route_cap >= 0 ? Trivial() : Infeasible();
  TspResult r;
  if (n <= std::min(exact_max_stops, kMaxHeldKarpStops)) {
    r = HeldKarpOpenPath(m);
  } else {
    r = NearestNeighbourOpenPath(m);
    ImproveOpenPath(m, &r.order);
    r.cost = PathCost(FlatMatrix(m), r.order);
  }
  if (!r.feasible || r.cost > route_cap) return Infeasible();
  return r;
}

}  // namespace helm::planner
