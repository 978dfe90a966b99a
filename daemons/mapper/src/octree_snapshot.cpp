#include "sextant/mapper/octree_snapshot.hpp"

#include <octomap/AbstractOcTree.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <sextant/io/atomic_file.hpp>
#include <sstream>

namespace sextant::mapper {
namespace {

constexpr int kTreeDepth = 16;  // OcTree's levels below the root (octomap::OcTreeBaseImpl)

// The header AbstractOcTree::readHeader / OcTree::readBinary accept: lines of "id <name>",
// "size <n>", "res <r>", "# comments", ended by the "data" line. Sets `data_at` to the first
// byte of the node stream.
std::string read_header(const std::string& bytes, const char* first_line, std::size_t& data_at,
                        std::size_t& size) {
  std::istringstream s(bytes, std::ios::binary);
  std::string line;
  if (!std::getline(s, line) || line.rfind(first_line, 0) != 0)
    return std::string("the first line is not \"") + first_line + "\"";
  std::string id;
  double res = 0.0;
  bool have_size = false;
  std::string token;
  while (s >> token) {
    if (token == "data") {
      std::getline(s, line);  // as OctoMap: the rest of the "data" line
      // A line that runs to the end of the file leaves eofbit set, and tellg() then returns -1
      // (a node stream "starting" at SIZE_MAX); a file written by OctoMap ends it with '\n'.
      if (!s || s.eof()) return "the \"data\" line has no newline";
      data_at = static_cast<std::size_t>(s.tellg());
      // "1" is OctoMap's old name of OcTree (AbstractOcTree::createTree accepts it).
      if (id != "OcTree" && id != "1") return "id is \"" + id + "\", not OcTree";
      if (!(std::isfinite(res) && res > 0.0)) return "res is not a positive number";
      if (!have_size) return "no size line";
      return "";
    }
    if (token.front() == '#') {
      std::getline(s, line);
    } else if (token == "id") {
      s >> id;
    } else if (token == "res") {
      s >> res;
    } else if (token == "size") {
      long long n = -1;
      s >> n;
      if (!s || n < 0) return "size is not a count";
      size = static_cast<std::size_t>(n);
      have_size = true;
    } else {
      return "unknown header line \"" + token + "\"";
    }
    if (!s) return "header line \"" + token + "\" has no value";
  }
  return "no \"data\" line";
}

// Node records of AbstractOcTree::read: a 4-byte value and a child bit mask, children in order.
bool walk_ot(const std::string& b, std::size_t& at, int depth, std::size_t& nodes) {
  if (depth > kTreeDepth || b.size() - at < 5) return false;
  float value = 0.0f;  // log-odds, as OcTreeNode::readData reads it (host byte order)
  std::memcpy(&value, b.data() + at, sizeof value);
  if (!std::isfinite(value)) return false;
  const auto children = static_cast<unsigned char>(b[at + 4]);
  at += 5;
  ++nodes;
  if (depth == kTreeDepth && children != 0) return false;
  for (int i = 0; i < 8; ++i)
    if ((children >> i) & 1U)
      if (!walk_ot(b, at, depth + 1, nodes)) return false;
  return true;
}

// Inner-node records of OcTree::readBinary: two bytes, 2 bits per child (0 none, 1 free leaf,
// 2 occupied leaf, 3 inner node whose record follows, in child order).
bool walk_bt(const std::string& b, std::size_t& at, int depth, std::size_t& nodes) {
  if (depth >= kTreeDepth || b.size() - at < 2) return false;
  const unsigned bits =
      static_cast<unsigned char>(b[at]) | (static_cast<unsigned char>(b[at + 1]) << 8U);
  at += 2;
  ++nodes;
  for (int i = 0; i < 8; ++i) {
    const unsigned child = (bits >> (2 * i)) & 3U;
    if (child == 1 || child == 2) ++nodes;
    if (child == 3 && !walk_bt(b, at, depth + 1, nodes)) return false;
  }
  return true;
}

std::string check_stream(const std::string& bytes, std::size_t at, std::size_t size, bool binary) {
  std::size_t nodes = 0;
  // An empty tree is written as its header alone.
  if (at == bytes.size() && size == 0) return "";
  if (!(binary ? walk_bt(bytes, at, 0, nodes) : walk_ot(bytes, at, 0, nodes)))
    return "the node stream is truncated, deeper than 16 levels or holds a non-finite value";
  if (at != bytes.size()) return std::to_string(bytes.size() - at) + " bytes after the tree";
  if (nodes != size)
    return "the header says " + std::to_string(size) + " nodes, the stream holds " +
           std::to_string(nodes);
  return "";
}

}  // namespace

std::string read_octree_ot(const std::string& bytes, std::unique_ptr<octomap::OcTree>& tree) {
  std::size_t at = 0, size = 0;
  if (std::string e = read_header(bytes, "# Octomap OcTree file", at, size); !e.empty()) return e;
  if (std::string e = check_stream(bytes, at, size, false); !e.empty()) return e;
  std::istringstream s(bytes, std::ios::binary);
  std::unique_ptr<octomap::AbstractOcTree> a(octomap::AbstractOcTree::read(s));
  auto* ot = dynamic_cast<octomap::OcTree*>(a.get());
  if (ot == nullptr) return "not an OcTree (.ot) file";
  (void)a.release();
  tree.reset(ot);
  return "";
}

std::string read_octree_bt(const std::string& bytes, std::unique_ptr<octomap::OcTree>& tree) {
  std::size_t at = 0, size = 0;
  if (std::string e = read_header(bytes, "# Octomap OcTree binary file", at, size); !e.empty())
    return e;
  if (std::string e = check_stream(bytes, at, size, true); !e.empty()) return e;
  std::istringstream s(bytes, std::ios::binary);
  auto t = std::make_unique<octomap::OcTree>(0.1);
  if (!t->readBinary(s)) return "OcTree::readBinary failed";
  tree = std::move(t);
  return "";
}

void serialize_octree_binary(const octomap::OcTree& tree, std::string& out) {
  std::ostringstream s(std::ios::binary);
  (void)tree.writeBinaryConst(s);
  out = std::move(s).str();
}

std::string save_octree_snapshot(const std::string& dir, const octomap::OcTree& tree,
                                 std::string& buffer) {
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

}  // namespace sextant::mapper
