// transport.*: the settings of TransportSettings (transport_config.h) and, read by name in
// node.cc, the queue and timing limits of the topics (QueueLimits).
#include "common/base/config_table.h"
#include "common/dds/transport_config.h"

namespace ssc::dds {

const ConfigTable<TransportSettings>& TransportKeys() {
  using S = TransportSettings;
  static const ConfigTable<S> table =
      ConfigTable<S>("the DDS transport (common/dds/transport_keys.cc)")
          .Field("transport.domain_id", &S::domain_id, InRange("[0,232]"),
                 "DDS domain id (232: the RTPS port mapping limit with the default port gains)")
          .Field("transport.interface", &S::interface, "network interface name or address (lo for localhost)")
          .Key("transport.hosts_file", "", "file with one peer host per line (multi-host); empty: localhost only")
          .Field("transport.max_participants", &S::max_participants, InRange("[1,119]"),
                 "MaxAutoParticipantIndex: processes per host (119: 250 ports per domain, 2 per participant, minus "
                 "the fixed ones)")
          .Key("transport.trajectory_queue", 32, InRange("[1,100000]"),
               "trajectory samples a reader buffers per writer, and the trajectories an actor's writer keeps for "
               "readers that have not acknowledged them (older ones are dropped for those readers: a stuck reader "
               "never blocks an actor); the learner's credits never let an actor run further ahead of it, so it "
               "must hold one round (actor.num_envs) (8 made small samples round-trip bound: 1.8k/s vs 6.4k/s at "
               "150 kB)")
          .Key("transport.episode_queue", 256, InRange("[1,1000000]"),
               "episode-result samples buffered per writer before backpressure")
          .Field("transport.heartbeat_interval_s", &S::heartbeat_interval_s, InRange("[0.002,10]"),
                 "reliable writers' heartbeat interval (Cyclone default 0.1): acknowledgements and repairs of lost "
                 "fragments answer heartbeats")
          .Key("transport.take_coalesce_us", 200, InRange("[0,100000]"),
               "trajectory / episode readers: after waking for a sample, wait this long so one take gets the "
               "samples right behind it (0: take at once)")
          .Field("transport.lease_s", &S::lease_s, InRange("[0.2,3600]"),
                 "liveliness lease: how soon peers notice a killed process")
          .Field("transport.security_dir", &S::security_dir,
                 "DDS Security: one host's directory from deploy/security.sh (its CA, identity, signed governance "
                 "and permissions); every process of the experiment needs one; empty: off")
          .Key("transport.write_timeout_s", 5.0, InRange("(0,3600]"),
               "max_blocking_time: how long a reliable write waits for reader capacity before it counts a drop");
  return table;
}

namespace {
const ConfigRegistrar kTransportKeys(TransportKeys());
}  // namespace

}  // namespace ssc::dds
