#include "common/base/meters.h"

#include <gtest/gtest.h>

namespace ssc {
namespace {

TEST(MinMeanMax, MinMeanAndMaxSinceReset) {
  MinMeanMax m;
  EXPECT_EQ(m.count(), 0);
  EXPECT_EQ(m.mean(), 0.0);
  m.Add(3);
  m.Add(-1);
  m.Add(4);
  EXPECT_EQ(m.min(), -1);
  EXPECT_EQ(m.max(), 4);
  EXPECT_DOUBLE_EQ(m.mean(), 2.0);
  EXPECT_EQ(m.Json().Str(), R"({"min":-1,"mean":2,"max":4})");
  m.Reset();
  EXPECT_EQ(m.count(), 0);
}

TEST(RateMeter, RateSinceThePreviousTake) {
  RateMeter r(10.0);
  EXPECT_DOUBLE_EQ(r.Take(100, 12.0), 50.0);
  EXPECT_DOUBLE_EQ(r.Take(130, 13.0), 30.0);
  EXPECT_DOUBLE_EQ(r.Take(130, 13.0), 0.0);
}

TEST(EpisodeTally, SuccessRateByCategory) {
  EpisodeTally t;
  t.Add("oracle", 1.0, true);
  t.Add("oracle", 0.0, false);
  t.Add("eval", 1.0, true);
  EXPECT_DOUBLE_EQ(t.success_rate("oracle"), 0.5);
  EXPECT_DOUBLE_EQ(t.success_rate("eval"), 1.0);
  EXPECT_DOUBLE_EQ(t.success_rate("random"), -1.0);
  EXPECT_EQ(t.episodes("oracle"), 2);
  EXPECT_EQ(t.Json().Str(),
            R"({"eval":{"episodes":1,"success":1,"return":1},"oracle":{"episodes":2,"success":0.5,"return":0.5}})");
}

TEST(Meters, DottedNamesNestInTheOrderOfFirstUse) {
  Meters m;
  m.Add("updates_left", 2);
  m.Add("judge.loss", 1.0);
  m.Add("setter_loss.validity", 4.0);
  m.Add("judge.auc", 0.5);
  m.Add("judge.loss", 3.0);
  m.Add("setter_loss.terms.coverage", -1.0);
  EXPECT_DOUBLE_EQ(m.Mean("judge.loss"), 2.0);
  EXPECT_DOUBLE_EQ(m.Mean("unknown"), 0.0);
  EXPECT_EQ(m.Get("judge.loss").count(), 2);
  EXPECT_EQ(m.Json().Str(),
            R"({"updates_left":2,"judge":{"loss":2,"auc":0.5},"setter_loss":{"validity":4,"terms":{"coverage":-1}}})");
}

TEST(Meters, ResetKeepsTheNamesAndAnEmptyMeanIsNullOrZero) {
  Meters nulls;
  nulls.Declare("loss.total");
  nulls.Declare("lag", Meters::Show::kMinMeanMax);
  EXPECT_EQ(nulls.Json().Str(), R"({"loss":{"total":null},"lag":{"min":0,"mean":0,"max":0}})");
  nulls.Add("lag", 1.0);
  nulls.Add("lag", 3.0);
  nulls.Add({{"loss.total", 0.25}, {"loss.policy", 0.5}});
  EXPECT_EQ(nulls.Json().Str(), R"({"loss":{"total":0.25,"policy":0.5},"lag":{"min":1,"mean":2,"max":3}})");
  nulls.Reset();
  EXPECT_EQ(nulls.Get("lag").count(), 0);
  EXPECT_EQ(nulls.Json().Str(), R"({"loss":{"total":null,"policy":null},"lag":{"min":0,"mean":0,"max":0}})");

  Meters zeros(Meters::Empty::kZero);
  zeros.Declare("entropy");
  EXPECT_EQ(zeros.Json().Str(), R"({"entropy":0})");
}

TEST(Meters, AddToReplacesFieldsOfARecord) {
  Meters m;
  m.Add("judge.loss", 0.5);
  JsonObject record;
  record.Add("updates", 3).Add("judge", "replaced");
  m.AddTo(record);
  EXPECT_EQ(record.Str(), R"({"updates":3,"judge":{"loss":0.5}})");
}

TEST(MetersDeathTest, ANameThatIsAlsoAGroupIsRejected) {
  Meters m;
  m.Add("judge.loss", 1.0);
  EXPECT_DEATH(m.Add("judge", 1.0), "share a JSON key");
  EXPECT_DEATH(m.Add("judge.loss.x", 1.0), "share a JSON key");
  EXPECT_DEATH(m.Add("loss.", 1.0), "empty part");
}

}  // namespace
}  // namespace ssc
