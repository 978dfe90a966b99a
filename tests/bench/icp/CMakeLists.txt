# ICP benchmarks; the PCL peer (ICP, GICP on the same clouds) only with -DSEXTANT_WITH_PCL=ON.
sextant_benchmark(bench_icp SOURCES bench_icp.cpp
  DEPS sextant::icp sextant::lidar_odometry sextant::pointcloud_io sextant::datasets sextant_icp_tools_common)
if(TARGET bench_icp AND SEXTANT_WITH_PCL)
  find_package(PCL REQUIRED COMPONENTS common registration filters kdtree search)
  target_include_directories(bench_icp SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(bench_icp PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(bench_icp PRIVATE SEXTANT_WITH_PCL=1)
endif()
