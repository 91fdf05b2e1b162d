// Language preferences as structure: ordered stages of regions, regions to avoid, behaviours, and
// the words that could not be used. The frame is the project's: world x to the right, y up —
// "up", "top", "upper" and "north" are +y. Named regions (halves, corners, the centre) are
// fractions of the map's explored-or-known extent at the time they are used; discs and boxes
// given with coordinates are in world metres. Pure C++, no I/O.
#ifndef HELM_SERVICES_PREFERENCE_PREFERENCE_H_
#define HELM_SERVICES_PREFERENCE_PREFERENCE_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "common/grid.h"

namespace helm {

struct PreferenceRegion {
  enum class Frame { kExtent, kWorld };
  enum class Shape { kBox, kDisc };
  std::string name;  // "bottom-left corner", "left half", "centre", "within 15 m of (20, -10)"
  Frame frame = Frame::kExtent;
  Shape shape = Shape::kBox;
  // kBox: [x0, x1] × [y0, y1], fractions of the extent (kExtent) or metres (kWorld).
  double x0 = 0, y0 = 0, x1 = 1, y1 = 1;
  // kDisc (always kWorld): centre and radius, metres.
  double cx = 0, cy = 0, radius = 0;
  double weight = 1.0;
};

struct PreferenceStage {
  std::vector<PreferenceRegion> regions;  // one stage's regions, equally preferred
};

struct StructuredPreference {
  std::string text;                     // the person's words, as given
  std::vector<PreferenceStage> stages;  // stage 1 first
  std::vector<PreferenceRegion> avoid;  // regions to stay out of
  bool avoid_revisit = false;           // "don't revisit"
  bool prioritize_unknown = false;      // "focus on the unexplored regions"
  std::vector<std::string> unused;      // words the compiler could not use, in order

  // One line: "stages: [bottom-left corner] then [right half]; avoid: [top half]; avoid_revisit;
  // prioritize_unknown" (parts without content are left out).
  std::string Summary() const;
  // What was understood, in words, with the unused words named (the reply to the person);
  // "no preference: plain exploration" when there is nothing.
  std::string Understood() const;
};

// The map's bounds in world metres: what named regions are fractions of. On the benchmark maps
// the free space fills the map within 5 % of each side.
struct MapBounds {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
// The bounds of a grid in its world frame (cell centres).
MapBounds BoundsOf(const Grid& grid);
// Whether the point (metres) lies in the region.
bool RegionContains(const PreferenceRegion& region, const MapBounds& bounds, const Point2& p);
bool AnyRegionContains(const std::vector<PreferenceRegion>& regions, const MapBounds& bounds,
                       const Point2& p);
// Metres from the point to the region (0 inside it); to the nearest of the regions (infinity when
// there are none).
double DistanceToRegion(const PreferenceRegion& region, const MapBounds& bounds, const Point2& p);
double DistanceToRegions(const std::vector<PreferenceRegion>& regions, const MapBounds& bounds,
                         const Point2& p);

// The preference with every region in world metres for `bounds`: a named region (fractions of the
// extent) becomes the world box it covers there, keeping its name; discs and boxes given in metres
// are unchanged. What a model or the local reasoner gets, since neither knows the bounds.
StructuredPreference InWorldFrame(const StructuredPreference& p, const MapBounds& bounds);
// The stages, avoid regions and behaviours with each region's extent in world metres (x to the
// right, y up), for a language model: "stage 1 [bottom-left corner: x -40.0 to 10.0 m, y -30.0 to
// 20.0 m] then stage 2 [right half: …]; avoid [within 15 m of (20, -10)]; do not revisit explored
// places; unexplored space first". Named regions are resolved with `bounds`. Empty when nothing
// was understood.
std::string DescribeInWorld(const StructuredPreference& p, const MapBounds& bounds);

// Checks a structured preference that came from outside the rule compiler (a language model, a
// client): every region has a name; extent boxes lie within 0..1 with x0 < x1 and y0 < y1; world
// boxes have x0 < x1 and y0 < y1; discs are in the world frame with a radius > 0; coordinates are
// finite (|v| <= 1e6 m), weights > 0; every stage has a region; at most 32 stages, regions per
// stage and avoid regions; no stage region lies wholly inside an avoid region of the same frame
// (explore it and stay out of it); and there is at least one stage, avoid region or behaviour.
// INVALID_ARGUMENT naming the first offence by its path ("stages[0].regions[1]: x0 0.7 must be
// < x1 0.5 ...").
absl::Status ValidatePreference(const StructuredPreference& preference);

// The longest preference text taken, in bytes (about a paragraph; longer is refused, not cut).
inline constexpr size_t kMaxPreferenceTextBytes = 4000;

// Whether `text` can be a preference's words at all: INVALID_ARGUMENT when it is longer than
// kMaxPreferenceTextBytes, not valid UTF-8 (naming the byte) or only whitespace. Empty is OK here
// (it means "no preference" where a caller allows that).
absl::Status CheckPreferenceText(std::string_view text);

// `text` for an error message: at most 60 characters, "…" where it was cut, valid UTF-8.
std::string QuotedPreference(std::string_view text);

// The offline, rule-based compiler. INVALID_ARGUMENT explaining what is accepted when the text is
// empty or names no region, area to avoid or behaviour, fails CheckPreferenceText, or asks for
// something contradictory (a region both to explore and to avoid).
absl::StatusOr<StructuredPreference> CompilePreference(const std::string& text);

}  // namespace helm

#endif  // HELM_SERVICES_PREFERENCE_PREFERENCE_H_
