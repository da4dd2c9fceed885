#include "two_level_split_impl.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/logpolar/two_level_split.hpp>

#include <string>

namespace sensorimotor {

TwoLevelSplit two_level_split(const double* values, int n) {
  if (values == nullptr) check::fail("two_level_split", "values", "must not be null", "nullptr");
  if (n < 2) check::fail("two_level_split", "n", "must be >= 2", std::to_string(n));
  for (int i = 0; i < n; ++i) check::finite(values[i], "two_level_split", "values[" + std::to_string(i) + "]");
  return detail::split_row(values, n);
}

}  // namespace sensorimotor
