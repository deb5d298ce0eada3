// Checkpoints: parameters, optimizer state, named counters, RNG state and free-form
// metadata in one file, written atomically (temp file in the same folder, fsync, rename,
// fsync of the folder).
//
// File format (little-endian):
//   "SSCCKPT1" magic (8 bytes) | u32 format version | u64 payload size | u64 FNV-1a 64 of
//   the payload | payload
// payload: u64 layout hash, layout entries (name, rank, dims), params, optimizer kind,
// optimizer steps, optimizer slots, counters (name, i64), has-rng flag + RNG state, metadata.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/nn/optim.h"
#include "common/nn/params.h"

namespace ssc::nn {

struct Checkpoint {
  uint64_t layout_hash = 0;
  std::vector<ParamEntry> layout;  // names and shapes (offsets recomputed), for diagnostics
  std::vector<float> params;
  std::string optimizer_kind;       // "" when no optimizer is stored
  int64_t optimizer_steps = 0;
  std::vector<float> optimizer_slots;
  std::map<std::string, int64_t> counters;  // e.g. version, updates, frames
  std::optional<Rng::State> rng;
  std::string metadata;
};

// Captures the store (and optimizer, if given).
Checkpoint MakeCheckpoint(const ParamStore& store, const Optimizer* optimizer);
// Applies a checkpoint: checks layout and optimizer kind/sizes first and changes nothing
// unless everything matches.
Status RestoreCheckpoint(const Checkpoint& ckpt, ParamStore& store, Optimizer* optimizer);

std::vector<uint8_t> SerializeCheckpoint(const Checkpoint& ckpt);
// DataLoss for a bad magic, a truncated file or a checksum mismatch.
Result<Checkpoint> ParseCheckpoint(std::span<const uint8_t> bytes);

// Atomic write: `path`.tmp in the same folder, fsync, rename over `path`, fsync the folder.
Status WriteCheckpoint(const std::filesystem::path& path, const Checkpoint& ckpt);
Result<Checkpoint> ReadCheckpoint(const std::filesystem::path& path);

// A folder of numbered checkpoints "ckpt-<step, 12 digits>.ssc"; keeps the newest `keep`.
class CheckpointDir {
 public:
  explicit CheckpointDir(std::filesystem::path dir, int keep = 3);
  // Writes checkpoint number `step` (creating the folder), then deletes all but the newest
  // `keep` files.
  Status Save(int64_t step, const Checkpoint& ckpt);
  // The newest checkpoint that reads back valid; corrupt ones are skipped (and logged).
  // NotFound if there is none.
  Result<Checkpoint> LoadNewest() const;
  // Existing checkpoint files, oldest first.
  std::vector<std::filesystem::path> List() const;
  // A fresh run in a folder that holds an earlier run's checkpoints: moves them into the
  // subfolder `earlier-<label>` (out of List(), LoadNewest() and the pruning, so the earlier
  // run's higher steps neither evict the new run's checkpoints nor get resumed in their
  // place). Returns that subfolder, or an empty path when there was nothing to move.
  Result<std::filesystem::path> SetAside(const std::string& label);
  std::filesystem::path PathFor(int64_t step) const;

 private:
  std::filesystem::path dir_;
  int keep_;
};

}  // namespace ssc::nn
