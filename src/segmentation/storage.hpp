#pragma once
// cv::FileStorage helpers of the segmentation loaders: every missing, mistyped or oversized
// node becomes an InvalidArgument naming the loader and the field, and a matrix node is
// checked (type, size, element count) before OpenCV allocates or reads it.

#include <sensorimotor/core/storage.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>

#include <exception>
#include <string>

namespace sensorimotor::detail::storage {

// Through core/storage.hpp's gate, which turns away text OpenCV's readers mishandle.
inline void open(cv::FileStorage& fs, const std::string& path, int mode, const char* function) {
  if (mode == cv::FileStorage::WRITE) {
    open_for_writing(fs, path, function);
  } else {
    open_for_reading(fs, path, function);
  }
}

inline int read_int(const cv::FileNode& node, const char* function, const std::string& name) {
  if (!node.isInt()) check::fail(function, name, "must be an integer", node_kind(node));
  return static_cast<int>(node);
}

inline double read_real(const cv::FileNode& node, const char* function, const std::string& name) {
  if (!(node.isReal() || node.isInt())) check::fail(function, name, "must be a number", node_kind(node));
  return static_cast<double>(node);
}

inline bool read_bool(const cv::FileNode& node, const char* function, const std::string& name) {
  const int v = read_int(node, function, name);
  if (v != 0 && v != 1) check::fail(function, name, "must be 0 or 1", std::to_string(v));
  return v == 1;
}

// OpenCV's "dt" text of a float or double matrix with `channels` channels: "f", "3f", "d".
inline std::string dt_text(int depth, int channels) {
  const char c = depth == CV_64F ? 'd' : 'f';
  return channels == 1 ? std::string(1, c) : std::to_string(channels) + c;
}

// A matrix node of exactly `type`, `rows` × `cols`, checked before it is read.
inline cv::Mat read_mat(const cv::FileNode& node, int type, int rows, int cols, const char* function,
                        const std::string& name) {
  const std::string expected = "must be a " + std::to_string(rows) + "x" + std::to_string(cols) + " " +
                               cv::typeToString(type) + " matrix";
  if (!node.isMap()) check::fail(function, name, expected, node_kind(node));
  const cv::FileNode r = node["rows"], c = node["cols"], dt = node["dt"], data = node["data"];
  if (!r.isInt() || !c.isInt() || !dt.isString() || !data.isSeq()) {
    check::fail(function, name, expected, "a map without rows, cols, dt and data");
  }
  const std::string got = std::to_string(static_cast<int>(r)) + "x" + std::to_string(static_cast<int>(c)) + " '" +
                          dt.string() + "'";
  if (static_cast<int>(r) != rows || static_cast<int>(c) != cols || dt.string() != dt_text(CV_MAT_DEPTH(type), CV_MAT_CN(type))) {
    check::fail(function, name, expected, got);
  }
  const std::size_t count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * CV_MAT_CN(type);
  if (data.size() != count) {
    check::fail(function, name + ".data", "must hold " + std::to_string(count) + " numbers", std::to_string(data.size()));
  }
  std::size_t i = 0;
  for (cv::FileNodeIterator it = data.begin(); it != data.end(); ++it, ++i) {
    const cv::FileNode v = *it;
    if (!(v.isReal() || v.isInt())) check::fail(function, name + ".data[" + std::to_string(i) + "]", "must be a number", node_kind(v));
  }
  cv::Mat m;
  node >> m;
  if (m.type() != type || m.rows != rows || m.cols != cols) check::fail(function, name, expected, got);
  return m;
}

// Runs `body`, turning any OpenCV or standard exception other than InvalidArgument into one.
template <typename Body>
auto guarded(const char* function, const std::string& path, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const InvalidArgument&) {
    throw;
  } catch (const cv::Exception& e) {
    check::fail(function, "path", "must name a well-formed file", "'" + path + "' (" + e.what() + ")");
  } catch (const std::exception& e) {
    check::fail(function, "path", "must name a well-formed file", "'" + path + "' (" + e.what() + ")");
  }
}

}  // namespace sensorimotor::detail::storage
