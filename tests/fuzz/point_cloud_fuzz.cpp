// Point-cloud files (tools/pointcloud_io): PCD (ascii/binary), PLY (ascii), legacy VTK (ascii).
// Input: [format selector][file bytes]; selector % 3 = PCD, PLY, VTK, read through
// read_point_cloud() by the file's extension.
// Checks: on error the cloud is empty (point_cloud_file.hpp's promise); on success normals and
// intensities are empty or one per point.
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "sextant/pointcloud_io/point_cloud_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kNames[] = {"cloud.pcd", "cloud.ply", "cloud.vtk"};
  const std::string path = sextant::fuzz::write_scratch(kNames[data[0] % 3], data + 1, size - 1);
  sextant::pointcloud_io::PointCloud cloud;
  const std::string err = sextant::pointcloud_io::read_point_cloud(path, cloud);
  if (!err.empty()) {
    SEXTANT_FUZZ_CHECK(cloud.points.empty() && cloud.normals.empty() && cloud.intensities.empty(),
                       "a failed read left points behind: " + err);
    return 0;
  }
  const std::size_t n = cloud.points.size();
  SEXTANT_FUZZ_CHECK(cloud.normals.empty() || cloud.normals.size() == n,
                     "normals not one per point");
  SEXTANT_FUZZ_CHECK(cloud.intensities.empty() || cloud.intensities.size() == n,
                     "intensities not one per point");
  return 0;
}
