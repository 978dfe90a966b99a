# The benchmark folders.
sextant_add_components(icp localizer mapper tracker wheel_odometry)
