#pragma once
/// \file
/// DeepMat: a cv::Mat whose copies own their pixels.

#include <opencv2/core.hpp>

#include <utility>

namespace sensorimotor {

/// A cv::Mat whose copies are deep: the library's results and classes hold their images as
/// DeepMat, so copying a result (a LogPolarBlob, a VisuomotorRecord, a BodyObservation) never
/// shares pixels with the object it was copied from, and a kept copy survives the next call.
///
/// Everything else is cv::Mat: a DeepMat is a cv::Mat (pass it wherever a cv::Mat, an
/// InputArray or an OutputArray is taken), and making or assigning one from a cv::Mat or a
/// matrix expression shares that Mat's pixels, as cv::Mat does. Only DeepMat → DeepMat copies
/// clone:
///   - copy construction allocates a compact copy (a view copies only its region);
///   - copy assignment reuses this DeepMat's buffer when it is the buffer's only owner, has
///     the type and is at least as large (it becomes a view of the buffer's top-left corner),
///     so assigning results of one size class into a kept one allocates nothing after the
///     first; otherwise it allocates, as construction does. A buffer that anything else still
///     references is never written.
/// Moves transfer the buffer, as cv::Mat's do.
class DeepMat : public cv::Mat {
 public:
  DeepMat() = default;
  using cv::Mat::Mat;
  /// Shares m's pixels (a cv::Mat copy).
  DeepMat(const cv::Mat& m) : cv::Mat(m) {}  // NOLINT(google-explicit-constructor): a DeepMat is a cv::Mat
  DeepMat(cv::Mat&& m) noexcept : cv::Mat(std::move(m)) {}  // NOLINT(google-explicit-constructor)
  DeepMat(const cv::MatExpr& e) : cv::Mat(e) {}  // NOLINT(google-explicit-constructor)

  /// A compact copy of other's pixels.
  DeepMat(const DeepMat& other) : cv::Mat(other.clone()) {}
  DeepMat(DeepMat&& other) noexcept : cv::Mat(std::move(static_cast<cv::Mat&>(other))) {}
  ~DeepMat() = default;

  /// Copies other's pixels into this DeepMat's own buffer when it can (see the class), else
  /// into a new one.
  DeepMat& operator=(const DeepMat& other) {
    if (this == &other) return *this;
    if (other.empty()) {
      release();
      return *this;
    }
    if (reusable_for(other)) {
      cv::Size whole;
      cv::Point offset;
      locateROI(whole, offset);
      adjustROI(offset.y, whole.height - offset.y - rows, offset.x, whole.width - offset.x - cols);
      cv::Mat::operator=((*this)(cv::Rect(0, 0, other.cols, other.rows)));
      other.copyTo(static_cast<cv::Mat&>(*this));  // same size and type: written in place
    } else {
      cv::Mat::operator=(other.clone());
    }
    return *this;
  }
  DeepMat& operator=(DeepMat&& other) noexcept {
    cv::Mat::operator=(std::move(static_cast<cv::Mat&>(other)));
    return *this;
  }
  /// Shares m's pixels (a cv::Mat assignment).
  DeepMat& operator=(const cv::Mat& m) {
    cv::Mat::operator=(m);
    return *this;
  }
  DeepMat& operator=(cv::Mat&& m) {
    cv::Mat::operator=(std::move(m));
    return *this;
  }
  DeepMat& operator=(const cv::MatExpr& e) {
    cv::Mat::operator=(e);
    return *this;
  }
  /// Sets every pixel to s (cv::Mat::operator=(Scalar)).
  DeepMat& operator=(const cv::Scalar& s) {
    cv::Mat::operator=(s);
    return *this;
  }

 private:
  // This DeepMat alone references an allocated 2-D buffer of other's type that holds other.
  [[nodiscard]] bool reusable_for(const cv::Mat& other) const {
    if (u == nullptr || u->refcount != 1 || dims != 2 || other.dims != 2 || type() != other.type()) return false;
    cv::Size whole;
    cv::Point offset;
    locateROI(whole, offset);
    return whole.width >= other.cols && whole.height >= other.rows;
  }
};

}  // namespace sensorimotor
