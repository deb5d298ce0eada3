// The fuzz target's entry (libFuzzer, tests/bench/fuzz/run_fuzz.sh) and its replay in the unit
// tests: raw CDR bytes of a received sample -> the in-place view (common/dds/cdr_view.h) ->
// the validator (common/dds/validate.h), the path every sample from the network takes.
//
// An input is one type byte (mod 3: 0 Trajectory, 1 EpisodeResult, 2 Parameters) followed by
// the sample's serialized form, encapsulation header first. Whatever the bytes, the entry must
// neither crash nor read outside them (the fuzz build runs it under ASan and UBSan), and a
// sample the validator accepts must honour everything the validator promises a learner; the
// entry aborts (SSC_CHECK) when one does not, which is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/dds/validate.h"
#include "common/trajectory/trajectory.h"

namespace ssc::dds::fuzz {

enum class InputType : uint8_t { kTrajectory = 0, kEpisodeResult = 1, kParameters = 2 };

// What the validators expect (the seeds have these shapes, boxes and names).
TrajectoryShape FuzzTrajectoryShape();
EpisodeShape FuzzEpisodeShape();
GoalBox FuzzGoalBox();
inline constexpr uint64_t kFuzzLayoutHash = 42;
inline constexpr size_t kFuzzBlobSize = 16;
inline constexpr const char* kFuzzModel = "probe";

enum class Verdict { kMalformed, kRejected, kAccepted };
// Runs one input: how far it got; aborts on a finding.
Verdict RunCdrInputVerdict(const uint8_t* data, size_t size);
// The same for libFuzzer: returns 0.
int RunCdrInput(const uint8_t* data, size_t size);

// Valid samples of every type (with and without the optional fields, in XCDR1 and XCDR2), as
// Cyclone's generated types serialize them, each prefixed with its type byte: the seed corpus.
// Uses a private loopback DDS domain `domain_id`. Empty on failure.
std::vector<std::vector<uint8_t>> SeedInputs(int domain_id);

}  // namespace ssc::dds::fuzz
