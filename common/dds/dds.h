// ssc::dds — the DDS layer: typed topics over Cyclone DDS for the actor, the learners and the
// tools. Include this header only.
//
//   ssc::Config cfg = ...;                                        // transport.*, experiment.name
//   SSC_ASSIGN_OR_RETURN(auto node, ssc::dds::Node::Create(cfg, "actor", actor_id));
//
//   // actor
//   SSC_ASSIGN_OR_RETURN(auto traj_w, node->TrajectoryWriter());
//   ssc::TrajectoryShape shape{T, H, W, C, A, G, S};             // common/trajectory/trajectory.h
//   ssc::dds::BufferPool pool(shape.observations_size(), ssc::dds::kTrajectoryHeadroom,
//                             ssc::dds::TrajectoryTailroom(shape));
//   pool.Unshare(buf);                   // a buffer no in-flight sample holds; record the
//   ssc::TrajectoryView v{shape, version, {pool.Payload(buf), n}, ...};  // observations there
//   ssc::dds::Trajectory t = ssc::dds::TrajectorySample(v, {actor_id, env_index, node->run_id(), seq++});
//   ssc::Status s = traj_w.WriteShared(t, buf, pool.headroom(), pool.tailroom());  // sent from buf,
//                                        // no copy; or traj_w.Write(t), which serializes a copy.
//                                        // Both block when the learner is behind (backpressure);
//                                        // kUnavailable after transport.write_timeout_s (a drop).
//                                        // actor::UnrollBuffer does the pool part (view()).
//   SSC_ASSIGN_OR_RETURN(auto params_r, node->ParametersReader(ssc::dds::ParamsTopic::kSolver, hash));
//   SSC_ASSIGN_OR_RETURN(auto newest, params_r.TakeNewest());     // non-blocking, newest only
//   if (newest) Load(ssc::dds::AsSpan((*newest)->blob), (*newest)->version);
//
//   // solver learner
//   SSC_ASSIGN_OR_RETURN(auto traj_r, node->TrajectoryReader(shape));  // what samples must have
//   std::vector<ssc::dds::Loaned<ssc::dds::Trajectory>> batch;
//   auto n = traj_r.Take(batch, B - batch.size(), /*timeout_s=*/1.0);  // kCancelled on SIGTERM
//   ssc::TrajectoryView v = ssc::dds::ViewOf(batch[0].get());   // spans into the received
//                                                                 // bytes: no copy (cdr_view.h)
//   node->rejects().ToJson();                                     // dropped samples by reason
//
// Topics, QoS and validation: messages.h, qos_profiles.h, validate.h. The trajectory sample
// and its view: trajectory_sample.h; its wire format and zero-copy send: trajectory_sertype.h.
// Transport XML: transport_config.h. RAII owners and error translation: entity.h. Lifetimes:
// Loaned samples before their reader, readers and writers before their Node.
#pragma once

#include "common/dds/buffer_pool.h"
#include "common/dds/entity.h"
#include "common/dds/messages.h"
#include "common/dds/node.h"
#include "common/dds/qos_profiles.h"
#include "common/dds/topic.h"
#include "common/dds/trajectory_sample.h"
#include "common/dds/transport_config.h"
#include "common/dds/validate.h"
