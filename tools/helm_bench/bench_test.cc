#include "tools/helm_bench/bench.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/grid.h"
#include "common/image.h"
#include "common/pyfloat.h"
#include "common/testing/shared_data.h"
#include "gtest/gtest.h"
#include "services/graph/planner/planner.h"
#include "services/mission/environment.h"
#include "services/mission/episode.h"
#include "services/simulation/world.h"
#include "tools/cli_flags.h"

namespace helm::bench {
namespace {

namespace fs = std::filesystem;

// ----- helpers -----

// A fresh, empty folder for the current test.
fs::path ScratchDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir =
      fs::path(testing::TempDir()) / absl::StrCat("helm_bench_test_", getpid(), "_", info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteFile(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out.push_back(line);
  }
  while (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

std::vector<std::string> FileLines(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return Lines(ss.str());
}

// CSV fields of one line, honouring double quotes.
std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos;
       pos = text.find(needle, pos + needle.size())) {
    ++n;
  }
  return n;
}

// Whether {} and [] nest properly outside JSON strings (and strings are closed).
bool JsonBracketsBalance(const std::string& json) {
  std::string stack;
  bool in_string = false;
  for (size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        return false;  // raw control character inside a string
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      stack.push_back(c);
    } else if (c == '}' || c == ']') {
      if (stack.empty() || stack.back() != (c == '}' ? '{' : '[')) return false;
      stack.pop_back();
    }
  }
  return stack.empty() && !in_string;
}

const World& Generated(uint64_t seed) {
  static auto* cache = new std::map<uint64_t, World>();
  auto it = cache->find(seed);
  if (it == cache->end()) {
    absl::StatusOr<World> w = GenerateWorld(seed);
    EXPECT_TRUE(w.ok()) << w.status();
    it = cache->emplace(seed, w.ok() ? *std::move(w) : World{}).first;
  }
  return it->second;
}

// Two generated dungeons and one map that failed to load.
std::vector<MapEntry> TinyMaps() {
  std::vector<MapEntry> maps(3);
  maps[0].index = 0;
  maps[0].name = Generated(1).name;
  maps[0].world = Generated(1);
  maps[1].index = 1;
  maps[1].name = "broken.png";
  maps[1].path = "/nowhere/broken.png";
  maps[1].error = "cannot decode \"broken.png\"\nsecond line";
  maps[2].index = 2;
  maps[2].name = Generated(2).name;
  maps[2].world = Generated(2);
  return maps;
}

RunOptions TinyOptions() {
  RunOptions o;
  o.planners = {"nearest", "tare_local"};
  o.seeds = 2;
  o.jobs = 2;
  o.progress = false;
  return o;
}

// The rows of the tiny run, computed once.
const std::vector<EpisodeRow>& TinyRows() {
  static const auto* rows = new std::vector<EpisodeRow>(RunAll(TinyMaps(), TinyOptions()));
  return *rows;
}

// ----- Summarise and Percentile -----

TEST(CliFlagsTest, ArgumentProblemsAreNamedForWhatTheyAre) {
  EXPECT_EQ(cli::ArgumentProblem("--maps", "dir", {"--maps", "--json"}), "");
  EXPECT_EQ(cli::ArgumentProblem("--maps", nullptr, {"--maps"}),
            "option --maps needs a value (see --help)");
  EXPECT_EQ(cli::ArgumentProblem("--bogus", "x", {"--maps"}),
            "unknown option '--bogus' (see --help)");
  EXPECT_EQ(cli::ArgumentProblem("--bogus", nullptr, {"--maps"}),
            "unknown option '--bogus' (see --help)")
      << "not 'needs a value'";
  EXPECT_EQ(cli::ArgumentProblem("extra", nullptr, {"--maps"}),
            "unexpected argument 'extra' (options start with --; see --help)");
}

TEST(CliFlagsTest, AnOptionIsNotTakenAsTheValueBeforeIt) {
  // `--json --quiet` wrote a file named "--quiet"; `--json ""` meant no file at all.
  EXPECT_EQ(cli::ArgumentProblem("--json", "--quiet", {"--json"}),
            "option --json needs a value, got the option '--quiet' (see --help)");
  EXPECT_EQ(cli::ArgumentProblem("--json", "", {"--json"}),
            "option --json needs a value, got an empty one (see --help)");
  EXPECT_EQ(cli::ArgumentProblem("--seed", "-1", {"--seed"}), "") << "a negative number is a value";
  EXPECT_EQ(cli::ArgumentProblem("--json", "./--quiet", {"--json"}), "");
}

TEST(CliFlagsTest, OutputFileProblemNamesFoldersAndLeavesNoFile) {
  const fs::path dir = ScratchDir();
  EXPECT_EQ(cli::OutputFileProblem("--json", dir.string()),
            "--json: '" + dir.string() + "' is a folder; give a file name");
  const fs::path missing = dir / "no" / "such" / "out.json";
  EXPECT_NE(cli::OutputFileProblem("--json", missing.string()).find("--json: cannot write"),
            std::string::npos);
  const fs::path fresh = dir / "out.json";
  EXPECT_EQ(cli::OutputFileProblem("--json", fresh.string()), "");
  EXPECT_FALSE(fs::exists(fresh)) << "the check must not leave a file for a run that may not come";
  WriteFile(fresh, "kept");
  EXPECT_EQ(cli::OutputFileProblem("--json", fresh.string()), "");
  EXPECT_EQ(FileLines(fresh), std::vector<std::string>{"kept"})
      << "an existing file stays as it is";
  fs::remove_all(dir);
}

TEST(BenchTest, SummariseEvenCount) {
  const Stats s = Summarise({9, 2, 4, 4, 5, 4, 7, 5});
  EXPECT_EQ(s.n, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.std_pop, 2.0);                     // sqrt(32 / 8)
  EXPECT_DOUBLE_EQ(s.std_sample, std::sqrt(32.0 / 7));  // sqrt(32 / 7)
  EXPECT_DOUBLE_EQ(s.median, 4.5);                      // (4 + 5) / 2
  EXPECT_DOUBLE_EQ(s.min, 2.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
}

TEST(BenchTest, SummariseOddCount) {
  const Stats s = Summarise({3.0, 10.0, 1.0, 2.0, 4.0});
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  // deviations −3, −2, −1, 0, 6: Σd² = 50
  EXPECT_DOUBLE_EQ(s.std_pop, std::sqrt(10.0));
  EXPECT_DOUBLE_EQ(s.std_sample, std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 10.0);
}

TEST(BenchTest, SummariseSingleAndEmpty) {
  const Stats one = Summarise({42.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 42.5);
  EXPECT_DOUBLE_EQ(one.std_pop, 0.0);
  EXPECT_DOUBLE_EQ(one.std_sample, 0.0);
  EXPECT_DOUBLE_EQ(one.median, 42.5);
  EXPECT_DOUBLE_EQ(one.min, 42.5);
  EXPECT_DOUBLE_EQ(one.max, 42.5);
  const Stats none = Summarise({});
  EXPECT_EQ(none.n, 0);
  EXPECT_DOUBLE_EQ(none.mean, 0.0);
  EXPECT_DOUBLE_EQ(none.std_pop, 0.0);
}

TEST(BenchTest, PercentileIsNearestRank) {
  // The classic nearest-rank example: rank = ceil(p/100 · N) on the sorted values.
  const std::vector<double> v = {35, 20, 50, 15, 40};
  EXPECT_DOUBLE_EQ(Percentile(v, 5), 15);
  EXPECT_DOUBLE_EQ(Percentile(v, 30), 20);
  EXPECT_DOUBLE_EQ(Percentile(v, 40), 20);
  EXPECT_DOUBLE_EQ(Percentile(v, 50), 35);
  EXPECT_DOUBLE_EQ(Percentile(v, 100), 50);
  EXPECT_DOUBLE_EQ(Percentile(v, 0), 15);  // rank clamped to 1
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);
  EXPECT_DOUBLE_EQ(Percentile(hundred, 50), 50);
  EXPECT_DOUBLE_EQ(Percentile(hundred, 99), 99);
  EXPECT_DOUBLE_EQ(Percentile(hundred, 99.5), 100);
  EXPECT_DOUBLE_EQ(Percentile({7.0}, 99), 7.0);
  EXPECT_DOUBLE_EQ(Percentile({}, 50), 0.0);
}

// ----- ListMaps -----

TEST(BenchTest, ListMapsSortsPngNamesAsStrings) {
  const fs::path dir = ScratchDir();
  for (const char* name : {"2.png", "100.png", "1.png", "10.png", "notes.txt", "3.png.bak"}) {
    WriteFile(dir / name, "x");
  }
  fs::create_directories(dir / "sub");
  WriteFile(dir / "sub" / "0.png", "x");
  absl::StatusOr<std::vector<std::string>> maps = ListMaps(dir.string());
  ASSERT_TRUE(maps.ok()) << maps.status();
  EXPECT_EQ(*maps, (std::vector<std::string>{"1.png", "10.png", "100.png", "2.png"}));
  fs::remove_all(dir);
}

TEST(BenchTest, ListMapsEmptyFolderIsAnErrorNamingIt) {
  const fs::path dir = ScratchDir();
  WriteFile(dir / "readme.md", "no maps here");
  absl::StatusOr<std::vector<std::string>> maps = ListMaps(dir.string());
  ASSERT_FALSE(maps.ok());
  EXPECT_NE(std::string(maps.status().message()).find(dir.string()), std::string::npos)
      << maps.status();
  fs::remove_all(dir);
}

TEST(BenchTest, ListMapsMissingFolderIsNotFound) {
  const std::string dir = (ScratchDir() / "does_not_exist").string();
  absl::StatusOr<std::vector<std::string>> maps = ListMaps(dir);
  ASSERT_FALSE(maps.ok());
  EXPECT_EQ(maps.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(std::string(maps.status().message()).find(dir), std::string::npos) << maps.status();
}

TEST(BenchTest, ListMapsOrderMatchesReferenceEpisodeIndices) {
  HELM_REQUIRE_SHARED(shared);
  absl::StatusOr<std::vector<std::string>> maps =
      ListMaps((*shared / "maps" / "dare_train").string());
  ASSERT_TRUE(maps.ok()) << maps.status();
  ASSERT_EQ(maps->size(), 200u);
  const std::vector<std::string> lines =
      FileLines(*shared / "spec" / "reference" / "initial_state_reference.csv");
  ASSERT_EQ(lines.size(), 201u);
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = absl::StrSplit(lines[i], ',');
    ASSERT_GE(f.size(), 2u);
    const int index = std::stoi(f[0]);
    ASSERT_GE(index, 0);
    ASSERT_LT(index, 200);
    EXPECT_EQ((*maps)[index], f[1]) << "episode " << index;
  }
  EXPECT_EQ((*maps)[0], "1.png");
  EXPECT_EQ((*maps)[1], "10.png");
  EXPECT_EQ((*maps)[2], "100.png");
  EXPECT_EQ((*maps)[199], "99.png");
}

// ----- RunAll, SummariseAll, CollectFailures -----

TEST(BenchTest, IsRandomisedOnlyForSamplingPlanners) {
  EXPECT_FALSE(IsRandomised("nearest"));
  EXPECT_FALSE(IsRandomised("greedy"));
  EXPECT_TRUE(IsRandomised("tare_local"));
  EXPECT_TRUE(IsRandomised("optimal"));
}

TEST(BenchTest, RunAllRowsInPlannerMapSeedOrder) {
  const std::vector<EpisodeRow>& rows = TinyRows();
  // nearest: one row per loaded map; tare_local: seeds 1 and 2 per loaded map.
  ASSERT_EQ(rows.size(), 6u);
  const std::string m1 = Generated(1).name;
  const std::string m2 = Generated(2).name;
  const std::vector<std::tuple<std::string, std::string, uint64_t, int>> expected = {
      {"nearest", m1, 1, 0},    {"nearest", m2, 1, 2},    {"tare_local", m1, 1, 0},
      {"tare_local", m1, 2, 0}, {"tare_local", m2, 1, 2}, {"tare_local", m2, 2, 2},
  };
  for (size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(rows[i].planner, std::get<0>(expected[i]));
    EXPECT_EQ(rows[i].map, std::get<1>(expected[i]));
    EXPECT_EQ(rows[i].seed, std::get<2>(expected[i]));
    EXPECT_EQ(rows[i].map_index, std::get<3>(expected[i]));
    ASSERT_TRUE(rows[i].result.has_value()) << rows[i].error;
    EXPECT_TRUE(rows[i].error.empty());
    EXPECT_EQ(rows[i].result->planner, rows[i].planner);
    EXPECT_EQ(rows[i].result->map, rows[i].map);
    EXPECT_EQ(rows[i].result->seed, rows[i].seed);
    EXPECT_TRUE(rows[i].result->coverage_success(kDefaultMoveCap));
  }
}

TEST(BenchTest, RunAllMatchesASingleEpisode) {
  // A row of the parallel run is the same episode as a direct RunEpisode call.
  const std::vector<EpisodeRow>& rows = TinyRows();
  ASSERT_EQ(rows.size(), 6u);
  absl::StatusOr<std::unique_ptr<PlannerInterface>> p = CreatePlanner("tare_local", {.seed = 2});
  ASSERT_TRUE(p.ok());
  absl::StatusOr<EpisodeResult> direct = RunEpisode(Generated(2), **p, EpisodeOptions{}, 2);
  ASSERT_TRUE(direct.ok()) << direct.status();
  ASSERT_TRUE(rows[5].result.has_value());
  EXPECT_EQ(rows[5].result->trajectory, direct->trajectory);
  EXPECT_EQ(rows[5].result->distance, direct->distance);
}

TEST(BenchTest, SummariseAllAggregatesTheRows) {
  const std::vector<EpisodeRow>& rows = TinyRows();
  const std::vector<PlannerSummary> ss = SummariseAll(rows, {"nearest", "tare_local"}, 512);
  ASSERT_EQ(ss.size(), 2u);
  for (const PlannerSummary& s : ss) {
    SCOPED_TRACE(s.name);
    std::vector<double> dist, util, moves, capped;
    int capped_ok = 0;
    for (const EpisodeRow& r : rows) {
      if (r.planner != s.name) continue;
      dist.push_back(r.result->coverage_done->distance);
      moves.push_back(r.result->coverage_done->moves);
      util.push_back(r.result->utility_done->distance);
      if (r.result->coverage_success(kDareMoveCap)) {
        ++capped_ok;
        capped.push_back(r.result->coverage_done->distance);
      } else {
        capped.push_back(r.result->at_dare_cap.distance);
      }
    }
    EXPECT_EQ(s.episodes, static_cast<int>(dist.size()));
    EXPECT_EQ(s.errors, 0);
    EXPECT_EQ(s.successes, s.episodes);
    EXPECT_DOUBLE_EQ(s.success_rate, 1.0);
    EXPECT_EQ(s.utility_successes, s.episodes);
    const Stats d = Summarise(dist);
    EXPECT_EQ(s.distance.n, d.n);
    EXPECT_DOUBLE_EQ(s.distance.mean, d.mean);
    EXPECT_DOUBLE_EQ(s.distance.std_pop, d.std_pop);
    EXPECT_DOUBLE_EQ(s.distance.min, d.min);
    EXPECT_DOUBLE_EQ(s.distance.max, d.max);
    EXPECT_DOUBLE_EQ(s.success_distance.mean, d.mean);
    EXPECT_DOUBLE_EQ(s.utility_distance.mean, Summarise(util).mean);
    EXPECT_DOUBLE_EQ(s.moves.mean, Summarise(moves).mean);
    EXPECT_DOUBLE_EQ(s.capped128.mean, Summarise(capped).mean);
    EXPECT_EQ(s.capped128_successes, capped_ok);
    EXPECT_FALSE(s.gap_to_optimal.has_value()) << "optimal did not run";
  }
  EXPECT_EQ(ss[0].episodes, 2);
  EXPECT_EQ(ss[1].episodes, 4);
  ASSERT_TRUE(ss[0].published.has_value());
  EXPECT_DOUBLE_EQ(*ss[0].published, 578.49);
  ASSERT_TRUE(ss[1].published.has_value());
  EXPECT_DOUBLE_EQ(*ss[1].published, 552.44);
}

TEST(BenchTest, SummariseAllGapToOptimal) {
  // Fake rows: only coverage marks matter for the headline distance.
  auto row = [](const std::string& planner, double dist) {
    EpisodeRow r;
    r.planner = planner;
    r.map = "m";
    EpisodeResult res;
    res.coverage_done = DoneMark{10, dist};
    res.utility_done = DoneMark{12, dist + 5};
    res.moves = 12;
    res.distance = dist + 5;
    res.at_dare_cap = {12, dist + 5};
    res.steps.resize(13);
    r.result = res;
    return r;
  };
  const std::vector<EpisodeRow> rows = {row("greedy", 110), row("greedy", 130), row("optimal", 100),
                                        row("optimal", 100)};
  const std::vector<PlannerSummary> ss = SummariseAll(rows, {"greedy", "optimal"}, 512);
  ASSERT_EQ(ss.size(), 2u);
  ASSERT_TRUE(ss[0].gap_to_optimal.has_value());
  EXPECT_NEAR(*ss[0].gap_to_optimal, 0.2, 1e-12);
  ASSERT_TRUE(ss[1].gap_to_optimal.has_value());
  EXPECT_NEAR(*ss[1].gap_to_optimal, 0.0, 1e-12);
  EXPECT_FALSE(ss[0].published.has_value());
  EXPECT_DOUBLE_EQ(ss[0].distance.mean, 120.0);
  EXPECT_DOUBLE_EQ(ss[0].utility_distance.mean, 125.0);
  EXPECT_DOUBLE_EQ(ss[0].moves.mean, 10.0);
}

TEST(BenchTest, CollectFailuresListsLoadErrorsOnlyWhenAllSucceed) {
  const std::vector<MapEntry> maps = TinyMaps();
  const std::vector<Failure> failures = CollectFailures(maps, TinyRows(), 512);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].map, "broken.png");
  EXPECT_EQ(failures[0].error, maps[1].error);
}

TEST(BenchTest, RenderWithAPreferenceDrawsThePreferenceFigureForEachTwin) {
  std::vector<MapEntry> maps = {TinyMaps()[0]};
  RunOptions o = TinyOptions();
  o.planners = {"compiled", "compiled/none"};
  o.seeds = 1;
  absl::StatusOr<StructuredPreference> p = CompilePreference("the bottom-left corner first");
  ASSERT_TRUE(p.ok());
  o.compiled = std::make_shared<const StructuredPreference>(*p);
  const fs::path dir = fs::path(::testing::TempDir()) / "bench_render_preference";
  fs::remove_all(dir);
  fs::create_directories(dir);
  o.render_dir = dir.string();
  const std::vector<EpisodeRow> rows = RunAll(maps, o);
  ASSERT_EQ(rows.size(), 2u);
  const std::string stem = fs::path(maps[0].name).stem().string();
  for (const char* planner : {"compiled", "compiled-none"}) {
    for (const char* suffix : {"", "_preference"}) {
      const fs::path file = dir / absl::StrCat(stem, "_", planner, "_s1", suffix, ".png");
      EXPECT_TRUE(fs::exists(file)) << file;
      absl::StatusOr<GrayImage> not_gray = ReadGrayPng(file.string());
      EXPECT_FALSE(not_gray.ok()) << "an RGB picture";
    }
  }
  for (const EpisodeRow& r : rows) {
    ASSERT_TRUE(r.preference.has_value());
    EXPECT_FALSE(r.preference->snapshot.has_value()) << "the snapshot is dropped once drawn";
  }
}

TEST(BenchTest, CappedEpisodesAreFailures) {
  std::vector<MapEntry> maps = TinyMaps();
  RunOptions o = TinyOptions();
  o.planners = {"nearest"};
  o.episode.max_moves = 3;
  const std::vector<EpisodeRow> rows = RunAll(maps, o);
  ASSERT_EQ(rows.size(), 2u);
  for (const EpisodeRow& r : rows) {
    ASSERT_TRUE(r.result.has_value()) << r.error;
    EXPECT_TRUE(r.result->hit_move_cap);
    EXPECT_EQ(r.result->moves, 3);
  }
  const std::vector<Failure> failures = CollectFailures(maps, rows, 3);
  ASSERT_EQ(failures.size(), 3u);
  EXPECT_EQ(failures[0].map, "broken.png");
  std::vector<std::string> capped;
  for (size_t i = 1; i < failures.size(); ++i) {
    capped.push_back(failures[i].map);
    EXPECT_NE(failures[i].error.find("nearest"), std::string::npos) << failures[i].error;
    EXPECT_NE(failures[i].error.find("3 moves"), std::string::npos) << failures[i].error;
  }
  std::sort(capped.begin(), capped.end());
  std::vector<std::string> expected = {Generated(1).name, Generated(2).name};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(capped, expected);

  const std::vector<PlannerSummary> ss = SummariseAll(rows, {"nearest"}, 3);
  ASSERT_EQ(ss.size(), 1u);
  EXPECT_EQ(ss[0].episodes, 2);
  EXPECT_EQ(ss[0].successes, 0);
  EXPECT_DOUBLE_EQ(ss[0].success_rate, 0.0);
  EXPECT_EQ(ss[0].success_distance.n, 0);
  // Failures count with the distance where the loop stopped.
  EXPECT_DOUBLE_EQ(ss[0].distance.mean, (rows[0].result->distance + rows[1].result->distance) / 2);
  EXPECT_DOUBLE_EQ(ss[0].moves.mean, 3.0);
}

TEST(BenchTest, UnknownPlannerRowsAreErrors) {
  std::vector<MapEntry> maps = TinyMaps();
  RunOptions o = TinyOptions();
  o.planners = {"bogus"};
  const std::vector<EpisodeRow> rows = RunAll(maps, o);
  ASSERT_EQ(rows.size(), 2u);
  for (const EpisodeRow& r : rows) {
    EXPECT_FALSE(r.result.has_value());
    EXPECT_NE(r.error.find("bogus"), std::string::npos) << r.error;
  }
  const std::vector<PlannerSummary> ss = SummariseAll(rows, {"bogus"}, 512);
  ASSERT_EQ(ss.size(), 1u);
  EXPECT_EQ(ss[0].episodes, 0);
  EXPECT_EQ(ss[0].errors, 2);
  EXPECT_DOUBLE_EQ(ss[0].success_rate, 0.0);
  const std::vector<Failure> failures = CollectFailures(maps, rows, 512);
  EXPECT_EQ(failures.size(), 3u);
}

TEST(BenchTest, TheLlmPlannerRunsOnTheLocalReasonerAndReportsItsCalls) {
  RunOptions o = TinyOptions();
  o.planners = {"llm"};
  EXPECT_EQ(CreateBenchPlanner("llm", 1, o).status().code(), absl::StatusCode::kFailedPrecondition);
  absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR);
  ASSERT_TRUE(composer.ok()) << composer.status();
  o.composer = std::make_shared<const PromptComposer>(std::move(*composer));
  o.gateway = std::make_shared<const LlmGateway>(*LlmGateway::Create("local"));
  const std::vector<EpisodeRow> rows = RunAll(TinyMaps(), o);
  ASSERT_EQ(rows.size(), 2u);
  for (const EpisodeRow& r : rows) {
    ASSERT_TRUE(r.result.has_value()) << r.error;
    EXPECT_TRUE(r.result->coverage_success(512));
    ASSERT_TRUE(r.llm.has_value());
    EXPECT_EQ(r.llm->decisions, r.result->moves);
  }
  const std::vector<PlannerSummary> ss = SummariseAll(rows, {"llm"}, 512);
  ASSERT_EQ(ss.size(), 1u);
  EXPECT_TRUE(ss[0].has_llm);
  EXPECT_EQ(ss[0].llm_calls, rows[0].llm->llm_calls + rows[1].llm->llm_calls);
  EXPECT_EQ(ss[0].llm_fallbacks, 0);
  EXPECT_GT(ss[0].prompt_tokens_p50, 0);
  EXPECT_LE(ss[0].prompt_tokens_max, kDefaultTokenBudget);
  std::ostringstream json;
  WriteJson(json, ss, {}, o);
  for (const char* key : {"\"llm_calls\":", "\"llm_retries\":0", "\"llm_fallbacks\":0",
                          "\"prompt_tokens_p50\":", "\"prompt_tokens_max\":", "\"llm_ms_p50\":"}) {
    EXPECT_NE(json.str().find(key), std::string::npos) << key << " in " << json.str();
  }
}

TEST(BenchTest, RunAllStartsNoMoreThreadsThanEpisodes) {
  // --jobs 50000 on one map ended in std::system_error ("Resource temporarily unavailable").
  RunOptions o = TinyOptions();
  o.planners = {"nearest"};
  o.jobs = 1000000;
  const std::vector<EpisodeRow> rows = RunAll(TinyMaps(), o);
  ASSERT_EQ(rows.size(), 2u);
  for (const EpisodeRow& r : rows) EXPECT_TRUE(r.result.has_value()) << r.error;
}

TEST(BenchTest, RunWorkersDoesTheWorkWithAnyCount) {
  for (int count : {0, 1, 3}) {
    std::atomic<int> next{0}, done{0};
    RunWorkers(count, [&] {
      for (int i = next++; i < 10; i = next++) ++done;
    });
    EXPECT_EQ(done.load(), 10) << count << " workers";
  }
}

// ----- WriteJson, WriteCsv -----

TEST(BenchTest, WriteJsonHasPlannersAndFailures) {
  const std::vector<MapEntry> maps = TinyMaps();
  const RunOptions o = TinyOptions();
  const std::vector<PlannerSummary> ss = SummariseAll(TinyRows(), o.planners, 512);
  const std::vector<Failure> failures = CollectFailures(maps, TinyRows(), 512);
  std::ostringstream out;
  WriteJson(out, ss, failures, o);
  const std::string json = out.str();
  EXPECT_TRUE(JsonBracketsBalance(json)) << json;
  EXPECT_EQ(Count(json, "\"planners\":["), 1) << json;
  EXPECT_EQ(Count(json, "\"failures\":["), 1) << json;
  for (const char* key : {"\"name\":", "\"episodes\":", "\"success_rate\":", "\"distance_mean\":",
                          "\"distance_std\":", "\"moves_mean\":", "\"decision_ms_p50\":",
                          "\"decision_ms_p99\":", "\"wall_s\":"}) {
    EXPECT_EQ(Count(json, key), 2) << key << " in " << json;
  }
  EXPECT_NE(json.find("\"name\":\"nearest\""), std::string::npos);
  EXPECT_NE(json.find("\"name\":\"tare_local\""), std::string::npos);
  EXPECT_NE(json.find("\"episodes\":2,"), std::string::npos);
  EXPECT_NE(json.find("\"episodes\":4,"), std::string::npos);
  EXPECT_NE(json.find("\"success_rate\":1.0"), std::string::npos);
  EXPECT_NE(
      json.find(absl::StrCat("\"distance_mean\":", PyRepr(RoundDecimals(ss[0].distance.mean, 4)))),
      std::string::npos)
      << json;
  // The failure, with its quotes and newline escaped.
  EXPECT_NE(json.find("\"map\":\"broken.png\""), std::string::npos) << json;
  EXPECT_NE(json.find("cannot decode \\\"broken.png\\\"\\nsecond line"), std::string::npos) << json;
  EXPECT_NE(json.find("\"max_moves\":512"), std::string::npos);
}

TEST(BenchTest, WriteJsonEmptyFailures) {
  std::ostringstream out;
  WriteJson(out, {}, {}, TinyOptions());
  const std::string json = out.str();
  EXPECT_TRUE(JsonBracketsBalance(json)) << json;
  EXPECT_NE(json.find("\"planners\":[]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"failures\":[]"), std::string::npos) << json;
}

TEST(BenchTest, WriteCsvHeaderAndOneRowPerEpisode) {
  const std::vector<EpisodeRow>& rows = TinyRows();
  std::ostringstream out;
  WriteCsv(out, rows, 512);
  const std::vector<std::string> lines = Lines(out.str());
  ASSERT_EQ(lines.size(), rows.size() + 1);
  const std::vector<std::string> header = CsvFields(lines[0]);
  EXPECT_EQ(lines[0].rfind("episode_index,map_file,planner,seed,moves,", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("success_coverage_cap512"), std::string::npos);
  EXPECT_NE(lines[0].find("success_coverage_cap128"), std::string::npos);
  auto col = [&](const std::string& name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int c_dist = col("dist_at_coverage_done_m");
  const int c_moves_cov = col("moves_at_coverage_done");
  const int c_succ = col("success_coverage_cap512");
  const int c_after = col("dist_after_128_moves_m");
  ASSERT_LT(c_after, static_cast<int>(header.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(lines[i + 1]);
    const std::vector<std::string> f = CsvFields(lines[i + 1]);
    ASSERT_EQ(f.size(), header.size());
    const EpisodeResult& r = *rows[i].result;
    EXPECT_EQ(f[0], absl::StrCat(rows[i].map_index));
    EXPECT_EQ(f[1], rows[i].map);
    EXPECT_EQ(f[2], rows[i].planner);
    EXPECT_EQ(f[3], absl::StrCat(rows[i].seed));
    EXPECT_EQ(f[4], absl::StrCat(r.moves));
    EXPECT_EQ(f[c_dist], absl::StrFormat("%.3f", r.coverage_done->distance));
    EXPECT_EQ(f[c_moves_cov], absl::StrCat(r.coverage_done->moves));
    EXPECT_EQ(f[c_succ], "1");
    if (r.moves >= kDareMoveCap) {
      EXPECT_EQ(f[c_after], absl::StrFormat("%.3f", r.at_dare_cap.distance));
    } else {
      EXPECT_EQ(f[c_after], "");
    }
    EXPECT_EQ(f.back(), "") << "no error";
  }
}

// The index of a column by its header name (the header's size if absent).
size_t ColumnOf(const std::vector<std::string>& header, const std::string& name) {
  return std::find(header.begin(), header.end(), name) - header.begin();
}

TEST(BenchTest, WriteCsvErrorRowHasTheHeaderColumnCount) {
  std::vector<EpisodeRow> rows(1);
  rows[0].map_index = 4;
  rows[0].map = "x.png";
  rows[0].planner = "bogus";
  rows[0].seed = 1;
  rows[0].error = "unknown planner 'bogus'; known planners: nearest, greedy";
  std::ostringstream out;
  WriteCsv(out, rows, 512);
  const std::vector<std::string> lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 2u);
  const std::vector<std::string> header = CsvFields(lines[0]);
  const std::vector<std::string> f = CsvFields(lines[1]);
  EXPECT_EQ(f.size(), header.size()) << lines[1];
  const size_t error = ColumnOf(header, "error");
  ASSERT_LT(error, f.size());
  EXPECT_EQ(f[error], rows[0].error) << "the error must sit in the 'error' column";
  EXPECT_EQ(f[0], "4");
  EXPECT_EQ(f[1], "x.png");
}

TEST(BenchTest, WriteCsvCarriesThePreferenceFiguresPerMap) {
  std::vector<EpisodeRow> rows(2);
  rows[0].map = "a.png";
  rows[0].planner = "nearest";
  rows[0].error = "no";
  rows[0].preference = PreferenceFigures{.initial_coverage = 0.02,
                                         .d95 = 123.4567,
                                         .stage1_at_entry = 0.9125,
                                         .reentries = 2,
                                         .stage1_parts = 1,
                                         .stage2_parts = 3,
                                         .exploring_reentries = 1,
                                         .reentries_bound = 1};
  rows[1].map = "b.png";
  rows[1].planner = "nearest";
  rows[1].error = "no";
  std::ostringstream out;
  WriteCsv(out, rows, 512);
  const std::vector<std::string> lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 3u);
  const std::vector<std::string> header = CsvFields(lines[0]);
  const std::vector<std::string> with = CsvFields(lines[1]);
  const std::vector<std::string> without = CsvFields(lines[2]);
  ASSERT_EQ(with.size(), header.size()) << lines[1];
  ASSERT_EQ(without.size(), header.size()) << lines[2];
  EXPECT_EQ(with[ColumnOf(header, "pref_initial_coverage")], "0.02000");
  EXPECT_EQ(with[ColumnOf(header, "pref_d95_m")], "123.457");
  EXPECT_EQ(with[ColumnOf(header, "pref_stage1_at_entry")], "0.91250");
  EXPECT_EQ(with[ColumnOf(header, "pref_reentries")], "2");
  EXPECT_EQ(with[ColumnOf(header, "pref_stage1_parts")], "1");
  EXPECT_EQ(with[ColumnOf(header, "pref_stage2_parts")], "3");
  EXPECT_EQ(with[ColumnOf(header, "pref_exploring_reentries")], "1");
  EXPECT_EQ(with[ColumnOf(header, "pref_reentries_bound")], "1");
  EXPECT_EQ(without[ColumnOf(header, "pref_d95_m")], "") << "no preference, no figures";
  EXPECT_EQ(without[ColumnOf(header, "pref_stage2_parts")], "");
  EXPECT_EQ(without[ColumnOf(header, "pref_reentries_bound")], "");
}

TEST(BenchTest, SummarisePreferenceCountsReentriesAlsoWhereEachStageIsOnePart) {
  // Three maps, left-then-right: re-entries 0 (both halves one part), 2 (the right half in two
  // parts) and 1 (both one part), with the fewest possible 0, 1 and 0; the twins without the
  // preference only need to exist.
  std::vector<EpisodeRow> rows;
  auto add = [&](const std::string& map, const std::string& planner, PreferenceFigures f) {
    EpisodeRow r;
    r.map = map;
    r.planner = planner;
    r.seed = 1;
    r.result = EpisodeResult{};
    r.result->coverage_done = DoneMark{.moves = 10, .distance = 100};
    r.preference = std::move(f);
    rows.push_back(std::move(r));
  };
  const struct {
    const char* map;
    int reentries, parts2, bound;
  } maps[] = {{"a.png", 0, 1, 0}, {"b.png", 2, 2, 1}, {"c.png", 1, 1, 0}};
  for (const auto& m : maps) {
    add(m.map, "compiled",
        {.stage1_at_entry = 0.95,
         .reentries = m.reentries,
         .stage1_parts = 1,
         .stage2_parts = m.parts2,
         .exploring_reentries = m.reentries > 1 ? 1 : 0,
         .reentries_bound = m.bound});
    add(m.map, "compiled/none", {.stage1_at_entry = 0.5, .reentries = 3});
  }
  std::vector<PlannerSummary> out(2);
  out[0].name = "compiled";
  out[1].name = "compiled/none";
  SummarisePreference(rows, &out);
  ASSERT_TRUE(out[0].reentries_median.has_value());
  EXPECT_DOUBLE_EQ(*out[0].reentries_median, 1);
  ASSERT_TRUE(out[0].reentries_connected_median.has_value());
  EXPECT_DOUBLE_EQ(*out[0].reentries_connected_median, 0.5);
  EXPECT_EQ(out[0].connected_maps, 2);
  ASSERT_TRUE(out[0].exploring_reentries_median.has_value());
  EXPECT_DOUBLE_EQ(*out[0].exploring_reentries_median, 0);
  ASSERT_TRUE(out[0].reentries_bound_median.has_value());
  EXPECT_DOUBLE_EQ(*out[0].reentries_bound_median, 0);
  EXPECT_EQ(out[0].bound_maps, 3);
  EXPECT_EQ(out[0].maps_at_bound, 1) << "only a.png made no more than the fewest possible";
  ASSERT_TRUE(out[0].distance_overhead_median.has_value());
  EXPECT_DOUBLE_EQ(*out[0].distance_overhead_median, 0);
  // The twin is measured on the same regions: its own staged figures, no ratio of its own.
  ASSERT_TRUE(out[1].stage1_coverage_at_entry_median.has_value());
  EXPECT_DOUBLE_EQ(*out[1].stage1_coverage_at_entry_median, 0.5);
  ASSERT_TRUE(out[1].reentries_median.has_value());
  EXPECT_DOUBLE_EQ(*out[1].reentries_median, 3);
  EXPECT_FALSE(out[1].distance_overhead_median.has_value()) << "the twin has no twin";
  EXPECT_FALSE(out[1].reentries_connected_median.has_value()) << "its stages have no parts";
  EXPECT_FALSE(out[1].reentries_bound_median.has_value());
}

TEST(BenchTest, SummarisePreferenceGivesTheStagedFiguresWithoutATwin) {
  // --preference without --compare-none: coverage at entry and re-entries need no twin; the D95
  // ratio and the distance overhead do.
  std::vector<EpisodeRow> rows;
  for (const char* map : {"a.png", "b.png", "c.png"}) {
    EpisodeRow r;
    r.map = map;
    r.planner = "compiled";
    r.seed = 1;
    r.result = EpisodeResult{};
    r.result->coverage_done = DoneMark{.moves = 10, .distance = 100};
    r.preference = PreferenceFigures{.d95 = 50.0,
                                     .stage1_at_entry = map[0] == 'b' ? 0.8 : 0.97,
                                     .reentries = map[0] == 'c' ? 2 : 0,
                                     .reentries_bound = 0};
    rows.push_back(std::move(r));
  }
  std::vector<PlannerSummary> out(1);
  out[0].name = "compiled";
  SummarisePreference(rows, &out);
  ASSERT_TRUE(out[0].stage1_coverage_at_entry_median.has_value());
  EXPECT_DOUBLE_EQ(*out[0].stage1_coverage_at_entry_median, 0.97);
  ASSERT_TRUE(out[0].reentries_median.has_value());
  EXPECT_DOUBLE_EQ(*out[0].reentries_median, 0);
  EXPECT_EQ(out[0].maps_at_bound, 2);
  EXPECT_FALSE(out[0].d95_ratio_median.has_value());
  EXPECT_FALSE(out[0].distance_overhead_median.has_value());
  EXPECT_EQ(out[0].preference_maps, 0);
}

TEST(BenchTest, SummarisePreferenceMeasuresTheOverheadWithoutStages) {
  // "avoid the bottom-left corner": no stage, so no figures per row — but both runs exist, and
  // the overhead is their distances.
  std::vector<EpisodeRow> rows;
  for (const auto& [planner, dist] :
       {std::pair{"compiled", 120.0}, std::pair{"compiled/none", 100.0}}) {
    EpisodeRow r;
    r.map = "a.png";
    r.planner = planner;
    r.seed = 1;
    r.result = EpisodeResult{};
    r.result->coverage_done = DoneMark{.moves = 10, .distance = dist};
    rows.push_back(std::move(r));
  }
  std::vector<PlannerSummary> out(2);
  out[0].name = "compiled";
  out[1].name = "compiled/none";
  SummarisePreference(rows, &out);
  ASSERT_TRUE(out[0].distance_overhead_median.has_value());
  EXPECT_NEAR(*out[0].distance_overhead_median, 0.2, 1e-12);
  EXPECT_FALSE(out[0].d95_ratio_median.has_value());

  RunOptions o = TinyOptions();
  absl::StatusOr<StructuredPreference> p = CompilePreference("avoid the bottom-left corner");
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_TRUE(p->stages.empty());
  o.compiled = std::make_shared<const StructuredPreference>(*p);
  std::ostringstream table;
  PrintTable(table, out, 1, o);
  EXPECT_NE(table.str().find("no region to explore first, so there is no D95 ratio"),
            std::string::npos)
      << table.str();
  EXPECT_NE(table.str().find("distance overhead             20.0 %"), std::string::npos)
      << table.str();
}

TEST(BenchTest, WriteCurvesListsEachStepOfEachEpisodeWithAPreference) {
  std::vector<EpisodeRow> rows(2);
  rows[0].map = "a.png";
  rows[0].planner = "compiled";
  rows[0].seed = 1;
  rows[0].preference = PreferenceFigures{.curve = {{0.0, 0.0}, {4.0, 0.25}, {9.66, 0.5}}};
  rows[1].map = "b.png";
  rows[1].planner = "compiled";
  std::ostringstream out;
  WriteCurves(out, rows);
  EXPECT_EQ(out.str(),
            "map_file,planner,seed,step,distance_m,stage1_coverage\n"
            "a.png,compiled,1,0,0.000,0.00000\n"
            "a.png,compiled,1,1,4.000,0.25000\n"
            "a.png,compiled,1,2,9.660,0.50000\n");
}

TEST(BenchTest, WriteCsvErrorFieldEscapesQuotes) {
  // RFC 4180: a quoted field doubles its embedded quotes, so the error reads back unchanged.
  std::vector<EpisodeRow> rows(1);
  rows[0].map = "y.png";
  rows[0].planner = "nearest";
  rows[0].error = "planner said \"no\", twice";
  std::ostringstream out;
  WriteCsv(out, rows, 512);
  const std::vector<std::string> lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 2u);
  const std::vector<std::string> f = CsvFields(lines[1]);
  const size_t error = ColumnOf(CsvFields(lines[0]), "error");
  ASSERT_LT(error, f.size());
  EXPECT_EQ(f[error], rows[0].error) << lines[1];
}

TEST(BenchTest, WriteOutputFileReportsAFullDisk) {
  // /dev/full opens fine and refuses the bytes at the flush: the run said nothing and exited 0.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  const absl::Status s =
      WriteOutputFile("/dev/full", [](std::ostream& out) { out << std::string(100000, 'x'); });
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("cannot write '/dev/full'"), std::string::npos) << s;
  EXPECT_NE(std::string(s.message()).find(std::strerror(ENOSPC)), std::string::npos) << s;
}

TEST(BenchTest, WriteOutputFileWritesAndNamesAnUnwritablePath) {
  const fs::path dir = ScratchDir();
  ASSERT_TRUE(
      WriteOutputFile((dir / "a.txt").string(), [](std::ostream& out) { out << "hi\n"; }).ok());
  EXPECT_EQ(FileLines(dir / "a.txt"), std::vector<std::string>{"hi"});
  const absl::Status s = WriteOutputFile((dir / "no" / "a.txt").string(), [](std::ostream&) {});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("cannot write"), std::string::npos) << s;
  fs::remove_all(dir);
}

TEST(BenchTest, CheckRenderFolderCreatesItOrSaysWhyNot) {
  const fs::path dir = ScratchDir();
  const fs::path fresh = dir / "pics" / "deeper";
  EXPECT_TRUE(CheckRenderFolder(fresh.string()).ok());
  EXPECT_TRUE(fs::is_directory(fresh));
  EXPECT_TRUE(fs::is_empty(fresh)) << "the probe file is removed";
  WriteFile(dir / "file", "x");
  const absl::Status on_file = CheckRenderFolder((dir / "file").string());
  EXPECT_EQ(on_file.code(), absl::StatusCode::kInvalidArgument) << on_file;
  EXPECT_NE(std::string(on_file.message()).find("--render"), std::string::npos) << on_file;
  // A folder that exists and takes no files (every episode warned, and the run exited 0).
  if (fs::is_directory("/proc/self")) {
    const absl::Status proc = CheckRenderFolder("/proc/self");
    EXPECT_EQ(proc.code(), absl::StatusCode::kInvalidArgument) << proc;
    EXPECT_NE(std::string(proc.message()).find("'/proc/self' takes no pictures"), std::string::npos)
        << proc;
  }
  fs::remove_all(dir);
}

TEST(BenchTest, WriteCsvQuotesAMapNameWithAComma) {
  std::vector<EpisodeRow> rows(1);
  rows[0].map = "a,b.png";
  rows[0].planner = "nearest";
  rows[0].error = "no";
  rows[0].preference = PreferenceFigures{.curve = {{0.0, 0.0}}};
  std::ostringstream csv, curves;
  WriteCsv(csv, rows, 512);
  WriteCurves(curves, rows);
  for (const std::string& text : {csv.str(), curves.str()}) {
    const std::vector<std::string> lines = Lines(text);
    ASSERT_EQ(lines.size(), 2u) << text;
    const std::vector<std::string> header = CsvFields(lines[0]);
    const std::vector<std::string> f = CsvFields(lines[1]);
    EXPECT_EQ(f.size(), header.size()) << lines[1];
    ASSERT_LT(ColumnOf(header, "map_file"), f.size());
    EXPECT_EQ(f[ColumnOf(header, "map_file")], "a,b.png") << lines[1];
    EXPECT_EQ(f[ColumnOf(header, "planner")], "nearest");
  }
  EXPECT_NE(csv.str().find("\n0,\"a,b.png\",nearest,"), std::string::npos) << csv.str();
  EXPECT_NE(curves.str().find("\n\"a,b.png\",nearest,"), std::string::npos) << curves.str();
}

TEST(BenchTest, NoFigureOverNoEpisodes) {
  // Only bad maps (no episode) and only capped episodes (no success): null and "-", not 0.
  std::vector<MapEntry> maps = TinyMaps();
  RunOptions o = TinyOptions();
  o.planners = {"nearest"};
  o.episode.max_moves = 3;
  const std::vector<EpisodeRow> rows = RunAll(maps, o);
  std::vector<PlannerSummary> ss = SummariseAll(rows, {"nearest"}, 3);
  const std::vector<PlannerSummary> none = SummariseAll({}, {"greedy"}, 3);
  ss.push_back(none[0]);
  std::ostringstream json;
  WriteJson(json, ss, {}, o);
  const std::string j = json.str();
  EXPECT_TRUE(JsonBracketsBalance(j)) << j;
  const std::string no_stats =
      "{\"n\":0,\"mean\":null,\"std\":null,\"std_sample\":null,\"min\":null,\"median\":null,"
      "\"max\":null}";
  EXPECT_NE(j.find("\"success_distance\":" + no_stats), std::string::npos) << j;
  EXPECT_NE(j.find("\"name\":\"greedy\",\"episodes\":0,\"errors\":0,\"successes\":0,"
                   "\"success_rate\":null,\"distance_mean\":null,\"distance_std\":null,"
                   "\"distance_std_sample\":null,\"distance\":" +
                   no_stats),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"moves_mean\":null,\"decision_ms_p50\":null"), std::string::npos) << j;
  std::ostringstream table;
  PrintTable(table, ss, 2, o);
  const std::string t = table.str();
  EXPECT_EQ(t.find("0.00 (0.00)"), std::string::npos) << t;
  EXPECT_NE(t.find("mean over successes           -"), std::string::npos) << t;
  EXPECT_NE(t.find("success                       0/2 (0%)          0/0"), std::string::npos) << t;
}

TEST(BenchTest, TheDareCapFiguresNeedEpisodesThatGotThere) {
  // With --max-moves 3 an unfinished episode says nothing about move 128.
  RunOptions o = TinyOptions();
  o.planners = {"nearest"};
  o.episode.max_moves = 3;
  const std::vector<EpisodeRow> rows = RunAll(TinyMaps(), o);
  const std::vector<PlannerSummary> ss = SummariseAll(rows, {"nearest"}, 3);
  ASSERT_EQ(ss.size(), 1u);
  EXPECT_FALSE(ss[0].capped128_known);
  EXPECT_EQ(ss[0].capped128.n, 0);
  std::ostringstream table, json, csv;
  PrintTable(table, ss, 2, o);
  EXPECT_NE(table.str().find("Within DARE's 128-move cap: not measured (--max-moves 3 stopped "
                             "episodes before move 128)"),
            std::string::npos)
      << table.str();
  EXPECT_EQ(table.str().find("capped distance"), std::string::npos) << table.str();
  WriteJson(json, ss, {}, o);
  EXPECT_NE(json.str().find("\"capped128\":{\"distance\":{\"n\":0,\"mean\":null"),
            std::string::npos)
      << json.str();
  EXPECT_NE(json.str().find("\"successes\":null}"), std::string::npos) << json.str();
  WriteCsv(csv, rows, 3);
  const std::vector<std::string> lines = Lines(csv.str());
  ASSERT_EQ(lines.size(), 3u);
  const std::vector<std::string> header = CsvFields(lines[0]);
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = CsvFields(lines[i]);
    EXPECT_EQ(f[ColumnOf(header, "success_coverage_cap128")], "") << lines[i];
    EXPECT_EQ(f[ColumnOf(header, "success_utility_cap128")], "") << lines[i];
    EXPECT_EQ(f[ColumnOf(header, "success_coverage_cap3")], "0") << lines[i];
  }
  // The default cap gets there: the section is back.
  std::ostringstream full;
  PrintTable(full, SummariseAll(TinyRows(), {"nearest", "tare_local"}, 512), 2, TinyOptions());
  EXPECT_NE(full.str().find("capped distance, m"), std::string::npos) << full.str();
}

TEST(BenchTest, NoGapToOptimalFromUnfinishedEpisodes) {
  // A capped episode counts where it stopped: its planner looked better than optimal (-39 %).
  auto row = [](const std::string& planner, double dist, bool done) {
    EpisodeRow r{.map = "m", .planner = planner};
    EpisodeResult res;
    if (done) res.coverage_done = DoneMark{10, dist};
    res.moves = 10;
    res.distance = dist;
    res.hit_move_cap = !done;
    r.result = res;
    return r;
  };
  const std::vector<EpisodeRow> rows = {row("greedy", 50, false), row("greedy", 130, true),
                                        row("optimal", 100, true), row("optimal", 100, true),
                                        row("nearest", 150, true)};
  const std::vector<PlannerSummary> ss = SummariseAll(rows, {"greedy", "optimal", "nearest"}, 10);
  ASSERT_EQ(ss.size(), 3u);
  EXPECT_FALSE(ss[0].gap_to_optimal.has_value()) << "greedy did not finish every episode";
  ASSERT_TRUE(ss[2].gap_to_optimal.has_value());
  EXPECT_NEAR(*ss[2].gap_to_optimal, 0.5, 1e-12);
  const std::vector<PlannerSummary> unfinished_optimal = SummariseAll(
      {row("optimal", 40, false), row("nearest", 150, true)}, {"optimal", "nearest"}, 10);
  EXPECT_FALSE(unfinished_optimal[1].gap_to_optimal.has_value());
}

// ----- The command line -----

// ParseCommandLine's refusal of `args`: its message ("" when it was accepted).
std::string Refusal(const std::vector<std::string>& args) {
  absl::StatusOr<CommandLine> c = ParseCommandLine(args);
  if (c.ok()) return "";
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument) << c.status();
  return std::string(c.status().message());
}

TEST(CommandLineTest, AcceptsARunAndAReplay) {
  absl::StatusOr<CommandLine> c =
      ParseCommandLine({"--generate", "3", "--seed", "7", "--planner", "nearest,greedy", "--jobs",
                        "2", "--json", "out.json", "--quiet"});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->generate, 3);
  EXPECT_EQ(c->seed, 7);
  EXPECT_EQ(c->options.planners, (std::vector<std::string>{"nearest", "greedy"}));
  EXPECT_EQ(c->options.jobs, 2);
  EXPECT_EQ(c->json, "out.json");
  EXPECT_FALSE(c->options.progress);
  absl::StatusOr<CommandLine> r = ParseCommandLine({"--map", "1.png", "--replay", "t.csv"});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->replay, "t.csv");
  absl::StatusOr<CommandLine> h = ParseCommandLine({"--bogus", "--help"});
  EXPECT_FALSE(h.ok()) << "an unknown option before --help is still named";
  ASSERT_TRUE(ParseCommandLine({"--help", "--bogus"}).ok());
  EXPECT_TRUE(ParseCommandLine({"--help"})->help);
}

TEST(CommandLineTest, APlannerNamedTwiceIsRefused) {
  // Each episode ran (and counted) twice.
  EXPECT_EQ(Refusal({"--generate", "1", "--planner", "nearest,greedy,nearest"}),
            "planner 'nearest' named twice in --planner");
  EXPECT_EQ(Refusal({"--generate", "1", "--planner", "compiled,compiled/none", "--preference",
                     "the bottom-left corner first", "--compare-none"}),
            "planner 'compiled/none' named twice: --compare-none adds it beside compiled");
  EXPECT_EQ(Refusal({"--generate", "1", "--planner", "compiled,compiled/none", "--preference",
                     "the bottom-left corner first"}),
            "")
      << "without --compare-none the twin may be named";
  EXPECT_NE(Refusal({"--generate", "1", "--planner", "nearest/none"}).find("only compiled and llm"),
            std::string::npos);
}

TEST(CommandLineTest, AnOptionDoesNotSwallowTheNextOne) {
  EXPECT_EQ(Refusal({"--generate", "1", "--json", "--quiet"}),
            "option --json needs a value, got the option '--quiet' (see --help)");
  EXPECT_EQ(Refusal({"--maps", "--quiet"}),
            "option --maps needs a value, got the option '--quiet' (see --help)");
  EXPECT_EQ(Refusal({"--generate", "1", "--json", ""}),
            "option --json needs a value, got an empty one (see --help)");
  EXPECT_EQ(Refusal({"--generate", "1", "--render", ""}),
            "option --render needs a value, got an empty one (see --help)");
  EXPECT_EQ(Refusal({"--generate", "1", "--json", "a.json", "--json", "b.json"}),
            "option --json given twice");
}

TEST(CommandLineTest, NumbersHaveTheirDocumentedRanges) {
  EXPECT_EQ(Refusal({"--generate", "10001"}),
            "option --generate expects an integer in [1, 10000], got '10001'");
  EXPECT_EQ(Refusal({"--generate", "10000"}), "");
  EXPECT_EQ(Refusal({"--generate", "1", "--jobs", "50000"}),
            "option --jobs expects an integer in [1, 1024], got '50000'");
  EXPECT_EQ(Refusal({"--generate", "1", "--seed", "-1"}),
            "option --seed expects an integer in [0, 4611686018427387904], got '-1'")
      << "a negative value reaches the range check";
}

TEST(CommandLineTest, OptionsThatWouldBeIgnoredOrClashAreRefused) {
  EXPECT_EQ(Refusal({"--generate", "2", "--limit", "1"}),
            "--limit takes the first N maps of --maps DIR; with --generate N, N is the count");
  EXPECT_NE(Refusal({"--maps", "dir", "--seed", "3"}).find("--seed S numbers the dungeons"),
            std::string::npos);
  EXPECT_EQ(Refusal({"--map", "1.png", "--replay", "t.csv", "--planner", "greedy"}),
            "--replay replays one trace on --map and takes no run option (got --planner)");
  EXPECT_EQ(Refusal({"--maps", "dir", "--map", "1.png", "--replay", "t.csv"}),
            "--replay replays one trace on --map and takes no run option (got --maps)");
  EXPECT_EQ(Refusal({"--map", "1.png", "--replay", "t.csv", "--quiet"}), "");
  EXPECT_EQ(Refusal({"--replay", "t.csv"}), "--replay and --map go together");
  EXPECT_EQ(Refusal({"--generate", "1", "--llm-model", "m"}),
            "--llm-model is for the llm planner; add llm to --planner");
  EXPECT_EQ(Refusal({"--generate", "1", "--template-dir", "t"}),
            "--template-dir is for the llm planner; add llm to --planner");
  EXPECT_EQ(Refusal({"--generate", "1", "--planner", "llm", "--template-dir", "t"}), "");
  EXPECT_EQ(Refusal({"--generate", "1", "--json", "x", "--csv", "./x"}),
            "--csv './x' and --json 'x' name the same path");
  EXPECT_EQ(Refusal({"--generate", "1", "--json", "x", "--render", "d/../x"}),
            "--json 'x' and --render 'd/../x' name the same path");
  EXPECT_EQ(Refusal({"--generate", "1", "--maps", "dir"}),
            "give exactly one of --maps DIR or --generate N");
}

TEST(CommandLineTest, CurvesNeedAStageToPlot) {
  // The curves file had only its header, and nothing said why.
  const std::string why = Refusal({"--generate", "1", "--planner", "compiled", "--preference",
                                   "avoid the bottom-left corner", "--curves", "c.csv"});
  EXPECT_NE(why.find("names no region to explore first"), std::string::npos) << why;
  EXPECT_EQ(Refusal({"--generate", "1", "--planner", "compiled", "--preference",
                     "the bottom-left corner first", "--curves", "c.csv"}),
            "");
}

TEST(CommandLineTest, CompareNoneAddsTheTwins) {
  absl::StatusOr<CommandLine> c =
      ParseCommandLine({"--generate", "1", "--planner", "nearest,compiled", "--preference",
                        "the bottom-left corner first", "--compare-none"});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->options.planners,
            (std::vector<std::string>{"nearest", "compiled", "compiled/none"}));
  ASSERT_NE(c->options.compiled, nullptr);
  EXPECT_EQ(c->options.compiled->stages.size(), 1u);
}

// ----- Traces -----

TEST(BenchTest, TraceHeaderAndInitialRowMatchReference) {
  HELM_REQUIRE_SHARED(shared);
  absl::StatusOr<World> world = LoadDareMap((*shared / "maps" / "dare_train" / "1.png").string());
  ASSERT_TRUE(world.ok()) << world.status();
  const std::vector<std::string> ref = FileLines(*shared / "spec" / "reference" / "trace_1.csv");
  ASSERT_GE(ref.size(), 2u);
  EXPECT_EQ(std::string(kTraceHeader), ref[0]);
  const ExplorationEnv env(*world);
  EXPECT_EQ(TraceRow(env.State()), ref[1]);
}

void CheckReplay(const fs::path& shared, const std::string& map, const std::string& trace) {
  absl::StatusOr<World> world = LoadDareMap((shared / "maps" / "dare_train" / map).string());
  ASSERT_TRUE(world.ok()) << world.status();
  const fs::path path = shared / "spec" / "reference" / trace;
  std::ostringstream out;
  const absl::Status s = ReplayTrace(*world, path.string(), out);
  ASSERT_TRUE(s.ok()) << s;
  const std::vector<std::string> got = Lines(out.str());
  const std::vector<std::string> want = FileLines(path);
  EXPECT_EQ(got.size(), want.size());
  int shown = 0;
  for (size_t i = 0; i < std::min(got.size(), want.size()) && shown < 10; ++i) {
    if (got[i] != want[i]) {
      ++shown;
      ADD_FAILURE() << trace << " line " << i + 1 << "\n  expected: " << want[i]
                    << "\n  actual:   " << got[i];
    }
  }
}

TEST(BenchTest, ReplayTrace1MatchesReference) {
  HELM_REQUIRE_SHARED(shared);
  CheckReplay(*shared, "1.png", "trace_1.csv");
}

TEST(BenchTest, ReplayTrace10MatchesReference) {
  HELM_REQUIRE_SHARED(shared);
  CheckReplay(*shared, "10.png", "trace_10.csv");
}

TEST(BenchTest, ReplayTrace100MatchesReference) {
  HELM_REQUIRE_SHARED(shared);
  CheckReplay(*shared, "100.png", "trace_100.csv");
}

TEST(BenchTest, ReplayOfAnEpisodeReproducesItsRows) {
  // Write an episode's steps as a trace (CRLF, like the reference files), replay it, and get
  // the same rows back.
  const World& world = Generated(3);
  absl::StatusOr<std::unique_ptr<PlannerInterface>> p = CreatePlanner("greedy", {});
  ASSERT_TRUE(p.ok());
  EpisodeOptions eo;
  eo.max_moves = 40;
  absl::StatusOr<EpisodeResult> r = RunEpisode(world, **p, eo);
  ASSERT_TRUE(r.ok()) << r.status();
  std::string trace = std::string(kTraceHeader) + "\r\n";
  std::string expected = std::string(kTraceHeader) + "\n";
  for (const StepRecord& s : r->steps) {
    trace += TraceRow(s.state) + "\r\n";
    expected += TraceRow(s.state) + "\n";
  }
  const fs::path path = ScratchDir() / "episode.csv";
  WriteFile(path, trace);
  std::ostringstream out;
  const absl::Status s = ReplayTrace(world, path.string(), out);
  ASSERT_TRUE(s.ok()) << s;
  EXPECT_EQ(out.str(), expected);
  // TraceRow's travel column is the distance rounded to 6 decimals.
  const std::vector<std::string> f = absl::StrSplit(TraceRow(r->steps.back().state), ',');
  ASSERT_GE(f.size(), 4u);
  EXPECT_NEAR(std::stod(f[3]), r->distance, 5e-7);
  fs::remove_all(path.parent_path());
}

// Replays `content` as a trace on a generated dungeon.
absl::Status ReplayText(const std::string& content) {
  const fs::path dir = ScratchDir();
  const fs::path path = dir / "trace.csv";
  WriteFile(path, content);
  std::ostringstream out;
  const absl::Status s = ReplayTrace(Generated(1), path.string(), out);
  fs::remove_all(dir);
  return s;
}

TEST(BenchTest, ReplayMissingTraceIsNotFound) {
  std::ostringstream out;
  const std::string path = (ScratchDir() / "nope.csv").string();
  const absl::Status s = ReplayTrace(Generated(1), path, out);
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound) << s;
  EXPECT_NE(std::string(s.message()).find(path), std::string::npos) << s;
}

TEST(BenchTest, ReplayOfAFolderSaysItIsAFolder) {
  // It said "trace 'DIR' is empty".
  const fs::path dir = ScratchDir();
  std::ostringstream out;
  const absl::Status s = ReplayTrace(Generated(1), dir.string(), out);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_NE(std::string(s.message()).find("is a folder"), std::string::npos) << s;
  fs::remove_all(dir);
}

TEST(BenchTest, ReplayWrongStartNamesTheLine) {
  const absl::Status s = ReplayText("step,x,y\n0,4.0,0.0\n1,4.0,4.0\n");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_NE(std::string(s.message()).find("line 2"), std::string::npos) << s;
}

TEST(BenchTest, ReplayNonNumericCoordinateNamesTheLine) {
  for (const char* bad : {"1,abc,0.0", "1,4.0abc,0.0", "1,4.0,", "1"}) {
    SCOPED_TRACE(bad);
    const absl::Status s = ReplayText(absl::StrCat("step,x,y\n0,0.0,0.0\n", bad, "\n"));
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
    EXPECT_NE(std::string(s.message()).find("line 3"), std::string::npos) << s;
  }
}

TEST(BenchTest, ReplayMoveToOccupiedCellIsInvalid) {
  const World& world = Generated(1);
  ASSERT_EQ(world.ground_truth.at(0, 0), kOccupied);
  const Point2 wall = world.ground_truth.WorldOf(0, 0);
  const absl::Status s = ReplayText(
      absl::StrCat("step,x,y\n0,0.0,0.0\n1,", PyRepr(wall.x), ",", PyRepr(wall.y), "\n"));
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_NE(std::string(s.message()).find("line 3"), std::string::npos) << s;
}

TEST(BenchTest, ReplayEmptyOrHeaderlessTraceIsInvalid) {
  EXPECT_EQ(ReplayText("").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ReplayText("step,a,b\n0,0.0,0.0\n").code(), absl::StatusCode::kInvalidArgument);
}

TEST(BenchTest, ReplayStartOnlyTraceGivesOneRow) {
  std::ostringstream out;
  const fs::path dir = ScratchDir();
  const fs::path path = dir / "start.csv";
  WriteFile(path, "y,x\r\n0.0,0.0\r\n");
  ASSERT_TRUE(ReplayTrace(Generated(1), path.string(), out).ok());
  const ExplorationEnv env(Generated(1));
  EXPECT_EQ(out.str(), absl::StrCat(kTraceHeader, "\n", TraceRow(env.State()), "\n"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace helm::bench
