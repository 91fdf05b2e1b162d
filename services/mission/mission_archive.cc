#include "services/mission/mission_archive.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/utf8.h"
#include "services/mission/mission_service.h"
#include "spdlog/spdlog.h"

namespace helm {
namespace fs = std::filesystem;

namespace {
constexpr char kSuffix[] = ".report.pb";
constexpr char kNumberingFile[] = "next_mission";

// `bytes` as the whole of `path`, or the file as it was: written to a temporary file, flushed to
// the disk (`durable`: fsync, before the rename) and renamed over it. Every step checked (a full
// disk fails at write or close, not at open), the temporary file removed on failure.
// RESOURCE_EXHAUSTED (a full disk) or UNAVAILABLE, naming the file and the cause.
absl::Status WriteFileAtomically(const fs::path& path, const std::string& bytes, bool durable) {
  const fs::path tmp = path.string() + ".tmp";
  auto failed = [&](const char* what, int err) {
    ::unlink(tmp.c_str());
    const std::string m =
        absl::StrCat("cannot write '", path.string(), "' (", what, "): ", std::strerror(err));
    // A full disk (or quota) is RESOURCE_EXHAUSTED: room may come back; the rest UNAVAILABLE.
    return err == ENOSPC || err == EDQUOT ? absl::ResourceExhaustedError(m)
                                          : absl::UnavailableError(m);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return failed("open", errno);
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      return failed("write", err);
    }
    done += static_cast<size_t>(n);
  }
  if (durable && ::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    return failed("fsync", err);
  }
  if (::close(fd) != 0) return failed("close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) return failed("rename", errno);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<MissionArchive> MissionArchive::Open(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    return absl::UnavailableError(
        absl::StrCat("cannot use '", dir, "' as the mission state folder: ", ec.message()));
  }
  return MissionArchive(dir);
}

absl::Status MissionArchive::Save(const v1::MissionReport& report, bool durable) const {
  const std::string id = report.status().mission_id();
  if (id.empty() || id.find('/') != std::string::npos || id.find("..") != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat("mission id '", id, "' is not a file name"));
  }
  std::string bytes;
  if (!report.SerializeToString(&bytes)) {
    return absl::InternalError(absl::StrCat("mission ", id, ": the report cannot be serialized"));
  }
  // (A failed write leaves the record before it in place: a full disk made them empty files.)
  return WriteFileAtomically(fs::path(dir_) / (id + kSuffix), bytes, durable);
}

absl::Status MissionArchive::SaveNextNumber(int next) const {
  static std::mutex mu;  // one writer at a time, the highest number last
  std::lock_guard<std::mutex> lock(mu);
  if (next <= saved_next_) return absl::OkStatus();
  absl::Status s =
      WriteFileAtomically(fs::path(dir_) / kNumberingFile, absl::StrCat(next, "\n"), true);
  if (s.ok()) saved_next_ = next;
  return s;
}

int MissionArchive::SavedNextNumber(std::string* problem) const {
  const fs::path path = fs::path(dir_) / kNumberingFile;
  std::ifstream in(path);
  if (!in) {
    if (fs::exists(path)) *problem = absl::StrCat("cannot read '", path.string(), "'");
    return 0;
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int n = 0;
  if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(text), &n) || n < 1) {
    *problem = absl::StrCat("'", path.string(), "' holds no mission number");
    return 0;
  }
  return n;
}

absl::StatusOr<v1::MissionReport> MissionArchive::Load(const std::string& dir,
                                                       const std::string& id) {
  // Only our own ids name a file: nothing else reaches the file system.
  if (MissionNumber(id) <= 0 ||
      absl::StrCat("m-", absl::StrFormat("%04d", MissionNumber(id))) != id) {
    return absl::NotFoundError(absl::StrCat("no record of mission '", Utf8Abbrev(id), "'"));
  }
  const fs::path path = fs::path(dir) / (id + kSuffix);
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("no record of mission '", id, "' in ", dir));
  v1::MissionReport r;
  if (!r.ParseFromIstream(&in) || r.status().mission_id() != id) {
    return absl::DataLossError(absl::StrCat("the record '", path.string(), "' cannot be read"));
  }
  return r;
}

std::vector<std::string> MissionArchive::Prune(
    int keep, const std::function<bool(const std::string&)>& running) const {
  std::vector<std::pair<int, fs::path>> records;
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!absl::EndsWith(name, kSuffix)) continue;
    const int n = MissionNumber(name.substr(0, name.size() - std::strlen(kSuffix)));
    if (n > 0) records.emplace_back(n, it->path());
  }
  std::vector<std::string> deleted;
  if (keep < 0 || records.size() <= static_cast<size_t>(keep)) return deleted;
  std::sort(records.begin(), records.end());
  for (size_t i = 0; i + keep < records.size(); ++i) {
    const std::string id = absl::StrFormat("m-%04d", records[i].first);
    if (running && running(id)) continue;
    if (fs::remove(records[i].second, ec)) deleted.push_back(id);
  }
  return deleted;
}

std::vector<v1::MissionReport> MissionArchive::LoadAll(std::vector<std::string>* skipped,
                                                       int* highest) const {
  std::vector<v1::MissionReport> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!absl::EndsWith(name, kSuffix)) continue;
    const std::string id = name.substr(0, name.size() - std::strlen(kSuffix));
    // The file's number is taken whether or not it can be read: a new mission never gets it (and
    // never overwrites a record a permission or a bad sector keeps from being read).
    if (highest) *highest = std::max(*highest, MissionNumber(id));
    auto skip = [&](const std::string& why) {
      if (skipped) skipped->push_back(absl::StrCat(it->path().string(), ": ", why));
    };
    std::ifstream in(it->path(), std::ios::binary);
    if (!in) {
      skip(std::strerror(errno));
      continue;
    }
    v1::MissionReport r;
    if (!r.ParseFromIstream(&in) || r.status().mission_id().empty()) {
      skip("not a mission record (cut short or overwritten?)");
      continue;
    }
    if (r.status().mission_id() != id) {
      skip(absl::StrCat("it holds mission '", Utf8Abbrev(r.status().mission_id()),
                        "', not the one its name says"));
      continue;
    }
    out.push_back(std::move(r));
  }
  return out;
}

void ReportRecorder::OnEvent(const std::string& id, const MissionEvent& e) const {
  if (!archive_ || manager_ == nullptr) return;
  using Kind = MissionEvent::Kind;
  const bool final = e.kind == Kind::kFinished;
  const bool progress = e.kind == Kind::kStarted || e.kind == Kind::kStateChanged ||
                        e.kind == Kind::kPreferenceChanged ||
                        (e.kind == Kind::kStep && e.step % kProgressSteps == 0);
  if (!final && !progress) return;
  absl::StatusOr<MissionReport> r = manager_->Report(id, /*picture=*/final);
  if (!r.ok()) {
    spdlog::warn("report of {} not archived: {}", id, r.status().ToString());
    return;
  }
  // A progress event delivered after the end: the final record (with its picture) is the one.
  if (!final && IsFinal(r->status.state)) return;
  v1::MissionReport proto;
  ToProto(*r, &proto);
  // A progress record is replaced soon and is not waited for (it is written on the mission's
  // thread, and on SetPreference's); the final one is flushed to the disk.
  if (absl::Status s = archive_->Save(proto, /*durable=*/final); !s.ok()) {
    spdlog::warn("mission {}: record not kept: {}", id, std::string(s.message()));
  }
  if (final && max_records_ >= 0) {
    const std::vector<std::string> deleted =
        archive_->Prune(max_records_, [this](const std::string& other) {
          absl::StatusOr<MissionSnapshot> s = manager_->Get(other);
          return s.ok() && !IsFinal(s->state);
        });
    if (!deleted.empty()) {
      // Their summaries go too (ListMissions listed them, GetReport found no record).
      manager_->ForgetSummaries(deleted);
      spdlog::info("deleted the {} oldest mission record(s) beyond max_records ({})",
                   deleted.size(), max_records_);
    }
  }
}

absl::Status ReportRecorder::ReserveNumber(int number) const {
  if (!archive_) return absl::OkStatus();
  absl::Status s = archive_->SaveNextNumber(number + 1);
  if (!s.ok()) {
    return absl::UnavailableError(absl::StrCat(
        "no mission was started: its number cannot be recorded in state_dir (", s.message(),
        "), and an id is never handed out twice; free space there or fix the folder"));
  }
  return s;
}

int MarkInterrupted(const MissionArchive& archive, std::vector<v1::MissionReport>* records) {
  int n = 0;
  for (v1::MissionReport& r : *records) {
    const v1::MissionState s = r.status().state();
    if (s == v1::MISSION_STATE_SUCCEEDED || s == v1::MISSION_STATE_FAILED ||
        s == v1::MISSION_STATE_STOPPED) {
      continue;
    }
    ++n;
    r.mutable_status()->set_state(v1::MISSION_STATE_FAILED);
    r.mutable_status()->set_message(absl::StrCat(
        "interrupted: the mission service stopped while the mission ran; this record was kept at "
        "step ",
        r.status().step(), " (start a new mission to explore the world again)"));
    if (absl::Status saved = archive.Save(r); !saved.ok()) spdlog::warn("{}", saved.ToString());
  }
  return n;
}

absl::StatusOr<MissionRecords> OpenMissionRecords(const std::string& state_dir, int max_records) {
  if (max_records == 0 || max_records < -1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_records: must be at least 1 (the newest record keeps the numbering) or -1 (keep "
        "all); got ",
        max_records));
  }
  MissionRecords out;
  std::unique_ptr<MissionArchive> archive;
  if (!state_dir.empty()) {
    absl::StatusOr<MissionArchive> a = MissionArchive::Open(state_dir);
    if (!a.ok()) return a.status();
    std::vector<std::string> skipped;
    int highest = 0;
    out.archived = a->LoadAll(&skipped, &highest);
    for (const std::string& f : skipped) {
      spdlog::warn("skipping unreadable mission record {} (left as it is)", f);
    }
    std::string problem;
    const int saved = a->SavedNextNumber(&problem);
    if (!problem.empty()) spdlog::warn("{}; numbering from the records", problem);
    out.first_mission_number = std::max({out.first_mission_number, highest + 1, saved});
    // Written now: the folder must take it (or the service would hand out ids it cannot keep).
    if (absl::Status s = a->SaveNextNumber(out.first_mission_number); !s.ok()) {
      if (s.code() != absl::StatusCode::kResourceExhausted) {
        return absl::UnavailableError(
            absl::StrCat("state_dir: ", s.message(), "; give a folder this service can write"));
      }
      // Full: the records are served, and no mission starts until there is room (each Start
      // tries again).
      spdlog::warn("state_dir: {}; no mission starts until there is room there",
                   std::string(s.message()));
    }
    const int interrupted = MarkInterrupted(*a, &out.archived);
    spdlog::info("{} missions restored from {} ({} interrupted while running)", out.archived.size(),
                 a->dir(), interrupted);
    archive = std::make_unique<MissionArchive>(std::move(*a));
  }
  out.recorder = std::make_shared<ReportRecorder>(std::move(archive), max_records);
  return out;
}

int MissionNumber(const std::string& id) {
  int n = 0;
  if (!absl::StartsWith(id, "m-") || !absl::SimpleAtoi(id.substr(2), &n)) return 0;
  return n;
}

}  // namespace helm
