// sextant-map-compare: free/occupied/unknown agreement of two maps: two ROS grids (YAML) cell by
// cell at the same world positions, or two OctoMap trees (.bt/.ot) leaf by leaf.
#include <octomap/OcTree.h>

#include <cstdio>
#include <memory>
#include <sextant/io/ros_map.hpp>
#include <string>

#include "sextant/io/params.hpp"
#include "sextant/map_tools/grid_compare.hpp"
#include "sextant/map_tools/octree_compare.hpp"

namespace {

struct Options {
  std::string map_a, map_b;
  double min_agreement = 0.0;  // agreement is in [0, 1]: 0 never fails
};

const char* kAbout =
    "Free/occupied/unknown agreement of two maps: both ROS map YAML files (cell by cell at the\n"
    "same world positions), or both OctoMap .bt/.ot files (leaf by leaf). Prints counts of both\n"
    "free / both occupied / disagreeing / known in one map only, and the agreement (of the cells\n"
    "known in either map). Grid cells are occupied at >= 50%; tree voxels by each tree's\n"
    "threshold. Exit status: 0 ok, 1 unreadable map or agreement below --min-agreement, 2 usage\n"
    "error (a grid given with a tree too).";

bool ends_with(const std::string& s, const char* e) {
  const std::string suf(e);
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}
std::unique_ptr<octomap::OcTree> read_tree(const std::string& path, std::string& err) {
  if (ends_with(path, ".bt")) {
    auto t = std::make_unique<octomap::OcTree>(0.1);
    if (!t->readBinary(path)) {
      err = path + ": cannot read binary OcTree";
      return nullptr;
    }
    return t;
  }
  std::unique_ptr<octomap::AbstractOcTree> a(octomap::AbstractOcTree::read(path));
  auto* t = dynamic_cast<octomap::OcTree*>(a.get());
  if (t == nullptr) {
    err = path + ": not an OcTree .ot file";
    return nullptr;
  }
  (void)a.release();
  return std::unique_ptr<octomap::OcTree>(t);
}
}  // namespace

int main(int argc, char** argv) {
  Options o;
  sextant::io::ParamTable p;
  p.add_positional("map_a", "first map (ROS map YAML, or OctoMap .bt/.ot)", &o.map_a);
  p.add_positional("map_b", "second map, of the same kind", &o.map_b);
  p.add("min_agreement", "exit 1 if the agreement is below this", &o.min_agreement, 0.0, 1.0);
  sextant::io::parse_command_line_or_exit(p, argc, argv, "sextant-map-compare", kAbout);
  const std::string& a = o.map_a;
  const std::string& b = o.map_b;
  const bool trees = ends_with(a, ".bt") || ends_with(a, ".ot");
  if (trees != (ends_with(b, ".bt") || ends_with(b, ".ot"))) {
    std::fprintf(stderr, "error: cannot compare a grid with a tree\n");
    return 2;
  }
  unsigned long long both_free, both_occ, flips, only_a, only_b, known;
  double agreement;
  if (trees) {
    std::string err;
    auto ta = read_tree(a, err);
    if (!ta) {
      std::fprintf(stderr, "error: %s\n", err.c_str());
      return 1;
    }
    auto tb = read_tree(b, err);
    if (!tb) {
      std::fprintf(stderr, "error: %s\n", err.c_str());
      return 1;
    }
    const auto c = sextant::map_tools::compare_octrees(*ta, *tb);
    if (!c.same_resolution) {
      std::fprintf(stderr, "error: resolutions differ (%g vs %g)\n", ta->getResolution(),
                   tb->getResolution());
      return 1;
    }
    both_free = c.both_free;
    both_occ = c.both_occupied;
    flips = c.a_free_b_occupied + c.a_occupied_b_free;
    only_a = c.only_a;
    only_b = c.only_b;
    known = c.known_either();
    agreement = c.agreement();
    std::printf("leaf-by-leaf (finest level): log-odds differing %llu, max difference %g\n",
                static_cast<unsigned long long>(c.log_odds_mismatch), c.max_log_odds_difference);
  } else {
    sextant::map_io::GridMap ga, gb;
    if (const std::string e = sextant::map_io::read_ros_map(a, ga); !e.empty()) {
      std::fprintf(stderr, "error: %s\n", e.c_str());
      return 1;
    }
    if (const std::string e = sextant::map_io::read_ros_map(b, gb); !e.empty()) {
      std::fprintf(stderr, "error: %s\n", e.c_str());
      return 1;
    }
    sextant::map_tools::GridComparison c;
    if (const std::string e = sextant::map_tools::compare_grids(ga, gb, c); !e.empty()) {
      std::fprintf(stderr, "error: %s\n", e.c_str());
      return 1;
    }
    both_free = c.both_free;
    both_occ = c.both_occupied;
    flips = c.a_free_b_occupied + c.a_occupied_b_free;
    only_a = c.only_a;
    only_b = c.only_b;
    known = c.known_either();
    agreement = c.agreement();
  }
  std::printf(
      "known in either %llu: both free %llu, both occupied %llu, free/occupied disagree %llu,"
      " only A %llu, only B %llu; agreement %.5f\n",
      known, both_free, both_occ, flips, only_a, only_b, agreement);
  if (agreement < o.min_agreement) {
    std::fprintf(stderr, "agreement %.5f below --min-agreement %.5f\n", agreement, o.min_agreement);
    return 1;
  }
  return 0;
}
