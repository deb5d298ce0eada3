// ssc::dds — the DDS layer: typed topics over Cyclone DDS for the actor, the learners and the
// tools. Include this header only.
//
//   ssc::Config cfg = ...;                                        // transport.*, experiment.name
//   SSC_ASSIGN_OR_RETURN(auto node, ssc::dds::Node::Create(cfg, "actor", actor_id));
//
//   // actor
//   SSC_ASSIGN_OR_RETURN(auto traj_w, node->TrajectoryWriter());
//   ssc::dds::Trajectory t{};                                     // generated C struct
//   t.actor_id = actor_id; t.run_id = node->run_id(); t.sequence = seq++; ...
//   ssc::dds::BufferPool pool(n, ssc::dds::kTrajectoryHeadroom, ssc::dds::TrajectoryTailroom(T, A, G, S));
//   pool.Unshare(buf);                   // a buffer no in-flight sample holds; fill n bytes at
//   t.observations._buffer = pool.Payload(buf); ...            // pool.Payload(buf) (buffer_pool.h)
//   t.schema = ssc::dds::kSchemaVersion;
//   ssc::Status s = traj_w.WriteShared(t, buf, pool.headroom(), pool.tailroom());  // sent from buf,
//                                        // no copy; or traj_w.Write(t), which serializes a copy.
//                                        // Both block when the learner is behind (backpressure);
//                                        // kUnavailable after transport.write_timeout_s (a drop)
//   SSC_ASSIGN_OR_RETURN(auto params_r, node->ParametersReader(ssc::dds::ParamsTopic::kSolver, hash));
//   SSC_ASSIGN_OR_RETURN(auto newest, params_r.TakeNewest());     // non-blocking, newest only
//   if (newest) Load(ssc::dds::AsSpan((*newest)->blob), (*newest)->version);
//
//   // solver learner
//   SSC_ASSIGN_OR_RETURN(auto traj_r, node->TrajectoryReader({H, W, C, T, A, G, S}));
//   std::vector<ssc::dds::Loaned<ssc::dds::Trajectory>> batch;
//   auto n = traj_r.Take(batch, B - batch.size(), /*timeout_s=*/1.0);  // kCancelled on SIGTERM
//   std::span<const uint8_t> obs = ssc::dds::AsSpan(batch[0]->observations);  // in the received
//                                                                 // bytes: no copy (cdr_view.h)
//   node->rejects().ToJson();                                     // dropped samples by reason
//
// Topics, QoS and validation: messages.h, qos_profiles.h, validate.h. The trajectory wire
// format and its zero-copy send: trajectory_sertype.h. Transport XML:
// transport_config.h. RAII owners and error translation: entity.h. Lifetimes: Loaned samples
// before their reader, readers and writers before their Node.
#pragma once

#include "common/dds/buffer_pool.h"
#include "common/dds/entity.h"
#include "common/dds/messages.h"
#include "common/dds/node.h"
#include "common/dds/qos_profiles.h"
#include "common/dds/topic.h"
#include "common/dds/transport_config.h"
#include "common/dds/validate.h"
