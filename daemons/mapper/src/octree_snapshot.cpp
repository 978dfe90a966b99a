#include "sextant/mapper/octree_snapshot.hpp"

#include <filesystem>
#include <sstream>

#include <sextant/map_io/atomic_file.hpp>

namespace sextant::mapper {

void serialize_octree_binary(const octomap::OcTree& tree, std::string& out) {
  std::ostringstream s(std::ios::binary);
  (void)tree.writeBinaryConst(s);
  out = std::move(s).str();
}

std::string save_octree_snapshot(const std::string& dir, const octomap::OcTree& tree, std::string& buffer) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  const std::filesystem::path d(dir);
  {
    std::ostringstream s(std::ios::binary);
    if (!tree.write(s)) return (d / "map3d.ot").string() + ": OcTree::write failed";
    buffer = std::move(s).str();
  }
  if (std::string e = map_io::write_file_atomically(d / "map3d.ot", buffer); !e.empty()) return e;
  serialize_octree_binary(tree, buffer);
  return map_io::write_file_atomically(d / "map3d.bt", buffer);
}

std::string load_octree_snapshot(const std::string& dir, std::unique_ptr<octomap::OcTree>& out) {
  const std::filesystem::path ot = std::filesystem::path(dir) / "map3d.ot";
  const std::filesystem::path bt = std::filesystem::path(dir) / "map3d.bt";
  std::string bytes;
  if (std::filesystem::exists(ot)) {
    if (std::string e = map_io::read_whole_file(ot, bytes); !e.empty()) return e;
    std::istringstream s(bytes, std::ios::binary);
    std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(s));
    auto* tree = dynamic_cast<octomap::OcTree*>(t.get());
    if (tree == nullptr) return ot.string() + ": not an OcTree (.ot) file";
    (void)t.release();
    out.reset(tree);
    return "";
  }
  if (!std::filesystem::exists(bt)) return "absent";
  if (std::string e = map_io::read_whole_file(bt, bytes); !e.empty()) return e;
  std::istringstream s(bytes, std::ios::binary);
  auto tree = std::make_unique<octomap::OcTree>(0.1);  // readBinary sets the file's resolution
  if (!tree->readBinary(s)) return bt.string() + ": not a binary OcTree (.bt) file";
  out = std::move(tree);
  return "";
}

}  // namespace sextant::mapper
