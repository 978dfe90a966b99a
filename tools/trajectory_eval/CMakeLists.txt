# Trajectory evaluation: reference poses for Radish raw logs, ATE/RPE, TUM export, PNG, and the
# offline particle-filter evaluation (sextant-localize-eval).
add_library(sextant_trajectory_eval STATIC
  src/trajectory.cpp
  src/trajectory_metrics.cpp
  src/radish_log.cpp
  src/map_from_log.cpp
  src/offline_localization.cpp
  src/localization_trials.cpp
  src/odometry_repair.cpp
  src/trajectory_png.cpp)
target_include_directories(sextant_trajectory_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sextant_trajectory_eval
  PUBLIC sextant::particle_filter sextant::datasets sextant::io_map sextant::occupancy_grid
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs sextant::map_picture)
sextant_target_warnings(sextant_trajectory_eval)
add_library(sextant::trajectory_eval ALIAS sextant_trajectory_eval)

add_executable(sextant-localize-eval src/localize_eval_main.cpp)
target_link_libraries(sextant-localize-eval PRIVATE sextant::trajectory_eval sextant::io_params)
sextant_target_warnings(sextant-localize-eval)

# The MRPT peer of the filter (mrpt_localization.hpp, `--peer mrpt`), only with
# -DSEXTANT_WITH_MRPT=ON: its own library, so MRPT reaches only the targets that ask for it.
if(SEXTANT_WITH_MRPT)
  find_package(mrpt-slam REQUIRED)
  add_library(sextant_trajectory_eval_mrpt STATIC src/mrpt_localization.cpp)
  target_link_libraries(sextant_trajectory_eval_mrpt PUBLIC sextant::trajectory_eval PRIVATE mrpt::slam)
  sextant_target_warnings(sextant_trajectory_eval_mrpt)
  add_library(sextant::trajectory_eval_mrpt ALIAS sextant_trajectory_eval_mrpt)
  target_link_libraries(sextant-localize-eval PRIVATE sextant::trajectory_eval_mrpt)
  target_compile_definitions(sextant-localize-eval PRIVATE SEXTANT_WITH_MRPT=1)
endif()

add_executable(sextant-traj-eval src/traj_eval_main.cpp)
target_link_libraries(sextant-traj-eval PRIVATE sextant::trajectory_eval sextant::io_params)
sextant_target_warnings(sextant-traj-eval)

# POSE_ESTIMATE (or any pose2d_t channel) of an LCM log -> TUM trajectory file.
add_executable(sextant-localizer-tum src/poses_to_tum_main.cpp)
target_link_libraries(sextant-localizer-tum PRIVATE sextant::lcmtypes sextant::io_lcm_log sextant::io_params)
sextant_target_warnings(sextant-localizer-tum)
