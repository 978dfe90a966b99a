#include "sextant/mapper/verified_snapshot.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sextant/io/atomic_file.hpp>
#include <sextant/io/ros_map.hpp>
#include <sstream>

#include "sextant/mapper/grid_snapshot.hpp"
#include "sextant/mapper/octree_snapshot.hpp"

namespace sextant::mapper {
namespace {
namespace fs = std::filesystem;

constexpr const char* kMagic = "sextant-mapper-restore 1";
constexpr const char* kGridYaml = "grid.yaml";
constexpr const char* kGridPgm = "grid.pgm";
constexpr const char* kOctree = "map3d.ot";

std::string crc_hex(std::uint32_t c) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", c);
  return buf;
}

std::string fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return dir.string() + ": open: " + std::strerror(errno);
  const int r = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  return r == 0 ? "" : dir.string() + ": fsync: " + std::strerror(err);
}

// Appends "file <name> <size> <crc>" for the file as written.
std::string list_file(const fs::path& dir, const char* name, std::string& manifest,
                      std::string& bytes) {
  if (std::string e = map_io::read_whole_file(dir / name, bytes); !e.empty()) return e;
  manifest += std::string("file ") + name + " " + std::to_string(bytes.size()) + " " +
              crc_hex(crc32_of(bytes)) + "\n";
  return "";
}

struct Manifest {
  ResumeState resume;
  struct Entry {
    std::string name;
    unsigned long long size = 0;
    std::uint32_t crc = 0;
  };
  std::vector<Entry> files;
  [[nodiscard]] const Entry* find(const std::string& n) const {
    for (const Entry& e : files)
      if (e.name == n) return &e;
    return nullptr;
  }
};

// Parses and checks the manifest text (its own checksum first). "" or the reason.
std::string parse_manifest(const std::string& text, Manifest& m) {
  const std::string key = "manifest_crc32 ";
  const std::size_t at = text.rfind(key);
  if (at == std::string::npos || (at > 0 && text[at - 1] != '\n'))
    return "no manifest_crc32 line (truncated?)";
  const std::string body = text.substr(0, at);
  std::string tail = text.substr(at + key.size());
  while (!tail.empty() && (tail.back() == '\n')) tail.pop_back();
  if (tail != crc_hex(crc32_of(body))) return "manifest checksum mismatch (corrupted)";
  std::istringstream in(body);
  std::string line;
  if (!std::getline(in, line) || line != kMagic)
    return "not a snapshot manifest (want '" + std::string(kMagic) + "')";
  bool have_grid_utime = false, have_octree_utime = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "grid_utime" || word == "octree_utime") {
      long long v = 0;
      if (!(ls >> v)) return "bad line '" + line + "'";
      (word == "grid_utime" ? m.resume.grid_utime : m.resume.octree_utime) = v;
      (word == "grid_utime" ? have_grid_utime : have_octree_utime) = true;
    } else if (word == "file") {
      Manifest::Entry e;
      std::string crc;
      if (!(ls >> e.name >> e.size >> crc) || crc.size() != 8) return "bad line '" + line + "'";
      char* end = nullptr;
      e.crc = static_cast<std::uint32_t>(std::strtoul(crc.c_str(), &end, 16));
      if (end != crc.c_str() + crc.size()) return "bad line '" + line + "'";
      if (e.name != kGridYaml && e.name != kGridPgm && e.name != kOctree)
        return "unknown file '" + e.name + "'";
      m.files.push_back(e);
    } else {
      return "bad line '" + line + "'";
    }
  }
  if (!have_grid_utime || !have_octree_utime) return "grid_utime or octree_utime missing";
  if ((m.find(kGridYaml) == nullptr) != (m.find(kGridPgm) == nullptr))
    return "grid.yaml without grid.pgm";
  return "";
}
}  // namespace

std::uint32_t crc32_of(std::string_view bytes) noexcept {
  return static_cast<std::uint32_t>(::crc32_z(
      ::crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
}

std::string save_verified_snapshot(const std::string& dir,
                                   const occupancy_grid::OccupancyGrid* grid,
                                   const octomap::OcTree* tree, const ResumeState& resume,
                                   std::vector<std::int8_t>& scratch, std::string& buffer) {
  const fs::path root(dir);
  const fs::path next = root / "restore.next";
  const fs::path current = root / "restore";
  std::error_code ec;
  fs::remove_all(next, ec);
  if (ec) return next.string() + ": " + ec.message();
  fs::create_directories(next, ec);
  if (ec) return next.string() + ": " + ec.message();
  std::string manifest = std::string(kMagic) + "\n";
  manifest +=
      "grid_utime " + std::to_string(grid != nullptr ? resume.grid_utime : INT64_MIN) + "\n";
  manifest +=
      "octree_utime " + std::to_string(tree != nullptr ? resume.octree_utime : INT64_MIN) + "\n";
  if (grid != nullptr) {
    map_io::GridMap m = grid_header(*grid);
    m.cells.swap(scratch);
    m.cells.resize(static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height));
    std::string err;
    if (!grid->export_occupancy(m.cells)) err = "grid export failed";
    map_io::RosMapWriteOptions raw;
    raw.mode = map_io::PixelMode::kRaw;
    if (err.empty()) err = map_io::write_ros_map(next / kGridYaml, m, raw);
    m.cells.swap(scratch);
    if (!err.empty()) return err;
    if (std::string e = list_file(next, kGridYaml, manifest, buffer); !e.empty()) return e;
    if (std::string e = list_file(next, kGridPgm, manifest, buffer); !e.empty()) return e;
  }
  if (tree != nullptr) {
    std::ostringstream s(std::ios::binary);
    if (!tree->write(s)) return (next / kOctree).string() + ": OcTree::write failed";
    buffer = std::move(s).str();
    if (std::string e = map_io::write_file_atomically(next / kOctree, buffer); !e.empty()) return e;
    manifest += std::string("file ") + kOctree + " " + std::to_string(buffer.size()) + " " +
                crc_hex(crc32_of(buffer)) + "\n";
  }
  manifest += "manifest_crc32 " + crc_hex(crc32_of(manifest)) + "\n";
  // write_file_atomically fsyncs the file and restore.next/ itself.
  if (std::string e = map_io::write_file_atomically(next / "manifest", manifest); !e.empty())
    return e;
  // The commit: one atomic exchange (or rename for the first snapshot), then <dir> fsynced.
  if (fs::exists(current, ec)) {
    if (::renameat2(AT_FDCWD, next.c_str(), AT_FDCWD, current.c_str(), RENAME_EXCHANGE) != 0) {
      if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP)
        return current.string() + ": renameat2(RENAME_EXCHANGE): " + std::strerror(errno);
      // A filesystem without the exchange (NFS): two renames. Between them only restore.prev
      // exists, which remove_interrupted_snapshot() puts back at the next start.
      const fs::path prev = root / "restore.prev";
      fs::remove_all(prev, ec);
      if (::rename(current.c_str(), prev.c_str()) != 0)
        return current.string() + ": rename: " + std::strerror(errno);
      if (std::string e = fsync_dir(root); !e.empty()) return e;
      if (::rename(next.c_str(), current.c_str()) != 0)
        return current.string() + ": rename: " + std::strerror(errno);
      if (std::string e = fsync_dir(root); !e.empty()) return e;
      fs::remove_all(prev, ec);
      return ec ? prev.string() + ": " + ec.message() : "";
    }
  } else if (::rename(next.c_str(), current.c_str()) != 0) {
    return current.string() + ": rename: " + std::strerror(errno);
  }
  if (std::string e = fsync_dir(root); !e.empty()) return e;
  fs::remove_all(next, ec);  // the previous snapshot
  if (ec) return next.string() + ": " + ec.message();
  return "";
}

RestoreResult load_verified_snapshot(const std::string& dir, occupancy_grid::OccupancyGrid& grid,
                                     double octree_resolution,
                                     std::unique_ptr<octomap::OcTree>& tree) {
  RestoreResult r;
  const fs::path current = fs::path(dir) / "restore";
  const std::string where = current.string();
  std::error_code ec;
  if (!fs::exists(current, ec)) {
    // Map files without a verified snapshot (an older mapper's, or copied in by hand) are not
    // restored: nothing vouches that they are complete or belong together.
    for (const char* legacy : {"map.yaml", "map3d.ot", "resume.txt"})
      if (fs::exists(fs::path(dir) / legacy, ec)) {
        r.kind = RestoreResult::Kind::kRefused;
        r.message =
            dir + "/" + legacy + " has no verified snapshot (" + where + "/manifest): not restored";
        return r;
      }
    r.message = "no snapshot in " + dir;
    return r;
  }
  r.kind = RestoreResult::Kind::kRefused;
  auto refuse = [&](const std::string& why) {
    r.message = "snapshot " + where + " refused, nothing restored: " + why;
    return r;
  };
  std::string text;
  if (std::string e = map_io::read_whole_file(current / "manifest", text); !e.empty())
    return refuse(e);
  Manifest m;
  if (std::string e = parse_manifest(text, m); !e.empty()) return refuse("manifest: " + e);
  std::string yaml_bytes, pgm_bytes, octree_bytes;
  for (const Manifest::Entry& f : m.files) {
    std::string& into = f.name == kOctree     ? octree_bytes
                        : f.name == kGridYaml ? yaml_bytes
                                              : pgm_bytes;
    // Bounded by the manifest's size, not the image readers' bound: an octree may be larger
    // than any map image, and a file larger than its manifest says is refused unread.
    if (std::string e =
            map_io::read_whole_file(current / f.name, into, static_cast<std::size_t>(f.size));
        !e.empty())
      return refuse(e);
    if (into.size() != f.size)
      return refuse(f.name + ": " + std::to_string(into.size()) + " bytes, the manifest says " +
                    std::to_string(f.size) + " (truncated or replaced)");
    if (crc32_of(into) != f.crc) return refuse(f.name + ": checksum mismatch (corrupted)");
  }
  // Parse everything before touching the maps.
  map_io::GridMap gm;
  const bool has_grid = m.find(kGridYaml) != nullptr;
  if (has_grid) {
    // From the verified bytes, never from a file the YAML names: grid.yaml's `image` must be
    // the grid.pgm the manifest checked (another name would load an unverified image).
    const std::string yaml_name = (current / kGridYaml).string();
    map_io::RosMapMetadata meta;
    if (std::string e = map_io::parse_ros_map_yaml(yaml_bytes, yaml_name, meta); !e.empty())
      return refuse(e);
    if (meta.image != kGridPgm)
      return refuse(yaml_name + ": field 'image': '" + meta.image + "', the snapshot's image is " +
                    kGridPgm);
    map_io::GrayImage img;
    if (std::string e = map_io::parse_pgm(pgm_bytes, (current / kGridPgm).string(), img);
        !e.empty())
      return refuse(e);
    gm = map_io::ros_map_from_image(img, meta);
  }
  std::unique_ptr<octomap::OcTree> t;
  if (m.find(kOctree) != nullptr) {
    if (std::string e = read_octree_ot(octree_bytes, t); !e.empty())
      return refuse(std::string(kOctree) + ": " + e);
    // The .ot header holds the resolution as text: compare relatively.
    if (std::abs(t->getResolution() - octree_resolution) > 1e-9 * octree_resolution)
      return refuse(std::string(kOctree) + ": resolution " + std::to_string(t->getResolution()) +
                    " m, octree_resolution is " + std::to_string(octree_resolution) + " m");
  }
  if (has_grid) {
    if (std::string e = restore_grid_cells(gm, kGridYaml, grid); !e.empty()) return refuse(e);
  }
  r.kind = RestoreResult::Kind::kRestored;
  r.grid = has_grid;
  r.octree = t != nullptr;
  r.resume.grid_utime = has_grid ? m.resume.grid_utime : INT64_MIN;
  r.resume.octree_utime = t ? m.resume.octree_utime : INT64_MIN;
  r.message = "snapshot " + where + " verified and restored:";
  r.message +=
      has_grid ? " grid (scans up to " + std::to_string(r.resume.grid_utime) + " us)" : " no grid";
  r.message += t ? ", octree of " + std::to_string(t->size()) + " nodes (clouds up to " +
                       std::to_string(r.resume.octree_utime) + " us)"
                 : ", no octree";
  tree = std::move(t);
  return r;
}

bool remove_interrupted_snapshot(const std::string& dir, std::string& error) {
  const fs::path root(dir);
  const fs::path next = root / "restore.next", current = root / "restore",
                 prev = root / "restore.prev";
  std::error_code ec;
  bool found = false;
  if (fs::exists(next, ec)) {
    found = true;
    fs::remove_all(next, ec);
    if (ec) error = next.string() + ": " + ec.message();
  }
  if (fs::exists(prev, ec)) {
    found = true;
    // The two-rename commit stopped between its renames: restore.prev is the last committed
    // snapshot when restore/ is missing, else the one it replaced.
    if (fs::exists(current, ec)) {
      fs::remove_all(prev, ec);
      if (ec) error = prev.string() + ": " + ec.message();
    } else if (::rename(prev.c_str(), current.c_str()) != 0) {
      error = prev.string() + ": rename: " + std::strerror(errno);
    }
  }
  return found;
}

}  // namespace sextant::mapper
