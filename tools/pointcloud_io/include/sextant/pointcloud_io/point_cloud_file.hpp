#pragma once
// Readers for point-cloud files: PCD (ascii and binary; binary_compressed is reported as
// unsupported), PLY (ascii) and legacy VTK (ascii POINTS). Coordinates are returned as read
// (metres for the shared datasets), in the file's own frame.
//
// Every reader returns "" on success, else an error of the form "<file>:<line>: <what>"
// (line 0 when the problem is not tied to one line). On error the cloud is left empty.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace sextant::pointcloud_io {

struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d>
      normals;                     // empty unless the file has normal_x/y/z (PCD) or nx/ny/nz (PLY)
  std::vector<float> intensities;  // empty unless the file has an intensity field
};

[[nodiscard]] std::string read_pcd(const std::string& path, PointCloud& out);
[[nodiscard]] std::string read_ply(const std::string& path, PointCloud& out);
[[nodiscard]] std::string read_vtk(const std::string& path, PointCloud& out);
// Chooses the reader by extension (.pcd, .ply, .vtk, case-insensitive).
[[nodiscard]] std::string read_point_cloud(const std::string& path, PointCloud& out);

}  // namespace sextant::pointcloud_io
