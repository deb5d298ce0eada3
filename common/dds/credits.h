// Consumption credits: the solver learner's flow control of the trajectory topic.
//
// The learner publishes (topic ssc_credits) for every actor process (actor_id + run_id) it
// receives trajectories from the sequence after the highest one it received and a limit; an
// actor starts acting a round of unrolls (one per training environment, all published together)
// only when the whole round stays below its limit, and waits otherwise. The learner grants
// rounds so that the trajectories in circulation (granted, not yet received) stay within a
// budget of a few batches over all actors: the learner's queue, and with it the policy lag,
// no longer grows with the actor count, and actors beyond what the learner consumes wait
// (paused, without CPU) instead of filling queues. Before this, each actor waited for the
// acknowledgements of its last 2 rounds: mean lag 4.5 versions at 1 actor, 25.6 at 8.
//
//   CreditLedger (learner)  OnReceived per taken trajectory, Allocate grants rounds, Fill makes
//                           the message.
//   CreditGate (actor)      OnCredits per message, MayStartRound before acting a round.
//
// Restarts: a new learner run (learner_run_id) resets every actor's gate (it adopts the new
// learner and writes one round to announce itself); a new actor run replaces the old run of the
// same actor id in the ledger. An actor the learner does not list may write one round; if it
// stays unlisted while the learner keeps publishing (that round was lost, e.g. written before
// its writer matched the learner's reader) it writes another after retry_s.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/messages.h"
#include "common/dds/validate.h"

namespace ssc::dds {

struct CreditBudget {
  int64_t unrolls = 32;       // in circulation over all actors (learner.credit_batches x B)
  int64_t per_actor = 32;     // at most in flight from one actor (transport.trajectory_queue)
  int default_round = 8;      // an actor's round until its trajectories show it (actor.num_envs)
  double expire_s = 10.0;     // a run not heard from this long is dropped (its credits freed)
};

class CreditLedger {
 public:
  explicit CreditLedger(const CreditBudget& budget) : budget_(budget) {}

  // One trajectory taken from actor run (actor_id, run_id). A newer run of an actor id
  // replaces the older one. Returns true if the sample opened a new run.
  bool OnReceived(uint32_t actor_id, uint64_t run_id, uint64_t sequence, int env_index, double now);
  // Drops runs silent for expire_s, then grants rounds (to the run with the fewest in
  // circulation first, then the longest without a grant) while the budget allows. True if a
  // limit changed.
  bool Allocate(double now);
  // The message for every listed run (storage holds the entries the message points to).
  void Fill(Credits& msg, std::vector<ActorCredit>& storage) const;

  int64_t circulating() const;  // granted, not yet received, over all runs
  int runs() const { return static_cast<int>(runs_.size()); }
  int64_t gaps() const { return gaps_; }  // sequences skipped within a run (lost trajectories)
  // The budget in force: at least one batch ahead of the largest round, so one actor can always act.
  int64_t budget() const;

 private:
  struct Run {
    uint64_t run_id = 0;
    uint64_t received = 0;  // highest sequence received + 1
    uint64_t limit = 0;
    uint64_t written = 0;   // end of the round of the newest received trajectory
    int round = 0;
    double last_seen_s = 0.0;
    double last_grant_s = -1.0;
  };
  int64_t Circulating(const Run& r) const { return r.limit > r.received ? int64_t(r.limit - r.received) : 0; }

  CreditBudget budget_;
  std::map<uint32_t, Run> runs_;  // actor_id -> its newest run
  int64_t gaps_ = 0;
};

class CreditGate {
 public:
  // `round`: unrolls the actor writes per round (its training environments); `depth`: the
  // trajectory writer's history (transport.trajectory_queue), at least one round.
  CreditGate(uint32_t actor_id, uint64_t run_id, int round, int depth, double retry_s)
      : actor_id_(actor_id), run_id_(run_id), round_(round), depth_(depth), retry_s_(retry_s) {}

  // One credits message; `next` is the sequence the actor writes next.
  void OnCredits(const Credits& c, uint64_t next, double now);
  // While waiting: an actor still unlisted retry_s after its last free round, while the
  // learner keeps publishing, may write another.
  void Tick(uint64_t next, double now);
  bool MayStartRound(uint64_t next) const;

  bool has_learner() const { return has_learner_; }
  uint64_t learner_run_id() const { return learner_run_id_; }
  int64_t learner_version() const { return learner_version_; }
  uint64_t limit() const { return limit_; }
  uint64_t received() const { return received_; }
  bool listed() const { return listed_; }
  int64_t learner_changes() const { return learner_changes_; }
  int64_t free_rounds() const { return free_rounds_; }

 private:
  void FreeRound(uint64_t next, double now);

  uint32_t actor_id_;
  uint64_t run_id_;
  int round_;
  int depth_;
  double retry_s_;
  bool has_learner_ = false;
  uint64_t learner_run_id_ = 0;
  int64_t learner_version_ = -1;
  uint64_t limit_ = 0;
  uint64_t received_ = 0;  // what the learner last said it received from this run
  bool listed_ = false;
  double free_round_s_ = 0.0;   // when the last free round was given
  double last_message_s_ = 0.0;
  int64_t learner_changes_ = 0;
  int64_t free_rounds_ = 0;
};

// Drops credits of another schema, with more entries than any experiment runs, with a limit
// below what was received, or out of order within a learner run (reasons as in validate.h).
class CreditsValidator {
 public:
  explicit CreditsValidator(std::shared_ptr<RejectCounters> rejects) : rejects_(std::move(rejects)) {}
  std::string Check(const Credits& c);
  bool Accept(const Credits& c);

 private:
  std::shared_ptr<RejectCounters> rejects_;
  std::map<uint64_t, uint64_t> last_sequence_;  // learner_run_id -> sequence
};

}  // namespace ssc::dds
