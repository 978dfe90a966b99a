// sextant-map-compare: free/occupied/unknown agreement of two maps: two ROS grids (YAML) cell by
// cell at the same world positions, or two OctoMap trees (.bt/.ot) leaf by leaf.
#include <octomap/OcTree.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sextant/io/ros_map.hpp>
#include <string>

#include "sextant/map_tools/grid_compare.hpp"
#include "sextant/map_tools/octree_compare.hpp"

namespace {
void usage(std::FILE* f) {
  std::fprintf(
      f,
      "Usage: sextant-map-compare A B [--min-agreement F]\n"
      "  A, B        both ROS map YAML files, or both OctoMap .bt/.ot files\n"
      "  --min-agreement F   exit 1 if the agreement (of cells known in either map) is below F\n"
      "Prints counts of both free / both occupied / disagreeing / known in one map only, and the\n"
      "agreement. Grid cells are occupied at >= 50%%; tree voxels by each tree's threshold.\n");
}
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
  std::string a, b;
  double min_agreement = -1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      usage(stdout);
      return 0;
    }
    if (s == "--min-agreement") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "error: --min-agreement needs a value\n");
        return 2;
      }
      char* end = nullptr;
      min_agreement = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(min_agreement >= 0.0 && min_agreement <= 1.0)) {
        std::fprintf(stderr, "error: --min-agreement: want 0..1\n");
        return 2;
      }
    } else if (!s.empty() && s[0] == '-') {
      std::fprintf(stderr, "error: unknown option '%s' (see --help)\n", s.c_str());
      return 2;
    } else if (a.empty())
      a = s;
    else if (b.empty())
      b = s;
    else {
      std::fprintf(stderr, "error: more than two maps given\n");
      return 2;
    }
  }
  if (b.empty()) {
    std::fprintf(stderr, "error: give two maps (see --help)\n");
    return 2;
  }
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
  if (min_agreement >= 0.0 && agreement < min_agreement) {
    std::fprintf(stderr, "agreement %.5f below --min-agreement %.5f\n", agreement, min_agreement);
    return 1;
  }
  return 0;
}
