# ICP benchmarks; the PCL peer (ICP, GICP on the same clouds) only with -DSEXTANT_WITH_PCL=ON.
# kiss_icp_radish.py, the KISS-ICP peer of the 2D lidar odometry, is a manual script (it needs the
# pip package kiss-icp): CMake neither builds nor runs it (tools/icp_tools/README.md).
sextant_benchmark(bench_icp SOURCES bench_icp.cpp
  DEPS sextant::icp sextant::lidar_odometry sextant::pointcloud_io sextant::datasets sextant_icp_tools_common)
if(TARGET bench_icp AND SEXTANT_WITH_PCL)
  find_package(PCL REQUIRED COMPONENTS common registration kdtree search)
  # PCL's headers live in their own translation unit; GCC 12 reports a false -Warray-bounds
  # inside the SSE loads of PCL's inlined Eigen code (transformation_estimation_svd.hpp).
  target_sources(bench_icp PRIVATE pcl_peer.cpp)
  set_source_files_properties(pcl_peer.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
  target_include_directories(bench_icp SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(bench_icp PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(bench_icp PRIVATE SEXTANT_WITH_PCL=1)
endif()
