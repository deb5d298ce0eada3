// One process's presence on the DDS network: the participant (configured from the
// experiment config), a publisher and a subscriber in the experiment's partition, the topics,
// and factories for the typed writers/readers with their QoS profile and validator.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "common/base/config.h"
#include "common/dds/credits.h"
#include "common/dds/entity.h"
#include "common/dds/qos_profiles.h"
#include "common/dds/reader_set.h"
#include "common/dds/topic.h"
#include "common/dds/transport_config.h"
#include "common/dds/validate.h"

namespace ssc::dds {

enum class ParamsTopic { kSolver, kSetter };
const char* TopicName(ParamsTopic t);

struct NodeOptions {
  // If non-empty, a copy of the generated Cyclone XML is written here (for the record).
  std::string xml_copy_path;
};

class Node {
 public:
  // Validates transport.*, sets CYCLONEDDS_URI and creates the participant. `role` and `id`
  // name this process in status messages ("actor", 3).
  static Result<std::unique_ptr<Node>> Create(const Config& cfg, std::string role, uint32_t id,
                                              const NodeOptions& options = {});
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  ~Node();

  // kKeepLastQueue: never waits for a reader (qos_profiles.h); for actors under flow control.
  Result<TopicWriter<Trajectory>> TrajectoryWriter(WriterHistory history = WriterHistory::kProfile);
  Result<TopicReader<Trajectory>> TrajectoryReader(const TrajectoryShape& shape, GoalBox goal_box = {});
  Result<TopicWriter<EpisodeResult>> EpisodeResultWriter();
  Result<TopicReader<EpisodeResult>> EpisodeResultReader(const EpisodeShape& shape);
  Result<TopicWriter<Parameters>> ParametersWriter(ParamsTopic which);
  // expected_layout_hash / expected_size 0, expected_model empty: not checked.
  Result<TopicReader<Parameters>> ParametersReader(ParamsTopic which, uint64_t expected_layout_hash,
                                                   size_t expected_size = 0, std::string expected_model = {});
  Result<TopicWriter<Credits>> CreditsWriter();
  Result<TopicReader<Credits>> CreditsReader();
  Result<TopicWriter<StatusMessage>> StatusWriter();
  Result<TopicReader<StatusMessage>> StatusReader();

  // Publishes this process's heartbeat (role, id, host, pid, uptime + the given fields).
  Status PublishStatus(TopicWriter<StatusMessage>& writer, const std::string& counters_json,
                       const std::string& last_error = "");

  const std::string& role() const { return role_; }
  uint32_t id() const { return id_; }
  // Random per process start: a restarted actor or learner gets a new one.
  uint64_t run_id() const { return run_id_; }
  const std::string& host() const { return host_; }
  const TransportSettings& transport() const { return transport_; }
  const QosLimits& limits() const { return limits_; }
  // Samples dropped by every validator of this node, by reason.
  RejectCounters& rejects() { return *rejects_; }
  std::shared_ptr<RejectCounters> shared_rejects() const { return rejects_; }
  dds_entity_t participant() const { return participant_.get(); }

 private:
  Node() = default;
  // The topic `name` of type Msg, created on first use (with the type's own sertype if it has one).
  template <class Msg>
  Result<dds_entity_t> Topic(const std::string& name, Profile profile);
  template <class Msg>
  Result<TopicWriter<Msg>> MakeWriter(const std::string& topic, Profile profile,
                                      WriterHistory history = WriterHistory::kProfile);
  template <class Msg>
  Result<TopicReader<Msg>> MakeReader(const std::string& topic, Profile profile,
                                      typename TopicReader<Msg>::Validator validator);

  std::string role_;
  uint32_t id_ = 0;
  uint64_t run_id_ = 0;
  std::string host_;
  double start_s_ = 0;
  TransportSettings transport_;
  QosLimits limits_;
  std::shared_ptr<RejectCounters> rejects_;
  std::shared_ptr<ReaderSet> readers_;  // live readers, kept drained while any reader is deleted
  // Creation order: participant, publisher, subscriber, topics (destroyed in reverse).
  Entity participant_;
  Entity publisher_;
  Entity subscriber_;
  std::map<std::string, Entity> topics_;
  std::map<std::string, const ddsi_sertype*> sertypes_;  // topics with their own sertype (owned by Cyclone)
};

}  // namespace ssc::dds
