#pragma once
// Shared test helpers.

#include <sensorimotor/core/error.hpp>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace sensorimotor::test {

// An Eigen vector from a list: vec({0.1, 0.2}).
inline Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

// Runs `body` and checks that it throws sensorimotor::InvalidArgument whose message
// contains every string of `needles` (the function and the argument it must name).
template <typename Body>
void expect_invalid_argument(Body&& body, std::initializer_list<const char*> needles, const char* text) {
  try {
    body();
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    for (const char* needle : needles) {
      EXPECT_NE(what.find(needle), std::string::npos)
          << text << ": message \"" << what << "\" does not contain \"" << needle << "\"";
    }
    EXPECT_NE(what.find(", got "), std::string::npos) << text << ": message \"" << what << "\" lacks \", got \"";
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << text << ": threw another exception: " << e.what();
    return;
  }
  ADD_FAILURE() << text << ": did not throw sensorimotor::InvalidArgument";
}

}  // namespace sensorimotor::test

// SM_EXPECT_INVALID(statement, "function", "argument", ...): the statement throws
// InvalidArgument naming each of the strings.
#define SM_EXPECT_INVALID(statement, ...) \
  ::sensorimotor::test::expect_invalid_argument([&]() { statement; }, {__VA_ARGS__}, #statement)
