// The trajectory topic's own Cyclone DDS sertype, so an actor publishes an unroll without
// copying its observations into a serialized buffer first.
//
// With the generated descriptor, dds_write serializes the whole sample (2 MB at 72x96) into
// one contiguous buffer: ~15% of a publishing process's CPU per sample (tests/bench/transport).
// A "gathered" serdata instead holds three pieces: the fields up to the observations' length
// (owned), the observation bytes (the caller's, kept alive by a shared owner until Cyclone
// drops the sample, i.e. every reader has acknowledged it) and the fields after them (owned).
// Cyclone sends a sample as fragments and asks for each fragment's bytes in one piece; only the
// two fragments that straddle a piece boundary are copied (into a temporary).
//
// Everything else behaves as the generated type: received samples are one contiguous owned
// buffer (dds_takecdr + cdr_view.h read them in place), dds_write copies and dds_take
// deserializes with the generated marshalling ops, the key is actor_id, and the wire format is
// the same little-endian plain CDR (XCDR1) Cyclone writes, so processes interoperate with any
// reader of the generated type by topic and type name.
#pragma once

#include <memory>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include "common/dds/messages.h"
#include "common/trajectory/trajectory.h"

namespace ssc::dds {

// A new sertype named like the generated type; dds_create_topic_sertype takes it over.
ddsi_sertype* NewTrajectorySertype();

// A serialized sample of type `type` (a trajectory sertype) whose observation bytes are
// msg.observations' buffer, not a copy. `keep` must own that buffer; the serdata holds it
// until Cyclone frees the sample. The other fields are copied. Pass the result to
// dds_writecdr, which takes the reference.
//
// If the buffer has at least kTrajectoryHeadroom writable bytes before the observations and
// TrajectoryTailroom(shape) after them (`room_before`, `room_after`), the other fields are
// serialized into that room and the whole sample is one piece of the caller's buffer: no
// fragment is copied at all. Otherwise they are separate pieces.
ddsi_serdata* NewGatheredTrajectory(const ddsi_sertype* type, const Trajectory& msg, std::shared_ptr<const void> keep,
                                    size_t room_before = 0, size_t room_after = 0);

// Room an observation buffer needs around it for a one-piece sample (see above).
inline constexpr size_t kTrajectoryHeadroom = 64;
size_t TrajectoryTailroom(const TrajectoryShape& shape);

// True when `d` is a gathered trajectory serdata (for tests: the write took the zero-copy path).
bool IsGatheredTrajectory(const ddsi_serdata* d);

}  // namespace ssc::dds
