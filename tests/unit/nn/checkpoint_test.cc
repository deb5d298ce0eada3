#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/nn/nn.h"

namespace ssc::nn {
namespace {

namespace fs = std::filesystem;

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssc_nn_ckpt_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    store_.Add("w", {3, 4});
    store_.Add("b", {4}, Init::Zeros());
    store_.Initialize(5);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Checkpoint Make(int64_t version) {
    RmsProp opt(store_, {});
    store_.grads()[0] = 0.5f;
    opt.Step(store_);
    Checkpoint c = MakeCheckpoint(store_, &opt);
    c.counters["version"] = version;
    c.counters["frames"] = 1234567890123LL;
    Rng rng(99);
    rng.Normal();
    c.rng = rng.GetState();
    c.metadata = "{\"run\":\"test\"}";
    return c;
  }
  static std::vector<uint8_t> ReadBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void WriteBytes(const fs::path& p, const std::vector<uint8_t>& b) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }

  fs::path dir_;
  ParamStore store_;
};

TEST_F(CheckpointTest, RoundTripIsBitExact) {
  const Checkpoint c = Make(7);
  const fs::path p = dir_ / "a.ssc";
  ASSERT_TRUE(WriteCheckpoint(p, c).ok());
  EXPECT_FALSE(fs::exists(dir_ / "a.ssc.tmp"));
  Result<Checkpoint> r = ReadCheckpoint(p);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->layout_hash, store_.layout_hash());
  ASSERT_EQ(r->params.size(), c.params.size());
  EXPECT_EQ(0, std::memcmp(r->params.data(), c.params.data(), c.params.size() * 4));
  EXPECT_EQ(r->optimizer_kind, "rmsprop");
  EXPECT_EQ(r->optimizer_steps, 1);
  EXPECT_EQ(r->optimizer_slots, c.optimizer_slots);
  EXPECT_EQ(r->counters, c.counters);
  ASSERT_TRUE(r->rng.has_value());
  Rng a(0), b(0);
  a.SetState(*c.rng);
  b.SetState(*r->rng);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.Normal(), b.Normal());
  EXPECT_EQ(r->metadata, c.metadata);
  ASSERT_EQ(r->layout.size(), 2u);
  EXPECT_EQ(r->layout[1].name, "b");
  EXPECT_EQ(r->layout[1].shape, Shape({4}));

  // Restore into a fresh model and optimizer.
  ParamStore other;
  other.Add("w", {3, 4});
  other.Add("b", {4}, Init::Zeros());
  RmsProp opt(other, {});
  ASSERT_TRUE(RestoreCheckpoint(*r, other, &opt).ok());
  EXPECT_EQ(other.Snapshot(), c.params);
  EXPECT_EQ(opt.StateSlots(), c.optimizer_slots);
  EXPECT_EQ(opt.steps(), 1);
}

TEST_F(CheckpointTest, WrongLayoutOrOptimizerRefusedAndNothingChanges) {
  const Checkpoint c = Make(1);
  ParamStore other;
  other.Add("w", {3, 4});
  other.Add("b", {5});
  other.Initialize(1);
  const std::vector<float> before = other.Snapshot();
  Status s = RestoreCheckpoint(c, other, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("entry 1: expected b [5], got b [4]"), std::string::npos) << s.message();
  EXPECT_EQ(other.Snapshot(), before);

  ParamStore same;
  same.Add("w", {3, 4});
  same.Add("b", {4});
  same.Initialize(2);
  const std::vector<float> same_before = same.Snapshot();
  Adam adam(same, {});
  s = RestoreCheckpoint(c, same, &adam);
  EXPECT_NE(s.message().find("optimizer"), std::string::npos) << s.message();
  EXPECT_EQ(same.Snapshot(), same_before);
}

TEST_F(CheckpointTest, TruncatedAndBitFlippedAreDataLoss) {
  const fs::path p = dir_ / "a.ssc";
  ASSERT_TRUE(WriteCheckpoint(p, Make(1)).ok());
  const std::vector<uint8_t> good = ReadBytes(p);
  for (size_t cut : {size_t{0}, size_t{5}, size_t{27}, good.size() / 2, good.size() - 1}) {
    WriteBytes(p, std::vector<uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(cut)));
    Result<Checkpoint> r = ReadCheckpoint(p);
    EXPECT_EQ(r.status().code(), StatusCode::kDataLoss) << "cut at " << cut;
  }
  for (size_t pos : {size_t{3}, size_t{10}, size_t{30}, good.size() / 2, good.size() - 1}) {
    std::vector<uint8_t> bad = good;
    bad[pos] ^= 0x10;
    WriteBytes(p, bad);
    Result<Checkpoint> r = ReadCheckpoint(p);
    EXPECT_EQ(r.status().code(), StatusCode::kDataLoss) << "flip at " << pos << ": " << r.status().message();
  }
  EXPECT_EQ(ReadCheckpoint(dir_ / "missing.ssc").status().code(), StatusCode::kNotFound);
}

TEST_F(CheckpointTest, DirKeepsNewestAndFallsBackPastCorruptOne) {
  CheckpointDir dir(dir_ / "ckpt", /*keep=*/2);
  EXPECT_EQ(dir.LoadNewest().status().code(), StatusCode::kNotFound);
  for (int64_t v : {10, 20, 30}) ASSERT_TRUE(dir.Save(v, Make(v)).ok());
  const auto files = dir.List();
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0], dir.PathFor(20));
  EXPECT_EQ(files[1], dir.PathFor(30));
  Result<Checkpoint> r = dir.LoadNewest();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->counters.at("version"), 30);

  // Corrupt the newest: the previous one is found and left intact.
  std::vector<uint8_t> bytes = ReadBytes(dir.PathFor(30));
  bytes[bytes.size() / 2] ^= 0xff;
  WriteBytes(dir.PathFor(30), bytes);
  r = dir.LoadNewest();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->counters.at("version"), 20);
  // A stray temp file (a crash mid-write) is ignored.
  WriteBytes(dir_ / "ckpt" / "ckpt-000000000040.ssc.tmp", {1, 2, 3});
  r = dir.LoadNewest();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->counters.at("version"), 20);
}

// A fresh run in the folder of an earlier, longer one: the earlier checkpoints are moved aside
// whole, the new run's first checkpoint is not pruned for being "older", and it is the one a
// resume finds.
TEST_F(CheckpointTest, SetAsideKeepsAnEarlierRunOutOfTheNewOne) {
  CheckpointDir dir(dir_ / "ckpt_aside", /*keep=*/2);
  Result<std::filesystem::path> none = dir.SetAside("first");
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  for (int64_t v : {300, 400}) ASSERT_TRUE(dir.Save(v, Make(v)).ok());
  Result<std::filesystem::path> moved = dir.SetAside("run1");
  ASSERT_TRUE(moved.ok()) << moved.status().message();
  EXPECT_EQ(moved->filename(), "earlier-run1");
  EXPECT_TRUE(dir.List().empty());
  EXPECT_TRUE(std::filesystem::exists(*moved / "ckpt-000000000400.ssc"));
  EXPECT_TRUE(std::filesystem::exists(*moved / "ckpt-000000000300.ssc"));

  ASSERT_TRUE(dir.Save(10, Make(10)).ok());
  ASSERT_EQ(dir.List().size(), 1u);
  Result<Checkpoint> r = dir.LoadNewest();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->counters.at("version"), 10);
  // The same label again does not overwrite the first set-aside run.
  Result<std::filesystem::path> again = dir.SetAside("run1");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->filename(), "earlier-run1-2");
  EXPECT_TRUE(std::filesystem::exists(*moved / "ckpt-000000000400.ssc"));
}

}  // namespace
}  // namespace ssc::nn
