// Typed writers and readers over one topic.
//
//   TopicWriter<Msg>::Write(msg)   reliable topics block up to max_blocking_time when the
//                                  reader is behind (backpressure); a timeout comes back as
//                                  kUnavailable and is counted in drops().
//   TopicWriter<Trajectory>::WriteShared(msg, owner)
//                                  the same without serializing the observations: Cyclone
//                                  sends them from owner's buffer and holds owner until
//                                  every reader has acknowledged (trajectory_sertype.h).
//   TopicReader<Msg>::Take(out, max, timeout_s)
//                                  waits (waitset on a read condition) until samples arrive,
//                                  the timeout passes, or shutdown is requested (a guard
//                                  condition triggered from ssc::Shutdown::OnShutdown wakes
//                                  it; the result is then kCancelled). Samples are taken
//                                  with loans: each Loaned<Msg> points into the reader's
//                                  buffer (no copy of the observation bytes); the loan goes
//                                  back when the last Loaned of one take is destroyed.
//                                  Every sample passes the reader's validator first; rejected
//                                  ones are counted (RejectCounters) and never returned.
//   TopicReader<Msg>::TakeNewest() non-blocking: drains the reader, returns the newest valid
//                                  sample (or nothing): what an actor does between unrolls.
// Destroy Loaned samples before their reader, and readers/writers before their Node.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>

#include "common/base/shutdown.h"
#include "common/dds/cdr_view.h"
#include "common/dds/entity.h"
#include "common/dds/messages.h"
#include "common/dds/reader_set.h"
#include "common/dds/trajectory_sertype.h"
#include "common/dds/validate.h"

namespace ssc::dds {

// The samples of one dds_take; returned to the reader when the last reference goes.
class LoanBatch {
 public:
  LoanBatch(dds_entity_t reader, int max) : reader_(reader), ptrs_(static_cast<size_t>(max), nullptr) {}
  LoanBatch(const LoanBatch&) = delete;
  LoanBatch& operator=(const LoanBatch&) = delete;
  ~LoanBatch() {
    if (count_ > 0) (void)dds_return_loan(reader_, ptrs_.data(), count_);
  }
  void** ptrs() { return ptrs_.data(); }
  dds_sample_info_t* infos() { return infos_.data(); }
  void SetCount(int n) { count_ = n; }
  void ReserveInfos() { infos_.resize(ptrs_.size()); }

 private:
  dds_entity_t reader_;
  std::vector<void*> ptrs_;
  std::vector<dds_sample_info_t> infos_;
  int count_ = 0;
};

// Types read in place from their serialized form (cdr_view.h) instead of being deserialized.
template <class Msg>
struct CdrView {
  static constexpr bool kEnabled = false;
};
template <>
struct CdrView<Trajectory> {
  static constexpr bool kEnabled = true;
  static Status Parse(const uint8_t* p, size_t n, Trajectory* t) { return ParseTrajectoryCdr(p, n, t); }
};
// Episode results and parameters too: the path the fuzz target covers is the one every
// received sample takes, and a solver's parameter blob is not copied once more.
template <>
struct CdrView<EpisodeResult> {
  static constexpr bool kEnabled = true;
  static Status Parse(const uint8_t* p, size_t n, EpisodeResult* e) { return ParseEpisodeResultCdr(p, n, e); }
};
template <>
struct CdrView<Parameters> {
  static constexpr bool kEnabled = true;
  static Status Parse(const uint8_t* p, size_t n, Parameters* m) { return ParseParametersCdr(p, n, m); }
};

// Serialized samples taken with dds_takecdr, each with its in-place view; releases the
// references when the last Loaned of the batch goes.
template <class Msg>
class CdrBatch {
 public:
  explicit CdrBatch(int max)
      : sds_(static_cast<size_t>(max), nullptr), refs_(static_cast<size_t>(max), nullptr),
        iovs_(static_cast<size_t>(max)), infos_(static_cast<size_t>(max)), msgs_(static_cast<size_t>(max)) {}
  CdrBatch(const CdrBatch&) = delete;
  CdrBatch& operator=(const CdrBatch&) = delete;
  ~CdrBatch() {
    for (int i = 0; i < count_; ++i) {
      const size_t k = static_cast<size_t>(i);
      if (refs_[k]) ddsi_serdata_to_ser_unref(refs_[k], &iovs_[k]);
      if (sds_[k]) ddsi_serdata_unref(sds_[k]);
    }
  }
  ddsi_serdata** serdata() { return sds_.data(); }
  dds_sample_info_t* infos() { return infos_.data(); }
  void SetCount(int n) { count_ = n; }
  // Maps sample i's bytes and parses the view into msg(i).
  Status Parse(int i) {
    const size_t k = static_cast<size_t>(i);
    const uint32_t size = ddsi_serdata_size(sds_[k]);
    refs_[k] = ddsi_serdata_to_ser_ref(sds_[k], 0, size, &iovs_[k]);
    if (refs_[k] == nullptr || iovs_[k].iov_len < size) return InvalidArgument("serialized sample is not contiguous");
    return CdrView<Msg>::Parse(static_cast<const uint8_t*>(iovs_[k].iov_base), iovs_[k].iov_len, &msgs_[k]);
  }
  const Msg* msg(int i) const { return &msgs_[static_cast<size_t>(i)]; }

 private:
  std::vector<ddsi_serdata*> sds_;
  std::vector<ddsi_serdata*> refs_;
  std::vector<ddsrt_iovec_t> iovs_;
  std::vector<dds_sample_info_t> infos_;
  std::vector<Msg> msgs_;
  int count_ = 0;
};

// One received sample, read in place. Move-only in spirit; copies share the loan.
template <class Msg>
class Loaned {
 public:
  // `owner` keeps the memory `msg` lives in (a LoanBatch or a CdrBatch).
  Loaned(std::shared_ptr<const void> owner, const Msg* msg, const dds_sample_info_t& info)
      : batch_(std::move(owner)), msg_(msg), info_(info) {}
  const Msg& operator*() const { return *msg_; }
  const Msg* operator->() const { return msg_; }
  const Msg& get() const { return *msg_; }
  const dds_sample_info_t& info() const { return info_; }

 private:
  std::shared_ptr<const void> batch_;
  const Msg* msg_;
  dds_sample_info_t info_;
};

template <class Msg>
class TopicWriter {
 public:
  TopicWriter() = default;
  // `sertype`: the topic's own sertype when it has one (trajectory_sertype.h), for WriteShared.
  TopicWriter(Entity writer, std::string topic, const ddsi_sertype* sertype = nullptr)
      : writer_(std::move(writer)), topic_(std::move(topic)), sertype_(sertype) {}
  TopicWriter(TopicWriter&&) noexcept = default;
  TopicWriter& operator=(TopicWriter&&) noexcept = default;
  ~TopicWriter() {
    // Let reliable readers receive what was written before the writer goes (bounded).
    if (writer_) (void)dds_wait_for_acks(writer_.get(), DDS_SECS(1));
  }

  Status Write(const Msg& msg) { return Finish(dds_write(writer_.get(), &msg)); }
  // Trajectories: writes without copying msg.observations, whose buffer `owner` keeps alive;
  // Cyclone holds `owner` until every reader has acknowledged the sample, so the caller must
  // not change that buffer while owner.use_count() > 1 (a BufferPool hands out free ones).
  // `room_before` / `room_after`: writable bytes around the observations in that buffer; with
  // kTrajectoryHeadroom / TrajectoryTailroom(...) the sample is sent without any copy.
  Status WriteShared(const Msg& msg, std::shared_ptr<const void> owner, size_t room_before = 0, size_t room_after = 0)
    requires std::is_same_v<Msg, Trajectory>
  {
    if (sertype_ == nullptr) return Internal("writer on '" + topic_ + "' has no trajectory sertype");
    return Finish(dds_writecdr(writer_.get(),
                               NewGatheredTrajectory(sertype_, msg, std::move(owner), room_before, room_after)));
  }
  // Waits until every reliable reader has acknowledged everything written so far.
  Status WaitForAcks(double timeout_s) {
    return CheckRc(dds_wait_for_acks(writer_.get(), static_cast<dds_duration_t>(timeout_s * 1e9)),
                   "waiting for acknowledgements on '" + topic_ + "'");
  }
  // Number of matched readers (publication_matched status).
  int MatchedReaders() const {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_.get(), &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }
  uint64_t written() const { return written_; }
  uint64_t drops() const { return drops_; }
  dds_entity_t handle() const { return writer_.get(); }
  const std::string& topic() const { return topic_; }

 private:
  Status Finish(dds_return_t rc) {
    if (rc == DDS_RETCODE_OK) {
      ++written_;
      return Status::Ok();
    }
    if (rc == DDS_RETCODE_TIMEOUT) {
      ++drops_;
      return Unavailable("writing '" + topic_ + "': no reader capacity within max_blocking_time (dropped)");
    }
    return DdsError(rc, "writing '" + topic_ + "'");
  }

  Entity writer_;
  std::string topic_;
  const ddsi_sertype* sertype_ = nullptr;
  uint64_t written_ = 0;
  uint64_t drops_ = 0;
};

template <class Msg>
class TopicReader {
 public:
  using Validator = std::function<bool(const Msg&)>;

  TopicReader() = default;
  // Creates the read condition, the shutdown guard condition and the waitset for `reader`.
  // `siblings` (may be null): the Node's live readers, kept drained while this one is deleted.
  // `coalesce_s`: see Take. `rejects` (may be null: the reader keeps its own): where samples
  // whose serialized form does not parse are counted ("malformed_cdr").
  static Result<TopicReader> Create(Entity reader, std::string topic, Validator validator,
                                    std::shared_ptr<ReaderSet> siblings = nullptr, double coalesce_s = 0.0,
                                    std::shared_ptr<RejectCounters> rejects = nullptr) {
    TopicReader r;
    r.rejects_ = rejects ? std::move(rejects) : std::make_shared<RejectCounters>();
    r.topic_ = std::move(topic);
    r.coalesce_s_ = coalesce_s;
    r.siblings_ = siblings ? std::move(siblings) : std::make_shared<ReaderSet>();
    r.validator_ = std::move(validator);
    const dds_entity_t participant = dds_get_participant(reader.get());
    r.reader_ = std::move(reader);
    SSC_ASSIGN_OR_RETURN(r.readcond_, Entity::Adopt(dds_create_readcondition(r.reader_.get(), DDS_ANY_STATE),
                                                    "creating read condition on '" + r.topic_ + "'"));
    r.siblings_->Add(r.reader_.get(), r.readcond_.get());
    SSC_ASSIGN_OR_RETURN(r.guard_, Entity::Adopt(dds_create_guardcondition(participant),
                                                 "creating guard condition for '" + r.topic_ + "'"));
    SSC_ASSIGN_OR_RETURN(r.waitset_, Entity::Adopt(dds_create_waitset(participant),
                                                   "creating waitset for '" + r.topic_ + "'"));
    SSC_RETURN_IF_ERROR(CheckRc(dds_waitset_attach(r.waitset_.get(), r.readcond_.get(), 0),
                                "attaching read condition"));
    SSC_RETURN_IF_ERROR(CheckRc(dds_waitset_attach(r.waitset_.get(), r.guard_.get(), 1), "attaching guard"));
    // Runs on the shutdown watcher thread, never in the signal handler.
    const dds_entity_t guard = r.guard_.get();
    r.shutdown_cb_ = std::make_unique<int>(Shutdown::OnShutdown([guard] { (void)dds_set_guardcondition(guard, true); }));
    return r;
  }
  TopicReader(TopicReader&&) noexcept = default;
  TopicReader& operator=(TopicReader&& o) noexcept {
    if (this != &o) {
      Close();
      siblings_ = std::move(o.siblings_);
      waitset_ = std::move(o.waitset_);
      guard_ = std::move(o.guard_);
      readcond_ = std::move(o.readcond_);
      reader_ = std::move(o.reader_);
      topic_ = std::move(o.topic_);
      validator_ = std::move(o.validator_);
      shutdown_cb_ = std::move(o.shutdown_cb_);
      taken_ = o.taken_;
      coalesce_s_ = o.coalesce_s_;
      rejects_ = std::move(o.rejects_);
    }
    return *this;
  }
  ~TopicReader() { Close(); }

  // Deletes the waitset, the guard and then the reader itself (with its read condition) while
  // a ScopedDrainer keeps every live reader of the Node empty (see reader_set.h). Idempotent;
  // the destructor calls it.
  void Close() {
    Unregister();
    waitset_.Reset();
    guard_.Reset();
    if (reader_) {
      const dds_entity_t h = reader_.get();
      {
        ScopedDrainer drainer(siblings_);
        reader_.Reset();  // deletes readcond_ too, after the reader's close
      }
      readcond_.Release();
      if (siblings_) siblings_->Remove(h);
    }
    readcond_.Reset();
  }

  // Appends up to `max` valid samples to `out`; waits up to `timeout_s` (0: poll) for the
  // first. Returns how many were appended (0: timeout), or kCancelled on shutdown.
  Result<int> Take(std::vector<Loaned<Msg>>& out, int max, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      SSC_ASSIGN_OR_RETURN(int n, TakeNow(out, max));
      if (n > 0) return n;
      if (Shutdown::Requested()) return Cancelled("shutdown requested while waiting on '" + topic_ + "'");
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::steady_clock::duration::zero()) return 0;
      const dds_duration_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
      dds_return_t rc = dds_waitset_wait(waitset_.get(), nullptr, 0, ns);
      if (rc < 0) return DdsError(rc, "waiting on '" + topic_ + "'");
      // Woken by the first sample: give the ones right behind it a moment to arrive, so one
      // take returns several. Waking once per sample cost ~35 us each: 150 kB trajectories
      // went from 1.75 to 2.9 GB/s with 0.2 ms here (tests/bench/transport).
      if (rc > 0 && coalesce_s_ > 0 && !Shutdown::Requested()) {
        std::this_thread::sleep_for(std::chrono::duration<double>(coalesce_s_));
      }
    }
  }

  // Drains the reader (non-blocking) and returns the newest valid sample, if any.
  Result<std::optional<Loaned<Msg>>> TakeNewest() {
    std::vector<Loaned<Msg>> got;
    while (true) {
      SSC_ASSIGN_OR_RETURN(int n, TakeNow(got, 16));
      if (n == 0 && !more_) break;
    }
    if (got.empty()) return std::optional<Loaned<Msg>>();
    return std::optional<Loaned<Msg>>(std::move(got.back()));
  }

  // Wakes a blocked Take from another thread (it then re-checks and times out or returns).
  void Wake() { (void)dds_set_guardcondition(guard_.get(), true); }
  uint64_t taken() const { return taken_; }
  dds_entity_t handle() const { return reader_.get(); }
  const std::string& topic() const { return topic_; }
  // Number of matched writers (subscription_matched status).
  int MatchedWriters() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_.get(), &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }

 private:
  // One dds_take with loans; keeps valid, accepted samples. Sets more_ when the take was full.
  Result<int> TakeNow(std::vector<Loaned<Msg>>& out, int max) {
    more_ = false;
    if (max <= 0) return 0;
    if constexpr (CdrView<Msg>::kEnabled) return TakeSerialized(out, max);
    auto batch = std::make_shared<LoanBatch>(reader_.get(), max);
    batch->ReserveInfos();
    const dds_return_t n = dds_take(reader_.get(), batch->ptrs(), batch->infos(), static_cast<size_t>(max),
                                    static_cast<uint32_t>(max));
    return Accept(batch, n, max, [&](int i) {
      return Keep(out, batch, static_cast<const Msg*>(batch->ptrs()[i]), batch->infos()[i]);
    });
  }

  // TakeNow for CdrView types: dds_takecdr and views into the serialized bytes (no copy).
  Result<int> TakeSerialized(std::vector<Loaned<Msg>>& out, int max) {
    auto batch = std::make_shared<CdrBatch<Msg>>(max);
    const dds_return_t n = dds_takecdr(reader_.get(), batch->serdata(), static_cast<uint32_t>(max), batch->infos(),
                                       DDS_ANY_STATE);
    return Accept(batch, n, max, [&](int i) {
      const Status parsed = batch->Parse(i);
      if (!parsed.ok()) {
        rejects_->Count(topic_, "malformed_cdr", parsed.message());
        return 0;
      }
      return Keep(out, batch, batch->msg(i), batch->infos()[i]);
    });
  }

  // The rest of one take of `n` samples into `batch`: records the count, skips dispose /
  // unregister notifications and passes each data sample's index to `keep_one` (returns 0/1).
  template <class Batch, class KeepOne>
  Result<int> Accept(const std::shared_ptr<Batch>& batch, dds_return_t n, int max, KeepOne keep_one) {
    if (n < 0) return DdsError(n, "taking from '" + topic_ + "'");
    batch->SetCount(n);
    more_ = (n == max);
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      if (batch->infos()[i].valid_data) kept += keep_one(i);
    }
    return Finish(kept);
  }

  // Appends `m` (owned by `owner`) to `out` if the validator accepts it; returns 1 if kept.
  int Keep(std::vector<Loaned<Msg>>& out, std::shared_ptr<const void> owner, const Msg* m,
           const dds_sample_info_t& info) {
    if (validator_ && !validator_(*m)) return 0;
    out.emplace_back(std::move(owner), m, info);
    return 1;
  }

  // Counts what a take kept and re-arms the guard (still set if a shutdown is pending).
  int Finish(int kept) {
    taken_ += static_cast<uint64_t>(kept);
    (void)dds_set_guardcondition(guard_.get(), false);
    if (Shutdown::Requested()) (void)dds_set_guardcondition(guard_.get(), true);
    return kept;
  }

  void Unregister() {
    if (shutdown_cb_) Shutdown::Remove(*shutdown_cb_);
    shutdown_cb_.reset();
  }

  std::shared_ptr<ReaderSet> siblings_;  // null when moved from
  // Creation order: reader, read condition, guard, waitset (Close deletes them in reverse).
  Entity reader_;
  Entity readcond_;
  Entity guard_;
  Entity waitset_;
  std::string topic_;
  Validator validator_;
  std::unique_ptr<int> shutdown_cb_;  // id of the Shutdown callback (null when moved from)
  uint64_t taken_ = 0;
  double coalesce_s_ = 0.0;
  std::shared_ptr<RejectCounters> rejects_;  // the Node's, or this reader's own
  bool more_ = false;
};

}  // namespace ssc::dds
