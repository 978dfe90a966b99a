#pragma once
// The snapshot a restart restores, committed and verified as a whole: <dir>/restore/ holds
// grid.yaml + grid.pgm (ROS map_server, mode raw: the 0..100 / -1 cell values), map3d.ot
// (OcTree::write, full log-odds) and `manifest`, which lists the newest scan and cloud time the
// maps contain (the resume point) and the size and CRC-32 of every file, and ends with its own
// CRC-32. A save writes a complete new snapshot into <dir>/restore.next/ (every file fsynced),
// then exchanges the two folders with one renameat2(RENAME_EXCHANGE) (rename(2) for the first;
// two renames through restore.prev/ where the filesystem has no exchange) and fsyncs <dir>: a
// reader, or a restart after kill -9 or power loss, sees either the previous snapshot or the new
// one, never a mix. restore.next/ left by an interrupted save is removed at start. A restore reads
// and checks everything (manifest checksum, every file's size and checksum, the grid's geometry
// against the configured grid, the tree's resolution) before it changes anything: the snapshot is
// restored whole, with its resume point, or not at all.
#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sextant/mapper/resume_state.hpp"
#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace sextant::mapper {

// Writes and commits a snapshot of `grid` (nullptr = none) and `tree` (nullptr = none) with
// `resume`. `scratch` is reused for the cell export. "" or an error naming the file.
[[nodiscard]] std::string save_verified_snapshot(
    const std::string& dir, const occupancy_grid::OccupancyGrid* grid, const octomap::OcTree* tree,
    const ResumeState& resume, std::vector<std::int8_t>& scratch, std::string& buffer);

struct RestoreResult {
  enum class Kind { kAbsent, kRestored, kRefused };
  Kind kind = Kind::kAbsent;
  // kRestored: what was restored; kRefused: why not (names the file and the check that failed).
  std::string message;
  bool grid = false;    // the grid was restored
  bool octree = false;  // `tree` was set
  ResumeState resume;   // kRestored: the snapshot's resume point (INT64_MIN for an absent map)
};

// Verifies <dir>/restore and, only when every check passes, loads the grid into `grid` and the
// tree into `tree` (whose resolution must be `octree_resolution` [m]). On kAbsent and kRefused
// neither is touched.
[[nodiscard]] RestoreResult load_verified_snapshot(const std::string& dir,
                                                   occupancy_grid::OccupancyGrid& grid,
                                                   double octree_resolution,
                                                   std::unique_ptr<octomap::OcTree>& tree);

// Removes <dir>/restore.next (a save interrupted before its commit) and finishes a commit
// interrupted on a filesystem without RENAME_EXCHANGE (<dir>/restore.prev). True if there was
// either; `error` gets "<path>: <reason>" when one cannot be removed.
bool remove_interrupted_snapshot(const std::string& dir, std::string& error);

// CRC-32 (zlib's, the ISO-HDLC polynomial) of `bytes`.
[[nodiscard]] std::uint32_t crc32_of(std::string_view bytes) noexcept;

}  // namespace sextant::mapper
