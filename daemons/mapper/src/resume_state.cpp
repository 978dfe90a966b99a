#include "sextant/mapper/resume_state.hpp"

#include <filesystem>
#include <sstream>

#include <sextant/map_io/atomic_file.hpp>

namespace sextant::mapper {

std::string save_resume_state(const std::string& dir, const ResumeState& s) {
  const std::string text = "grid_utime " + std::to_string(s.grid_utime) + "\noctree_utime " +
                           std::to_string(s.octree_utime) + "\n";
  return map_io::write_file_atomically(std::filesystem::path(dir) / "resume.txt", text);
}

std::string load_resume_state(const std::string& dir, ResumeState& s) {
  const std::filesystem::path p = std::filesystem::path(dir) / "resume.txt";
  if (!std::filesystem::exists(p)) return "absent";
  std::string text;
  if (std::string e = map_io::read_whole_file(p, text); !e.empty()) return e;
  std::istringstream in(text);
  std::string key, line;
  ResumeState r;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::istringstream ls(line);
    long long v = 0;
    if (!(ls >> key >> v)) return p.string() + ":" + std::to_string(n) + ": want '<key> <utime>'";
    if (key == "grid_utime") r.grid_utime = v;
    else if (key == "octree_utime") r.octree_utime = v;
    else return p.string() + ":" + std::to_string(n) + ": unknown key '" + key + "'";
  }
  s = r;
  return "";
}

}  // namespace sextant::mapper
