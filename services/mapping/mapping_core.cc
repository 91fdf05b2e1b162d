#include "services/mapping/mapping_core.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace helm {

absl::Status MappingCore::CreateMap(const std::string& session, const std::string& backend,
                                    int width, int height, double origin_x, double origin_y,
                                    const Grid* initial) {
  // 4096 a side, as the simulation's maps (16.8 M cells, 16 MiB a belief): a bigger grid is a
  // mistake, and an unbounded one an allocation the process may not survive.
  constexpr int kMaxSide = 4096;
  if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide) {
    return absl::InvalidArgumentError(absl::StrCat("width, height: must be 1..", kMaxSide,
                                                   " cells each, got ", width, "x", height));
  }
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y) || std::abs(origin_x) > 1e6 ||
      std::abs(origin_y) > 1e6) {
    return absl::InvalidArgumentError(absl::StrCat(
        "origin: must be finite metres within 1e6, got (", origin_x, ", ", origin_y, ")"));
  }
  if (initial != nullptr) {
    if (absl::Status s =
            CheckCellValues(initial->cells().data(), initial->cells().size(), "initial");
        !s.ok()) {
      return s;
    }
  }
  absl::StatusOr<std::unique_ptr<BeliefBackend>> b =
      CreateBeliefBackend(backend, Grid(width, height, kUnknown, origin_x, origin_y));
  if (!b.ok()) return b.status();
  if (initial != nullptr) {
    if (initial->width() != width || initial->height() != height) {
      return absl::InvalidArgumentError(absl::StrCat("initial: a ", initial->width(), "x",
                                                     initial->height(), " belief for a ", width,
                                                     "x", height, " map"));
    }
    if (initial->origin_x() != origin_x || initial->origin_y() != origin_y) {
      return absl::InvalidArgumentError(
          absl::StrCat("initial: its origin (", initial->origin_x(), ", ", initial->origin_y(),
                       ") is not the map's (", origin_x, ", ", origin_y, ")"));
    }
    (*b)->Restore(*initial);
  }
  return sessions_.Insert(session, Session{std::move(*b), width, height});
}

absl::StatusOr<MapCounts> MappingCore::Integrate(const std::string& session,
                                                 const std::vector<Scan>& scans,
                                                 BeliefDelta* changes, uint64_t sequence) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  if (auto repeat = s.last_integrate.Repeat(sequence, "integrate")) {
    if (!repeat->ok()) return repeat->status();
    if (changes) {
      const BeliefDelta& d = (*repeat)->changes;
      changes->index.insert(changes->index.end(), d.index.begin(), d.index.end());
      changes->value.insert(changes->value.end(), d.value.begin(), d.value.end());
    }
    return (*repeat)->counts;
  }
  uint64_t ray_cells = 0;
  for (size_t i = 0; i < scans.size(); ++i) {
    const Scan& scan = scans[i];
    if (absl::Status v = CheckCellValues(scan.values.data(), scan.values.size(),
                                         absl::StrCat("scans[", i, "].values"));
        !v.ok()) {
      return v;
    }
    if (scan.origin.c < 0 || scan.origin.r < 0 || scan.origin.c >= s.width ||
        scan.origin.r >= s.height) {
      return absl::InvalidArgumentError(absl::StrCat("scans[", i, "].origin: (", scan.origin.c,
                                                     ", ", scan.origin.r, ") is outside the ",
                                                     s.width, "x", s.height, " map"));
    }
    for (size_t k = 0; k < scan.ray_hit.size(); ++k) {
      if (scan.ray_hit[k] > 1) {
        return absl::InvalidArgumentError(absl::StrCat("scans[", i, "].ray_hit[", k,
                                                       "]: ", static_cast<int>(scan.ray_hit[k]),
                                                       " is neither 0 nor 1"));
      }
    }
    for (uint32_t length : scan.ray_lengths) ray_cells += length;
    if (ray_cells > kMaxRayCellsPerIntegrate) {
      return absl::InvalidArgumentError(
          absl::StrCat("scans: the rays walk more than ", kMaxRayCellsPerIntegrate,
                       " cells in one call (by scans[", i,
                       "]); send the scans in parts (one LiDAR scan walks "
                       "at most 720 x 51)"));
    }
    for (const Cell& c : scans[i].cells) {
      if (c.c < 0 || c.r < 0 || c.c >= s.width || c.r >= s.height) {
        return absl::InvalidArgumentError(absl::StrCat("scans[", i, "]: cell (", c.c, ", ", c.r,
                                                       ") is outside the ", s.width, "x", s.height,
                                                       " map"));
      }
    }
  }
  MapCounts out;
  // A numbered call keeps its changes for a retry (whether or not this try asked for them).
  BeliefDelta kept;
  BeliefDelta* collect = sequence != 0 ? &kept : changes;
  for (const Scan& scan : scans) out.changed_cells += s.backend->Integrate(scan, collect);
  out.free_cells = s.backend->free_cells();
  out.occupied_cells = s.backend->occupied_cells();
  if (sequence != 0) {
    if (changes) {
      changes->index.insert(changes->index.end(), kept.index.begin(), kept.index.end());
      changes->value.insert(changes->value.end(), kept.value.begin(), kept.value.end());
    }
    s.last_integrate.Record(sequence, Integrated{out, std::move(kept)});
  }
  return out;
}

absl::StatusOr<Grid> MappingCore::Belief(const std::string& session) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  return (*entry)->value.backend->Belief();
}

absl::StatusOr<Cell> MappingCore::Size(const std::string& session) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  return Cell{(*entry)->value.width, (*entry)->value.height};
}

bool MappingCore::DropMap(const std::string& session) { return sessions_.Erase(session); }

}  // namespace helm
