// Readers against the shared datasets (counts and values read by hand from the files, e.g.
// with sed / python struct) and against malformed files written to the test output dir.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sextant/pointcloud_io/point_cloud_file.hpp"

namespace sextant::pointcloud_io {
namespace {

const std::string kData = std::string(SEXTANT_SHARED_DATA_DIR) + "/pointclouds/";

#define REQUIRE_FILE(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << (path)

void expect_point(const Eigen::Vector3d& p, double x, double y, double z) {
  EXPECT_NEAR(p.x(), x, 1e-7);
  EXPECT_NEAR(p.y(), y, 1e-7);
  EXPECT_NEAR(p.z(), z, 1e-7);
}

TEST(IcpPointCloudIo, PcdAsciiWithNormals) {
  const std::string f = kData + "pcl_test/bun0.pcd";
  REQUIRE_FILE(f);
  PointCloud c;
  ASSERT_EQ(read_point_cloud(f, c), "");
  ASSERT_EQ(c.points.size(), 397u);
  ASSERT_EQ(c.normals.size(), 397u);
  expect_point(c.points.front(), 0.0054215998, 0.11349, 0.040748999);
  expect_point(c.normals.front(), -0.16884723, -0.45159745, -0.87609947);
  expect_point(c.points.back(), -0.077930003, 0.17516001, -0.044399999);
}

TEST(IcpPointCloudIo, PcdAsciiVersion05) {
  const std::string f = kData + "pcl_test/bun4.pcd";
  REQUIRE_FILE(f);
  PointCloud c;
  ASSERT_EQ(read_pcd(f, c), "");
  ASSERT_EQ(c.points.size(), 361u);
  EXPECT_TRUE(c.normals.empty());
  expect_point(c.points.front(), 0.053026, 0.11349, 0.077131);
  expect_point(c.points.back(), -0.046917, 0.080411, 0.022365);
}

TEST(IcpPointCloudIo, PcdBinaryWithIntensity) {
  const std::string f = kData + "velodyne_pair/251370668.pcd";
  REQUIRE_FILE(f);
  PointCloud c;
  ASSERT_EQ(read_pcd(f, c), "");
  ASSERT_EQ(c.points.size(), 69088u);
  ASSERT_EQ(c.intensities.size(), 69088u);
  // float32 values, compared at float precision.
  EXPECT_FLOAT_EQ(static_cast<float>(c.points.front().x()), 0.0031398916617035866f);
  EXPECT_FLOAT_EQ(static_cast<float>(c.points.front().y()), 2.570034980773926f);
  EXPECT_FLOAT_EQ(static_cast<float>(c.points.front().z()), -1.5241568088531494f);
  EXPECT_FLOAT_EQ(c.intensities.front(), 68.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(c.points.back().y()), 1.9261064529418945f);
  EXPECT_FLOAT_EQ(c.intensities.back(), 36.0f);
  PointCloud s;
  ASSERT_EQ(read_pcd(kData + "velodyne_pair/251371071.pcd", s), "");
  EXPECT_EQ(s.points.size(), 69792u);
}

TEST(IcpPointCloudIo, PlyAscii) {
  const std::string f = kData + "bun000.ply";
  REQUIRE_FILE(f);
  PointCloud c;
  ASSERT_EQ(read_ply(f, c), "");
  ASSERT_EQ(c.points.size(), 40256u);
  expect_point(c.points.front(), -0.06325, 0.0359793, 0.0420873);
  PointCloud d;
  ASSERT_EQ(read_point_cloud(kData + "bun045.ply", d), "");
  EXPECT_EQ(d.points.size(), 40097u);
}

TEST(IcpPointCloudIo, VtkLegacyAscii) {
  const std::string f = kData + "libpointmatcher/cloud.00000.vtk";
  REQUIRE_FILE(f);
  PointCloud c;
  ASSERT_EQ(read_vtk(f, c), "");
  ASSERT_EQ(c.points.size(), 24989u);
  expect_point(c.points.front(), -3.79521, 0.0131325, -0.95763);
  expect_point(c.points.back(), 0.438149, -0.000387187, 6.72051);
  PointCloud d;
  ASSERT_EQ(read_point_cloud(kData + "libpointmatcher/cloud.00001.vtk", d), "");
  EXPECT_EQ(d.points.size(), 25193u);
}

std::string write(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = SEXTANT_TEST_OUTPUT_DIR;
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(IcpPointCloudIo, ErrorsNameFileAndLine) {
  PointCloud c;
  const std::string pcd = write("bad.pcd",
                                "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                "POINTS 3\nDATA ascii\n1 2 3\n4 five 6\n");
  const std::string e1 = read_pcd(pcd, c);
  EXPECT_NE(e1.find(pcd + ":9:"), std::string::npos) << e1;
  EXPECT_TRUE(c.points.empty());
  const std::string short_pcd = write("short.pcd", "FIELDS x y z\nPOINTS 3\nDATA ascii\n1 2 3\n");
  EXPECT_NE(read_pcd(short_pcd, c).find("data ends after 1 of 3"), std::string::npos);
  const std::string noxyz =
      write("noxyz.pcd", "FIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nPOINTS 0\nDATA ascii\n");
  EXPECT_NE(read_pcd(noxyz, c).find("lack x, y or z"), std::string::npos);
  const std::string badtype = write("badtype.pcd", "FIELDS x y z\nTYPE F Q F\n");
  EXPECT_NE(read_pcd(badtype, c).find(badtype + ":2:"), std::string::npos);
  const std::string compressed =
      write("comp.pcd", "FIELDS x y z\nPOINTS 1\nDATA binary_compressed\n");
  EXPECT_NE(read_pcd(compressed, c).find("not supported"), std::string::npos);
  const std::string truncated_bin = write(
      "trunc.pcd",
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 2\nDATA binary\n0123456789ab");
  EXPECT_NE(read_pcd(truncated_bin, c).find("binary data ends after 1 of 2"), std::string::npos);

  const std::string ply = write("bad.ply",
                                "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                                "property float y\nproperty float z\nend_header\n1 2 3\n4 5\n");
  const std::string e2 = read_ply(ply, c);
  EXPECT_NE(e2.find(ply + ":9:"), std::string::npos) << e2;
  const std::string binply = write("bin.ply", "ply\nformat binary_little_endian 1.0\n");
  EXPECT_NE(read_ply(binply, c).find(binply + ":2:"), std::string::npos);

  const std::string vtk =
      write("bad.vtk",
            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n1 2 3 4\nx\n");
  const std::string e3 = read_vtk(vtk, c);
  EXPECT_NE(e3.find(vtk + ":7:"), std::string::npos) << e3;
  const std::string binvtk = write("bin.vtk", "# vtk DataFile Version 3.0\nt\nBINARY\n");
  EXPECT_NE(read_vtk(binvtk, c).find(binvtk + ":3:"), std::string::npos);
  // Points spread over lines arbitrarily are fine.
  const std::string okvtk = write(
      "ok.vtk",
      "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n1 2\n3 4 5 6\n");
  ASSERT_EQ(read_vtk(okvtk, c), "");
  ASSERT_EQ(c.points.size(), 2u);
  expect_point(c.points[1], 4, 5, 6);

  EXPECT_NE(read_point_cloud("/nonexistent/x.pcd", c).find("/nonexistent/x.pcd:0: cannot open"),
            std::string::npos);
  EXPECT_NE(read_point_cloud(write("x.xyz", ""), c).find("unknown extension"), std::string::npos);
}

}  // namespace
}  // namespace sextant::pointcloud_io
