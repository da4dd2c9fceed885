#pragma once
/// \file
/// The one exception type of the library.

#include <stdexcept>
#include <string>

namespace sensorimotor {

/// Thrown on bad input to any public function: an empty or wrong-type image, a vector of
/// the wrong length, NaN/Inf, sizes that disagree, impossible parameters.
///
/// The message always reads `<function>: <argument> <what was expected>, got <what came>`,
/// e.g. `MotionSaliency::update: frame must have type CV_8UC3, got CV_8UC1`.
/// Outcomes that carry no answer (no motion, an undefined correlation, an empty memory)
/// are never reported this way: they are values (`std::optional`, a status field).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace sensorimotor
