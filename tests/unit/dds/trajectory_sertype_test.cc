// The trajectory sertype (trajectory_sertype.h): a gathered sample (observations referenced,
// not copied) serializes to exactly the bytes Cyclone's generated type writes, every fragment
// range Cyclone can ask for comes back right (in place inside a piece, copied across pieces),
// the observation buffer's owner is held exactly as long as the sample, deserialization and
// keys behave as the generated type's, and a malformed received sample is refused, not read.
#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_keyhash.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <tuple>
#include <vector>

#include "deploy/tools/synthetic.h"
#include "common/dds/trajectory_sertype.h"
#include "tests/unit/dds/generated_bytes.h"

namespace ssc::dds {
namespace {

// A private domain on loopback, so nothing else on the machine sees these participants.
constexpr dds_domainid_t kDomain = 204;
constexpr const char* kLoopback =
    "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>";

std::vector<uint8_t> Bytes(const ddsi_serdata* sd) {
  std::vector<uint8_t> b(ddsi_serdata_size(sd));
  ddsi_serdata_to_ser(sd, 0, b.size(), b.data());
  return b;
}

dds_qos_t* ReliableKeepAll() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

struct SertypeDeleter {
  void operator()(ddsi_sertype* t) const { t->ops->free(t); }
};
using SertypePtr = std::unique_ptr<ddsi_sertype, SertypeDeleter>;

struct SerdataDeleter {
  void operator()(ddsi_serdata* d) const { ddsi_serdata_unref(d); }
};
using SerdataPtr = std::unique_ptr<ddsi_serdata, SerdataDeleter>;

// Shapes chosen so the fields after the observations start at every alignment (observation
// byte counts 0, 1, 2, 3 mod 8) and one is as large as a real 72x96 unroll.
class GatheredTest : public ::testing::TestWithParam<TrajectoryShape> {
 protected:
  SertypePtr type_{NewTrajectorySertype()};
};

TEST_P(GatheredTest, SerializesToTheGeneratedTypesBytes) {
  SyntheticTrajectory synth(GetParam(), /*actor_id=*/7);
  const Trajectory& msg = synth.Make(/*run_id=*/99, /*sequence=*/5, /*env_index=*/3);
  const std::vector<uint8_t> want = GeneratedTypeBytesOrFail(msg, kDomain);
  ASSERT_GT(want.size(), 4u);

  SerdataPtr gathered(NewGatheredTrajectory(type_.get(), msg, synth.observations));
  ASSERT_TRUE(IsGatheredTrajectory(gathered.get()));
  EXPECT_EQ(Bytes(gathered.get()), want);
  // With room around the observations: one piece of the caller's buffer, the same bytes.
  SerdataPtr one_piece(
      NewGatheredTrajectory(type_.get(), msg, synth.observations, synth.room_before(), synth.room_after()));
  EXPECT_EQ(Bytes(one_piece.get()), want);

  // dds_write's path (the sertype's from_sample) writes the same bytes, contiguously.
  SerdataPtr copied(ddsi_serdata_from_sample(type_.get(), SDK_DATA, &msg));
  EXPECT_FALSE(IsGatheredTrajectory(copied.get()));
  EXPECT_EQ(Bytes(copied.get()), want);
}

class FragmentTest : public ::testing::TestWithParam<std::tuple<TrajectoryShape, bool>> {
 protected:
  SertypePtr type_{NewTrajectorySertype()};
};

TEST_P(FragmentTest, EveryFragmentRangeReadsRightAndInteriorOnesInPlace) {
  const auto [shape, with_room] = GetParam();
  SyntheticTrajectory synth(shape, /*actor_id=*/7);
  const Trajectory& msg = synth.Make(99, 5);
  SerdataPtr d(with_room ? NewGatheredTrajectory(type_.get(), msg, synth.observations, synth.room_before(),
                                                 synth.room_after())
                         : NewGatheredTrajectory(type_.get(), msg, synth.observations));
  const std::vector<uint8_t> all = Bytes(d.get());
  const uint8_t* obs = synth.frame_observations().data();
  const size_t obs_n = synth.frame_observations().size();
  if (with_room && obs_n > 0) {
    // One piece: the whole sample, header included, is read in place, right before obs.
    ddsrt_iovec_t iov;
    ddsi_serdata* ref = ddsi_serdata_to_ser_ref(d.get(), 0, (all.size() + 3) / 4 * 4, &iov);
    EXPECT_LT(iov.iov_base, static_cast<const void*>(obs));
    EXPECT_GE(static_cast<const uint8_t*>(iov.iov_base) + synth.room_before(), obs);
    ddsi_serdata_to_ser_unref(ref, &iov);
  }
  // Cyclone asks for [off, off + len rounded up to 4): the last range may pass the end by up
  // to 3 bytes, which read as zero.
  for (size_t frag : {size_t(4), size_t(12), size_t(60), size_t(1000), size_t(62000)}) {
    for (size_t off = 0; off < all.size(); off += frag) {
      const size_t len = std::min(frag, all.size() - off);
      const size_t len4 = (len + 3) / 4 * 4;
      ddsrt_iovec_t iov;
      ddsi_serdata* ref = ddsi_serdata_to_ser_ref(d.get(), off, len4, &iov);
      ASSERT_EQ(ref, d.get());
      ASSERT_EQ(iov.iov_len, len4);
      const auto* got = static_cast<const uint8_t*>(iov.iov_base);
      ASSERT_EQ(std::memcmp(got, all.data() + off, len), 0) << "frag " << frag << " off " << off;
      for (size_t i = len; i < len4; ++i) ASSERT_EQ(got[i], 0) << "padding at " << off + i;
      if (!with_room && obs_n > 0 && got >= obs && got < obs + obs_n) {
        EXPECT_LE(got + len4, obs + obs_n);
      }
      ddsi_serdata_to_ser_unref(ref, &iov);
    }
  }
  // A range strictly inside the observations is the caller's buffer itself, not a copy.
  if (obs_n >= 16) {
    const auto it = std::search(all.begin(), all.end(), obs, obs + 16);
    ASSERT_NE(it, all.end());
    const size_t off = static_cast<size_t>(it - all.begin()) + 4;
    ddsrt_iovec_t iov;
    ddsi_serdata* ref = ddsi_serdata_to_ser_ref(d.get(), off, 8, &iov);
    EXPECT_EQ(iov.iov_base, obs + 4);
    ddsi_serdata_to_ser_unref(ref, &iov);
  }
}

TEST_P(GatheredTest, DeserializesLikeTheGeneratedType) {
  SyntheticTrajectory synth(GetParam(), /*actor_id=*/7);
  const Trajectory& msg = synth.Make(99, 5, 3);
  SerdataPtr d(NewGatheredTrajectory(type_.get(), msg, synth.observations));
  Trajectory out{};
  ASSERT_TRUE(ddsi_serdata_to_sample(d.get(), &out, nullptr, nullptr));
  SyntheticTrajectory expected(GetParam(), 7);
  EXPECT_EQ(CompareSynthetic(out, expected), "");
  EXPECT_EQ(out.run_id, 99u);
  EXPECT_EQ(out.env_index, 3);
  dds_sample_free(&out, TopicTraits<Trajectory>::Descriptor(), DDS_FREE_CONTENTS);
}

// TrajectoryShape{T, H, W, C, A, G, S}.
const auto kShapes = ::testing::Values(TrajectoryShape{4, 6, 5, 3, 3, 2, 8},      // 450 obs bytes
                                       TrajectoryShape{0, 1, 1, 1, 3, 2, 8},      // 1 byte, no steps
                                       TrajectoryShape{4, 5, 5, 1, 3, 2, 8},      // 125
                                       TrajectoryShape{2, 3, 3, 3, 5, 3, 0},      // 81, no state
                                       TrajectoryShape{100, 72, 96, 3, 9, 3, 512}  // ~2 MB
);
INSTANTIATE_TEST_SUITE_P(Shapes, GatheredTest, kShapes);
INSTANTIATE_TEST_SUITE_P(Shapes, FragmentTest, ::testing::Combine(kShapes, ::testing::Bool()));

TEST(TrajectorySertype, TooLittleRoomFallsBackToPieces) {
  SertypePtr type(NewTrajectorySertype());
  SyntheticTrajectory synth({4, 6, 5, 3, 3, 2, 8}, 7);
  const Trajectory& msg = synth.Make(1, 0);
  SerdataPtr pieces(NewGatheredTrajectory(type.get(), msg, synth.observations));
  const std::vector<uint8_t> want = Bytes(pieces.get());
  SerdataPtr short_after(NewGatheredTrajectory(type.get(), msg, synth.observations, synth.room_before(), 16));
  SerdataPtr short_before(NewGatheredTrajectory(type.get(), msg, synth.observations, 8, synth.room_after()));
  EXPECT_EQ(Bytes(short_after.get()), want);
  EXPECT_EQ(Bytes(short_before.get()), want);
  // The room was not written: the bytes before and after the observations are untouched.
  const uint8_t* obs = synth.frame_observations().data();
  for (size_t i = 1; i <= synth.room_before(); ++i) EXPECT_EQ(obs[-static_cast<std::ptrdiff_t>(i)], 0) << i;
}

TEST(TrajectorySertype, HoldsTheObservationOwnerExactlyAsLongAsTheSample) {
  SertypePtr type(NewTrajectorySertype());
  SyntheticTrajectory synth({4, 6, 5, 3, 3, 2, 8}, 7);
  const Trajectory& msg = synth.Make(1, 0);
  const long before = synth.observations.use_count();  // synth's only
  ddsi_serdata* d = NewGatheredTrajectory(type.get(), msg, synth.observations);
  EXPECT_EQ(synth.observations.use_count(), before + 1);
  ddsi_serdata* extra = ddsi_serdata_ref(d);  // e.g. the writer history and one fragment
  ddsi_serdata_unref(d);
  EXPECT_EQ(synth.observations.use_count(), before + 1);
  const std::vector<uint8_t>* held = synth.observations.get();
  // While a sample holds the buffer, the pool swaps in another one...
  BufferPool::Buffer b = synth.observations;
  synth.observations.reset();
  EXPECT_TRUE(synth.pool.Unshare(b));
  EXPECT_NE(b.get(), held);
  EXPECT_EQ(synth.pool.allocated(), 2u);
  ddsi_serdata_unref(extra);
  // ...and once none does, that one comes back instead of a new allocation.
  BufferPool::Buffer c;
  EXPECT_TRUE(synth.pool.Unshare(c));
  EXPECT_EQ(c.get(), held);
  EXPECT_EQ(synth.pool.allocated(), 2u);
  EXPECT_FALSE(synth.pool.Unshare(c));  // not shared: kept
  EXPECT_EQ(c.get(), held);
}

TEST(TrajectorySertype, KeysAreTheActorId) {
  SertypePtr type(NewTrajectorySertype());
  SyntheticTrajectory a({4, 6, 5, 3, 3, 2, 8}, 7), b({4, 6, 5, 3, 3, 2, 8}, 8);
  SerdataPtr da(NewGatheredTrajectory(type.get(), a.Make(1, 0), a.observations));
  SerdataPtr da2(ddsi_serdata_from_sample(type.get(), SDK_DATA, &a.Make(1, 1)));
  SerdataPtr db(NewGatheredTrajectory(type.get(), b.Make(1, 0), b.observations));
  EXPECT_TRUE(da->ops->eqkey(da.get(), da2.get()));
  EXPECT_FALSE(da->ops->eqkey(da.get(), db.get()));
  EXPECT_EQ(da->hash, da2->hash);

  ddsi_keyhash_t kh;
  ddsi_serdata_get_keyhash(da.get(), &kh, false);
  const uint8_t want[16] = {0, 0, 0, 7};  // the key in big-endian order, zero-padded
  EXPECT_EQ(std::memcmp(kh.value, want, 16), 0);
  SerdataPtr from_kh(ddsi_serdata_from_keyhash(type.get(), &kh));
  EXPECT_TRUE(da->ops->eqkey(da.get(), from_kh.get()));

  SerdataPtr untyped(ddsi_serdata_to_untyped(da.get()));
  EXPECT_TRUE(da->ops->eqkey(da.get(), untyped.get()));
  Trajectory key_only{};
  ASSERT_TRUE(ddsi_serdata_untyped_to_sample(type.get(), untyped.get(), &key_only, nullptr, nullptr));
  EXPECT_EQ(key_only.actor_id, 7u);
}

TEST(TrajectorySertype, AMalformedReceivedSampleIsRefusedNotRead) {
  SertypePtr type(NewTrajectorySertype());
  SyntheticTrajectory synth({4, 6, 5, 3, 3, 2, 8}, 7);
  std::vector<uint8_t> bytes = Bytes(SerdataPtr(ddsi_serdata_from_sample(type.get(), SDK_DATA, &synth.Make(1, 0))).get());
  // The observations' length word (after the header and 48 bytes of fixed fields) overruns.
  const uint32_t huge = 0x7fffffff;
  std::memcpy(bytes.data() + 4 + 48, &huge, 4);
  ddsrt_iovec_t iov{bytes.data(), static_cast<ddsrt_iov_len_t>(bytes.size())};
  SerdataPtr d(ddsi_serdata_from_ser_iov(type.get(), SDK_DATA, 1, &iov, bytes.size()));
  Trajectory out{};
  EXPECT_FALSE(ddsi_serdata_to_sample(d.get(), &out, nullptr, nullptr));
  dds_sample_free(&out, TopicTraits<Trajectory>::Descriptor(), DDS_FREE_CONTENTS);
}

// Through Cyclone: a topic on the sertype, a gathered write (dds_writecdr), and a reader
// that takes it both serialized (what the learner does) and deserialized.
TEST(TrajectorySertype, AGatheredWriteReachesReadersIntact) {
  SyntheticTrajectory synth({4, 6, 5, 3, 3, 2, 8}, 7);
  const std::vector<uint8_t> want = GeneratedTypeBytesOrFail(synth.Make(99, 0), kDomain);  // before our domain exists
  const dds_entity_t domain = dds_create_domain(kDomain, kLoopback);
  ASSERT_GT(domain, 0);
  const dds_entity_t p = dds_create_participant(kDomain, nullptr, nullptr);
  dds_qos_t* q = ReliableKeepAll();
  ddsi_sertype* st = NewTrajectorySertype();
  const dds_entity_t t = dds_create_topic_sertype(p, "sertype_test_own", &st, q, nullptr, nullptr);
  ASSERT_GT(t, 0);
  const dds_entity_t rd = dds_create_reader(p, t, q, nullptr);
  const dds_entity_t wr = dds_create_writer(p, t, q, nullptr);
  dds_delete_qos(q);
  ASSERT_EQ(dds_writecdr(wr, NewGatheredTrajectory(st, synth.Make(99, 0), synth.observations)), DDS_RETCODE_OK);
  ASSERT_EQ(dds_writecdr(wr, NewGatheredTrajectory(st, synth.Make(99, 1), synth.observations)), DDS_RETCODE_OK);

  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  ASSERT_EQ(dds_takecdr(rd, &sd, 1, &info, DDS_ANY_STATE), 1);
  EXPECT_EQ(Bytes(sd), want);
  ddsi_serdata_unref(sd);

  void* sample = nullptr;
  ASSERT_EQ(dds_take(rd, &sample, &info, 1, 1), 1);
  ASSERT_TRUE(info.valid_data);
  SyntheticTrajectory expected({4, 6, 5, 3, 3, 2, 8}, 7);
  EXPECT_EQ(CompareSynthetic(*static_cast<Trajectory*>(sample), expected), "");
  EXPECT_EQ(static_cast<Trajectory*>(sample)->sequence, 1u);
  dds_return_loan(rd, &sample, 1);
  dds_delete(domain);
}

}  // namespace
}  // namespace ssc::dds
