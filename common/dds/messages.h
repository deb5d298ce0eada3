// The topic types (generated from idl/ssc_topics.idl) seen from C++: short aliases, the topic
// names, per-type traits, and zero-copy views over the generated sequences.
//
// Reading: `std::span<const uint8_t> obs = AsSpan(traj.observations);` views the received
// bytes in place. Writing: `Borrow(msg.observations, my_vector)` points the sequence at the
// caller's buffer (nothing is copied until dds_write serialises it; the buffer must outlive
// the Write call; trajectories can skip that copy with WriteShared, see topic.h).
// `Borrow(msg.model, my_string)` does the same for a string field.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "ssc_topics.h"

namespace ssc::dds {

using Trajectory = ssc_idl_Trajectory;
using EpisodeResult = ssc_idl_EpisodeResult;
using Parameters = ssc_idl_Parameters;
using StatusMessage = ssc_idl_Status;  // "Status" is taken by ssc::Status
using Credits = ssc_idl_Credits;
using ActorCredit = ssc_idl_ActorCredit;

inline constexpr uint32_t kSchemaVersion = ssc_idl_kSchemaVersion;

inline constexpr const char* kTrajectoryTopic = "ssc_trajectory";
inline constexpr const char* kEpisodeResultTopic = "ssc_episode_result";
inline constexpr const char* kSolverParamsTopic = "ssc_solver_params";
inline constexpr const char* kSetterParamsTopic = "ssc_setter_params";
inline constexpr const char* kStatusTopic = "ssc_status";
inline constexpr const char* kCreditsTopic = "ssc_credits";

// Where an episode's goal came from (the IDL enum, carried in EpisodeResult.goal_source). Its
// name is the metrics category ("success_oracle", the progress line's "oracle=0.83") and the
// value of actor.goal_source; kEval names the fixed eval distribution, which trains nothing.
using GoalSource = ssc_idl_GoalSource;
inline constexpr GoalSource kGoalUniform = ssc_idl_GOAL_SOURCE_UNIFORM;
inline constexpr GoalSource kGoalOracle = ssc_idl_GOAL_SOURCE_ORACLE;
inline constexpr GoalSource kGoalSetter = ssc_idl_GOAL_SOURCE_SETTER;
inline constexpr GoalSource kGoalDesired = ssc_idl_GOAL_SOURCE_DESIRED;
inline constexpr GoalSource kGoalGan = ssc_idl_GOAL_SOURCE_GOAL_GAN;
inline constexpr GoalSource kGoalEval = ssc_idl_GOAL_SOURCE_EVAL;
// Every source, in enum order: the categories metrics report.
inline constexpr GoalSource kGoalSources[] = {kGoalUniform, kGoalOracle, kGoalSetter, kGoalDesired, kGoalGan, kGoalEval};

constexpr const char* GoalSourceName(GoalSource s) {
  switch (s) {
    case ssc_idl_GOAL_SOURCE_UNIFORM: return "uniform";
    case ssc_idl_GOAL_SOURCE_ORACLE: return "oracle";
    case ssc_idl_GOAL_SOURCE_SETTER: return "setter";
    case ssc_idl_GOAL_SOURCE_DESIRED: return "desired";
    case ssc_idl_GOAL_SOURCE_GOAL_GAN: return "goal_gan";
    case ssc_idl_GOAL_SOURCE_EVAL: return "eval";
  }
  return "unknown";
}
constexpr bool IsKnownGoalSource(int v) { return v >= kGoalUniform && v <= kGoalEval; }

template <class Msg>
struct TopicTraits;
template <>
struct TopicTraits<Trajectory> {
  static const dds_topic_descriptor_t* Descriptor() { return &ssc_idl_Trajectory_desc; }
};
template <>
struct TopicTraits<EpisodeResult> {
  static const dds_topic_descriptor_t* Descriptor() { return &ssc_idl_EpisodeResult_desc; }
};
template <>
struct TopicTraits<Parameters> {
  static const dds_topic_descriptor_t* Descriptor() { return &ssc_idl_Parameters_desc; }
};
template <>
struct TopicTraits<StatusMessage> {
  static const dds_topic_descriptor_t* Descriptor() { return &ssc_idl_Status_desc; }
};
template <>
struct TopicTraits<Credits> {
  static const dds_topic_descriptor_t* Descriptor() { return &ssc_idl_Credits_desc; }
};

// Element type of a generated dds_sequence_* struct.
template <class Seq>
using SeqElement = std::remove_pointer_t<decltype(Seq::_buffer)>;

template <class Seq>
std::span<const SeqElement<Seq>> AsSpan(const Seq& seq) {
  if (seq._buffer == nullptr) return {};
  return {seq._buffer, seq._length};
}
template <class Seq>
std::span<SeqElement<Seq>> AsMutableSpan(Seq& seq) {
  if (seq._buffer == nullptr) return {};
  return {seq._buffer, seq._length};
}

// Points `seq` at caller memory for a write (no copy, not released by DDS).
template <class Seq, class T>
void Borrow(Seq& seq, std::span<T> data) {
  static_assert(std::is_same_v<std::remove_const_t<T>, SeqElement<Seq>>, "element type mismatch");
  seq._buffer = const_cast<SeqElement<Seq>*>(data.data());
  seq._length = static_cast<uint32_t>(data.size());
  seq._maximum = static_cast<uint32_t>(data.size());
  seq._release = false;
}
template <class Seq, class T>
void Borrow(Seq& seq, const std::vector<T>& data) {
  Borrow(seq, std::span<const T>(data));
}
inline void Borrow(char*& field, const std::string& s) { field = const_cast<char*>(s.c_str()); }
// std::vector<bool> has no contiguous storage: episode flags travel as std::vector<uint8_t>.
inline void BorrowBools(dds_sequence_bool& seq, std::span<const uint8_t> flags) {
  static_assert(sizeof(bool) == sizeof(uint8_t));
  seq._buffer = reinterpret_cast<bool*>(const_cast<uint8_t*>(flags.data()));
  seq._length = seq._maximum = static_cast<uint32_t>(flags.size());
  seq._release = false;
}

}  // namespace ssc::dds
