// helm-bench: the benchmark CLI. See `helm-bench --help`.
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"
#include "tools/cli_flags.h"
#include "tools/helm_bench/bench.h"

namespace {

constexpr char kUsage[] =
    R"(helm-bench — exploration benchmark (DARE/ARiADNE protocol, HELM Table 1 layout)

Usage:
  helm-bench (--maps DIR [--limit N] | --generate N [--seed S]) [--planner a,b,c]
             [--jobs J] [--seeds K] [--max-moves M] [--csv FILE] [--json FILE] [--render DIR]
             [--preference TEXT [--compare-none] [--curves FILE]]
  helm-bench --map FILE.png --replay TRACE.csv

  --maps DIR       DARE-format maps (*.png), taken in string-sorted order (episode i = entry i)
  --limit N        only the first N maps of DIR (not with --generate)
  --generate N     N procedural dungeons, N <= 10000 (all are held in memory), seeds S, S+1, ...
  --seed S         the first dungeon's seed (default 1; with --generate only)
  --planner LIST   comma-separated, each once: nearest, greedy, tare_local, optimal, compiled,
                   llm (default nearest)
  --jobs J         worker threads, 1..1024 (default: number of cores; never more than episodes)
  --seeds K        seeds 1..K for the randomised planners (tare_local, optimal); default 1
  --max-moves M    move cap (default 512; the original's cap of 128 is reported beside it,
                   when the episodes get that far)
  --csv FILE       per-episode rows (protocol §12; with --preference also its per-map figures)
  --curves FILE    with --preference (one with a region first): stage 1's coverage against
                   travel distance, per step
  --json FILE      per-planner summary and failures (a figure over no episode is null)
  --render DIR     one PNG per episode: belief, trajectory, nodes by utility (+y up)
  --replay TRACE   replay a trace's recorded positions on --map FILE and print the per-step
                   columns of the reference traces as CSV on stdout (no other option but --quiet)
  --quiet          no progress line on stderr, and of the log (stderr) only errors

The llm planner (the paper's: the sparse graph described to a model, which picks the next node):
  --llm-base-url URL   an OpenAI-compatible endpoint (e.g. https://api.deepseek.com); without it
                       the built-in offline reasoner decides (the "local" backend)
  --llm-model NAME     the model (required with --llm-base-url); key from HELM_LLM_API_KEY
  --llm-timeout-ms MS  per request (default 60000)
  --preference TEXT    the person's preference: given to the llm planner's model, compiled for
                       the compiled planner (an unusable text is an error), and measured for
                       every planner: coverage of its stage-1 regions, D95, and (staged)
                       stage-1 coverage at the first entry into stage 2 and re-entries (all;
                       where each stage is one connected part; those that explored stage 1
                       again; the fewest any planner could make on the map, and on how many
                       maps it made no more)
  --compare-none       also run compiled / llm without the preference (rows "compiled/none",
                       measured the same way: the baseline), per map, and report the D95 ratio
                       and the distance overhead against them
  --template-dir DIR   the prompt templates (default services/prompt/templates)
  (--llm-* and --template-dir only with llm in --planner.)

Each option at most once; a value may not be empty or start with "--" (write ./--x for such a
file). Options that would be ignored or clash are refused: --limit with --generate, --seed with
--maps, run options with --replay, two outputs naming one file.

Exit status: 0 when at least one episode ran; 2 for bad arguments (also: a --maps folder that is
missing or holds no .png, a --map or --replay file that is missing or a folder, an output file
or --render folder that cannot be written); 1 when nothing could run, a map or trace could not
be read, or an output could not be written at the end.
)";

int Fail(const std::string& msg, int code = 2) { return helm::cli::Fail("helm-bench", msg, code); }

}  // namespace

int main(int argc, char** argv) {
  using namespace helm;
  using namespace helm::bench;
  absl::StatusOr<CommandLine> parsed = ParseCommandLine({argv + 1, argv + argc});
  if (!parsed.ok()) return Fail(std::string(parsed.status().message()));
  CommandLine& c = *parsed;
  RunOptions& options = c.options;
  if (c.help) {
    std::cout << kUsage;
    return 0;
  }
  // The log (the llm gateway's warnings: an endpoint that fails, the local reasoner deciding
  // instead) goes to stderr: stdout is the table. --quiet keeps only errors; the table counts the
  // fallbacks.
  spdlog::set_default_logger(spdlog::stderr_color_mt("helm-bench"));
  if (!options.progress) spdlog::set_level(spdlog::level::err);
  // stdout may be a full disk or a closed pipe: the table (or the replay) must not vanish quietly.
  auto stdout_ok = [] {
    std::cout.flush();
    return std::cout ? 0 : Fail("cannot write to stdout", 1);
  };

  if (!c.replay.empty()) {
    for (const auto& [flag, path] :
         {std::pair{"--map", &c.map_file}, std::pair{"--replay", &c.replay}}) {
      std::error_code ec;
      if (std::filesystem::is_directory(*path, ec)) {
        return Fail(std::string(flag) + ": '" + *path + "' is a folder; give a file");
      }
      if (!std::filesystem::exists(*path, ec)) {
        return Fail(std::string(flag) + ": no file '" + *path + "'");
      }
    }
    absl::StatusOr<World> world = LoadDareMap(c.map_file);
    if (!world.ok()) return Fail(std::string(world.status().message()), 1);
    if (absl::Status s = ReplayTrace(*world, c.replay, std::cout); !s.ok()) {
      return Fail(std::string(s.message()), 1);
    }
    return stdout_ok();
  }

  // The inputs first: a bad folder must not leave output files behind.
  std::vector<std::string> names;
  if (!c.maps_dir.empty()) {
    absl::StatusOr<std::vector<std::string>> listed = ListMaps(c.maps_dir);
    // A folder that is missing or holds no map is the argument's fault (exit 2); maps that fail
    // to decode are skipped, and only "nothing ran" is 1.
    if (!listed.ok()) return Fail("--maps: " + std::string(listed.status().message()));
    names = std::move(*listed);
  }
  if (std::find(options.planners.begin(), options.planners.end(), "llm") !=
          options.planners.end() ||
      std::find(options.planners.begin(), options.planners.end(), "llm/none") !=
          options.planners.end()) {
    absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(c.template_dir);
    if (!composer.ok()) {
      return Fail(std::string(composer.status().message()) + " (see --template-dir)");
    }
    options.composer = std::make_shared<const PromptComposer>(std::move(*composer));
    LlmGatewayOptions g;
    if (c.llm_endpoint) {
      g.backend = "openai";
      g.openai = c.llm;
      if (const char* key = std::getenv("HELM_LLM_API_KEY")) g.openai.api_key = key;
    }
    absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(g);
    if (!gateway.ok()) return Fail("--llm-*: " + std::string(gateway.status().message()));
    options.gateway = std::make_shared<const LlmGateway>(std::move(*gateway));
    for (const std::string& p : options.planners) {
      if (absl::StatusOr<std::unique_ptr<PlannerInterface>> pl = CreateBenchPlanner(p, 1, options);
          !pl.ok()) {
        return Fail(std::string(pl.status().message()));
      }
    }
  }
  // The output files are written at the end: find out now, not after the run, that one cannot be.
  for (const auto& [flag, path] : {std::pair{"--csv", &c.csv}, std::pair{"--json", &c.json},
                                   std::pair{"--curves", &c.curves}}) {
    if (path->empty()) continue;
    if (absl::Status s = CheckOutputFile(flag, *path); !s.ok()) {
      return Fail(std::string(s.message()));
    }
  }
  if (!c.render.empty()) {
    if (absl::Status s = CheckRenderFolder(c.render); !s.ok())
      return Fail(std::string(s.message()));
  }

  std::vector<MapEntry> maps;
  if (!c.maps_dir.empty()) {
    const size_t n = c.limit > 0 ? std::min<size_t>(c.limit, names.size()) : names.size();
    maps.resize(n);
    for (size_t i = 0; i < n; ++i) {
      maps[i].index = static_cast<int>(i);
      maps[i].name = names[i];
      maps[i].path = (std::filesystem::path(c.maps_dir) / names[i]).string();
    }
  } else {
    maps.resize(c.generate);
    for (long long i = 0; i < c.generate; ++i) {
      maps[i].index = static_cast<int>(i);
      maps[i].name = GeneratedWorldName(c.seed + i);
    }
  }
  // Decode maps on the worker threads too.
  {
    std::atomic<size_t> next{0};
    RunWorkers(static_cast<int>(std::min<size_t>(options.jobs, maps.size())), [&]() {
      for (size_t i = next++; i < maps.size(); i = next++) {
        absl::StatusOr<World> w =
            maps[i].path.empty() ? GenerateWorld(c.seed + i) : LoadDareMap(maps[i].path);
        if (w.ok()) {
          maps[i].world = std::move(*w);
        } else {
          maps[i].error = std::string(w.status().message());
        }
      }
    });
  }
  int loaded = 0;
  for (const MapEntry& m : maps) {
    if (m.world) {
      ++loaded;
    } else {
      std::cerr << "helm-bench: skipping " << m.name << ": " << m.error << "\n";
    }
  }

  const std::vector<EpisodeRow> rows = RunAll(maps, options);
  std::vector<PlannerSummary> summaries =
      SummariseAll(rows, options.planners, options.episode.max_moves);
  SummarisePreference(rows, &summaries);
  const std::vector<Failure> failures = CollectFailures(maps, rows, options.episode.max_moves);
  PrintTable(std::cout, summaries, loaded, options);
  if (!failures.empty()) {
    std::cout << "\nFailures (" << failures.size() << "):\n";
    for (const Failure& f : failures) std::cout << "  " << f.map << ": " << f.error << "\n";
  }
  int status = stdout_ok();
  auto write = [&](const char* flag, const std::string& path,
                   const std::function<void(std::ostream&)>& w) {
    if (path.empty()) return;
    if (absl::Status s = WriteOutputFile(path, w); !s.ok()) {
      status = Fail(std::string(flag) + ": " + std::string(s.message()), 1);
    }
  };
  write("--json", c.json, [&](std::ostream& out) { WriteJson(out, summaries, failures, options); });
  write("--csv", c.csv, [&](std::ostream& out) { WriteCsv(out, rows, options.episode.max_moves); });
  write("--curves", c.curves, [&](std::ostream& out) { WriteCurves(out, rows); });
  int ran = 0;
  for (const EpisodeRow& r : rows) ran += r.result ? 1 : 0;
  if (ran == 0) return Fail("no episode ran", 1);
  return status;
}
