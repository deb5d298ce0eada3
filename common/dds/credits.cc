#include "common/dds/credits.h"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

namespace ssc::dds {
namespace {

// More actor processes than one experiment can have (transport.max_participants is <= 119 per
// host): a longer list is not from our learner.
constexpr uint32_t kMaxCreditEntries = 1 << 16;

}  // namespace

// ---------------------------------------------------------------------------------------------
// CreditLedger

bool CreditLedger::OnReceived(uint32_t actor_id, uint64_t run_id, uint64_t sequence, int env_index, double now) {
  auto [it, inserted] = runs_.try_emplace(actor_id);
  Run& r = it->second;
  const bool new_run = inserted || r.run_id != run_id;
  if (new_run) {
    // A new actor, or a restarted one (new run id): its old run's credits go with it.
    r = Run{.run_id = run_id, .received = sequence, .limit = sequence, .round = budget_.default_round};
  }
  if (sequence > r.received && !new_run) gaps_ += static_cast<int64_t>(sequence - r.received);
  r.received = std::max(r.received, sequence + 1);
  r.round = std::max(r.round, env_index + 1);
  // A round's unrolls are consecutive sequences in env order, so this one's round ends at
  // sequence - env_index + round: the actor has written (or is writing) up to there.
  const uint64_t start = sequence >= static_cast<uint64_t>(env_index) ? sequence - static_cast<uint64_t>(env_index) : 0;
  r.written = std::max(r.written, start + static_cast<uint64_t>(r.round));
  r.last_seen_s = now;
  return new_run;
}

int64_t CreditLedger::budget() const {
  int round = budget_.default_round;
  for (const auto& [id, r] : runs_) round = std::max(round, r.round);
  return std::max<int64_t>(budget_.unrolls, round);
}

int64_t CreditLedger::circulating() const {
  int64_t n = 0;
  for (const auto& [id, r] : runs_) n += Circulating(r);
  return n;
}

bool CreditLedger::Allocate(double now) {
  bool changed = false;
  for (auto it = runs_.begin(); it != runs_.end();) {
    if (now - it->second.last_seen_s > budget_.expire_s) {
      it = runs_.erase(it);
      changed = true;
    } else {
      ++it;
    }
  }
  const int64_t budget = this->budget();
  int64_t total = circulating();
  // A grant is one whole round after the round in flight (`written`): granting from what was
  // received would leave an actor in mid-round a grant it cannot use, which starved it
  // (measured: one of two actors acted 1 round in 10 s).
  const auto granted = [](const Run& r) { return std::max(r.limit, r.written) + static_cast<uint64_t>(r.round); };
  while (true) {
    Run* best = nullptr;
    int64_t best_delta = 0;
    for (auto& [id, r] : runs_) {
      const uint64_t limit = granted(r);
      const int64_t c = limit > r.received ? int64_t(limit - r.received) : 0;
      const int64_t delta = c - Circulating(r);
      // It must fit the budget and the actor's own queue (transport.trajectory_queue: its
      // writer's history and the learner's per-actor reader queue, which must never overflow).
      if (total + delta > budget || c > std::max<int64_t>(budget_.per_actor, r.round)) continue;
      if (best == nullptr || Circulating(r) < Circulating(*best) ||
          (Circulating(r) == Circulating(*best) && r.last_grant_s < best->last_grant_s)) {
        best = &r;
        best_delta = delta;
      }
    }
    if (best == nullptr) break;
    best->limit = granted(*best);
    best->last_grant_s = now;
    total += best_delta;
    changed = true;
  }
  return changed;
}

void CreditLedger::Fill(Credits& msg, std::vector<ActorCredit>& storage) const {
  storage.clear();
  for (const auto& [id, r] : runs_) {
    storage.push_back(ActorCredit{.actor_id = id, .run_id = r.run_id, .received = r.received,
                                      .limit = std::max(r.limit, r.received)});
  }
  msg.actors._buffer = storage.data();
  msg.actors._length = static_cast<uint32_t>(storage.size());
  msg.actors._maximum = static_cast<uint32_t>(storage.size());
  msg.actors._release = false;
}

// ---------------------------------------------------------------------------------------------
// CreditGate

void CreditGate::FreeRound(uint64_t next, double now) {
  limit_ = std::max(limit_, next + static_cast<uint64_t>(round_));
  free_round_s_ = now;
  ++free_rounds_;
}

void CreditGate::OnCredits(const Credits& c, uint64_t next, double now) {
  last_message_s_ = now;
  if (!has_learner_ || c.learner_run_id != learner_run_id_) {
    // A new learner (first, or restarted): what was written before went to the old one. Start
    // over from here with one round that announces this actor.
    has_learner_ = true;
    learner_run_id_ = c.learner_run_id;
    limit_ = 0;
    received_ = next;  // nothing written before counts against the new learner's queue
    listed_ = false;
    ++learner_changes_;
    FreeRound(next, now);
  }
  learner_version_ = c.version;
  const ActorCredit* mine = nullptr;
  for (uint32_t i = 0; i < c.actors._length; ++i) {
    const ActorCredit& e = c.actors._buffer[i];
    if (e.actor_id == actor_id_ && e.run_id == run_id_) mine = &e;
  }
  if (mine != nullptr) {
    // Limits of one learner run only grow; the free round may reach beyond the first grant.
    limit_ = std::max(limit_, mine->limit);
    received_ = std::max(received_, mine->received);
    listed_ = true;
  } else if (listed_) {
    // The learner dropped this run (silent past its expiry): announce it again.
    listed_ = false;
    FreeRound(next, now);
  }
}

bool CreditGate::MayStartRound(uint64_t next) const {
  const uint64_t end = next + static_cast<uint64_t>(round_);
  // The writer keeps the last `depth` trajectories: never more than that ahead of what the
  // learner is known to have received, so none it still needs is overwritten.
  return has_learner_ && end <= limit_ && end <= received_ + static_cast<uint64_t>(depth_);
}

void CreditGate::Tick(uint64_t next, double now) {
  if (!has_learner_ || listed_ || MayStartRound(next)) return;
  const bool learner_alive = now - last_message_s_ <= retry_s_;
  if (learner_alive && now - free_round_s_ > retry_s_) {
    received_ = std::max(received_, next);  // the unlisted rounds never arrived
    FreeRound(next, now);
  }
}

// ---------------------------------------------------------------------------------------------
// CreditsValidator

std::string CreditsValidator::Check(const Credits& c) {
  if (c.schema != kSchemaVersion) return "wrong_schema";
  if (c.actors._length > kMaxCreditEntries || (c.actors._length > 0 && c.actors._buffer == nullptr)) return "bad_length";
  for (uint32_t i = 0; i < c.actors._length; ++i) {
    if (c.actors._buffer[i].limit < c.actors._buffer[i].received) return "bad_value";
  }
  auto it = last_sequence_.find(c.learner_run_id);
  if (it != last_sequence_.end() && c.sequence <= it->second) return "old_sequence";
  return "";
}

bool CreditsValidator::Accept(const Credits& c) {
  const std::string reason = Check(c);
  if (reason.empty()) {
    last_sequence_[c.learner_run_id] = c.sequence;
    return true;
  }
  if (rejects_) {
    rejects_->Count(kCreditsTopic, reason,
                    fmt::format("learner run {:016x} sequence {} with {} entries", c.learner_run_id, c.sequence,
                                c.actors._length));
  }
  return false;
}

}  // namespace ssc::dds
