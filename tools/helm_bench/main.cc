// helm-bench: the benchmark CLI. See `helm-bench --help`.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_split.h"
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
  --limit N        only the first N maps of DIR
  --generate N     N procedural dungeons, seeds S, S+1, ... (default S = 1)
  --planner LIST   comma-separated: nearest, greedy, tare_local, optimal, compiled, llm
                   (default nearest)
  --jobs J         worker threads (default: number of cores)
  --seeds K        seeds 1..K for the randomised planners (tare_local, optimal); default 1
  --max-moves M    move cap (default 512; the original's cap of 128 is reported beside it)
  --csv FILE       per-episode rows (protocol §12; with --preference also its per-map figures)
  --curves FILE    with --preference: stage 1's coverage against travel distance, per step
  --json FILE      per-planner summary and failures
  --render DIR     one PNG per episode: belief, trajectory, nodes by utility (+y up)
  --replay TRACE   replay a trace's recorded positions on --map FILE and print the per-step
                   columns of the reference traces as CSV on stdout
  --quiet          no progress line on stderr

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

Exit status: 0 when at least one episode ran; 2 for bad arguments; 1 when nothing could run.
)";

int Fail(const std::string& msg, int code = 2) { return helm::cli::Fail("helm-bench", msg, code); }

}  // namespace

int main(int argc, char** argv) {
  using namespace helm;
  using namespace helm::bench;
  std::string maps_dir, map_file, replay, csv, json, render, curves;
  long long limit = -1, generate = -1, seed = 1,
            jobs = std::max(1u, std::thread::hardware_concurrency());
  RunOptions options;
  options.planners = {"nearest"};
  std::string template_dir = "services/prompt/templates";
  bool compare_none = false;
  OpenAiOptions llm;
  std::vector<std::string> args(argv + 1, argv + argc);
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--quiet") {
      options.progress = false;
      continue;
    }
    if (a == "--compare-none") {
      compare_none = true;
      continue;
    }
    if (const std::string why = helm::cli::ArgumentProblem(
            a, i + 1 < args.size(),
            {"--maps", "--map", "--replay", "--csv", "--curves", "--json", "--render",
             "--llm-base-url", "--llm-model", "--preference", "--template-dir", "--llm-timeout-ms",
             "--planner", "--limit", "--generate", "--seed", "--jobs", "--seeds", "--max-moves"});
        !why.empty()) {
      return Fail(why);
    }
    const std::string& v = args[++i];
    long long n = 0;
    if (a == "--maps") {
      maps_dir = v;
    } else if (a == "--map") {
      map_file = v;
    } else if (a == "--replay") {
      replay = v;
    } else if (a == "--csv") {
      csv = v;
    } else if (a == "--curves") {
      curves = v;
    } else if (a == "--json") {
      json = v;
    } else if (a == "--render") {
      render = v;
    } else if (a == "--llm-base-url") {
      llm.base_url = v;
    } else if (a == "--llm-model") {
      llm.model = v;
    } else if (a == "--preference") {
      options.preference = v;
    } else if (a == "--template-dir") {
      template_dir = v;
    } else if (a == "--llm-timeout-ms") {
      if (!helm::cli::ParseInt(v, 1, 3600000, &n)) {
        return Fail("option --llm-timeout-ms expects milliseconds in [1, 3600000], got '" + v +
                    "'");
      }
      llm.timeout_ms = static_cast<int>(n);
    } else if (a == "--planner") {
      options.planners = absl::StrSplit(v, ',', absl::SkipEmpty());
      if (options.planners.empty()) return Fail("--planner needs at least one name");
    } else if (a == "--limit" || a == "--generate" || a == "--seed" || a == "--jobs" ||
               a == "--seeds" || a == "--max-moves") {
      const long long lo = (a == "--seed") ? 0 : 1;
      const long long hi = (a == "--seed") ? (1LL << 62) : (a == "--max-moves" ? 100000 : 1000000);
      if (!helm::cli::ParseInt(v, lo, hi, &n)) {
        return Fail("option " + a + " expects an integer in [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "], got '" + v + "'");
      }
      if (a == "--limit") limit = n;
      if (a == "--generate") generate = n;
      if (a == "--seed") seed = n;
      if (a == "--jobs") jobs = n;
      if (a == "--seeds") options.seeds = static_cast<int>(n);
      if (a == "--max-moves") options.episode.max_moves = static_cast<int>(n);
    } else {
      return Fail("unknown option '" + a + "' (see --help)");
    }
  }
  options.jobs = static_cast<int>(jobs);
  options.render_dir = render;

  if (!replay.empty() || !map_file.empty()) {
    if (replay.empty() || map_file.empty()) return Fail("--replay and --map go together");
    absl::StatusOr<World> world = LoadDareMap(map_file);
    if (!world.ok()) return Fail(std::string(world.status().message()), 1);
    if (absl::Status s = ReplayTrace(*world, replay, std::cout); !s.ok()) {
      return Fail(std::string(s.message()), 1);
    }
    return 0;
  }
  if (maps_dir.empty() == (generate < 0))
    return Fail("give exactly one of --maps DIR or --generate N");
  if (!options.preference.empty()) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(options.preference);
    if (!p.ok()) return Fail("--preference: " + std::string(p.status().message()));
    options.compiled = std::make_shared<const StructuredPreference>(std::move(*p));
  }
  if (compare_none) {
    if (options.preference.empty()) return Fail("--compare-none needs --preference TEXT");
  }
  if (!curves.empty() && options.preference.empty()) {
    return Fail("--curves needs --preference TEXT (it is the preferred region's coverage)");
  }
  if (compare_none) {
    std::vector<std::string> with_twins;
    for (const std::string& p : options.planners) {
      with_twins.push_back(p);
      if (p == "compiled" || p == "llm") with_twins.push_back(p + "/none");
    }
    if (with_twins.size() == options.planners.size()) {
      return Fail(
          "--compare-none runs compiled or llm without the preference beside the run with it; "
          "add one of them to --planner (the other planners do not read preferences)");
    }
    options.planners = with_twins;
  }
  if (std::find(options.planners.begin(), options.planners.end(), "llm") !=
      options.planners.end()) {
    absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(template_dir);
    if (!composer.ok()) {
      return Fail(std::string(composer.status().message()) + " (see --template-dir)");
    }
    options.composer = std::make_shared<const PromptComposer>(std::move(*composer));
    LlmGatewayOptions g;
    if (!llm.base_url.empty() || !llm.model.empty()) {
      g.backend = "openai";
      g.openai = llm;
      if (const char* key = std::getenv("HELM_LLM_API_KEY")) g.openai.api_key = key;
    }
    absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(g);
    if (!gateway.ok()) return Fail("--llm-*: " + std::string(gateway.status().message()));
    options.gateway = std::make_shared<const LlmGateway>(std::move(*gateway));
  }
  for (const std::string& p : options.planners) {
    if (absl::StatusOr<std::unique_ptr<PlannerInterface>> pl = CreateBenchPlanner(p, 1, options);
        !pl.ok()) {
      return Fail(p == "llm" ? std::string(pl.status().message())
                             : std::string(pl.status().message()) + "; or llm");
    }
  }
  if (!render.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(render, ec);
    if (ec) return Fail("cannot create render folder '" + render + "': " + ec.message());
  }
  // The output files are written at the end: find out now, not after the run, that one cannot be.
  for (const auto& [flag, path] :
       {std::pair{"--csv", &csv}, std::pair{"--json", &json}, std::pair{"--curves", &curves}}) {
    if (path->empty()) continue;
    std::error_code ec;
    if (std::filesystem::is_directory(*path, ec)) {
      return Fail(std::string(flag) + ": '" + *path + "' is a folder; give a file name");
    }
    if (!std::ofstream(*path, std::ios::app)) {
      return Fail(std::string(flag) + ": cannot write '" + *path + "'");
    }
  }

  std::vector<MapEntry> maps;
  if (!maps_dir.empty()) {
    absl::StatusOr<std::vector<std::string>> names = ListMaps(maps_dir);
    if (!names.ok()) return Fail(std::string(names.status().message()), 1);
    const size_t n = limit > 0 ? std::min<size_t>(limit, names->size()) : names->size();
    maps.resize(n);
    for (size_t i = 0; i < n; ++i) {
      maps[i].index = static_cast<int>(i);
      maps[i].name = (*names)[i];
      maps[i].path = (std::filesystem::path(maps_dir) / (*names)[i]).string();
    }
  } else {
    maps.resize(generate);
    for (long long i = 0; i < generate; ++i) {
      maps[i].index = static_cast<int>(i);
      maps[i].name = GeneratedWorldName(seed + i);
    }
  }
  // Decode maps on the worker threads too.
  {
    std::atomic<size_t> next{0};
    auto load = [&]() {
      for (size_t i = next++; i < maps.size(); i = next++) {
        absl::StatusOr<World> w =
            maps[i].path.empty() ? GenerateWorld(seed + i) : LoadDareMap(maps[i].path);
        if (w.ok()) {
          maps[i].world = std::move(*w);
        } else {
          maps[i].error = std::string(w.status().message());
        }
      }
    };
    std::vector<std::thread> threads;
    for (int j = 0; j < options.jobs; ++j) threads.emplace_back(load);
    for (std::thread& t : threads) t.join();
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
  if (!json.empty()) {
    std::ofstream out(json);
    if (!out) return Fail("cannot write --json file '" + json + "'", 1);
    WriteJson(out, summaries, failures, options);
  }
  if (!csv.empty()) {
    std::ofstream out(csv);
    if (!out) return Fail("cannot write --csv file '" + csv + "'", 1);
    WriteCsv(out, rows, options.episode.max_moves);
  }
  if (!curves.empty()) {
    std::ofstream out(curves);
    if (!out) return Fail("cannot write --curves file '" + curves + "'", 1);
    WriteCurves(out, rows);
  }
  int ran = 0;
  for (const EpisodeRow& r : rows) ran += r.result ? 1 : 0;
  if (ran == 0) return Fail("no episode ran", 1);
  return 0;
}
