#include "common/dds/node.h"

#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <type_traits>
#include <random>

#include <fmt/format.h>

#include "common/base/log.h"

namespace ssc::dds {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

uint64_t RandomRunId() {
  std::random_device rd;
  const uint64_t t = static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  uint64_t v = (uint64_t(rd()) << 32) ^ rd() ^ (t * 0x9E3779B97F4A7C15ull) ^ uint64_t(getpid());
  return v == 0 ? 1 : v;
}

// Multi-megabyte samples are serialised into, and received into, fresh heap buffers. With
// glibc's defaults each such buffer is a new mmap and its first touch page-faults 512 times
// per 2 MB: measured here, that cut trajectory throughput to a quarter. Serving them from the
// (reused) heap instead keeps the pages mapped. Process-wide, once; the heap's peak size is
// still bounded by the bounded DDS queues.
void TuneMallocForLargeSamples() {
  static const bool once = [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc maximum on 64-bit
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    return true;
  }();
  (void)once;
}

}  // namespace

const char* TopicName(ParamsTopic t) {
  return t == ParamsTopic::kSolver ? kSolverParamsTopic : kSetterParamsTopic;
}

Result<std::unique_ptr<Node>> Node::Create(const Config& cfg, std::string role, uint32_t id,
                                           const NodeOptions& options) {
  std::unique_ptr<Node> n(new Node());
  n->role_ = std::move(role);
  n->id_ = id;
  n->run_id_ = RandomRunId();
  n->start_s_ = Now();
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  n->host_ = host;
  n->rejects_ = std::make_shared<RejectCounters>();
  n->readers_ = std::make_shared<ReaderSet>();
  SSC_ASSIGN_OR_RETURN(n->transport_, TransportFromConfig(cfg));
  n->limits_.trajectory_queue = static_cast<int>(cfg.Int("transport.trajectory_queue"));
  n->limits_.episode_queue = static_cast<int>(cfg.Int("transport.episode_queue"));
  n->limits_.write_timeout_s = cfg.Float("transport.write_timeout_s");
  n->limits_.take_coalesce_s = double(cfg.Int("transport.take_coalesce_us")) * 1e-6;  // checked with transport.*
  SSC_RETURN_IF_ERROR(ApplyTransport(n->transport_, options.xml_copy_path));
  TuneMallocForLargeSamples();

  SSC_ASSIGN_OR_RETURN(
      n->participant_,
      Entity::Adopt(dds_create_participant(static_cast<dds_domainid_t>(n->transport_.domain_id), nullptr, nullptr),
                    fmt::format("creating DDS participant (domain {}, interface '{}')", n->transport_.domain_id,
                                n->transport_.interface)));
  {
    Qos q = PartitionQos(n->transport_.partition);
    SSC_ASSIGN_OR_RETURN(n->publisher_, Entity::Adopt(dds_create_publisher(n->participant_.get(), q.get(), nullptr),
                                                      "creating publisher"));
    SSC_ASSIGN_OR_RETURN(n->subscriber_, Entity::Adopt(dds_create_subscriber(n->participant_.get(), q.get(), nullptr),
                                                       "creating subscriber"));
  }
  return n;
}

Node::~Node() {
  // Readers still alive here (their owners outlive the Node, against the rule in dds.h) are
  // deleted with the participant: drain them first for the same reason as in reader_set.h.
  if (readers_ && readers_->size() > 0) log::Warn("DDS node deleted before {} of its readers", readers_->size());
  ScopedDrainer drainer(readers_);
  topics_.clear();
  subscriber_.Reset();
  publisher_.Reset();
  participant_.Reset();
}

template <class Msg>
Result<dds_entity_t> Node::Topic(const std::string& name, Profile profile) {
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second.get();
  Qos q = TopicQos(profile, limits_);
  dds_entity_t t = 0;
  if constexpr (std::is_same_v<Msg, Trajectory>) {
    ddsi_sertype* st = NewTrajectorySertype();
    t = dds_create_topic_sertype(participant_.get(), name.c_str(), &st, q.get(), nullptr, nullptr);
    if (t < 0) {
      st->ops->free(st);  // not taken over on failure
    } else {
      sertypes_[name] = st;  // the sertype Cyclone uses (ours, or an equal one it already had)
    }
  } else {
    t = dds_create_topic(participant_.get(), TopicTraits<Msg>::Descriptor(), name.c_str(), q.get(), nullptr);
  }
  SSC_ASSIGN_OR_RETURN(Entity topic, Entity::Adopt(t, "creating topic '" + name + "'"));
  const dds_entity_t h = topic.get();
  topics_.emplace(name, std::move(topic));
  return h;
}

template <class Msg>
Result<TopicWriter<Msg>> Node::MakeWriter(const std::string& topic, Profile profile, WriterHistory history) {
  SSC_ASSIGN_OR_RETURN(dds_entity_t t, Topic<Msg>(topic, profile));
  Qos q = WriterQos(profile, limits_, history);
  SSC_ASSIGN_OR_RETURN(Entity w, Entity::Adopt(dds_create_writer(publisher_.get(), t, q.get(), nullptr),
                                               "creating writer on '" + topic + "'"));
  auto st = sertypes_.find(topic);
  return TopicWriter<Msg>(std::move(w), topic, st == sertypes_.end() ? nullptr : st->second);
}

template <class Msg>
Result<TopicReader<Msg>> Node::MakeReader(const std::string& topic, Profile profile,
                                          typename TopicReader<Msg>::Validator validator) {
  SSC_ASSIGN_OR_RETURN(dds_entity_t t, Topic<Msg>(topic, profile));
  Qos q = ReaderQos(profile, limits_);
  SSC_ASSIGN_OR_RETURN(Entity r, Entity::Adopt(dds_create_reader(subscriber_.get(), t, q.get(), nullptr),
                                               "creating reader on '" + topic + "'"));
  const double coalesce_s = (profile == Profile::kTrajectory || profile == Profile::kEpisodeResult) ? limits_.take_coalesce_s : 0.0;
  return TopicReader<Msg>::Create(std::move(r), topic, std::move(validator), readers_, coalesce_s, rejects_);
}

Result<TopicWriter<Trajectory>> Node::TrajectoryWriter(WriterHistory history) {
  return MakeWriter<Trajectory>(kTrajectoryTopic, Profile::kTrajectory, history);
}

Result<TopicReader<Trajectory>> Node::TrajectoryReader(const TrajectoryShape& shape, GoalBox goal_box) {
  auto v = std::make_shared<TrajectoryValidator>(shape, rejects_, std::move(goal_box));
  return MakeReader<Trajectory>(kTrajectoryTopic, Profile::kTrajectory,
                                [v](const Trajectory& t) { return v->Accept(t); });
}

Result<TopicWriter<EpisodeResult>> Node::EpisodeResultWriter() {
  return MakeWriter<EpisodeResult>(kEpisodeResultTopic, Profile::kEpisodeResult);
}

Result<TopicReader<EpisodeResult>> Node::EpisodeResultReader(const EpisodeShape& shape) {
  auto v = std::make_shared<EpisodeValidator>(shape, rejects_);
  return MakeReader<EpisodeResult>(kEpisodeResultTopic, Profile::kEpisodeResult,
                                   [v](const EpisodeResult& e) { return v->Accept(e); });
}

Result<TopicWriter<Parameters>> Node::ParametersWriter(ParamsTopic which) {
  return MakeWriter<Parameters>(TopicName(which), Profile::kParameters);
}

Result<TopicReader<Parameters>> Node::ParametersReader(ParamsTopic which, uint64_t expected_layout_hash,
                                                       size_t expected_size, std::string expected_model) {
  auto v = std::make_shared<ParametersValidator>(expected_layout_hash, expected_size, rejects_,
                                                 std::move(expected_model));
  return MakeReader<Parameters>(TopicName(which), Profile::kParameters,
                                [v](const Parameters& p) { return v->Accept(p); });
}

Result<TopicWriter<Credits>> Node::CreditsWriter() { return MakeWriter<Credits>(kCreditsTopic, Profile::kCredits); }

Result<TopicReader<Credits>> Node::CreditsReader() {
  auto v = std::make_shared<CreditsValidator>(rejects_);
  return MakeReader<Credits>(kCreditsTopic, Profile::kCredits, [v](const Credits& c) { return v->Accept(c); });
}

Result<TopicWriter<StatusMessage>> Node::StatusWriter() {
  return MakeWriter<StatusMessage>(kStatusTopic, Profile::kStatus);
}

Result<TopicReader<StatusMessage>> Node::StatusReader() {
  auto v = std::make_shared<StatusValidator>(rejects_);
  return MakeReader<StatusMessage>(kStatusTopic, Profile::kStatus,
                                   [v](const StatusMessage& s) { return v->Accept(s); });
}

Status Node::PublishStatus(TopicWriter<StatusMessage>& writer, const std::string& counters_json,
                           const std::string& last_error) {
  StatusMessage m{};
  Borrow(m.role, role_);
  m.id = id_;
  Borrow(m.host, host_);
  m.pid = static_cast<int32_t>(getpid());
  m.uptime_s = Now() - start_s_;
  Borrow(m.counters_json, counters_json);
  Borrow(m.last_error, last_error);
  m.schema = kSchemaVersion;
  return writer.Write(m);
}

}  // namespace ssc::dds
