#pragma once
/// \file
/// cv::FileStorage helpers of the vocabulary's save() and load(): every malformed file becomes
/// an InvalidArgument naming the loader (files are opened through core/storage.hpp's gate).

#include <sensorimotor/core/storage.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core/persistence.hpp>

#include <cmath>
#include <cstddef>
#include <string>

namespace sensorimotor::vocabulary::detail {

inline double read_number(const cv::FileNode& node, const std::string& name, const char* fn) {
  if (node.empty() || !(node.isReal() || node.isInt())) check::fail(fn, name, "must be a number", "another node");
  const double v = static_cast<double>(node);
  if (!std::isfinite(v)) check::fail(fn, name, "must be finite", check::to_text(v));
  return v;
}

inline long long read_integer(const cv::FileNode& node, const std::string& name, const char* fn) {
  if (node.empty() || !node.isInt()) check::fail(fn, name, "must be an integer", "another node");
  return static_cast<int>(node);
}

inline std::string read_text(const cv::FileNode& node, const std::string& name, const char* fn) {
  if (node.empty() || !node.isString()) check::fail(fn, name, "must be a string", "another node");
  return node.string();
}

// The length of a sequence node (XML writes an empty sequence as a present NONE node).
inline std::size_t read_sequence(const cv::FileNode& node, const std::string& name, std::size_t max, const char* fn) {
  std::size_t n = 0;
  if (!(node.isNone() && !node.empty())) {
    if (!node.isSeq()) check::fail(fn, name, "must be a sequence", node.empty() ? "none" : "another node");
    n = node.size();
  }
  if (n > max) check::fail(fn, name, "must hold at most " + std::to_string(max) + " items", std::to_string(n));
  return n;
}

}  // namespace sensorimotor::vocabulary::detail
