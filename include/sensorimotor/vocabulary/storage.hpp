#pragma once
/// \file
/// cv::FileStorage helpers of the vocabulary's save() and load(): every malformed file becomes
/// an InvalidArgument naming the loader.

#include <sensorimotor/core/validate.hpp>

#include <opencv2/core/persistence.hpp>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace sensorimotor::vocabulary::detail {

inline void open_storage_for_writing(cv::FileStorage& fs, const std::string& path, const char* fn) {
  constexpr const char* kinds = "must name a writable .yml, .yaml, .json or .xml file";
  if (!std::ofstream(path, std::ios::binary | std::ios::app)) check::fail(fn, "path", kinds, "'" + path + "'");
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception& e) {
    check::fail(fn, "path", kinds, "'" + path + "' (" + e.what() + ")");
  }
  if (!fs.isOpened()) check::fail(fn, "path", kinds, "'" + path + "'");
}

// Opens a text file written by save(). OpenCV's parsers read lines as C strings (a NUL byte
// makes the XML parser dereference NULL) and its YAML parser can throw std::length_error on a
// mutated key, so both are turned away here.
inline void open_storage_for_reading(cv::FileStorage& fs, const std::string& path, const char* fn) {
  constexpr const char* kinds = "must name a readable .yml, .yaml, .json or .xml file";
  std::ifstream text(path, std::ios::binary);
  if (!text) check::fail(fn, "path", kinds, "'" + path + "'");
  char buffer[4096];
  std::size_t offset = 0;
  while (text.read(buffer, sizeof buffer) || text.gcount() > 0) {
    const auto n = static_cast<std::size_t>(text.gcount());
    if (const void* nul = std::memchr(buffer, '\0', n)) {
      check::fail(fn, "path", "must name a text file",
                  "'" + path + "' with a NUL byte at offset " +
                      std::to_string(offset + static_cast<std::size_t>(static_cast<const char*>(nul) - buffer)));
    }
    offset += n;
  }
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    check::fail(fn, "path", "must name a well-formed file", "'" + path + "' (" + e.what() + ")");
  } catch (const std::length_error& e) {
    check::fail(fn, "path", "must name a well-formed file", "'" + path + "' (" + e.what() + ")");
  }
  if (!fs.isOpened()) check::fail(fn, "path", kinds, "'" + path + "'");
}

inline void check_storage_header(const cv::FileStorage& fs, const char* format, int version, const char* fn) {
  const cv::FileNode f = fs["format"];
  if (f.empty() || !f.isString() || f.string() != format) {
    check::fail(fn, "format", std::string("must be '") + format + "'", f.isString() ? "'" + f.string() + "'" : "none");
  }
  const cv::FileNode v = fs["version"];
  if (v.empty() || !v.isInt()) check::fail(fn, "version", "must be an integer", "none");
  if (static_cast<int>(v) != version) {
    check::fail(fn, "version", "must be " + std::to_string(version), std::to_string(static_cast<int>(v)));
  }
}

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
