# ICP registration (2D and 3D): kd-tree, voxel filter, closed-form and Gauss-Newton steps.
sextant_core_library(icp SOURCES src/icp_config.cpp src/registration.cpp)
