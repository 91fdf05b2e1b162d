#include "services/mapping/mapping_core.h"

#include "absl/strings/str_cat.h"

namespace helm {

absl::Status MappingCore::CreateMap(const std::string& session, const std::string& backend,
                                    int width, int height, double origin_x, double origin_y,
                                    const Grid* initial) {
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("width, height: must be 1..100000 cells, got ", width, "x", height));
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
    (*b)->Restore(*initial);
  }
  return sessions_.Insert(session, Session{std::move(*b), width, height});
}

absl::StatusOr<MapCounts> MappingCore::Integrate(const std::string& session,
                                                 const std::vector<Scan>& scans,
                                                 BeliefDelta* changes) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  for (size_t i = 0; i < scans.size(); ++i) {
    for (const Cell& c : scans[i].cells) {
      if (c.c < 0 || c.r < 0 || c.c >= s.width || c.r >= s.height) {
        return absl::InvalidArgumentError(absl::StrCat("scans[", i, "]: cell (", c.c, ", ", c.r,
                                                       ") is outside the ", s.width, "x", s.height,
                                                       " map"));
      }
    }
  }
  MapCounts out;
  for (const Scan& scan : scans) out.changed_cells += s.backend->Integrate(scan, changes);
  out.free_cells = s.backend->free_cells();
  out.occupied_cells = s.backend->occupied_cells();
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
