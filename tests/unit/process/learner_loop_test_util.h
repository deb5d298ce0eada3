// A learner with a fetch and a step and no DDS, and sinks that record what the loop publishes
// and reports, for the learner loop's tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/log.h"
#include "common/base/run_dir.h"
#include "common/nn/params.h"
#include "common/process/learner_loop.h"

namespace ssc::process::testing {

class FakeLearner : public Learner {
 public:
  explicit FakeLearner(int64_t steps = 0) : steps_(steps) { params_[0] = static_cast<float>(steps); }

  int64_t steps() const override { return steps_; }
  // Every other fetch has nothing yet; each adds a "fetch_wait" value.
  Result<Fetched> Fetch(Meters& meters) override {
    ++fetches;
    meters.Add("fetch_wait", 1.0);
    if (fetch_error_at > 0 && fetches == fetch_error_at) return fetch_error;
    return fetches % 2 == 1 ? Fetched::kNotYet : Fetched::kReady;
  }
  // Step k reports loss(k), "loss.total" = k and "lag" = k and 2k.
  StepStats Step() override {
    ++steps_;
    params_[0] = static_cast<float>(steps_);
    if (on_step) on_step(steps_);
    const double k = static_cast<double>(steps_);
    return {.loss = loss(steps_), .scalars = {{"loss.total", k}, {"lag", k}, {"lag", 2 * k}}};
  }
  ParamsView Params() override { return {params_, kLayoutHash}; }
  nn::Checkpoint MakeCheckpoint() const override {
    nn::Checkpoint c;
    c.layout = {nn::ParamEntry{.name = "w", .shape = {3}, .offset = 0, .init = nn::Init::Zeros()}};
    c.layout_hash = nn::LayoutHash(c.layout);
    c.params = params_;
    c.counters["steps"] = steps_;
    return c;
  }
  std::string Report(const ReportInfo& info, JsonObject& record) override {
    record.Add("extra", 7);
    report_finals.push_back(info.final);
    return "fake progress step " + std::to_string(info.steps) + " loss " + std::to_string(info.meters.Mean("loss.total"));
  }
  Status AfterStep() override {
    after_steps.push_back(steps_);
    return steps_ == after_step_error_at ? Unavailable("cannot write the fake's snapshot") : Status::Ok();
  }
  Status Finish(Meters& meters) override {
    ++finishes;
    meters.Add("fetch_wait", 3.0);
    return Status::Ok();
  }

  static constexpr uint64_t kLayoutHash = 0xABC;
  std::function<double(int64_t)> loss = [](int64_t) { return 0.5; };
  std::function<void(int64_t)> on_step;
  int fetch_error_at = 0;  // the fetch (1-based) that fails with fetch_error (0: none)
  Status fetch_error = Status::Ok();
  int64_t after_step_error_at = -1;
  int fetches = 0, finishes = 0;
  std::vector<int64_t> after_steps;
  std::vector<bool> report_finals;

 private:
  int64_t steps_;
  std::vector<float> params_ = {0.f, 1.f, 2.f};
};

class CountingParams : public ParamSink {
 public:
  Status Publish(int64_t version, std::span<const float> blob, uint64_t layout_hash) override {
    EXPECT_EQ(layout_hash, FakeLearner::kLayoutHash);
    EXPECT_EQ(blob.size(), 3u);
    // The fake's first parameter is its step: the loop publishes the parameters of that step.
    if (!blob.empty()) {
      EXPECT_EQ(blob[0], static_cast<float>(version));
    }
    versions.push_back(version);
    published_ = version;
    return Status::Ok();
  }
  int64_t published_version() const override { return published_; }
  void WaitForAcks(double) override { ++acks_waited; }

  std::vector<int64_t> versions;
  int acks_waited = 0;

 private:
  int64_t published_ = -1;
};

class RecordingRecords : public RecordSink {
 public:
  void Report(JsonObject fields) override { records.push_back(fields.Str()); }
  std::vector<std::string> records;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A run directory and log file of their own per test; checkpoints by time never fall due.
class LearnerLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    root_ = std::filesystem::path(::testing::TempDir()) / ("ssc_learner_loop_" + name);
    std::filesystem::remove_all(root_);
    Result<Config> cfg = Config::FromYaml("experiment: {name: fake, run_root: '" + root_.string() + "'}");
    ASSERT_TRUE(cfg.ok()) << cfg.status().message();
    cfg_.emplace(std::move(*cfg));
    Result<RunDir> dir = RunDir::Open(*cfg_);
    ASSERT_TRUE(dir.ok()) << dir.status().message();
    run_dir_.emplace(*dir);
    log_path_ = (root_ / "test.log").string();
    ASSERT_TRUE(log::Init(log_path_, "fake_learner").ok());
    checkpointer_.emplace(*run_dir_, "fake", /*keep=*/3, /*interval_s=*/1e9, /*every_updates=*/0);
  }
  void TearDown() override { (void)log::Init("", "test"); }

  static LearnerLoopOptions Options(int64_t max_steps, int64_t publish_every, double report_interval_s = 1e9) {
    LearnerLoopOptions o{.role = "fake_learner", .max_steps = max_steps, .publish_every = publish_every,
                         .report_interval_s = report_interval_s};
    o.meters.Declare("loss.total");
    o.meters.Declare("lag", Meters::Show::kMinMeanMax);
    return o;
  }
  Status Run(FakeLearner& learner, LearnerLoopOptions options) {
    return LearnerLoop(learner, std::move(options), params_, records_, *checkpointer_).Run();
  }
  // The newest checkpoint's step counter (-1 when there is none).
  int64_t NewestCheckpointStep() const {
    Result<nn::Checkpoint> c = checkpointer_->LoadNewest();
    return c.ok() ? c->counters.at("steps") : -1;
  }
  std::string Log() const { return Slurp(log_path_); }

  std::filesystem::path root_;
  std::optional<Config> cfg_;
  std::optional<RunDir> run_dir_;
  std::string log_path_;
  std::optional<Checkpointer> checkpointer_;
  CountingParams params_;
  RecordingRecords records_;
};

}  // namespace ssc::process::testing
