// read_octree_ot / read_octree_bt (daemons/mapper/src/octree_snapshot.cpp): real OctoMap files
// pass the mapper's walk of the header and node stream and load as OctoMap itself loads them;
// every truncation, a byte past the tree, a wrong node count and a "data" line without its
// newline are refused before OctoMap reads anything.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>

#include "sextant/mapper/octree_snapshot.hpp"

namespace {

const std::string kWorld = std::string(SEXTANT_SHARED_DATA_DIR) + "/octomap/geb079.bt";

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(OctreeFiles, RealTreesLoadAsOctomapLoadsThem) {
  const std::string bt = file_bytes(kWorld);
  ASSERT_FALSE(bt.empty()) << "missing " << kWorld;
  octomap::OcTree reference(0.1);
  {
    std::istringstream s(bt, std::ios::binary);
    ASSERT_TRUE(reference.readBinary(s));
  }
  std::unique_ptr<octomap::OcTree> from_bt;
  ASSERT_EQ(sextant::mapper::read_octree_bt(bt, from_bt), "");
  EXPECT_EQ(from_bt->size(), reference.size());
  EXPECT_EQ(from_bt->getNumLeafNodes(), reference.getNumLeafNodes());
  EXPECT_DOUBLE_EQ(from_bt->getResolution(), reference.getResolution());

  std::ostringstream out(std::ios::binary);
  ASSERT_TRUE(reference.write(out));
  const std::string ot = out.str();
  std::unique_ptr<octomap::OcTree> from_ot;
  ASSERT_EQ(sextant::mapper::read_octree_ot(ot, from_ot), "");
  EXPECT_EQ(from_ot->size(), reference.size());
  EXPECT_TRUE(*from_ot == reference);  // OcTree::operator==: same structure and values
}

TEST(OctreeFiles, TruncatedPaddedOrMiscountedStreamsAreRefused) {
  octomap::OcTree small(0.2);
  for (int i = 0; i < 40; ++i)
    small.updateNode(octomap::point3d(0.1f * i, 0.05f * i, 0.3f), i % 3 != 0);
  std::ostringstream ot_out(std::ios::binary), bt_out(std::ios::binary);
  ASSERT_TRUE(small.write(ot_out));
  ASSERT_TRUE(small.writeBinaryConst(bt_out));
  const std::string ot = ot_out.str(), bt = bt_out.str();
  std::unique_ptr<octomap::OcTree> t;
  ASSERT_EQ(sextant::mapper::read_octree_ot(ot, t), "");
  ASSERT_EQ(sextant::mapper::read_octree_bt(bt, t), "");
  // Every truncation inside the node stream (the header's own truncations fail on the header).
  for (std::size_t n = 0; n < ot.size(); ++n) {
    std::unique_ptr<octomap::OcTree> u;
    EXPECT_NE(sextant::mapper::read_octree_ot(ot.substr(0, n), u), "") << n << " of " << ot.size();
    EXPECT_EQ(u, nullptr);
  }
  for (std::size_t n = 0; n < bt.size(); ++n) {
    std::unique_ptr<octomap::OcTree> u;
    EXPECT_NE(sextant::mapper::read_octree_bt(bt.substr(0, n), u), "") << n << " of " << bt.size();
  }
  EXPECT_NE(sextant::mapper::read_octree_ot(ot + "x", t), "");
  EXPECT_NE(sextant::mapper::read_octree_bt(bt + "x", t), "");
  // The header's node count must be the stream's.
  std::string miscounted = ot;
  const std::size_t at = miscounted.find("size ");
  ASSERT_NE(at, std::string::npos);
  miscounted.replace(at, 5, "size 1");  // prepends a digit: a different count
  EXPECT_NE(sextant::mapper::read_octree_ot(miscounted, t), "");
}

// A "data" line that runs to the end of the file has no node stream after it: istream::tellg()
// returns -1 there, and a walk from that offset read before the buffer (ASan/UBSan, found by
// fuzz_octomap: tests/fuzz/crashes/octomap/*_data_line_without_newline).
TEST(OctreeFiles, DataLineWithoutNewlineIsRefused) {
  const std::string fields = "\nid OcTree\nsize 1\nres 0.1\ndata";
  using namespace std::string_literals;  // the last tail holds NULs
  for (const std::string& tail : {""s, " "s, " x"s, " \x0b\xc0\xc0\x00\x03\x00\x03\x00"s}) {
    std::unique_ptr<octomap::OcTree> t;
    EXPECT_EQ(sextant::mapper::read_octree_ot("# Octomap OcTree file" + fields + tail, t),
              "the \"data\" line has no newline")
        << '"' << tail << '"';
    EXPECT_EQ(t, nullptr);
    EXPECT_EQ(sextant::mapper::read_octree_bt("# Octomap OcTree binary file" + fields + tail, t),
              "the \"data\" line has no newline")
        << '"' << tail << '"';
    EXPECT_EQ(t, nullptr);
  }
}

}  // namespace
