// Finished missions kept on disk, so that a restart of the mission service loses nothing it
// reported: one file per mission (`<id>.report.pb`, a serialized helm.v1.MissionReport), written
// atomically (temporary file + rename). Part of the adapter layer (it stores the wire format).
#ifndef HELM_SERVICES_MISSION_MISSION_ARCHIVE_H_
#define HELM_SERVICES_MISSION_MISSION_ARCHIVE_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "helm/v1/mission.pb.h"
#include "services/mission/mission_manager.h"

namespace helm {

class MissionArchive {
 public:
  // Creates `dir` if needed. UNAVAILABLE naming the folder if it cannot be created.
  static absl::StatusOr<MissionArchive> Open(const std::string& dir);

  // UNAVAILABLE naming the file and the cause on a write error (RESOURCE_EXHAUSTED for a full
  // disk); the record before it stays.
  // `durable`: flushed to the disk (fsync) before it replaces the one before.
  absl::Status Save(const v1::MissionReport& report, bool durable = true) const;
  // The stored report of mission `id`: NOT_FOUND if there is none (or `id` is not of the form
  // m-NNNN), DATA_LOSS if it cannot be read.
  static absl::StatusOr<v1::MissionReport> Load(const std::string& dir, const std::string& id);
  // Every stored report; unreadable files, and files holding another mission than their name
  // says, are skipped ("<file>: <why>" in `skipped`). `highest` (if given) becomes at least the
  // highest mission number a record file is named with, read or not.
  std::vector<v1::MissionReport> LoadAll(std::vector<std::string>* skipped = nullptr,
                                         int* highest = nullptr) const;
  // The number the next mission gets, kept in the folder (`next_mission`) before an id is handed
  // out, so that no id is handed out twice, even after a kill; a lower number than one already
  // kept is not written. RESOURCE_EXHAUSTED for a full disk, else UNAVAILABLE, naming the cause.
  absl::Status SaveNextNumber(int next) const;
  // The number kept by SaveNextNumber; 0 when there is none, or (with `problem` set) when it
  // cannot be read.
  int SavedNextNumber(std::string* problem) const;
  // Deletes the oldest records (by mission number) beyond the `keep` newest, skipping those
  // `running` says are of running missions. Returns the ids of those it deleted.
  std::vector<std::string> Prune(int keep,
                                 const std::function<bool(const std::string& id)>& running) const;
  const std::string& dir() const { return dir_; }

 private:
  explicit MissionArchive(std::string dir) : dir_(std::move(dir)) {}
  std::string dir_;
  mutable int saved_next_ = 0;  // (guarded by SaveNextNumber's mutex)
};

class ReportRecorder;

// A mission service's records: what `state_dir` holds (interrupted missions marked, see
// MarkInterrupted; unreadable files skipped with a warning), the number the next mission gets,
// and the recorder that keeps new ones there (it records nothing when `state_dir` is empty).
struct MissionRecords {
  std::vector<v1::MissionReport> archived;
  int first_mission_number = 1;
  std::shared_ptr<ReportRecorder> recorder;
};
// `max_records` as for ReportRecorder (at least 1: the newest record keeps the numbering).
absl::StatusOr<MissionRecords> OpenMissionRecords(const std::string& state_dir,
                                                  int max_records = -1);

// The number in an id "m-0042" (42), or 0 if it has another form.
int MissionNumber(const std::string& mission_id);

// Records loaded from the archive whose mission had not ended (the service stopped or died while
// it ran: its last progress record): marked FAILED, saying so and at which step the record was
// kept, and saved back. Returns how many there were.
int MarkInterrupted(const MissionArchive& archive, std::vector<v1::MissionReport>* records);

// Keeps each mission's record in an archive: the figures when it starts, when its state or
// preference changes and every kProgressSteps steps (a mission the service did not see to its
// end is still known after a restart, and its id is never handed out again), and the whole
// report with its picture when it ends. Hook OnEvent into MissionManagerOptions::on_event, then
// set_manager once the manager exists. The manager must not outlive the recorder's use (release
// the recorder after the manager). Thread-safe.
class ReportRecorder {
 public:
  static constexpr int kProgressSteps = 10;
  // `max_records`: after each mission's final record, the oldest beyond this many are deleted
  // (-1: none is).
  explicit ReportRecorder(std::unique_ptr<MissionArchive> archive, int max_records = -1)
      : archive_(std::move(archive)), max_records_(max_records) {}
  void set_manager(MissionManager* manager) { manager_ = manager; }
  void OnEvent(const std::string& id, const MissionEvent& event) const;
  // Keeps `number` as handed out (MissionManagerOptions::reserve_number): UNAVAILABLE, saying no
  // mission was started, when the folder does not take it. OK without a folder.
  absl::Status ReserveNumber(int number) const;

 private:
  std::unique_ptr<MissionArchive> archive_;
  int max_records_;
  MissionManager* manager_ = nullptr;
};

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_MISSION_ARCHIVE_H_
