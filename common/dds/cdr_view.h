// Zero-copy views of received trajectories: the reader takes the serialized sample
// (dds_takecdr) and fills the generated C struct with pointers into the CDR bytes instead of
// letting Cyclone deserialize it, which copies every bulk sequence once more. At 2 MB a sample
// that copy is ~1/4 of the receiving process's CPU per sample (tests/bench/transport).
//
// Supported encodings: little-endian plain CDR (XCDR1, what Cyclone 0.10 writes for @final
// types) and little-endian plain CDR2 (XCDR2, max alignment 4). Anything else, a truncated
// buffer, a length that overruns it, a misaligned sequence or a boolean that is not 0/1 is an
// error naming the field: the reader counts it as "malformed_cdr" and drops the sample.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/base/status.h"
#include "common/dds/messages.h"

namespace ssc::dds {

// `data` points at the 4-byte encapsulation header. On success every sequence of `out` points
// into `data` (`_release` false): `out` is valid while `data` is.
Status ParseTrajectoryCdr(const uint8_t* data, size_t size, Trajectory* out);

// A Trajectory's fields in IDL (= CDR) order: f(field, name) for each, stopping at the first
// error. The one list the in-place reader here and the writer (trajectory_sertype.cc) share.
template <class T, class F>  // T: Trajectory or const Trajectory
Status VisitTrajectoryFields(T& t, F&& f) {
  SSC_RETURN_IF_ERROR(f(t.actor_id, "actor_id"));
  SSC_RETURN_IF_ERROR(f(t.env_index, "env_index"));
  SSC_RETURN_IF_ERROR(f(t.run_id, "run_id"));
  SSC_RETURN_IF_ERROR(f(t.sequence, "sequence"));
  SSC_RETURN_IF_ERROR(f(t.policy_version, "policy_version"));
  SSC_RETURN_IF_ERROR(f(t.obs_height, "obs_height"));
  SSC_RETURN_IF_ERROR(f(t.obs_width, "obs_width"));
  SSC_RETURN_IF_ERROR(f(t.obs_channels, "obs_channels"));
  SSC_RETURN_IF_ERROR(f(t.unroll_length, "unroll_length"));
  SSC_RETURN_IF_ERROR(f(t.num_actions, "num_actions"));
  SSC_RETURN_IF_ERROR(f(t.goal_dim, "goal_dim"));
  SSC_RETURN_IF_ERROR(f(t.state_size, "state_size"));
  SSC_RETURN_IF_ERROR(f(t.observations, "observations"));
  SSC_RETURN_IF_ERROR(f(t.actions, "actions"));
  SSC_RETURN_IF_ERROR(f(t.rewards, "rewards"));
  SSC_RETURN_IF_ERROR(f(t.discounts, "discounts"));
  SSC_RETURN_IF_ERROR(f(t.behaviour_logits, "behaviour_logits"));
  SSC_RETURN_IF_ERROR(f(t.goals, "goals"));
  SSC_RETURN_IF_ERROR(f(t.episode_start, "episode_start"));
  SSC_RETURN_IF_ERROR(f(t.initial_state, "initial_state"));
  return f(t.schema, "schema");
}

// True for the generated dds_sequence_* structs.
template <class T>
inline constexpr bool kIsSequence = requires(T s) { s._buffer; s._length; };

}  // namespace ssc::dds
