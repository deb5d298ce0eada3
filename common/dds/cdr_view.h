// Zero-copy views of received trajectories, episode results and parameters: the reader takes the serialized sample
// (dds_takecdr) and fills the generated C struct with pointers into the CDR bytes instead of
// letting Cyclone deserialize it, which copies every bulk sequence once more. At 2 MB a sample
// that copy is ~1/4 of the receiving process's CPU per sample (tests/bench/transport).
//
// Supported encodings: little-endian plain CDR (XCDR1, what Cyclone 0.10 writes for @final
// types) and little-endian plain CDR2 (XCDR2, max alignment 4). Anything else, a truncated
// buffer, a length that overruns it, a misaligned sequence, a boolean that is not 0/1, an enum
// value without an enumerator or a string without its terminator is an error naming the field:
// the reader counts it as "malformed_cdr" and drops the sample. Bytes after the last field are
// ignored (CDR pads a sample to a multiple of 4). Nothing here reads past `size`; what the
// values mean is validate.h's to check. tests/bench/fuzz fuzzes both together.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/base/status.h"
#include "common/dds/messages.h"
#include "common/dds/trajectory_sample.h"

namespace ssc::dds {

// `data` points at the 4-byte encapsulation header. On success every sequence of `out` points
// into `data` (`_release` false): `out` is valid while `data` is, and so is ViewOf(*out), the
// trajectory it carries (trajectory_sample.h).
Status ParseTrajectoryCdr(const uint8_t* data, size_t size, Trajectory* out);
// The same for the other bulk topics; Parameters.model points at the string in `data`.
Status ParseEpisodeResultCdr(const uint8_t* data, size_t size, EpisodeResult* out);
Status ParseParametersCdr(const uint8_t* data, size_t size, Parameters* out);

}  // namespace ssc::dds
