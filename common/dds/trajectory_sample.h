// The Trajectory topic's sample and the trajectory it carries (common/trajectory/trajectory.h):
// the one place the topic's fields are spelled out, once in IDL (= CDR) order for the
// serializers (VisitTrajectoryFields) and once by name for the view <-> sample mapping.
//
//   sending:   dds::Trajectory m = TrajectorySample(unroll.view(), {actor_id, env_index, run_id, seq});
//              writer.WriteShared(m, owner, room_before, room_after);  // or writer.Write(m)
//   receiving: TrajectoryView v = ViewOf(*loaned);  // spans into the received bytes (cdr_view.h)
//
// Neither copies a field: the sample borrows the view's memory and the view the sample's.
#pragma once

#include <cstdint>

#include "common/base/status.h"
#include "common/dds/messages.h"
#include "common/trajectory/trajectory.h"

namespace ssc::dds {

// The fields of a Trajectory sample that are not the trajectory itself (its routing header).
struct TrajectoryHeader {
  uint32_t actor_id = 0;
  uint16_t env_index = 0;
  uint64_t run_id = 0;    // random per actor process start
  uint64_t sequence = 0;  // per writer, strictly increasing from 0
};

// The sample for TopicWriter<Trajectory>::Write / WriteShared: `h`, v's shape, policy version
// and kSchemaVersion, with every sequence pointing at v's memory (valid while that is; with
// WriteShared the observations are sent from it without a copy). v's lengths must match its
// shape and its dims fit the header's 16-bit fields (programmer errors otherwise).
Trajectory TrajectorySample(const TrajectoryView& v, const TrajectoryHeader& h);

// The shape a sample's header fields state.
TrajectoryShape ShapeOf(const Trajectory& t);

// A sample's trajectory: spans over its sequences (a received sample's point into its
// serialized bytes, cdr_view.h), shape from its header. Valid while `t`'s buffers are.
TrajectoryView ViewOf(const Trajectory& t);

// A Trajectory's fields in IDL (= CDR) order: f(field, name) for each, stopping at the first
// error. The one list the in-place reader (cdr_view.cc) and the writer (trajectory_sertype.cc)
// share; the IDL is the only other.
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
  SSC_RETURN_IF_ERROR(f(t.truncated, "truncated"));
  SSC_RETURN_IF_ERROR(f(t.initial_state, "initial_state"));
  return f(t.schema, "schema");
}

// True for the generated dds_sequence_* structs.
template <class T>
inline constexpr bool kIsSequence = requires(T s) { s._buffer; s._length; };

}  // namespace ssc::dds
