# ICP registration (2D and 3D): kd-tree, voxel filter, closed-form and Gauss-Newton steps.
# One translation unit per dimension (src/registration_impl.hpp holds the definitions) so the
# two Eigen-heavy instantiations build in parallel.
sextant_core_library(icp SOURCES src/icp_config.cpp src/registration_2d.cpp src/registration_3d.cpp)
