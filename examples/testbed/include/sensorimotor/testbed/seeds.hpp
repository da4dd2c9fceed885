#pragma once
/// \file
/// The `--seeds A-B` option every paper example takes.

#include <optional>
#include <string>

namespace sensorimotor::testbed {

/// An inclusive range of trial seeds.
struct SeedRange {
  long first = 0;
  long last = 0;
  [[nodiscard]] long count() const { return last - first + 1; }
};

/// Reads "A-B" or "A" (decimal whole numbers, 0 <= A <= B <= 10^9, nothing else); empty for
/// any other text, so an example can print its usage instead of aborting on std::stol.
[[nodiscard]] std::optional<SeedRange> parse_seed_range(const std::string& text);

/// parse_seed_range() of a `--seeds` argument; on bad text, prints "<program>: --seeds wants …"
/// to stderr before returning empty.
[[nodiscard]] std::optional<SeedRange> seeds_option(const char* program, const std::string& text);

}  // namespace sensorimotor::testbed
