#include "tools/helm_bench/bench.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "services/mission/episode_render.h"
#include "tools/cli_flags.h"
#include "tools/helm_bench/reentry_bound.h"

namespace helm::bench {
namespace fs = std::filesystem;

namespace {

struct Published {
  const char* column;
  double mean;
  double std;
};
// HELM paper, Table 1 ("identical 100 scenarios", dungeon maps), metres.
constexpr Published kPublished[] = {
    {"Nearest", 578.49, 65.01}, {"NBVP", 673.46, 119.79}, {"TARE Local", 552.44, 60.43},
    {"ARiADNE", 557.35, 76.38}, {"DARE", 572.08, 63.19},  {"HELM", 557.66, 65.01},
    {"Optimal", 483.04, 63.33},
};

std::optional<double> PublishedFor(const std::string& planner) {
  if (planner == "nearest") return 578.49;
  if (planner == "tare_local") return 552.44;
  if (planner == "optimal") return 483.04;
  if (planner == "llm") return 557.66;
  return std::nullopt;
}

std::string JsonEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += absl::StrFormat("\\u%04x", c);
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string JsonNumber(double v) { return std::isfinite(v) ? PyRepr(RoundDecimals(v, 4)) : "null"; }

// A CSV field in double quotes, inner quotes doubled (RFC 4180).
std::string CsvQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// A CSV field as it is, or quoted when it holds a separator, a quote or a line break (a map named
// "a,b.png" would otherwise shift the columns after it).
std::string CsvField(const std::string& s) {
  return s.find_first_of(",\"\r\n") == std::string::npos ? s : CsvQuote(s);
}

// Whether the episode's figures within DARE's 128-move cap are known: it ran that far or ended by
// itself (a --max-moves below 128 can stop it before).
bool KnownAtDareCap(const EpisodeResult& r) { return !r.hit_move_cap || r.moves >= kDareMoveCap; }

// Left-aligns s in a field of `width` characters, counting UTF-8 code points (for "±").
std::string Pad(const std::string& s, int width) {
  int chars = 0;
  for (unsigned char c : s) chars += (c & 0xC0) != 0x80;
  return s + std::string(std::max(1, width - chars), ' ');
}

std::string FileStem(const std::string& name) { return fs::path(name).stem().string(); }

// The regions as world rectangles (a disc as its bounding square) for the pictures.
std::vector<EpisodeRenderInput::Box> WorldBoxes(const std::vector<PreferenceRegion>& regions,
                                                const MapBounds& b) {
  StructuredPreference one;
  one.stages.push_back(PreferenceStage{regions});
  const StructuredPreference world = InWorldFrame(one, b);
  std::vector<EpisodeRenderInput::Box> out;
  for (const PreferenceRegion& r : world.stages.front().regions) {
    if (r.shape == PreferenceRegion::Shape::kDisc) {
      out.push_back({r.cx - r.radius, r.cy - r.radius, r.cx + r.radius, r.cy + r.radius});
    } else {
      out.push_back({r.x0, r.y0, r.x1, r.y1});
    }
  }
  return out;
}

}  // namespace

absl::StatusOr<std::vector<std::string>> ListMaps(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return absl::NotFoundError(
        absl::StrCat("map folder '", dir, "' does not exist or is not a folder"));
  }
  std::vector<std::string> names;
  fs::directory_iterator it(dir, ec), end;
  if (ec)
    return absl::NotFoundError(absl::StrCat("cannot read map folder '", dir, "': ", ec.message()));
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    if (it->path().extension() == ".png") names.push_back(it->path().filename().string());
  }
  if (names.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("map folder '", dir, "' holds no .png files"));
  }
  std::sort(names.begin(), names.end());  // string order, as the original lists them
  return names;
}

absl::Status WriteOutputFile(const std::string& path,
                             const std::function<void(std::ostream&)>& write) {
  std::ofstream out(path);
  if (!out) {
    return absl::PermissionDeniedError(
        absl::StrCat("cannot write '", path, "': ", std::strerror(errno)));
  }
  // A full disk (or /dev/full) shows as a failed write, midway or only when the rest is flushed.
  errno = 0;
  write(out);
  out.flush();
  if (out) out.close();
  if (!out) {
    return absl::DataLossError(
        absl::StrCat("cannot write '", path, "': ", errno ? std::strerror(errno) : "write failed"));
  }
  return absl::OkStatus();
}

absl::Status CheckOutputFile(const std::string& flag, const std::string& path) {
  const std::string why = cli::OutputFileProblem(flag, path);
  return why.empty() ? absl::OkStatus() : absl::InvalidArgumentError(why);
}

absl::Status CheckRenderFolder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return absl::InvalidArgumentError(
        absl::StrCat("--render: cannot create the folder '", dir, "': ", ec.message()));
  }
  if (!fs::is_directory(dir, ec)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--render: '", dir, "' is a file; give a folder for the pictures"));
  }
  // A folder can exist and still refuse files (read-only, /proc): find out before every episode
  // warns about its pictures.
  const fs::path probe = fs::path(dir) / absl::StrCat(".helm-bench-probe-", ::getpid());
  {
    std::ofstream out(probe);
    if (!out) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--render: the folder '", dir,
          "' takes no pictures (creating a file in it failed: ", std::strerror(errno), ")"));
    }
  }
  fs::remove(probe, ec);
  return absl::OkStatus();
}

void RunWorkers(int count, const std::function<void()>& work) {
  std::vector<std::thread> threads;
  for (int j = 0; j < count; ++j) {
    try {
      threads.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // the system has no more threads for us: the ones started share the queue
    }
  }
  if (threads.empty()) work();
  for (std::thread& t : threads) t.join();
}

absl::StatusOr<std::unique_ptr<PlannerInterface>> CreateBenchPlanner(const std::string& name,
                                                                     uint64_t seed,
                                                                     const RunOptions& options) {
  const bool none = absl::EndsWith(name, "/none");
  const std::string base = none ? name.substr(0, name.size() - 5) : name;
  if (base == "compiled") {
    return CreatePlanner(base, {.seed = seed, .preference = none ? nullptr : options.compiled});
  }
  if (base != "llm") return CreatePlanner(base, {.seed = seed});
  if (!options.composer || !options.gateway) {
    return absl::FailedPreconditionError(
        "the llm planner needs the prompt templates and a gateway");
  }
  return std::make_unique<LlmPlanner>(options.composer, options.gateway,
                                      none ? std::string() : options.preference);
}

bool IsRandomised(const std::string& planner) {
  return planner == "tare_local" || planner == "optimal";
}

std::vector<EpisodeRow> RunAll(const std::vector<MapEntry>& maps, const RunOptions& options) {
  std::vector<EpisodeRow> rows;
  for (const std::string& planner : options.planners) {
    const int seeds = IsRandomised(planner) ? std::max(1, options.seeds) : 1;
    for (const MapEntry& m : maps) {
      if (!m.world) continue;
      for (int s = 1; s <= seeds; ++s) {
        EpisodeRow row;
        row.map_index = m.index;
        row.map = m.name;
        row.planner = planner;
        row.seed = static_cast<uint64_t>(s);
        rows.push_back(std::move(row));
      }
    }
  }
  std::map<std::string, const MapEntry*> by_name;
  for (const MapEntry& m : maps) by_name[m.name] = &m;
  // The fewest re-entries possible is a property of the map and the preference: once per map,
  // by whichever worker needs it first.
  struct MapBound {
    std::once_flag once;
    std::optional<int> bound;
  };
  std::map<std::string, MapBound> bounds;
  for (const MapEntry& m : maps) bounds[m.name];

  std::atomic<size_t> next{0};
  std::atomic<size_t> finished{0};
  std::mutex progress_mu;
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&]() {
    for (size_t i = next++; i < rows.size(); i = next++) {
      EpisodeRow& row = rows[i];
      const World& world = *by_name[row.map]->world;
      const auto t0 = std::chrono::steady_clock::now();
      absl::StatusOr<std::unique_ptr<PlannerInterface>> planner =
          CreateBenchPlanner(row.planner, row.seed, options);
      if (!planner.ok()) {
        row.error = std::string(planner.status().message());
      } else {
        EpisodeOptions eo = options.episode;
        eo.keep_final_snapshot = !options.render_dir.empty();
        std::optional<PreferenceMeter> meter;
        if (options.compiled && !options.compiled->stages.empty()) {
          meter.emplace(*options.compiled, world.ground_truth);
          if (!options.render_dir.empty()) meter->KeepSnapshot();
          MapBound& mb = bounds.at(row.map);
          std::call_once(mb.once, [&] {
            if (std::optional<ReentryBound> b =
                    ReentryLowerBound(*options.compiled, world.ground_truth, world.start())) {
              mb.bound = b->bound;
            }
          });
          eo.on_step = [&](const Grid& b, const Point2& p, double d) { meter->OnStep(b, p, d); };
        }
        absl::StatusOr<EpisodeResult> r = RunEpisode(world, **planner, eo, row.seed);
        if (auto* llm = dynamic_cast<LlmPlanner*>(planner->get())) row.llm = llm->stats();
        if (meter) {
          row.preference = meter->figures();
          row.preference->reentries_bound = bounds.at(row.map).bound;
        }
        if (r.ok()) {
          row.result = std::move(*r);
        } else {
          row.error = std::string(r.status().message());
        }
      }
      row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (row.result && !options.render_dir.empty()) {
        const EpisodeResult& r = *row.result;
        EpisodeRenderInput in;
        in.belief = &*r.final_belief;
        in.trajectory = r.trajectory;
        in.nodes = r.final_nodes;
        in.title = absl::StrFormat("%s  %s  seed %d  %.1f m  %d moves", r.map, row.planner, r.seed,
                                   r.distance, r.moves);
        // "compiled/none" → "compiled-none": one file name per planner row.
        const std::string stem = absl::StrCat(
            FileStem(r.map), "_", absl::StrReplaceAll(row.planner, {{"/", "-"}}), "_s", r.seed);
        const std::string file = (fs::path(options.render_dir) / (stem + ".png")).string();
        if (absl::Status s = WriteRgbPng(file, RenderEpisode(in)); !s.ok()) {
          std::lock_guard<std::mutex> lock(progress_mu);
          std::cerr << "\nwarning: " << s.message() << "\n";
        }
        if (row.preference && row.preference->snapshot) {
          const PreferenceFigures& f = *row.preference;
          PreferenceFigureInput pf;
          pf.belief = &*f.snapshot;
          pf.ground_truth = &world.ground_truth;
          pf.trajectory.assign(
              r.trajectory.begin(),
              r.trajectory.begin() +
                  std::min(r.trajectory.size(), static_cast<size_t>(f.snapshot_step) + 1));
          pf.regions =
              WorldBoxes(options.compiled->stages.front().regions, BoundsOf(world.ground_truth));
          const double at = f.curve.empty() ? 0.0 : f.curve[f.snapshot_step].first;
          pf.title = absl::StrFormat(
              "%s  %s  \"%s\"  after %.1f m (%d moves)", r.map, row.planner,
              absl::EndsWith(row.planner, "/none") ? "no preference" : options.compiled->text, at,
              f.snapshot_step);
          pf.subtitle =
              absl::StrFormat("ground truth: green explored, red unexplored, %s %.0f %% covered%s",
                              options.compiled->stages.front().regions.front().name,
                              100.0 * (f.curve.empty() ? 0.0 : f.curve[f.snapshot_step].second),
                              f.d95 ? " (D95)" : " (end: never 95 %)");
          const std::string pfile =
              (fs::path(options.render_dir) / (stem + "_preference.png")).string();
          if (absl::Status s = WriteRgbPng(pfile, RenderPreferenceFigure(pf)); !s.ok()) {
            std::lock_guard<std::mutex> lock(progress_mu);
            std::cerr << "\nwarning: " << s.message() << "\n";
          }
          row.preference->snapshot.reset();  // only for the picture
        }
        row.result->final_belief.reset();  // free the memory once drawn
        row.result->final_nodes.clear();
      }
      const size_t done = ++finished;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mu);
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cerr << absl::StrFormat("\r[%zu/%zu] %-10s %-18s %8s  %.0f s elapsed   ", done,
                                     rows.size(), row.planner, row.map,
                                     row.result ? absl::StrFormat("%.1f m", row.result->distance)
                                                : std::string("error"),
                                     el)
                  << std::flush;
      }
    }
  };
  // No more threads than episodes: each would only find the queue empty.
  RunWorkers(static_cast<int>(std::clamp<size_t>(rows.size(), 1, std::max(1, options.jobs))),
             worker);
  if (options.progress && !rows.empty()) std::cerr << "\n";
  return rows;
}

Stats Summarise(std::vector<double> v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std_pop = std::sqrt(ss / s.n);
  s.std_sample = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  s.min = v.front();
  s.max = v.back();
  s.median = s.n % 2 ? v[s.n / 2] : (v[s.n / 2 - 1] + v[s.n / 2]) / 2;
  return s;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * v.size()));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

std::vector<PlannerSummary> SummariseAll(const std::vector<EpisodeRow>& rows,
                                         const std::vector<std::string>& planners, int max_moves) {
  std::vector<PlannerSummary> out;
  for (const std::string& name : planners) {
    PlannerSummary s;
    s.name = name;
    s.published = PublishedFor(name);
    std::vector<double> dist, succ, util, capped, moves, decisions, step_ms, walls;
    std::vector<double> prompt_tokens, llm_ms;
    for (const EpisodeRow& row : rows) {
      if (row.planner != name) continue;
      if (row.llm) {
        s.has_llm = true;
        s.llm_calls += row.llm->llm_calls;
        s.llm_retries += row.llm->retries;
        s.llm_fallbacks += row.llm->fallbacks;
        prompt_tokens.insert(prompt_tokens.end(), row.llm->prompt_tokens.begin(),
                             row.llm->prompt_tokens.end());
        llm_ms.insert(llm_ms.end(), row.llm->llm_ms.begin(), row.llm->llm_ms.end());
      }
      if (!row.result) {
        ++s.errors;
        continue;
      }
      const EpisodeResult& r = *row.result;
      ++s.episodes;
      s.wall_s += row.wall_s;
      walls.push_back(row.wall_s);
      const bool ok = r.coverage_success(max_moves);
      if (ok) {
        ++s.successes;
        succ.push_back(r.coverage_done->distance);
        dist.push_back(r.coverage_done->distance);
        moves.push_back(r.coverage_done->moves);
      } else {
        dist.push_back(r.distance);
        moves.push_back(r.moves);
      }
      if (r.utility_success(max_moves)) ++s.utility_successes;
      util.push_back(r.utility_done ? r.utility_done->distance : r.distance);
      if (r.coverage_success(kDareMoveCap)) {
        ++s.capped128_successes;
        capped.push_back(r.coverage_done->distance);
      } else if (KnownAtDareCap(r)) {
        capped.push_back(r.at_dare_cap.distance);
      } else {
        s.capped128_known = false;  // stopped by --max-moves before move 128, coverage not done
      }
      for (size_t i = 1; i < r.steps.size(); ++i) {
        decisions.push_back(r.steps[i].decision_ms);
        step_ms.push_back(r.steps[i].step_ms);
      }
    }
    s.success_rate = s.episodes ? static_cast<double>(s.successes) / s.episodes : 0.0;
    s.distance = Summarise(dist);
    s.success_distance = Summarise(succ);
    s.utility_distance = Summarise(util);
    if (s.capped128_known) {
      s.capped128 = Summarise(capped);
    } else {
      s.capped128_successes = 0;
    }
    s.moves = Summarise(moves);
    s.decision_ms_p50 = Percentile(decisions, 50);
    s.decision_ms_p99 = Percentile(decisions, 99);
    s.step_ms_p50 = Percentile(step_ms, 50);
    s.step_ms_p99 = Percentile(step_ms, 99);
    s.episode_wall_s_median = Summarise(walls).median;
    s.prompt_tokens_p50 = Percentile(prompt_tokens, 50);
    s.prompt_tokens_max = prompt_tokens.empty() ? 0 : Summarise(prompt_tokens).max;
    s.llm_ms_p50 = Percentile(llm_ms, 50);
    out.push_back(std::move(s));
  }
  const auto opt = std::find_if(out.begin(), out.end(),
                                [](const PlannerSummary& s) { return s.name == "optimal"; });
  // Only between complete explorations: a capped episode counts where it stopped.
  const auto finished_all = [](const PlannerSummary& s) {
    return s.episodes > 0 && s.successes == s.episodes;
  };
  if (opt != out.end() && finished_all(*opt) && opt->distance.mean > 0) {
    for (PlannerSummary& s : out) {
      if (finished_all(s)) s.gap_to_optimal = s.distance.mean / opt->distance.mean - 1.0;
    }
  }
  return out;
}

void SummarisePreference(const std::vector<EpisodeRow>& rows, std::vector<PlannerSummary>* out) {
  // A map counts for the D95 ratio when the start's scans saw (almost) none of stage 1.
  constexpr double kNotSeenCoverage = 0.05;
  auto median = [](std::vector<double> v) -> std::optional<double> {
    if (v.empty()) return std::nullopt;
    return Summarise(std::move(v)).median;
  };
  for (PlannerSummary& s : *out) {
    const std::string twin = s.name + "/none";
    std::map<std::pair<std::string, uint64_t>, const EpisodeRow*> none;
    for (const EpisodeRow& r : rows) {
      if (r.planner == twin && r.result) none[{r.map, r.seed}] = &r;
    }
    std::vector<double> ratios, overheads, at_entry, reentries, reentries_connected, exploring;
    std::vector<double> bounds;
    int at_bound = 0;
    for (const EpisodeRow& r : rows) {
      if (r.planner != s.name || !r.result) continue;
      auto it = none.find({r.map, r.seed});
      // The overhead needs only the two runs: a preference without stages (only regions to
      // avoid, say) has no figures of its own but still costs distance.
      if (it != none.end() && r.result->coverage_done && it->second->result->coverage_done) {
        overheads.push_back(
            r.result->coverage_done->distance / it->second->result->coverage_done->distance - 1.0);
      }
      if (!r.preference) continue;
      const PreferenceFigures& with = *r.preference;
      if (it != none.end() && it->second->preference) {
        const PreferenceFigures& without = *it->second->preference;
        if (with.initial_coverage < kNotSeenCoverage && with.d95 && without.d95 &&
            *without.d95 > 0) {
          ratios.push_back(*with.d95 / *without.d95);
        }
      }
      if (with.stage1_at_entry) {
        at_entry.push_back(*with.stage1_at_entry);
        reentries.push_back(with.reentries);
        exploring.push_back(with.exploring_reentries);
        if (with.stage1_parts == 1 && with.stage2_parts == 1) {
          reentries_connected.push_back(with.reentries);
        }
        if (with.reentries_bound) {
          bounds.push_back(*with.reentries_bound);
          at_bound += with.reentries <= *with.reentries_bound;
        }
      }
    }
    s.preference_maps = static_cast<int>(ratios.size());
    s.d95_ratio_median = median(ratios);
    s.distance_overhead_median = median(overheads);
    s.stage1_coverage_at_entry_median = median(at_entry);
    s.reentries_median = median(reentries);
    s.reentries_connected_median = median(reentries_connected);
    s.connected_maps = static_cast<int>(reentries_connected.size());
    s.exploring_reentries_median = median(exploring);
    s.reentries_bound_median = median(bounds);
    s.bound_maps = static_cast<int>(bounds.size());
    s.maps_at_bound = at_bound;
  }
}

std::vector<Failure> CollectFailures(const std::vector<MapEntry>& maps,
                                     const std::vector<EpisodeRow>& rows, int max_moves) {
  std::vector<Failure> out;
  for (const MapEntry& m : maps) {
    if (!m.world) out.push_back({m.name, m.error});
  }
  for (const EpisodeRow& row : rows) {
    if (!row.result) {
      out.push_back({row.map, absl::StrCat(row.planner, " seed ", row.seed, ": ", row.error)});
    } else if (!row.result->coverage_success(max_moves)) {
      out.push_back({row.map, absl::StrFormat("%s seed %d: coverage test not reached within %d "
                                              "moves (%d free cells still unknown)",
                                              row.planner, row.seed, max_moves,
                                              row.result->final_remaining)});
    }
  }
  return out;
}

void PrintTable(std::ostream& out, const std::vector<PlannerSummary>& ss, int map_count,
                const RunOptions& o) {
  const int w = 18;
  auto row = [&](const std::string& label, auto cell) {
    out << Pad(label, 30);
    for (const PlannerSummary& s : ss) out << Pad(cell(s), w);
    out << "\n";
  };
  // A figure over no episodes (all failed to run, none succeeded) is not 0: "-".
  auto ms = [](const Stats& st) {
    return st.n ? absl::StrFormat("%.2f (%.2f)", st.mean, st.std_pop) : std::string("-");
  };
  out << absl::StrFormat(
      "Travel distance to complete exploration, %d maps, seeds 1..%d for randomised planners.\n"
      "Headline: coverage test (<= %d free cells unknown), move cap %d; mean (population std), "
      "metres.\n\n",
      map_count, std::max(1, o.seeds), kCoverageDoneRemaining, o.episode.max_moves);
  row("", [](const PlannerSummary& s) { return s.name; });
  row("distance, m (± std)", [&](const PlannerSummary& s) { return ms(s.distance); });
  row("gap to optimal", [](const PlannerSummary& s) {
    return s.gap_to_optimal ? absl::StrFormat("%.1f %%", *s.gap_to_optimal * 100)
                            : std::string("-");
  });
  row("success", [](const PlannerSummary& s) {
    return s.episodes
               ? absl::StrFormat("%d/%d (%.0f%%)", s.successes, s.episodes, s.success_rate * 100)
               : std::string("0/0");
  });
  row("sample std (N-1)", [](const PlannerSummary& s) {
    return s.distance.n > 1 ? absl::StrFormat("%.2f", s.distance.std_sample) : std::string("-");
  });
  row("min / median / max", [](const PlannerSummary& s) {
    return s.distance.n ? absl::StrFormat("%.0f/%.0f/%.0f", s.distance.min, s.distance.median,
                                          s.distance.max)
                        : std::string("-");
  });
  row("mean over successes", [&](const PlannerSummary& s) { return ms(s.success_distance); });
  row("moves (mean)", [](const PlannerSummary& s) {
    return s.moves.n ? absl::StrFormat("%.1f", s.moves.mean) : std::string("-");
  });
  row("paper's figure", [](const PlannerSummary& s) {
    return s.published ? absl::StrFormat("%.2f", *s.published) : std::string("-");
  });
  const auto known128 = [](const PlannerSummary& s) { return s.capped128_known; };
  if (std::none_of(ss.begin(), ss.end(), known128)) {
    out << absl::StrFormat(
        "\nWithin DARE's 128-move cap: not measured (--max-moves %d stopped episodes before move "
        "128)\n",
        o.episode.max_moves);
  } else {
    out << "\nWithin DARE's 128-move cap (distance at coverage-done or after move 128"
        << (std::all_of(ss.begin(), ss.end(), known128)
                ? std::string()
                : absl::StrFormat("; -: --max-moves %d stopped an episode before move 128",
                                  o.episode.max_moves))
        << "):\n";
    row("capped distance, m (± std)", [&](const PlannerSummary& s) { return ms(s.capped128); });
    row("success within 128", [](const PlannerSummary& s) {
      return s.capped128_known ? absl::StrFormat("%d/%d", s.capped128_successes, s.episodes)
                               : std::string("-");
    });
  }
  out << "\nUtility test (sum of utilities = 0), same runs:\n";
  row("distance, m (± std)", [&](const PlannerSummary& s) { return ms(s.utility_distance); });
  row("success", [](const PlannerSummary& s) {
    return absl::StrFormat("%d/%d", s.utility_successes, s.episodes);
  });
  out << "\nSpeed (this machine):\n";
  row("decision ms p50 / p99", [](const PlannerSummary& s) {
    return s.episodes ? absl::StrFormat("%.2f / %.2f", s.decision_ms_p50, s.decision_ms_p99)
                      : std::string("-");
  });
  row("whole step ms p50 / p99", [](const PlannerSummary& s) {
    return s.episodes ? absl::StrFormat("%.2f / %.2f", s.step_ms_p50, s.step_ms_p99)
                      : std::string("-");
  });
  row("episode s (median)", [](const PlannerSummary& s) {
    return s.episodes ? absl::StrFormat("%.3f", s.episode_wall_s_median) : std::string("-");
  });
  row("total episode s", [](const PlannerSummary& s) { return absl::StrFormat("%.1f", s.wall_s); });
  const bool has_twins = std::any_of(ss.begin(), ss.end(), [](const PlannerSummary& s) {
    return absl::EndsWith(s.name, "/none");
  });
  if (o.compiled && o.compiled->stages.empty()) {
    // Nothing to explore first: D95, the curves and the stage figures all measure stage 1.
    out << "\nPreference \"" << o.compiled->text << "\" understood as: " << o.compiled->Understood()
        << "\n(it names no region to explore first, so there is no D95 ratio or stage-1 figure: "
           "those measure\n the coverage of stage 1's regions; "
        << (has_twins ? "overhead against the same planner without it, median over maps)\n"
                      : "--compare-none adds the distance overhead)\n");
    if (has_twins) {
      row("distance overhead", [&](const PlannerSummary& s) {
        return s.distance_overhead_median
                   ? absl::StrFormat("%.1f %%", *s.distance_overhead_median * 100)
                   : std::string("-");
      });
    }
  } else if (o.compiled && std::any_of(ss.begin(), ss.end(), [](const PlannerSummary& s) {
               return s.d95_ratio_median || s.distance_overhead_median ||
                      s.stage1_coverage_at_entry_median;
             })) {
    const bool twins = std::any_of(ss.begin(), ss.end(), [](const PlannerSummary& s) {
      return s.d95_ratio_median || s.distance_overhead_median;
    });
    out << "\nPreference \"" << o.compiled->text << "\" understood as: " << o.compiled->Understood()
        << (twins
                ? "\n(ratio and overhead against the same planner without it; medians over maps)\n"
                : "\n(medians over maps; --compare-none adds the D95 ratio and distance "
                  "overhead)\n");
    auto pref = [](const std::optional<double>& v, const char* fmt) {
      return v ? absl::StrFormat(fmt, *v) : std::string("-");
    };
    row("D95 ratio (maps)", [&](const PlannerSummary& s) {
      return s.d95_ratio_median
                 ? absl::StrFormat("%.2f (%d)", *s.d95_ratio_median, s.preference_maps)
                 : std::string("-");
    });
    row("distance overhead", [&](const PlannerSummary& s) {
      return s.distance_overhead_median
                 ? absl::StrFormat("%.1f %%", *s.distance_overhead_median * 100)
                 : std::string("-");
    });
    row("stage-1 coverage, 2 entered",
        [&](const PlannerSummary& s) { return pref(s.stage1_coverage_at_entry_median, "%.2f"); });
    row("re-entries into stage 1",
        [&](const PlannerSummary& s) { return pref(s.reentries_median, "%.0f"); });
    row("  where stages are 1 part", [&](const PlannerSummary& s) {
      return s.reentries_connected_median
                 ? absl::StrFormat("%.0f (%d)", *s.reentries_connected_median, s.connected_maps)
                 : std::string("-");
    });
    row("  that explored stage 1",
        [&](const PlannerSummary& s) { return pref(s.exploring_reentries_median, "%.0f"); });
    row("  fewest possible (bound)", [&](const PlannerSummary& s) {
      return s.reentries_bound_median
                 ? absl::StrFormat("%.0f (%d)", *s.reentries_bound_median, s.bound_maps)
                 : std::string("-");
    });
    row("  maps at the bound", [&](const PlannerSummary& s) {
      return s.reentries_bound_median ? absl::StrFormat("%d of %d", s.maps_at_bound, s.bound_maps)
                                      : std::string("-");
    });
  }
  if (std::any_of(ss.begin(), ss.end(), [](const PlannerSummary& s) { return s.has_llm; })) {
    const std::string backend = o.gateway ? o.gateway->backend() : "-";
    out << "\nLanguage model (" << backend << " backend"
        << (o.preference.empty() ? "" : ", preference \"" + o.preference + "\"") << "):\n";
    auto llm = [](auto f) {
      return [f](const PlannerSummary& s) { return s.has_llm ? f(s) : std::string("-"); };
    };
    row("calls / retries / fallbacks", llm([](const PlannerSummary& s) {
          return absl::StrFormat("%d / %d / %d", s.llm_calls, s.llm_retries, s.llm_fallbacks);
        }));
    row("prompt tokens p50 / max", llm([](const PlannerSummary& s) {
          return absl::StrFormat("%.0f / %.0f", s.prompt_tokens_p50, s.prompt_tokens_max);
        }));
    row("gateway ms p50",
        llm([](const PlannerSummary& s) { return absl::StrFormat("%.3f", s.llm_ms_p50); }));
  }

  out << "\nPublished (HELM paper, Table 1, its 100 dungeon maps; NOT measured here):\n";
  out << Pad("", 30);
  for (const Published& p : kPublished) out << Pad(p.column, 16);
  out << "\n" << Pad("distance, m (± std)", 30);
  for (const Published& p : kPublished)
    out << Pad(absl::StrFormat("%.2f (%.2f)", p.mean, p.std), 16);
  out << "\n";
}

void WriteJson(std::ostream& out, const std::vector<PlannerSummary>& ss,
               const std::vector<Failure>& failures, const RunOptions& o) {
  // A statistic over no values is null, not 0 (and the sample std needs two).
  auto num = [](bool known, double v) { return known ? JsonNumber(v) : std::string("null"); };
  auto stats = [&](const Stats& s) {
    return absl::StrCat(
        "{\"n\":", s.n, ",\"mean\":", num(s.n > 0, s.mean), ",\"std\":", num(s.n > 0, s.std_pop),
        ",\"std_sample\":", num(s.n > 1, s.std_sample), ",\"min\":", num(s.n > 0, s.min),
        ",\"median\":", num(s.n > 0, s.median), ",\"max\":", num(s.n > 0, s.max), "}");
  };
  auto opt = [](const std::optional<double>& v) {
    return v ? JsonNumber(*v) : std::string("null");
  };
  out << "{";
  if (o.compiled) {
    out << "\"preference\":{\"text\":\"" << JsonEscape(o.compiled->text) << "\",\"understood\":\""
        << JsonEscape(o.compiled->Understood()) << "\",\"structured\":\""
        << JsonEscape(o.compiled->Summary()) << "\"},";
  }
  out << "\"criterion\":\"coverage\",\"max_moves\":" << o.episode.max_moves
      << ",\"seeds\":" << std::max(1, o.seeds) << ",\"planners\":[";
  for (size_t i = 0; i < ss.size(); ++i) {
    const PlannerSummary& s = ss[i];
    const bool ran = s.episodes > 0;
    out << (i ? "," : "") << "{\"name\":\"" << JsonEscape(s.name) << "\""
        << ",\"episodes\":" << s.episodes << ",\"errors\":" << s.errors
        << ",\"successes\":" << s.successes << ",\"success_rate\":" << num(ran, s.success_rate)
        << ",\"distance_mean\":" << num(s.distance.n > 0, s.distance.mean)
        << ",\"distance_std\":" << num(s.distance.n > 0, s.distance.std_pop)
        << ",\"distance_std_sample\":" << num(s.distance.n > 1, s.distance.std_sample)
        << ",\"distance\":" << stats(s.distance)
        << ",\"success_distance\":" << stats(s.success_distance)
        << ",\"moves_mean\":" << num(s.moves.n > 0, s.moves.mean)
        << ",\"decision_ms_p50\":" << num(ran, s.decision_ms_p50)
        << ",\"decision_ms_p99\":" << num(ran, s.decision_ms_p99)
        << ",\"step_ms_p50\":" << num(ran, s.step_ms_p50)
        << ",\"step_ms_p99\":" << num(ran, s.step_ms_p99) << ",\"wall_s\":" << JsonNumber(s.wall_s)
        << ",\"episode_wall_s_median\":" << num(ran, s.episode_wall_s_median)
        << ",\"capped128\":{\"distance\":" << stats(s.capped128) << ",\"successes\":"
        << (s.capped128_known ? absl::StrCat(s.capped128_successes) : std::string("null")) << "}"
        << ",\"utility_test\":{\"distance\":" << stats(s.utility_distance)
        << ",\"successes\":" << s.utility_successes << "}"
        << ",\"gap_to_optimal\":" << opt(s.gap_to_optimal)
        << ",\"published_distance\":" << opt(s.published);
    if (o.compiled) {
      out << ",\"d95_ratio_median\":" << opt(s.d95_ratio_median)
          << ",\"distance_overhead_median\":" << opt(s.distance_overhead_median)
          << ",\"stage1_coverage_at_entry_median\":" << opt(s.stage1_coverage_at_entry_median)
          << ",\"reentries_median\":" << opt(s.reentries_median)
          << ",\"reentries_connected_median\":" << opt(s.reentries_connected_median)
          << ",\"connected_maps\":" << s.connected_maps
          << ",\"exploring_reentries_median\":" << opt(s.exploring_reentries_median)
          << ",\"reentries_bound_median\":" << opt(s.reentries_bound_median)
          << ",\"bound_maps\":" << s.bound_maps
          << ",\"maps_at_reentries_bound\":" << s.maps_at_bound
          << ",\"preference_maps\":" << s.preference_maps;
    }
    if (s.has_llm) {
      out << ",\"llm_calls\":" << s.llm_calls << ",\"llm_retries\":" << s.llm_retries
          << ",\"llm_fallbacks\":" << s.llm_fallbacks
          << ",\"prompt_tokens_p50\":" << JsonNumber(s.prompt_tokens_p50)
          << ",\"prompt_tokens_max\":" << JsonNumber(s.prompt_tokens_max)
          << ",\"llm_ms_p50\":" << JsonNumber(s.llm_ms_p50);
    }
    out << "}";
  }
  out << "],\"failures\":[";
  for (size_t i = 0; i < failures.size(); ++i) {
    out << (i ? "," : "") << "{\"map\":\"" << JsonEscape(failures[i].map) << "\",\"error\":\""
        << JsonEscape(failures[i].error) << "\"}";
  }
  out << "]}\n";
}

void WriteCsv(std::ostream& out, const std::vector<EpisodeRow>& rows, int max_moves) {
  out << "episode_index,map_file,planner,seed,moves,dist_at_coverage_done_m,"
         "moves_at_coverage_done,dist_at_utility_done_m,moves_at_utility_done,explored_rate,"
         "remaining_free,success_coverage_cap"
      << max_moves << ",success_utility_cap" << max_moves
      << ",success_coverage_cap128,success_utility_cap128,dist_after_128_moves_m,"
         "remaining_free_after_128_moves,decision_ms_p50,error,pref_initial_coverage,pref_d95_m,"
         "pref_stage1_at_entry,pref_reentries,pref_stage1_parts,pref_stage2_parts,"
         "pref_exploring_reentries,pref_reentries_bound\n";
  for (const EpisodeRow& row : rows) {
    out << row.map_index << "," << CsvField(row.map) << "," << CsvField(row.planner) << ","
        << row.seed << ",";
    // The preference's figures, empty without one.
    std::string pref = ",,,,,,,";
    if (row.preference) {
      const PreferenceFigures& f = *row.preference;
      pref =
          absl::StrFormat("%.5f,%s,%s,%d,%s,%s,%d,%s", f.initial_coverage,
                          f.d95 ? absl::StrFormat("%.3f", *f.d95) : "",
                          f.stage1_at_entry ? absl::StrFormat("%.5f", *f.stage1_at_entry) : "",
                          f.reentries, f.stage1_parts ? absl::StrCat(f.stage1_parts) : "",
                          f.stage2_parts ? absl::StrCat(f.stage2_parts) : "", f.exploring_reentries,
                          f.reentries_bound ? absl::StrCat(*f.reentries_bound) : "");
    }
    if (!row.result) {
      out << std::string(14, ',') << CsvQuote(row.error) << "," << pref << "\n";
      continue;
    }
    const EpisodeResult& r = *row.result;
    auto mark = [](const std::optional<DoneMark>& m) {
      return m ? absl::StrFormat("%.3f,%d", m->distance, m->moves) : std::string(",");
    };
    std::vector<double> d;
    for (size_t i = 1; i < r.steps.size(); ++i) d.push_back(r.steps[i].decision_ms);
    const bool past128 = r.moves >= kDareMoveCap;
    // Within 128 moves: empty where --max-moves stopped the episode before it could tell.
    auto within128 = [&](bool success) {
      return success || KnownAtDareCap(r) ? absl::StrCat(success) : std::string();
    };
    out << r.moves << "," << mark(r.coverage_done) << "," << mark(r.utility_done) << ","
        << absl::StrFormat("%.5f", r.final_explored_ratio) << "," << r.final_remaining << ","
        << r.coverage_success(max_moves) << "," << r.utility_success(max_moves) << ","
        << within128(r.coverage_success(kDareMoveCap)) << ","
        << within128(r.utility_success(kDareMoveCap)) << ","
        << (past128 ? absl::StrFormat("%.3f", r.at_dare_cap.distance) : "") << ","
        << (past128 ? absl::StrCat(r.remaining_at_dare_cap) : "") << ","
        << absl::StrFormat("%.3f", Percentile(d, 50)) << ",," << pref << "\n";
  }
}

void WriteCurves(std::ostream& out, const std::vector<EpisodeRow>& rows) {
  out << "map_file,planner,seed,step,distance_m,stage1_coverage\n";
  for (const EpisodeRow& row : rows) {
    if (!row.preference) continue;
    const auto& curve = row.preference->curve;
    for (size_t i = 0; i < curve.size(); ++i) {
      out << CsvField(row.map) << "," << CsvField(row.planner) << "," << row.seed << "," << i << ","
          << absl::StrFormat("%.3f,%.5f", curve[i].first, curve[i].second) << "\n";
    }
  }
}

absl::StatusOr<CommandLine> ParseCommandLine(const std::vector<std::string>& args) {
  CommandLine c;
  c.options.planners = {"nearest"};
  c.options.jobs =
      static_cast<int>(std::clamp<long long>(std::thread::hardware_concurrency(), 1, kMaxJobs));
  auto bad = [](const std::string& message) { return absl::InvalidArgumentError(message); };
  std::set<std::string> given;  // the options that appeared, for the conflicts below
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      c.help = true;
      return c;
    }
    if (a == "--quiet" || a == "--compare-none") {
      given.insert(a);
      if (a == "--quiet") c.options.progress = false;
      if (a == "--compare-none") c.compare_none = true;
      continue;
    }
    if (const std::string why = cli::ArgumentProblem(
            a, i + 1 < args.size() ? args[i + 1].c_str() : nullptr,
            {"--maps", "--map", "--replay", "--csv", "--curves", "--json", "--render",
             "--llm-base-url", "--llm-model", "--preference", "--template-dir", "--llm-timeout-ms",
             "--planner", "--limit", "--generate", "--seed", "--jobs", "--seeds", "--max-moves"});
        !why.empty()) {
      return bad(why);
    }
    // The second one would silently win.
    if (!given.insert(a).second) return bad("option " + a + " given twice");
    const std::string& v = args[++i];
    long long n = 0;
    if (a == "--maps") {
      c.maps_dir = v;
    } else if (a == "--map") {
      c.map_file = v;
    } else if (a == "--replay") {
      c.replay = v;
    } else if (a == "--csv") {
      c.csv = v;
    } else if (a == "--curves") {
      c.curves = v;
    } else if (a == "--json") {
      c.json = v;
    } else if (a == "--render") {
      c.render = v;
    } else if (a == "--llm-base-url") {
      c.llm.base_url = v;
      c.llm_endpoint = true;
    } else if (a == "--llm-model") {
      c.llm.model = v;
      c.llm_endpoint = true;
    } else if (a == "--preference") {
      c.options.preference = v;
    } else if (a == "--template-dir") {
      c.template_dir = v;
    } else if (a == "--llm-timeout-ms") {
      if (!cli::ParseInt(v, 1, 3600000, &n)) {
        return bad("option --llm-timeout-ms expects milliseconds in [1, 3600000], got '" + v + "'");
      }
      c.llm.timeout_ms = static_cast<int>(n);
    } else if (a == "--planner") {
      c.options.planners = absl::StrSplit(v, ',', absl::SkipEmpty());
      if (c.options.planners.empty()) return bad("--planner needs at least one name");
      // A planner named twice would run (and count) every episode twice.
      for (size_t p = 0; p < c.options.planners.size(); ++p) {
        if (std::find(c.options.planners.begin(), c.options.planners.begin() + p,
                      c.options.planners[p]) != c.options.planners.begin() + p) {
          return bad("planner '" + c.options.planners[p] + "' named twice in --planner");
        }
      }
    } else {
      // --limit, --generate, --seed, --jobs, --seeds, --max-moves.
      const long long lo = a == "--seed" ? 0 : 1;
      const long long hi = a == "--seed"        ? (1LL << 62)
                           : a == "--max-moves" ? 100000
                           : a == "--generate"  ? kMaxGenerate
                           : a == "--jobs"      ? kMaxJobs
                                                : 1000000;
      if (!cli::ParseInt(v, lo, hi, &n)) {
        return bad("option " + a + " expects an integer in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "], got '" + v + "'");
      }
      if (a == "--limit") c.limit = n;
      if (a == "--generate") c.generate = n;
      if (a == "--seed") c.seed = n;
      if (a == "--jobs") c.options.jobs = static_cast<int>(n);
      if (a == "--seeds") c.options.seeds = static_cast<int>(n);
      if (a == "--max-moves") c.options.episode.max_moves = static_cast<int>(n);
    }
  }
  c.options.render_dir = c.render;

  if (given.count("--replay") || given.count("--map")) {
    if (c.replay.empty() || c.map_file.empty()) return bad("--replay and --map go together");
    for (const std::string& o : given) {
      if (o != "--replay" && o != "--map" && o != "--quiet") {
        return bad("--replay replays one trace on --map and takes no run option (got " + o + ")");
      }
    }
    return c;
  }
  if (c.maps_dir.empty() == (c.generate < 0)) {
    return bad("give exactly one of --maps DIR or --generate N");
  }
  if (given.count("--limit") && c.generate >= 0) {
    return bad("--limit takes the first N maps of --maps DIR; with --generate N, N is the count");
  }
  if (given.count("--seed") && !c.maps_dir.empty()) {
    return bad(
        "--seed S numbers the dungeons of --generate N; the maps of --maps DIR have no seed (the "
        "randomised planners' seeds are --seeds K)");
  }
  if (!c.options.preference.empty()) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(c.options.preference);
    if (!p.ok()) return bad("--preference: " + std::string(p.status().message()));
    c.options.compiled = std::make_shared<const StructuredPreference>(std::move(*p));
  }
  if (c.compare_none && !c.options.compiled) {
    return bad("--compare-none needs --preference TEXT");
  }
  if (!c.curves.empty()) {
    if (!c.options.compiled) {
      return bad("--curves needs --preference TEXT (it is the preferred region's coverage)");
    }
    if (c.options.compiled->stages.empty()) {
      return bad("--curves: the preference \"" + c.options.preference +
                 "\" (understood as: " + c.options.compiled->Understood() +
                 ") names no region to explore first, so there is no stage-1 coverage to plot");
    }
  }
  for (const std::string& p : c.options.planners) {
    if (absl::EndsWith(p, "/none") && p != "compiled/none" && p != "llm/none") {
      return bad("planner '" + p +
                 "': only compiled and llm run without the preference (/none); the others do not "
                 "read it");
    }
  }
  if (c.compare_none) {
    std::vector<std::string> with_twins;
    for (const std::string& p : c.options.planners) {
      with_twins.push_back(p);
      if (p == "compiled" || p == "llm") {
        const std::string twin = p + "/none";
        if (std::find(c.options.planners.begin(), c.options.planners.end(), twin) !=
            c.options.planners.end()) {
          return bad("planner '" + twin + "' named twice: --compare-none adds it beside " + p);
        }
        with_twins.push_back(twin);
      }
    }
    if (with_twins.size() == c.options.planners.size()) {
      return bad(
          "--compare-none runs compiled or llm without the preference beside the run with it; "
          "add one of them to --planner (the other planners do not read preferences)");
    }
    c.options.planners = with_twins;
  }
  const bool llm = std::any_of(c.options.planners.begin(), c.options.planners.end(),
                               [](const std::string& p) { return p == "llm" || p == "llm/none"; });
  for (const char* o : {"--llm-base-url", "--llm-model", "--llm-timeout-ms", "--template-dir"}) {
    if (given.count(o) && !llm) {
      return bad(std::string(o) + " is for the llm planner; add llm to --planner");
    }
  }
  // The llm planner is checked by main, once the composer and the gateway exist.
  for (const std::string& p : c.options.planners) {
    if (p == "llm" || p == "llm/none") continue;
    if (absl::StatusOr<std::unique_ptr<PlannerInterface>> pl = CreateBenchPlanner(p, 1, c.options);
        !pl.ok()) {
      return bad(std::string(pl.status().message()) + "; or llm");
    }
  }
  // Two outputs into one file: the last written would be all there is of either.
  const std::pair<const char*, const std::string*> outputs[] = {
      {"--csv", &c.csv}, {"--json", &c.json}, {"--curves", &c.curves}, {"--render", &c.render}};
  auto same_place = [](const std::string& x, const std::string& y) {
    std::error_code ec;
    const fs::path ax = fs::absolute(x, ec).lexically_normal();
    const fs::path ay = fs::absolute(y, ec).lexically_normal();
    return ax == ay;
  };
  for (size_t i = 0; i < std::size(outputs); ++i) {
    for (size_t j = i + 1; j < std::size(outputs); ++j) {
      if (!outputs[i].second->empty() && !outputs[j].second->empty() &&
          same_place(*outputs[i].second, *outputs[j].second)) {
        return bad(absl::StrCat(outputs[i].first, " '", *outputs[i].second, "' and ",
                                outputs[j].first, " '", *outputs[j].second,
                                "' name the same path"));
      }
    }
  }
  return c;
}

const char kTraceHeader[] =
    "step,x,y,travel_dist,belief_free,belief_occupied,remaining_free,window_x0,window_y0,"
    "window_w,window_h,window_frontiers,global_frontiers,n_nodes,n_edges,utility_sum,"
    "n_utility_nodes,max_utility";

std::string TraceRow(const StepState& s) {
  return absl::StrCat(s.step, ",", PyRepr(s.pose.x), ",", PyRepr(s.pose.y), ",",
                      PyRepr(RoundDecimals(s.travel_distance, 6)), ",", s.belief_free, ",",
                      s.belief_occupied, ",", s.remaining_free, ",", PyRepr(s.window_x0), ",",
                      PyRepr(s.window_y0), ",", s.window_w, ",", s.window_h, ",",
                      s.window_frontiers, ",", s.global_frontiers, ",", s.totals.nodes, ",",
                      s.totals.edges, ",", s.totals.utility_sum, ",", s.totals.utility_nodes, ",",
                      s.totals.max_utility);
}

absl::Status ReplayTrace(const World& world, const std::string& trace_path, std::ostream& out) {
  std::error_code ec;
  if (fs::is_directory(trace_path, ec)) {
    // Opening a folder succeeds and reads nothing: it would be called empty.
    return absl::InvalidArgumentError(
        absl::StrCat("trace '", trace_path, "' is a folder; give the trace's CSV file"));
  }
  std::ifstream in(trace_path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open trace '", trace_path, "'"));
  std::string line;
  if (!std::getline(in, line)) {
    return absl::InvalidArgumentError(absl::StrCat("trace '", trace_path, "' is empty"));
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = absl::StrSplit(line, ',');
  const auto col = [&](const std::string& name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int cx = col("x");
  const int cy = col("y");
  if (cx >= static_cast<int>(header.size()) || cy >= static_cast<int>(header.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("trace '", trace_path, "' has no 'x' and 'y' columns in its header"));
  }
  ExplorationEnv env(world);
  out << kTraceHeader << "\n";
  int line_no = 1;
  bool first = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> f = absl::StrSplit(line, ',');
    Point2 p;
    try {
      size_t used = 0;
      if (std::max(cx, cy) >= static_cast<int>(f.size())) throw std::invalid_argument("short");
      p.x = std::stod(f[cx], &used);
      if (used != f[cx].size()) throw std::invalid_argument("x");
      p.y = std::stod(f[cy], &used);
      if (used != f[cy].size()) throw std::invalid_argument("y");
    } catch (const std::exception&) {
      return absl::InvalidArgumentError(absl::StrCat("trace '", trace_path, "' line ", line_no,
                                                     ": cannot read x and y from '", line, "'"));
    }
    if (first) {
      if (!(p == env.robot())) {
        return absl::InvalidArgumentError(
            absl::StrCat("trace '", trace_path, "' line ", line_no, ": starts at (", p.x, ", ", p.y,
                         ") but the robot starts at (0, 0) on '", world.name, "'"));
      }
      first = false;
    } else if (absl::Status s = env.MoveTo(p); !s.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("trace '", trace_path, "' line ", line_no, ": ", s.message()));
    }
    out << TraceRow(env.State()) << "\n";
  }
  return absl::OkStatus();
}

}  // namespace helm::bench
