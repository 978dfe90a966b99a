# The components, in dependency order.
sextant_add_components(
  runtime mapper localizer icp_odometry odometry tracker)
