#include <sensorimotor/testbed/seeds.hpp>

#include <cstddef>
#include <cstdio>

namespace sensorimotor::testbed {
namespace {

constexpr long kMaxSeed = 1000000000;

// The whole number in text[begin, end), or empty when it is not 1-10 decimal digits <= kMaxSeed.
std::optional<long> whole_number(const std::string& text, std::size_t begin, std::size_t end) {
  if (begin >= end || end - begin > 10) return std::nullopt;
  long value = 0;
  for (std::size_t i = begin; i < end; ++i) {
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
    value = value * 10 + (text[i] - '0');
  }
  if (value > kMaxSeed) return std::nullopt;
  return value;
}

}  // namespace

std::optional<SeedRange> parse_seed_range(const std::string& text) {
  const std::size_t dash = text.find('-');
  const std::optional<long> first = whole_number(text, 0, dash == std::string::npos ? text.size() : dash);
  if (!first) return std::nullopt;
  if (dash == std::string::npos) return SeedRange{*first, *first};
  const std::optional<long> last = whole_number(text, dash + 1, text.size());
  if (!last || *last < *first) return std::nullopt;
  return SeedRange{*first, *last};
}

std::optional<SeedRange> seeds_option(const char* program, const std::string& text) {
  std::optional<SeedRange> range = parse_seed_range(text);
  if (!range) std::fprintf(stderr, "%s: --seeds wants A-B or A (0 <= A <= B), got '%s'\n", program, text.c_str());
  return range;
}

}  // namespace sensorimotor::testbed
