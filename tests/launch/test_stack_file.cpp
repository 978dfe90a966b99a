// sextant-launch's stack file reader and executable lookup (tools/launch/stack_file.hpp):
// quoting, paths relative to the stack file, comments, and the lookup order bin-dir ->
// next to the launcher -> build tree -> PATH, on executables made in a scratch folder.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sextant/launch/stack_file.hpp"

namespace {
namespace fs = std::filesystem;
using namespace sextant::launch;

const fs::path kDir = fs::path(SEXTANT_TEST_OUTPUT_DIR);

void write(const fs::path& p, const std::string& text, bool exec = false) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  ::chmod(p.c_str(), exec ? 0755 : 0644);
}

TEST(StackFile, WordsSplitOnWhitespaceAndQuotesGroup) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_words(""), V{});
  EXPECT_EQ(split_words("  --a  1\t--b "), (V{"--a", "1", "--b"}));
  EXPECT_EQ(split_words("--name 'two words' \"x y\"z"), (V{"--name", "two words", "x yz"}));
  EXPECT_EQ(split_words("''"), V{""});  // an empty quoted word is a word
  EXPECT_EQ(split_words("--q \"it's\""), (V{"--q", "it's"}));
  EXPECT_FALSE(split_words("--a 'open").has_value());
}

TEST(StackFile, ReadsSectionsPathsAndComments) {
  const fs::path dir = kDir / "read";
  write(dir / "conf" / "mapper.conf", "scan_in = A\n");
  write(dir / "stack.conf",
        "# a stack\n"
        "lcm-url = udpm://239.255.76.67:7667?ttl=0   # on this host\n"
        "\n"
        "[ mapper ]  # spaces inside the brackets are allowed\n"
        "config = conf/mapper.conf\n"
        "args = --scan_in 'A B' --tag=x#y\n"
        "[localizer]\n"
        "exec = bin/loc\n");
  StackFile s;
  ASSERT_EQ(read_stack_file((dir / "stack.conf").string(), s), std::nullopt);
  EXPECT_EQ(s.lcm_url, "udpm://239.255.76.67:7667?ttl=0");
  ASSERT_EQ(s.daemons.size(), 2u);
  EXPECT_EQ(s.daemons[0].daemon, "mapper");
  EXPECT_EQ(s.daemons[0].line, 4);
  EXPECT_EQ(s.daemons[0].config, (fs::absolute(dir) / "conf" / "mapper.conf").lexically_normal());
  EXPECT_EQ(s.daemons[0].args, (std::vector<std::string>{"--scan_in", "A B", "--tag=x#y"}));
  EXPECT_EQ(s.daemons[1].daemon, "localizer");
  EXPECT_EQ(s.daemons[1].exec, (fs::absolute(dir) / "bin" / "loc").lexically_normal());
  EXPECT_EQ(s.daemons[1].exec_line, 8);
  EXPECT_TRUE(s.daemons[1].config.empty());

  write(dir / "empty.conf", "# nothing\nlcm-url = memq://\n");
  const auto err = read_stack_file((dir / "empty.conf").string(), s);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(*err, (dir / "empty.conf").string() + ": no [daemon] section: nothing to launch");
  write(dir / "late.conf", "[tracker]\nlcm-url = memq://\n");
  EXPECT_EQ(read_stack_file((dir / "late.conf").string(), s).value_or(""),
            (dir / "late.conf").string() +
                ":2: unknown key 'lcm-url' (in a [daemon]: config, args, exec)");
}

TEST(StackFile, ExecutableLookupOrder) {
  const fs::path dir = kDir / "lookup";
  fs::remove_all(dir);
  // A build tree: <build>/tools/launch/sextant-launch,
  // <build>/daemons/icp_odometry/sextant-icp-odometry.
  const fs::path self = dir / "build" / "tools" / "launch";
  const fs::path tree = dir / "build" / "daemons" / "icp_odometry";
  const fs::path bin = dir / "bin", path_dir = dir / "path";
  write(dir / "stack.conf", "[icp-odometry]\n");
  StackFile s;
  ASSERT_EQ(read_stack_file((dir / "stack.conf").string(), s), std::nullopt);
  const auto& e = s.daemons[0];
  ::setenv("PATH", path_dir.c_str(), 1);
  std::string err;
  auto find = [&](const std::string& bin_dir) {
    err.clear();
    return resolve_executable(s, e, bin_dir, self.string(), err);
  };
  EXPECT_EQ(find(bin.string()), "");
  EXPECT_NE(err.find("stack.conf:1: no executable for 'icp-odometry': looked for"),
            std::string::npos)
      << err;
  // Each candidate added wins over the ones added before it, in reverse lookup order.
  write(path_dir / "sextant-icp-odometry", "", true);
  EXPECT_EQ(find(bin.string()), (path_dir / "sextant-icp-odometry").string());
  write(tree / "sextant-icp-odometry", "", true);
  EXPECT_EQ(find(bin.string()), (tree / "sextant-icp-odometry").lexically_normal().string());
  write(self / "sextant-icp-odometry", "", true);
  EXPECT_EQ(find(bin.string()), (self / "sextant-icp-odometry").string());
  write(bin / "sextant-icp-odometry", "", true);
  EXPECT_EQ(find(bin.string()), (bin / "sextant-icp-odometry").string());
  EXPECT_EQ(find(""), (self / "sextant-icp-odometry").string());  // no --bin-dir
  // A file without execute permission is not a candidate.
  ::chmod((bin / "sextant-icp-odometry").c_str(), 0644);
  EXPECT_EQ(find(bin.string()), (self / "sextant-icp-odometry").string());
}

}  // namespace
