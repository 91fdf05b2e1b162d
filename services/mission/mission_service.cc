#include "services/mission/mission_service.h"

#include <filesystem>
#include <map>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/rpc/convert.h"
#include "common/rpc/status.h"
#include "common/rpc/unary.h"
#include "common/utf8.h"
#include "services/mission/mission_archive.h"
#include "services/preference/preference_proto.h"
#include "services/prompt/prompt_proto.h"
#include "services/simulation/simulation_core.h"

namespace helm {

using rpc::BlockingUnary;
using rpc::Unary;

namespace {

v1::MissionState ToProto(MissionState s) {
  switch (s) {
    case MissionState::kStarting:
      return v1::MISSION_STATE_STARTING;
    case MissionState::kRunning:
      return v1::MISSION_STATE_RUNNING;
    case MissionState::kPaused:
      return v1::MISSION_STATE_PAUSED;
    case MissionState::kDegraded:
      return v1::MISSION_STATE_DEGRADED;
    case MissionState::kSucceeded:
      return v1::MISSION_STATE_SUCCEEDED;
    case MissionState::kFailed:
      return v1::MISSION_STATE_FAILED;
    case MissionState::kStopped:
      return v1::MISSION_STATE_STOPPED;
  }
  return v1::MISSION_STATE_UNSPECIFIED;
}

void ToProto(const LlmExchange& x, v1::LlmExchange* out) {
  for (const ChatTurn& m : x.prompt.messages) ToProto(m, out->add_prompt());
  out->set_token_estimate(x.prompt.token_estimate);
  out->set_trimmed(x.prompt.trimmed);
  const DecideOutput& d = x.decision;
  out->set_raw_answer(d.raw_answer);
  out->set_reasoning(d.reasoning);
  *out->mutable_choice() = rpc::ToProto(d.choice);
  out->set_fallback(d.fallback);
  out->set_fallback_reason(d.fallback_reason);
  out->set_llm_calls(d.llm_calls);
  out->set_retries(d.retries);
  out->set_prompt_tokens(d.prompt_tokens);
  out->set_completion_tokens(d.completion_tokens);
  out->set_latency_ms(d.latency_ms);
  out->set_backend(d.backend);
}

void ToProto(const MissionDecision& d, v1::Decision* out) {
  *out->mutable_target() = rpc::ToProto(d.target);
  out->set_reasoning(d.reasoning);
  out->set_decision_ms(d.decision_ms);
  if (d.llm) ToProto(*d.llm, out->mutable_llm());
}

void ToProto(const MissionSnapshot& s, v1::MissionStatus* out) {
  out->set_mission_id(s.id);
  out->set_state(ToProto(s.state));
  out->set_world(s.world);
  out->set_planner(s.planner);
  out->set_preference(s.preference);
  out->set_step(s.step);
  *out->mutable_pose() = rpc::ToProto(s.pose);
  out->set_travel_distance_m(s.travel_distance);
  out->set_mission_time_s(s.mission_time_s);
  out->set_explored_ratio(s.explored_ratio);
  out->set_remaining_free_cells(s.remaining_free_cells);
  ToProto(s.last_decision, out->mutable_last_decision());
  out->set_message(s.message);
  out->set_max_moves(s.max_moves);
}

void ToProto(const PreferenceAck& a, v1::PreferenceChange* out) {
  out->set_text(a.text);
  out->set_understood(a.understood);
  out->set_applies_from_step(a.applies_from_step);
  out->set_source(a.source);
  if (a.structured) ToProto(*a.structured, out->mutable_structured());
  out->set_fallback(a.fallback);
  out->set_fallback_reason(a.fallback_reason);
}

v1::MissionEvent ToProto(const std::string& id, const MissionEvent& e) {
  v1::MissionEvent out;
  out.set_mission_id(id);
  switch (e.kind) {
    case MissionEvent::Kind::kStarted:
      out.set_kind(v1::MissionEvent::KIND_STARTED);
      break;
    case MissionEvent::Kind::kStep:
      out.set_kind(v1::MissionEvent::KIND_STEP);
      break;
    case MissionEvent::Kind::kPreferenceChanged:
      out.set_kind(v1::MissionEvent::KIND_PREFERENCE_CHANGED);
      break;
    case MissionEvent::Kind::kStateChanged:
      out.set_kind(v1::MissionEvent::KIND_STATE_CHANGED);
      break;
    case MissionEvent::Kind::kFinished:
      out.set_kind(v1::MissionEvent::KIND_FINISHED);
      break;
  }
  out.set_step(e.step);
  out.set_state(ToProto(e.state));
  *out.mutable_pose() = rpc::ToProto(e.pose);
  if (e.kind == MissionEvent::Kind::kStep) ToProto(e.decision, out.mutable_decision());
  out.set_travel_distance_m(e.travel_distance);
  out.set_explored_ratio(e.explored_ratio);
  out.set_message(e.message);
  if (e.preference) ToProto(*e.preference, out.mutable_preference());
  return out;
}

// Streams a mission's events: history first, then live ones as the mission adds them, one write
// in flight at a time; finishes when the mission has ended and everything was sent.
class WatchReactor final : public grpc::ServerWriteReactor<v1::MissionEvent> {
 public:
  WatchReactor(MissionManager* manager, std::string id) : manager_(manager), id_(std::move(id)) {
    absl::StatusOr<int> token = manager_->Subscribe(id_, [this] { Pump(); });
    if (!token.ok()) {
      finished_ = true;
      Finish(rpc::ToGrpcStatus(token.status()));
      return;
    }
    token_ = *token;
    Pump();
  }
  void OnWriteDone(bool ok) override {
    {
      std::lock_guard<std::mutex> l(mu_);
      writing_ = false;
      if (!ok && !finished_) {
        finished_ = true;
        Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the watcher went away"));
        return;
      }
    }
    Pump();
  }
  void OnCancel() override {
    std::lock_guard<std::mutex> l(mu_);
    if (!finished_ && !writing_) {
      finished_ = true;
      Finish(grpc::Status::CANCELLED);
    }
    cancelled_ = true;
  }
  void OnDone() override {
    if (token_ > 0) manager_->Unsubscribe(id_, token_);
    delete this;
  }

 private:
  void Pump() {
    std::lock_guard<std::mutex> l(mu_);
    if (writing_ || finished_) return;
    if (cancelled_) {
      finished_ = true;
      Finish(grpc::Status::CANCELLED);
      return;
    }
    bool ended = false;
    // One event at a time: copying all the rest for each write made a replay quadratic.
    absl::StatusOr<std::vector<MissionEvent>> events = manager_->Events(id_, next_, &ended, 1);
    if (!events.ok()) {
      finished_ = true;
      Finish(rpc::ToGrpcStatus(events.status()));
      return;
    }
    if (!events->empty()) {
      current_ = ToProto(id_, events->front());
      ++next_;
      writing_ = true;
      StartWrite(&current_);
      return;
    }
    if (ended) {
      finished_ = true;
      Finish(grpc::Status::OK);
    }
  }

  MissionManager* manager_;
  std::string id_;
  int token_ = 0;
  std::mutex mu_;
  size_t next_ = 0;
  bool writing_ = false;
  bool finished_ = false;
  bool cancelled_ = false;
  v1::MissionEvent current_;
};

// A stream that ends at once with `status`.
class RefusedWatch final : public grpc::ServerWriteReactor<v1::MissionEvent> {
 public:
  explicit RefusedWatch(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

void ToProto(const MissionReport& r, v1::MissionReport* resp) {
  ToProto(r.status, resp->mutable_status());
  for (const Point2& p : r.trajectory) *resp->add_trajectory() = rpc::ToProto(p);
  resp->set_coverage_done_distance_m(r.coverage_done_distance.value_or(0.0));
  resp->set_coverage_done_step(r.coverage_done_step);
  resp->set_decision_ms_p50(r.decision_ms_p50);
  resp->set_decision_ms_p99(r.decision_ms_p99);
  resp->set_png(r.png);
  for (const auto& [step, exchange] : r.llm_steps) {
    v1::LlmStepRecord* rec = resp->add_llm_steps();
    rec->set_step(step);
    ToProto(*exchange, rec->mutable_exchange());
  }
  resp->set_llm_calls(r.llm_calls);
  resp->set_llm_fallbacks(r.llm_fallbacks);
}

MissionService::MissionService(MissionManager* manager, std::vector<v1::MissionReport> archived,
                               std::string state_dir)
    : manager_(manager), state_dir_(std::move(state_dir)) {
  for (v1::MissionReport& r : archived) {
    const std::string id = r.status().mission_id();
    v1::MissionStatus& status = archived_[id] = std::move(*r.mutable_status());
    status.mutable_last_decision()->clear_llm();
  }
}

const v1::MissionStatus* MissionService::Archived(const std::string& id) const {
  auto it = archived_.find(id);
  if (it == archived_.end()) return nullptr;
  // Its record deleted since the start (beyond max_records): gone, as on disk.
  std::error_code ec;
  if (!state_dir_.empty() &&
      !std::filesystem::exists(std::filesystem::path(state_dir_) / (id + ".report.pb"), ec)) {
    return nullptr;
  }
  return &it->second;
}

absl::Status MissionService::ArchivedRefusal(const std::string& id) const {
  return absl::FailedPreconditionError(
      absl::StrCat("mission '", id,
                   "' ended before the mission service restarted; GetMission and GetReport "
                   "have its record"));
}

grpc::ServerUnaryReactor* MissionService::StartMission(grpc::CallbackServerContext* ctx,
                                                       const v1::StartMissionRequest* req,
                                                       v1::StartMissionReply* resp) {
  // On the blocking pool: a compiled mission's preference may wait for a model.
  return BlockingUnary(ctx, "StartMission", &blocking_, [this, ctx, req, resp]() -> absl::Status {
    MissionSpec spec;
    switch (req->world().source_case()) {
      case v1::WorldSource::kMapPath:
        if (req->world().map_path().empty()) {
          return absl::InvalidArgumentError("world.map_path: must not be empty");
        }
        if (absl::Status s = CheckMapPath(req->world().map_path()); !s.ok()) return s;
        spec.world.map_path = req->world().map_path();
        break;
      case v1::WorldSource::kGeneratorSeed:
        spec.world.seed = req->world().generator_seed();
        break;
      default:
        return absl::InvalidArgumentError("world: set map_path or generator_seed");
    }
    if (!v1::MotionMode_IsValid(req->motion())) {
      return absl::InvalidArgumentError("motion: unknown motion mode");
    }
    if (req->limits().max_moves() < 0) {
      return absl::InvalidArgumentError("limits.max_moves: must not be negative");
    }
    if (req->limits().done_remaining_cells() < 0) {
      return absl::InvalidArgumentError("limits.done_remaining_cells: must not be negative");
    }
    spec.step_interval_ms = req->limits().step_interval_ms();
    spec.planner = req->planner().empty() ? "tare_local" : req->planner();
    spec.preference = req->preference();
    if (req->limits().max_moves() > 0) spec.max_moves = req->limits().max_moves();
    if (req->limits().done_remaining_cells() > 0) {
      spec.done_remaining_cells = req->limits().done_remaining_cells();
    }
    spec.seed = req->seed() == 0 ? 1 : req->seed();
    spec.motion = req->motion() == v1::MOTION_MODE_CONTINUOUS ? MotionMode::kContinuous
                                                              : MotionMode::kGraphJump;
    spec.mapping_backend = req->mapping_backend().empty() ? "grid" : req->mapping_backend();
    absl::StatusOr<std::string> id = manager_->Start(spec, [ctx] { return ctx->IsCancelled(); });
    if (!id.ok()) return id.status();
    resp->set_mission_id(*id);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* MissionService::SetPreference(grpc::CallbackServerContext* ctx,
                                                        const v1::SetPreferenceRequest* req,
                                                        v1::SetPreferenceReply* resp) {
  return BlockingUnary(ctx, "SetPreference", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<PreferenceAck> ack = manager_->SetPreference(req->mission_id(), req->text());
    if (!ack.ok() && ack.status().code() == absl::StatusCode::kNotFound &&
        Archived(req->mission_id())) {
      return ArchivedRefusal(req->mission_id());
    }
    if (!ack.ok()) return ack.status();
    resp->set_understood(ack->understood);
    resp->set_applies_from_step(ack->applies_from_step);
    resp->set_source(ack->source);
    if (ack->structured) ToProto(*ack->structured, resp->mutable_structured());
    resp->set_fallback(ack->fallback);
    resp->set_fallback_reason(ack->fallback_reason);
    return absl::OkStatus();
  });
}

// Pause, Resume, Stop and GetMission: a manager call that answers a status. Archived missions
// (ended before a restart) answer GetMission from their record and refuse the others.
grpc::ServerUnaryReactor* MissionService::StatusCall(
    grpc::CallbackServerContext* ctx, const char* name, const v1::MissionRef* req,
    v1::MissionStatus* resp, bool read_only,
    const std::function<absl::StatusOr<MissionSnapshot>(const std::string&)>& call) {
  return Unary(ctx, name, [&]() -> absl::Status {
    absl::StatusOr<MissionSnapshot> s = call(req->mission_id());
    if (!s.ok() && s.status().code() == absl::StatusCode::kNotFound) {
      if (const v1::MissionStatus* a = Archived(req->mission_id())) {
        if (!read_only) return ArchivedRefusal(req->mission_id());
        *resp = *a;
        return absl::OkStatus();
      }
    }
    if (!s.ok()) return s.status();
    ToProto(*s, resp);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* MissionService::Pause(grpc::CallbackServerContext* ctx,
                                                const v1::MissionRef* req,
                                                v1::MissionStatus* resp) {
  return StatusCall(ctx, "Pause", req, resp, false,
                    [this](const std::string& id) { return manager_->Pause(id); });
}
grpc::ServerUnaryReactor* MissionService::Resume(grpc::CallbackServerContext* ctx,
                                                 const v1::MissionRef* req,
                                                 v1::MissionStatus* resp) {
  return StatusCall(ctx, "Resume", req, resp, false,
                    [this](const std::string& id) { return manager_->Resume(id); });
}
grpc::ServerUnaryReactor* MissionService::Stop(grpc::CallbackServerContext* ctx,
                                               const v1::MissionRef* req, v1::MissionStatus* resp) {
  return StatusCall(ctx, "Stop", req, resp, false,
                    [this](const std::string& id) { return manager_->Stop(id); });
}
grpc::ServerUnaryReactor* MissionService::GetMission(grpc::CallbackServerContext* ctx,
                                                     const v1::MissionRef* req,
                                                     v1::MissionStatus* resp) {
  return StatusCall(ctx, "GetMission", req, resp, true,
                    [this](const std::string& id) { return manager_->Get(id); });
}

grpc::ServerUnaryReactor* MissionService::ListMissions(grpc::CallbackServerContext* ctx,
                                                       const v1::ListMissionsRequest* req,
                                                       v1::ListMissionsReply* resp) {
  return Unary(ctx, "ListMissions", [&]() -> absl::Status {
    constexpr int kDefaultPage = 500, kMaxPage = 1000;
    if (req->page_size() < 0 || req->page_size() > kMaxPage) {
      return absl::InvalidArgumentError(absl::StrCat("page_size: must be in 0..", kMaxPage, " (0: ",
                                                     kDefaultPage, "); got ", req->page_size()));
    }
    const size_t page = req->page_size() == 0 ? kDefaultPage : req->page_size();
    // The token is the last id of the previous page ("m-0042"): the page starts after it.
    int after = 0;
    if (!req->page_token().empty()) {
      after = MissionNumber(req->page_token());
      // (Exactly as given: "m-5", "m-+5" and "m- 5" read as 5 too.)
      if (after <= 0 || absl::StrFormat("m-%04d", after) != req->page_token()) {
        return absl::InvalidArgumentError(
            absl::StrCat("page_token: '", Utf8Prefix(req->page_token(), 40),
                         "' is not a token this service gave (pass next_page_token as it came)"));
      }
    }
    // By number: the archived ones and those in memory (in memory wins: it is newer).
    std::map<int, v1::MissionStatus> by_number;
    for (const auto& [id, status] : archived_) {
      if (MissionNumber(id) > after && Archived(id)) by_number[MissionNumber(id)] = status;
    }
    for (const MissionSnapshot& s : manager_->List()) {
      if (MissionNumber(s.id) > after) ToProto(s, &by_number[MissionNumber(s.id)]);
    }
    for (auto it = by_number.begin(); it != by_number.end(); ++it) {
      if (static_cast<size_t>(resp->missions_size()) == page) {
        resp->set_next_page_token(resp->missions(resp->missions_size() - 1).mission_id());
        break;
      }
      v1::MissionStatus* st = resp->add_missions();
      *st = std::move(it->second);
      st->mutable_last_decision()->clear_llm();  // the summary: prompts are kilobytes each
    }
    return absl::OkStatus();
  });
}

grpc::ServerWriteReactor<v1::MissionEvent>* MissionService::WatchMission(
    grpc::CallbackServerContext*, const v1::MissionRef* req) {
  if (Archived(req->mission_id()) && !manager_->Get(req->mission_id()).ok()) {
    return new RefusedWatch(rpc::ToGrpcStatus(ArchivedRefusal(req->mission_id())));
  }
  if (manager_->Forgotten(req->mission_id())) {
    return new RefusedWatch(rpc::ToGrpcStatus(absl::FailedPreconditionError(absl::StrCat(
        "mission '", req->mission_id(),
        "' ended long ago and its events are no longer kept; GetMission and GetReport have "
        "its summary (GetReport its whole record where the service keeps them: state_dir)"))));
  }
  return new WatchReactor(manager_, req->mission_id());
}

grpc::ServerUnaryReactor* MissionService::GetReport(grpc::CallbackServerContext* ctx,
                                                    const v1::MissionRef* req,
                                                    v1::MissionReport* resp) {
  // On the blocking pool: a report may wait for a mission that is winding up.
  return BlockingUnary(ctx, "GetReport", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<MissionReport> r = manager_->Report(req->mission_id());
    if (!r.ok() && r.status().code() == absl::StatusCode::kNotFound) {
      if (const v1::MissionStatus* a = Archived(req->mission_id()); a && state_dir_.empty()) {
        *resp->mutable_status() = *a;  // no folder to read the rest from
        return absl::OkStatus();
      }
      if (state_dir_.empty() && manager_->Forgotten(req->mission_id())) {
        // Forgotten beyond max_finished_kept with no folder: the summary is what is left (as
        // GetMission answers).
        absl::StatusOr<MissionSnapshot> summary = manager_->Get(req->mission_id());
        if (summary.ok()) {
          ToProto(*summary, resp->mutable_status());
          return absl::OkStatus();
        }
      }
      // Ended before the restart, or forgotten by the manager (beyond max_finished_kept): the
      // record on disk.
      if (!state_dir_.empty() &&
          (Archived(req->mission_id()) || manager_->Forgotten(req->mission_id()))) {
        absl::StatusOr<v1::MissionReport> kept =
            MissionArchive::Load(state_dir_, req->mission_id());
        if (kept.ok()) {
          *resp = std::move(*kept);
          return absl::OkStatus();
        }
        return kept.status();
      }
    }
    if (!r.ok()) return r.status();
    ToProto(*r, resp);
    return absl::OkStatus();
  });
}

}  // namespace helm
