#pragma once
// Cell agreement of two ROS map_server maps on disk, for the mapper daemon tests; a file that
// does not read is a test failure naming it.
#include <gtest/gtest.h>

#include <sextant/io/ros_map.hpp>
#include <string>

#include "sextant/map_tools/grid_compare.hpp"

namespace mapper_test {

inline sextant::map_tools::GridComparison compare_map_files(const std::string& a,
                                                            const std::string& b) {
  sextant::map_io::GridMap ma, mb;
  sextant::map_tools::GridComparison c;
  EXPECT_EQ(sextant::map_io::read_ros_map(a, ma), "");
  EXPECT_EQ(sextant::map_io::read_ros_map(b, mb), "");
  EXPECT_EQ(sextant::map_tools::compare_grids(ma, mb, c), "");
  return c;
}

}  // namespace mapper_test
