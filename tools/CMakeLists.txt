# The components, in dependency order.
sextant_add_components(
  datasets map_picture pointcloud_io simulator lidar3d_simulator logplayer pointcloud_log
  map_tools trajectory_eval icp_tools odometry_calibration color_training track_render launch
  monitor lcmlog_dump spy)
