// Consumption credits (credits.h): the learner's ledger grants whole rounds within the budget and
// each actor's queue, restarts of either side start over cleanly, an actor waits without a
// learner, and in a simulated run the circulation stays bounded at any actor count while every
// actor keeps its share.
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <vector>

#include "common/dds/credits.h"

namespace ssc::dds {
namespace {

CreditBudget Budget(int64_t unrolls, int64_t per_actor, int round) {
  return CreditBudget{.unrolls = unrolls, .per_actor = per_actor, .default_round = round, .expire_s = 10.0};
}

// The message the ledger would publish.
struct Message {
  Credits msg{};
  std::vector<ActorCredit> entries;
  Message(const CreditLedger& ledger, uint64_t learner_run, uint64_t seq) {
    msg.learner_run_id = learner_run;
    msg.sequence = seq;
    msg.schema = kSchemaVersion;
    ledger.Fill(msg, entries);
  }
};

const ActorCredit* Entry(const Message& m, uint32_t actor) {
  for (const ActorCredit& e : m.entries)
    if (e.actor_id == actor) return &e;
  return nullptr;
}

// Receives sequences [from, to) of one actor run whose rounds of `round` start at sequence 0.
void Receive(CreditLedger& l, uint32_t actor, uint64_t run, uint64_t from, uint64_t to, int round, double now) {
  for (uint64_t s = from; s < to; ++s) l.OnReceived(actor, run, s, static_cast<int>(s % round), now);
}

TEST(CreditLedger, GrantsWholeRoundsWithinTheBudget) {
  CreditLedger l(Budget(/*unrolls=*/32, /*per_actor=*/64, /*round=*/8));
  // Four actors announce themselves with their free round (8 unrolls each).
  for (uint32_t a = 0; a < 4; ++a) Receive(l, a, 100 + a, 0, 8, 8, 0.0);
  EXPECT_EQ(l.runs(), 4);
  EXPECT_EQ(l.circulating(), 0);
  EXPECT_TRUE(l.Allocate(0.0));
  EXPECT_EQ(l.circulating(), 32);  // 4 rounds of 8: one each, the fewest in circulation first
  const Message m(l, 1, 0);
  for (uint32_t a = 0; a < 4; ++a) {
    ASSERT_NE(Entry(m, a), nullptr);
    EXPECT_EQ(Entry(m, a)->received, 8u);
    EXPECT_EQ(Entry(m, a)->limit, 16u);
  }
  EXPECT_FALSE(l.Allocate(0.0));  // the budget is spent
  // Actor 2's round arrives: it is granted the next one, nobody else gets more.
  Receive(l, 2, 102, 8, 16, 8, 1.0);
  EXPECT_TRUE(l.Allocate(1.0));
  EXPECT_EQ(l.circulating(), 32);
  const Message m2(l, 1, 1);
  EXPECT_EQ(Entry(m2, 2)->limit, 24u);
  EXPECT_EQ(Entry(m2, 0)->limit, 16u);
  EXPECT_EQ(l.gaps(), 0);
}

TEST(CreditLedger, OneActorGetsTheWholeBudgetUpToItsQueue) {
  CreditLedger l(Budget(48, /*per_actor=*/32, 16));
  Receive(l, 0, 7, 0, 16, 16, 0.0);
  l.Allocate(0.0);
  // 48 would fit the budget, but the actor's writer keeps only 32: two rounds.
  EXPECT_EQ(l.circulating(), 32);
}

TEST(CreditLedger, BudgetIsAtLeastTheLargestRound) {
  CreditLedger l(Budget(/*unrolls=*/4, 64, 4));
  Receive(l, 0, 7, 0, 16, 16, 0.0);  // env indices 0..15: a round of 16
  EXPECT_EQ(l.budget(), 16);
  l.Allocate(0.0);
  EXPECT_EQ(l.circulating(), 16);
}

TEST(CreditLedger, ARestartedActorReplacesItsOldRunAndASilentOneExpires) {
  CreditLedger l(Budget(16, 64, 8));
  Receive(l, 0, 1, 0, 8, 8, 0.0);
  Receive(l, 1, 2, 0, 8, 8, 0.0);
  l.Allocate(0.0);
  EXPECT_EQ(l.circulating(), 16);
  // Actor 0 restarts (new run id, sequences from 0 again): its old grant is gone.
  EXPECT_TRUE(l.OnReceived(0, 3, 0, 0, 1.0));
  EXPECT_FALSE(l.OnReceived(0, 3, 1, 1, 1.0));
  EXPECT_EQ(l.runs(), 2);
  EXPECT_EQ(l.circulating(), 8);  // actor 1's round only
  EXPECT_EQ(l.gaps(), 0);
  // Actor 1 goes silent: after expire_s its credits go to actor 0.
  Receive(l, 0, 3, 2, 8, 8, 20.0);
  l.Allocate(20.0);
  EXPECT_EQ(l.runs(), 1);
  const Message m(l, 1, 0);
  EXPECT_EQ(Entry(m, 1), nullptr);
  EXPECT_EQ(Entry(m, 0)->limit, 24u);  // two rounds: the whole budget
}

TEST(CreditLedger, GrantsARoundAfterTheRoundInFlight) {
  CreditLedger l(Budget(32, 64, 8));
  Receive(l, 0, 1, 0, 11, 8, 0.0);  // all of round 0, 3 of round 1 (8..15, being received)
  l.Allocate(0.0);
  const Message m(l, 1, 0);
  // The grant lets the actor write round 2 (16..23) once round 1 is out: a limit counted from
  // what was received (11 + 8 = 19) would be a grant it cannot use.
  EXPECT_EQ(Entry(m, 0)->limit % 8, 0u);
  EXPECT_GE(Entry(m, 0)->limit, 24u);
}

TEST(CreditLedger, CountsLostSequences) {
  CreditLedger l(Budget(16, 64, 4));
  Receive(l, 0, 1, 0, 4, 4, 0.0);
  Receive(l, 0, 1, 6, 8, 4, 0.0);  // 4 and 5 never arrived
  EXPECT_EQ(l.gaps(), 2);
}

TEST(CreditGate, WaitsWithoutALearnerAndJoinsWithOneRound) {
  CreditGate g(/*actor_id=*/3, /*run_id=*/42, /*round=*/8, /*depth=*/32, /*retry_s=*/5.0);
  EXPECT_FALSE(g.MayStartRound(0));  // no learner: nothing is written into the void
  g.Tick(0, 100.0);
  EXPECT_FALSE(g.MayStartRound(0));
  CreditLedger l(Budget(32, 32, 8));
  g.OnCredits(Message(l, /*learner_run=*/9, 0).msg, 0, 0.0);
  EXPECT_TRUE(g.MayStartRound(0));   // the free round
  EXPECT_FALSE(g.MayStartRound(8));  // and only that until the learner lists this actor
  Receive(l, 3, 42, 0, 8, 8, 0.1);
  l.Allocate(0.1);
  g.OnCredits(Message(l, 9, 1).msg, 8, 0.1);
  EXPECT_TRUE(g.listed());
  EXPECT_TRUE(g.MayStartRound(8));
  EXPECT_TRUE(g.MayStartRound(32));
  EXPECT_FALSE(g.MayStartRound(40));  // limit 40 = received 8 + the budget of 32
}

TEST(CreditGate, NeverRunsAheadOfItsWriterHistory) {
  CreditGate g(0, 1, 8, /*depth=*/16, 5.0);
  Credits c{};
  c.learner_run_id = 9;
  ActorCredit e{.actor_id = 0, .run_id = 1, .received = 0, .limit = 1000};
  c.actors._buffer = &e;
  c.actors._length = 1;
  g.OnCredits(c, 0, 0.0);
  EXPECT_TRUE(g.MayStartRound(8));
  EXPECT_FALSE(g.MayStartRound(16));  // 24 > received 0 + depth 16, whatever the limit
}

TEST(CreditGate, ANewLearnerRunOrAnotherActorRunResets) {
  CreditGate g(0, /*run_id=*/1, 8, 64, 5.0);
  CreditLedger l1(Budget(64, 64, 8));
  g.OnCredits(Message(l1, 9, 0).msg, 0, 0.0);
  Receive(l1, 0, 1, 0, 8, 8, 0.0);
  l1.Allocate(0.0);
  g.OnCredits(Message(l1, 9, 1).msg, 8, 0.0);
  EXPECT_EQ(g.limit(), 72u);
  // The learner restarts (new learner run, knows nobody): the actor starts over at its next
  // sequence with one round, whatever the old learner granted.
  CreditLedger l2(Budget(64, 64, 8));
  g.OnCredits(Message(l2, 10, 0).msg, 40, 1.0);
  EXPECT_EQ(g.learner_run_id(), 10u);
  EXPECT_EQ(g.learner_changes(), 2);
  EXPECT_EQ(g.limit(), 48u);
  EXPECT_EQ(g.received(), 40u);
  // An entry of another run of this actor id (its previous process) is not this actor's.
  Receive(l2, 0, /*run_id=*/77, 0, 8, 8, 1.0);
  l2.Allocate(1.0);
  g.OnCredits(Message(l2, 10, 1).msg, 48, 1.0);
  EXPECT_FALSE(g.listed());
  EXPECT_FALSE(g.MayStartRound(48));
}

TEST(CreditGate, ResendsItsRoundOnlyWhileTheLearnerIsAlive) {
  CreditGate g(0, 1, 8, 64, /*retry_s=*/5.0);
  CreditLedger l(Budget(64, 64, 8));  // never receives anything: the round was lost
  g.OnCredits(Message(l, 9, 0).msg, 0, 0.0);
  EXPECT_FALSE(g.MayStartRound(8));
  g.OnCredits(Message(l, 9, 1).msg, 8, 4.0);
  g.Tick(8, 4.0);
  EXPECT_FALSE(g.MayStartRound(8));  // not yet retry_s
  g.OnCredits(Message(l, 9, 2).msg, 8, 6.0);
  g.Tick(8, 6.0);
  EXPECT_TRUE(g.MayStartRound(8));  // the learner still publishes: one more round
  EXPECT_EQ(g.free_rounds(), 2);
  // The learner goes silent: no more rounds into the void.
  g.Tick(16, 30.0);
  EXPECT_FALSE(g.MayStartRound(16));
}

TEST(CreditGate, ListedThenDroppedAnnouncesAgain) {
  CreditGate g(0, 1, 8, 64, 5.0);
  CreditLedger l(Budget(16, 64, 8));
  g.OnCredits(Message(l, 9, 0).msg, 0, 0.0);
  Receive(l, 0, 1, 0, 8, 8, 0.0);
  g.OnCredits(Message(l, 9, 1).msg, 8, 0.0);  // listed with limit 8 (nothing granted yet)
  EXPECT_TRUE(g.listed());
  EXPECT_FALSE(g.MayStartRound(8));
  l.Allocate(50.0);  // expired
  g.OnCredits(Message(l, 9, 2).msg, 8, 50.0);
  EXPECT_TRUE(g.MayStartRound(8));
}

TEST(CreditsValidator, DropsWrongSchemaBadLimitsAndOldSequences) {
  auto rejects = std::make_shared<RejectCounters>();
  CreditsValidator v(rejects);
  Credits c{};
  c.schema = kSchemaVersion;
  c.learner_run_id = 5;
  c.sequence = 3;
  EXPECT_TRUE(v.Accept(c));
  EXPECT_FALSE(v.Accept(c));  // same sequence again
  EXPECT_EQ(rejects->Get("old_sequence"), 1u);
  c.sequence = 4;
  c.schema = kSchemaVersion + 1;
  EXPECT_FALSE(v.Accept(c));
  EXPECT_EQ(rejects->Get("wrong_schema"), 1u);
  c.schema = kSchemaVersion;
  ActorCredit e{.actor_id = 0, .run_id = 1, .received = 10, .limit = 9};
  c.actors._buffer = &e;
  c.actors._length = 1;
  EXPECT_FALSE(v.Accept(c));
  EXPECT_EQ(rejects->Get("bad_value"), 1u);
  c.actors._buffer = nullptr;
  EXPECT_FALSE(v.Accept(c));
  EXPECT_EQ(rejects->Get("bad_length"), 1u);
  c.learner_run_id = 6;  // another learner run has its own order
  c.sequence = 0;
  c.actors._length = 0;
  EXPECT_TRUE(v.Accept(c));
}

// N actors (round K, instant acting) and a learner that takes B per tick, with the message
// delivered every tick: after the actors have joined, the trajectories in circulation never
// exceed the budget, the learner is never short of a batch, and every actor keeps acting.
// With `partial` the learner takes 1..batch per tick (as takes return whatever has arrived).
void Simulate(int actors, int round, int batch, int64_t budget, bool partial = false) {
  CreditLedger l(Budget(budget, 64, round));
  std::vector<CreditGate> gates;
  std::vector<uint64_t> next(static_cast<size_t>(actors), 0);
  std::vector<int64_t> rounds(static_cast<size_t>(actors), 0);
  for (int a = 0; a < actors; ++a) gates.emplace_back(a, 1000 + a, round, 64, 5.0);
  struct Item {
    uint32_t actor;
    uint64_t seq;
    int env;
  };
  std::deque<Item> queue;  // written, not yet taken
  Message m0(l, 1, 0);
  for (auto& g : gates) g.OnCredits(m0.msg, 0, 0.0);
  int64_t short_ticks = 0;
  uint64_t msg_seq = 1;
  for (int tick = 0; tick < 2000; ++tick) {
    const double now = tick * 0.01;
    for (int a = 0; a < actors; ++a) {
      if (!gates[static_cast<size_t>(a)].MayStartRound(next[static_cast<size_t>(a)])) continue;
      for (int k = 0; k < round; ++k) queue.push_back({static_cast<uint32_t>(a), next[static_cast<size_t>(a)]++, k});
      ++rounds[static_cast<size_t>(a)];
    }
    if (tick > 50 && static_cast<int>(queue.size()) < batch) ++short_ticks;
    const int take = partial ? 1 + (tick * 7) % batch : batch;
    for (int b = 0; b < take && !queue.empty(); ++b) {
      const Item it = queue.front();
      queue.pop_front();
      l.OnReceived(it.actor, 1000 + it.actor, it.seq, it.env, now);
    }
    l.Allocate(now);
    if (tick > 50) {
      EXPECT_LE(l.circulating(), l.budget()) << "tick " << tick;
      EXPECT_LE(static_cast<int64_t>(queue.size()), l.budget()) << "tick " << tick;
    }
    const Message m(l, 1, msg_seq++);
    for (int a = 0; a < actors; ++a) gates[static_cast<size_t>(a)].OnCredits(m.msg, next[static_cast<size_t>(a)], now);
  }
  if (!partial) {
    EXPECT_EQ(short_ticks, 0) << actors << " actors";
  }
  EXPECT_EQ(l.gaps(), 0);
  const auto [lo, hi] = std::minmax_element(rounds.begin(), rounds.end());
  EXPECT_GT(*lo, 0);
  EXPECT_LE(*hi - *lo, 2 + *hi / 10) << "unfair share";
}

TEST(CreditSimulation, BoundedAndFairAtAnyActorCount) {
  for (int n : {1, 2, 4, 8}) Simulate(n, /*round=*/16, /*batch=*/16, /*budget=*/32);
  Simulate(3, 8, 16, 48);
}

TEST(CreditSimulation, FairWhenTakesSplitRounds) {
  for (int n : {2, 3, 8}) Simulate(n, /*round=*/16, /*batch=*/16, /*budget=*/32, /*partial=*/true);
}

}  // namespace
}  // namespace ssc::dds
