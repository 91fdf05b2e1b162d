// A restarted mission service loses nothing it reported: missions are archived on disk (progress
// records while they run, the report when they end) and served again (GetMission, ListMissions,
// GetReport); one the service did not see to its end is marked interrupted; state-changing calls
// refuse them with FAILED_PRECONDITION; new missions continue the numbering.
#include "services/mission/mission_archive.h"

#include <filesystem>
#include <fstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "common/rpc/server.h"
#include "gtest/gtest.h"
#include "services/mission/mission_service.h"
#include "services/mission/testing/local_stack.h"

namespace helm {
namespace {

struct Stack {
  // As the service starts: OpenMissionRecords (records loaded, interrupted ones marked, the
  // numbering read and written).
  explicit Stack(const std::string& dir, int max_finished_kept = 200, int max_records = -1) {
    absl::StatusOr<MissionRecords> records = OpenMissionRecords(dir, max_records);
    EXPECT_TRUE(records.ok()) << records.status();
    archived = std::move(records->archived);
    recorder = records->recorder;
    local = std::make_unique<test_support::LocalStack>(MissionManagerOptions{
        .on_event = [this](const std::string& id,
                           const MissionEvent& e) { recorder->OnEvent(id, e); },
        .first_mission_number = records->first_mission_number,
        .max_finished_kept = max_finished_kept,
        .reserve_number = [this](int n) { return recorder->ReserveNumber(n); }});
    manager = &local->manager;
    recorder->set_manager(manager);
    service = std::make_unique<MissionService>(manager, archived, dir);
    server = std::move(*rpc::RpcServer::Start(
        {.name = "mission", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {service.get()},
        nullptr));
    stub = v1::MissionService::NewStub(
        grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials()));
  }
  ~Stack() {
    server.reset();
    service.reset();
    local.reset();
  }
  // A short nearest-planner mission on dungeon `seed`, over gRPC, run to its end; its id.
  std::string RunShort(int seed, int max_moves) {
    v1::StartMissionRequest req;
    req.mutable_world()->set_generator_seed(seed);
    req.set_planner("nearest");
    req.mutable_limits()->set_max_moves(max_moves);
    v1::StartMissionReply reply;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    EXPECT_TRUE(stub->StartMission(&ctx, req, &reply).ok());
    EXPECT_TRUE(manager->WaitUntilEnded(reply.mission_id(), 60000));
    return reply.mission_id();
  }
  std::vector<v1::MissionReport> archived;
  std::shared_ptr<ReportRecorder> recorder;
  std::unique_ptr<test_support::LocalStack> local;
  MissionManager* manager = nullptr;
  std::unique_ptr<MissionService> service;
  std::unique_ptr<rpc::RpcServer> server;
  std::unique_ptr<v1::MissionService::Stub> stub;
};

// A test's own state_dir: emptied when made, removed when the test is done — after the stacks
// declared later are gone (a mission's final record may still be written until then).
struct ScratchDir {
  explicit ScratchDir(std::string p) : path(std::move(p)) {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  const std::string path;
};

std::unique_ptr<grpc::ClientContext> Ctx() {
  auto c = std::make_unique<grpc::ClientContext>();
  c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return c;
}

TEST(MissionArchiveTest, AMissionNoLongerKeptInMemoryIsServedFromItsRecord) {
  const ScratchDir scratch(::testing::TempDir() + "/helm_archive_kept_" + std::to_string(getpid()));
  const std::string& dir = scratch.path;
  Stack a(dir, /*max_finished_kept=*/1);
  std::vector<std::string> ids;
  for (int seed = 2; seed < 6; ++seed) ids.push_back(a.RunShort(seed, 4));
  // A mission is forgotten at a later start or end, once its thread has left (after it kept its
  // record): one more short mission makes sure the first four are counted.
  for (int more = 0; more < 20 && !a.manager->Forgotten(ids[0]); ++more) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    a.RunShort(9, 1);
  }
  ASSERT_TRUE(a.manager->Forgotten(ids[0]));
  v1::MissionRef ref;
  ref.set_mission_id(ids[0]);
  v1::MissionReport report;
  ASSERT_TRUE(a.stub->GetReport(Ctx().get(), ref, &report).ok());  // from state_dir
  EXPECT_EQ(report.status().mission_id(), ids[0]);
  EXPECT_EQ(report.status().step(), 4);
  EXPECT_EQ(report.png().substr(1, 3), "PNG");
  v1::MissionStatus status;
  ASSERT_TRUE(a.stub->GetMission(Ctx().get(), ref, &status).ok());  // the summary in memory
  EXPECT_EQ(status.step(), 4);
  EXPECT_EQ(a.stub->Stop(Ctx().get(), ref, &status).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  auto ctx = Ctx();
  auto reader = a.stub->WatchMission(ctx.get(), ref);
  v1::MissionEvent ev;
  EXPECT_FALSE(reader->Read(&ev));
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::FAILED_PRECONDITION);
}

TEST(MissionArchiveTest, RecordsBeyondMaxRecordsAreDeletedOldestFirst) {
  const ScratchDir scratch(::testing::TempDir() + "/helm_archive_prune_" +
                           std::to_string(getpid()));
  const std::string& dir = scratch.path;
  {
    Stack a(dir, 200, /*max_records=*/2);
    for (int seed = 2; seed < 6; ++seed) a.RunShort(seed, 2);
  }  // the last final record (and its pruning) is written before the manager is gone
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    files.push_back(e.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files,
            (std::vector<std::string>{"m-0003.report.pb", "m-0004.report.pb", "next_mission"}));
  {
    Stack b(dir);  // the numbering goes on from the newest kept
    EXPECT_EQ(b.RunShort(2, 1), "m-0005");
  }
  EXPECT_FALSE(OpenMissionRecords(dir, 0).ok());  // 0 would lose the numbering
  // Pruned while the service runs: their summaries go with them (ListMissions listed them and
  // GetReport found no record until a restart).
  const ScratchDir scratch2(dir + "_summaries");
  Stack c(scratch2.path, /*max_finished_kept=*/1, /*max_records=*/2);
  std::vector<std::string> ids;
  for (int seed = 2; seed < 7; ++seed) ids.push_back(c.RunShort(seed, 2));
  // A mission is forgotten at a later start or end, once its thread has left (its final record,
  // and the pruning, come after WaitUntilEnded): on a loaded machine that may take missions more.
  std::vector<std::string> listed;
  for (int more = 0; more < 50; ++more) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last final record
    v1::ListMissionsReply all;
    ASSERT_TRUE(c.stub->ListMissions(Ctx().get(), {}, &all).ok());
    listed.clear();
    for (const auto& st : all.missions()) listed.push_back(st.mission_id());
    if (listed.size() <= 2) break;
    ids.push_back(c.RunShort(7, 1));
  }
  EXPECT_EQ(listed, (std::vector<std::string>{ids[ids.size() - 2], ids.back()}));
  v1::MissionRef ref;
  ref.set_mission_id("m-0001");
  v1::MissionStatus st;
  EXPECT_EQ(c.stub->GetMission(Ctx().get(), ref, &st).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST(MissionArchiveTest, FinishedMissionsSurviveARestart) {
  const ScratchDir scratch(::testing::TempDir() + "/helm_archive_" + std::to_string(getpid()));
  const std::string& dir = scratch.path;
  std::string id;
  v1::MissionReport before;
  {
    Stack a(dir);
    v1::StartMissionRequest req;
    req.mutable_world()->set_generator_seed(4);
    req.set_planner("greedy");
    v1::StartMissionReply reply;
    ASSERT_TRUE(a.stub->StartMission(Ctx().get(), req, &reply).ok());
    id = reply.mission_id();
    ASSERT_TRUE(a.manager->WaitUntilEnded(id, 60000));
    v1::MissionRef ref;
    ref.set_mission_id(id);
    ASSERT_TRUE(a.stub->GetReport(Ctx().get(), ref, &before).ok());
  }
  ASSERT_TRUE(std::filesystem::exists(dir + "/" + id + ".report.pb"));
  Stack b(dir);  // a new process, as far as the mission service is concerned
  v1::MissionRef ref;
  ref.set_mission_id(id);
  v1::MissionStatus st;
  grpc::Status got = b.stub->GetMission(Ctx().get(), ref, &st);
  ASSERT_TRUE(got.ok()) << got.error_code() << " " << got.error_message();
  EXPECT_EQ(st.state(), v1::MISSION_STATE_SUCCEEDED);
  EXPECT_EQ(st.step(), before.status().step());
  v1::MissionReport after;
  ASSERT_TRUE(b.stub->GetReport(Ctx().get(), ref, &after).ok());
  EXPECT_EQ(after.png(), before.png());
  EXPECT_EQ(after.trajectory_size(), before.trajectory_size());
  v1::ListMissionsReply list;
  ASSERT_TRUE(b.stub->ListMissions(Ctx().get(), {}, &list).ok());
  ASSERT_EQ(list.missions_size(), 1);
  grpc::Status s = b.stub->Stop(Ctx().get(), ref, &st);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("restarted"), std::string::npos) << s.error_message();
  v1::SetPreferenceRequest pref;
  pref.set_mission_id(id);
  pref.set_text("x");
  v1::SetPreferenceReply pr;
  EXPECT_EQ(b.stub->SetPreference(Ctx().get(), pref, &pr).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  v1::StartMissionRequest req;
  req.mutable_world()->set_generator_seed(5);
  req.set_planner("nearest");
  v1::StartMissionReply reply;
  ASSERT_TRUE(b.stub->StartMission(Ctx().get(), req, &reply).ok());
  EXPECT_EQ(MissionNumber(reply.mission_id()), MissionNumber(id) + 1);
  b.manager->WaitUntilEnded(reply.mission_id(), 60000);
}

TEST(MissionArchiveTest, AMissionTheServiceDidNotSeeToItsEndIsKeptAndItsIdNotReused) {
  const ScratchDir scratch(::testing::TempDir() + "/helm_archive_run_" + std::to_string(getpid()));
  const std::string& dir = scratch.path;
  const ScratchDir crashed_scratch(dir + "_crashed");
  const std::string& crashed = crashed_scratch.path;
  std::filesystem::create_directories(crashed);
  std::string id;
  {
    Stack a(dir);
    v1::StartMissionRequest req;
    req.mutable_world()->set_generator_seed(4);
    req.set_planner("greedy");
    req.mutable_limits()->set_step_interval_ms(20);
    v1::StartMissionReply reply;
    ASSERT_TRUE(a.stub->StartMission(Ctx().get(), req, &reply).ok());
    id = reply.mission_id();
    const std::string record = dir + "/" + id + ".report.pb";
    // Progress records while it runs: at the start and every ReportRecorder::kProgressSteps.
    v1::MissionReport progress;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(record, std::ios::binary);
      if (in && progress.ParseFromIstream(&in) &&
          progress.status().step() >= ReportRecorder::kProgressSteps) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ(progress.status().state(), v1::MISSION_STATE_RUNNING);
    EXPECT_EQ(progress.status().step() % ReportRecorder::kProgressSteps, 0);
    EXPECT_TRUE(progress.png().empty()) << "progress records carry the figures only";
    // What a crash (SIGKILL) would leave behind: the last progress record.
    std::filesystem::copy_file(record, crashed + "/" + id + ".report.pb");
    // A stop (SIGTERM): the service stops the mission and keeps its whole report.
  }
  {
    Stack b(dir);
    ASSERT_EQ(b.archived.size(), 1u);
    EXPECT_EQ(b.archived[0].status().state(), v1::MISSION_STATE_STOPPED);
    EXPECT_FALSE(b.archived[0].png().empty());
  }
  absl::StatusOr<MissionArchive> c = MissionArchive::Open(crashed);
  ASSERT_TRUE(c.ok());
  std::vector<v1::MissionReport> records = c->LoadAll();
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(MarkInterrupted(*c, &records), 1);
  EXPECT_EQ(records[0].status().state(), v1::MISSION_STATE_FAILED);
  EXPECT_NE(records[0].status().message().find("interrupted"), std::string::npos);
  EXPECT_NE(
      records[0].status().message().find(absl::StrCat("step ", ReportRecorder::kProgressSteps)),
      std::string::npos)
      << records[0].status().message();
  // Saved back: a second restart finds it marked, and nothing more to mark.
  records = c->LoadAll();
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].status().state(), v1::MISSION_STATE_FAILED);
  EXPECT_EQ(MarkInterrupted(*c, &records), 0);
  // The restarted service serves it and numbers the next mission after it.
  Stack d(crashed);
  v1::MissionRef ref;
  ref.set_mission_id(id);
  v1::MissionStatus st;
  ASSERT_TRUE(d.stub->GetMission(Ctx().get(), ref, &st).ok());
  EXPECT_EQ(st.state(), v1::MISSION_STATE_FAILED);
  v1::StartMissionRequest req;
  req.mutable_world()->set_generator_seed(5);
  req.set_planner("nearest");
  v1::StartMissionReply reply;
  ASSERT_TRUE(d.stub->StartMission(Ctx().get(), req, &reply).ok());
  EXPECT_EQ(MissionNumber(reply.mission_id()), MissionNumber(id) + 1);
  d.manager->WaitUntilEnded(reply.mission_id(), 60000);
}

TEST(MissionArchiveTest, UnreadableRecordsAreSkippedAndNamed) {
  const ScratchDir scratch(::testing::TempDir() + "/helm_archive_bad_" + std::to_string(getpid()));
  const std::string& dir = scratch.path;
  absl::StatusOr<MissionArchive> a = MissionArchive::Open(dir);
  ASSERT_TRUE(a.ok());
  { std::ofstream(dir + "/m-0007.report.pb") << "not a protobuf"; }
  std::vector<std::string> skipped;
  int highest = 0;
  EXPECT_TRUE(a->LoadAll(&skipped, &highest).empty());
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_NE(skipped[0].find("m-0007.report.pb: not a mission record"), std::string::npos)
      << skipped[0];
  EXPECT_EQ(highest, 7);  // its number is taken, read or not
  EXPECT_EQ(MissionArchive::Open("/proc/no/such/dir").status().code(),
            absl::StatusCode::kUnavailable);
  EXPECT_EQ(MissionNumber("m-0042"), 42);
  EXPECT_EQ(MissionNumber("x-1"), 0);
}

// No id is handed out twice: the number is kept before the id is given (a kill before the first
// record reused it), a record that cannot be read keeps its number (the next mission got it and
// overwrote the file), and a record holding another mission than its name says is skipped.
TEST(MissionArchiveTest, NoIdIsHandedOutTwiceWhateverTheFolderHolds) {
  const ScratchDir scratch(::testing::TempDir() + "/helm_archive_ids_" + std::to_string(getpid()));
  const std::string& dir = scratch.path;
  std::string first;
  {
    Stack a(dir);
    first = a.RunShort(3, 4);
  }
  EXPECT_EQ(first, "m-0001");
  // A copy of m-0001's record under the name m-0005 (it holds m-0001), a cut-short m-0009.
  std::filesystem::copy_file(dir + "/m-0001.report.pb", dir + "/m-0005.report.pb");
  { std::ofstream(dir + "/m-0009.report.pb") << "\x0a\x05"; }
  {
    absl::StatusOr<MissionRecords> r = OpenMissionRecords(dir);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->archived.size(), 1u);  // m-0001 only
    EXPECT_EQ(r->first_mission_number, 10);
  }
  // What a kill right after StartMission leaves: the number kept, no record yet.
  {
    Stack b(dir);
    v1::StartMissionRequest req;
    req.mutable_world()->set_generator_seed(5);
    req.set_planner("nearest");
    v1::StartMissionReply reply;
    ASSERT_TRUE(b.stub->StartMission(Ctx().get(), req, &reply).ok());
    EXPECT_EQ(reply.mission_id(), "m-0010");
    b.manager->WaitUntilEnded(reply.mission_id(), 60000);
  }
  std::filesystem::remove(dir + "/m-0010.report.pb");
  absl::StatusOr<MissionRecords> r = OpenMissionRecords(dir);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->first_mission_number, 11);
  // A record not to be overwritten: m-0009's bytes are as they were.
  std::ifstream in(dir + "/m-0009.report.pb", std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "\x0a\x05");
}

// A disk that is full: a record's write fails and leaves the one before it (a full disk made
// them empty files), with no temporary file; a folder that does not take the numbering keeps the
// service from starting (it would hand out ids it cannot keep). (/dev/full and a folder in the
// way fail for root too.)
TEST(MissionArchiveTest, AFailedWriteKeepsTheRecordAndAnUnwritableFolderIsRefused) {
  const ScratchDir scratch(::testing::TempDir() + "/helm_archive_full_" + std::to_string(getpid()));
  const std::string& dir = scratch.path;
  absl::StatusOr<MissionArchive> a = MissionArchive::Open(dir);
  ASSERT_TRUE(a.ok());
  v1::MissionReport rec;
  rec.mutable_status()->set_mission_id("m-0002");
  rec.mutable_status()->set_step(7);
  ASSERT_TRUE(a->Save(rec).ok());
  std::filesystem::create_symlink("/dev/full", dir + "/m-0002.report.pb.tmp");
  rec.mutable_status()->set_step(8);
  const absl::Status s = a->Save(rec);
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(s.message().find("No space left on device"), std::string::npos) << s;
  EXPECT_FALSE(
      std::filesystem::exists(std::filesystem::symlink_status(dir + "/m-0002.report.pb.tmp")));
  absl::StatusOr<v1::MissionReport> kept = MissionArchive::Load(dir, "m-0002");
  ASSERT_TRUE(kept.ok()) << kept.status();
  EXPECT_EQ(kept->status().step(), 7);

  // A full disk at the start: the records are served, and no mission starts until there is room.
  std::filesystem::create_symlink("/dev/full", dir + "/next_mission.tmp");
  {
    Stack full(dir);
    EXPECT_EQ(full.archived.size(), 1u);
    // (Each failed write removes its temporary file: the disk stays full.)
    std::filesystem::create_symlink("/dev/full", dir + "/next_mission.tmp");
    v1::StartMissionRequest req;
    req.mutable_world()->set_generator_seed(5);
    req.set_planner("nearest");
    v1::StartMissionReply reply;
    const grpc::Status refused = full.stub->StartMission(Ctx().get(), req, &reply);
    EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE);
    EXPECT_NE(refused.error_message().find("No space left on device"), std::string::npos)
        << refused.error_message();
  }
  std::filesystem::remove(dir + "/next_mission.tmp");
  // Anything else that keeps the folder from being written keeps the service from starting.
  std::filesystem::create_directory(dir + "/next_mission.tmp");
  absl::StatusOr<MissionRecords> r = OpenMissionRecords(dir);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("state_dir"), std::string::npos) << r.status();
}

}  // namespace
}  // namespace helm
