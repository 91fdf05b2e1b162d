// The benchmark runner behind helm-bench: episodes over maps × planners × seeds on a worker pool,
// per-planner summaries (protocol §12), the Table 1 layout, JSON and CSV writers, and trace replay.
#ifndef HELM_TOOLS_HELM_BENCH_BENCH_H_
#define HELM_TOOLS_HELM_BENCH_BENCH_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/llm_gateway/llm_core.h"
#include "services/mission/episode.h"
#include "services/mission/llm_planner.h"
#include "services/prompt/prompt_core.h"
#include "services/simulation/world.h"
#include "tools/helm_bench/preference_meter.h"

namespace helm::bench {

// One map of the run: its episode index (position in the string-sorted listing, §2), name, and
// either the decoded world or the error that stopped it from loading.
struct MapEntry {
  int index = 0;
  std::string name;
  std::string path;  // empty for generated worlds
  std::optional<World> world;
  std::string error;
};

// Lists DIR's *.png files sorted as strings (the original's order). NOT_FOUND / INVALID_ARGUMENT
// naming the folder if it cannot be read or holds no PNG.
absl::StatusOr<std::vector<std::string>> ListMaps(const std::string& dir);

struct RunOptions {
  std::vector<std::string> planners;
  int seeds = 1;  // seeds 1..K for randomised planners; deterministic ones run once
  int jobs = 1;
  EpisodeOptions episode;
  std::string render_dir;  // empty: no pictures
  bool progress = true;    // progress line on stderr
  // For the llm planner: the composer and gateway every episode shares, and the preference.
  std::shared_ptr<const PromptComposer> composer;
  std::shared_ptr<const LlmGateway> gateway;
  std::string preference;
  // The preference compiled (for the compiled planner and the measurement); a planner named
  // "<name>/none" runs without it (--compare-none).
  std::shared_ptr<const StructuredPreference> compiled;
};

// The planner named `name`: the graph's planners, or "llm" over options.composer/gateway
// (FAILED_PRECONDITION without them).
absl::StatusOr<std::unique_ptr<PlannerInterface>> CreateBenchPlanner(const std::string& name,
                                                                     uint64_t seed,
                                                                     const RunOptions& options);

struct EpisodeRow {
  int map_index = 0;
  std::string map;
  std::string planner;
  uint64_t seed = 0;
  std::optional<EpisodeResult> result;
  std::string error;  // planner failure
  double wall_s = 0.0;
  std::optional<LlmCallStats> llm;              // the llm planner's model calls
  std::optional<PreferenceFigures> preference;  // with a staged preference given
};

// Runs every (map, planner, seed) episode. Maps that failed to load are skipped (they are in the
// failures of the report). Rows come back in (planner, map, seed) order.
std::vector<EpisodeRow> RunAll(const std::vector<MapEntry>& maps, const RunOptions& options);

// Whether a planner draws random numbers (then it runs once per seed).
bool IsRandomised(const std::string& planner);

struct Stats {
  int n = 0;
  double mean = 0, std_pop = 0, std_sample = 0, min = 0, median = 0, max = 0;
};
Stats Summarise(std::vector<double> values);
double Percentile(std::vector<double> values, double p);  // nearest-rank on sorted values

struct PlannerSummary {
  std::string name;
  int episodes = 0;  // that ran (planner errors excluded)
  int errors = 0;
  int successes = 0;  // coverage test within the move cap
  double success_rate = 0.0;
  Stats distance;          // coverage-done distance, or where the loop stopped for failures
  Stats success_distance;  // over successes only
  Stats utility_distance;  // utility-done distance, or where the loop stopped
  int utility_successes = 0;
  // Distance at coverage-done or after 128 moves, whichever first, and the successes within 128
  // moves: known only when every episode got that far or ended (not with --max-moves below 128
  // and an episode stopped by it); n = 0 and capped128_known false otherwise.
  Stats capped128;
  int capped128_successes = 0;
  bool capped128_known = true;
  Stats moves;  // moves until coverage-done (or stop)
  double decision_ms_p50 = 0, decision_ms_p99 = 0;
  double step_ms_p50 = 0, step_ms_p99 = 0;  // decision + move + scan + graph update
  double wall_s = 0.0;                      // sum of episode wall times
  double episode_wall_s_median = 0.0;       // one episode, one core
  // mean / optimal mean − 1, when optimal ran and both finished every episode (a capped
  // episode's distance is where it stopped, which would make the gap look smaller than it is).
  std::optional<double> gap_to_optimal;
  std::optional<double> published;  // the paper's Table 1 figure for this planner
  // llm planner only: calls to the gateway (a re-ask counts), retries, fallbacks to the local
  // reasoner, the prompts' token estimates and the gateway's latency per decision.
  bool has_llm = false;
  int llm_calls = 0, llm_retries = 0, llm_fallbacks = 0;
  double prompt_tokens_p50 = 0, prompt_tokens_max = 0, llm_ms_p50 = 0;
  // With a preference, against the same planner without it (its "/none" twin, --compare-none;
  // per map, then the median): D95 ratio over maps whose stage 1 was less than 5 % seen at the
  // start (their number), total distance overhead.
  int preference_maps = 0;
  std::optional<double> d95_ratio_median, distance_overhead_median;
  // With a staged preference, every planner's rows (a twin's too: the same regions measured
  // without the preference): stage-1 coverage at the first entry into stage 2 and re-entries into
  // stage 1, medians over the maps where the robot entered stage 2.
  std::optional<double> stage1_coverage_at_entry_median, reentries_median;
  // Re-entries over the maps where stage 1 and stage 2 are one part each (where the map forces
  // none; PreferenceFigures::stage1_parts).
  std::optional<double> reentries_connected_median;
  int connected_maps = 0;
  // Re-entries that explored stage 1 (PreferenceFigures::exploring_reentries), all maps.
  std::optional<double> exploring_reentries_median;
  // The fewest re-entries any planner could make (PreferenceFigures::reentries_bound), median
  // over the maps where it applies, and on how many of them the planner made no more.
  std::optional<double> reentries_bound_median;
  int bound_maps = 0, maps_at_bound = 0;
};

// Fills the preference figures: the staged ones for every planner with measured rows, the D95
// ratio and distance overhead for those with a "/none" twin in `rows`.
void SummarisePreference(const std::vector<EpisodeRow>& rows, std::vector<PlannerSummary>* out);

std::vector<PlannerSummary> SummariseAll(const std::vector<EpisodeRow>& rows,
                                         const std::vector<std::string>& planners, int max_moves);

struct Failure {
  std::string map;
  std::string error;
};
// Map load errors, planner errors and episodes that hit the move cap without the coverage test.
std::vector<Failure> CollectFailures(const std::vector<MapEntry>& maps,
                                     const std::vector<EpisodeRow>& rows, int max_moves);

void PrintTable(std::ostream& out, const std::vector<PlannerSummary>& summaries, int map_count,
                const RunOptions& options);
void WriteJson(std::ostream& out, const std::vector<PlannerSummary>& summaries,
               const std::vector<Failure>& failures, const RunOptions& options);
// Per-episode rows; with a preference, its per-map figures in the last columns. Text fields are
// quoted where they need it (RFC 4180: a comma, a quote or a line break), the error always.
void WriteCsv(std::ostream& out, const std::vector<EpisodeRow>& rows, int max_moves);
// With a preference: stage 1's coverage against travel distance, one row per step and episode.
void WriteCurves(std::ostream& out, const std::vector<EpisodeRow>& rows);

// Writes the file `path` with `write` and checks that all of it reached the disk: "cannot write
// 'PATH': reason" (a full disk, an unwritable place) otherwise.
absl::Status WriteOutputFile(const std::string& path,
                             const std::function<void(std::ostream&)>& write);

// Whether `path` can take an output file, found out before the run (the files are written at its
// end): INVALID_ARGUMENT naming `flag` when it is a folder or cannot be created. Leaves no file
// behind that was not there.
absl::Status CheckOutputFile(const std::string& flag, const std::string& path);
// Creates the --render folder if needed and checks that a file can be written in it.
absl::Status CheckRenderFolder(const std::string& dir);

// Runs `work` on up to `count` threads and waits for them: `work` takes its items from a shared
// queue, so fewer threads do the same work. When the system refuses a thread, the ones started
// go on alone (and with none, the calling thread does the work) rather than ending the program.
void RunWorkers(int count, const std::function<void()>& work);

// ----- helm-bench's command line -----

inline constexpr long long kMaxGenerate = 10000;  // every world is held in memory (~60 KB each)
inline constexpr long long kMaxJobs = 1024;

// One helm-bench invocation, parsed and checked against itself.
struct CommandLine {
  bool help = false;
  std::string maps_dir, map_file, replay, csv, json, render, curves;
  std::string template_dir = "services/prompt/templates";
  long long limit = -1, generate = -1, seed = 1;
  bool compare_none = false;
  OpenAiOptions llm;
  bool llm_endpoint = false;  // --llm-base-url or --llm-model given: the "openai" backend
  // Planners (with --compare-none's "/none" twins), jobs, seeds, move cap, progress and the
  // preference with its compiled form; the llm planner's composer and gateway are main's (they
  // read files and the environment).
  RunOptions options;
};

// Parses helm-bench's arguments (without the program name). INVALID_ARGUMENT with the message
// for the person: an unknown option or a bad value, an option or a planner given twice, options
// that conflict or would be ignored. Reads no file: whether the paths are usable is main's check.
absl::StatusOr<CommandLine> ParseCommandLine(const std::vector<std::string>& args);

// The reference traces' header and one row in their exact format (§13).
extern const char kTraceHeader[];
std::string TraceRow(const StepState& s);

// Replays a trace's recorded positions as the moves on `world` and writes the per-step CSV.
// INVALID_ARGUMENT naming the trace and line for malformed input or an impossible move.
absl::Status ReplayTrace(const World& world, const std::string& trace_path, std::ostream& out);

}  // namespace helm::bench

#endif  // HELM_TOOLS_HELM_BENCH_BENCH_H_
