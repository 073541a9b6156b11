#include "cli_common.hpp"

#include <stdexcept>

namespace exorehab::apps {

std::pair<int, int> parseShard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used_i = 0, used_n = 0;
    const int i = std::stoi(text.substr(0, slash), &used_i);
    const int n = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1 || n < 1 || i < 0 || i >= n) {
      throw std::invalid_argument("range");
    }
    return {i, n};
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard: expected I/N with 0 <= I < N (e.g. 0/4), got '" + text +
                                "'");
  }
}

}  // namespace exorehab::apps
