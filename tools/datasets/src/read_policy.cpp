#include "sextant/datasets/read_policy.hpp"

namespace sextant::datasets {

std::string ReadError::to_string() const {
  if (message.empty()) return {};
  if (line == 0) return file + ": " + message;
  return file + ":" + std::to_string(line) + ": " + message;
}

}  // namespace sextant::datasets
