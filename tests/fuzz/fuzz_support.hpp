#pragma once
// Shared helpers of the libFuzzer targets (tests/fuzz/*.cpp, docs/fuzzing.md).
//
// A target turns the fuzzer's bytes into arguments with Input, makes its calls through
// attempt() — which accepts a return or a well-formed sensorimotor::InvalidArgument and
// crashes on anything else — and checks every documented invariant of a result with
// require(), which prints what failed and aborts so that libFuzzer keeps the input.

#include <sensorimotor/core/error.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include <unistd.h>

namespace sensorimotor::fuzz {

// Prints the violated contract and aborts (libFuzzer reports a crash and saves the input).
[[noreturn]] inline void fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "\n*** fuzz contract violated: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::fflush(stderr);
  std::abort();
}

inline void require(bool ok, const char* what) {
  if (!ok) fail(what);
}

inline void require(bool ok, const char* what, const std::string& detail) {
  if (!ok) fail(what, detail);
}

// |a − b| <= tolerance · (1 + max(|a|, |b|)): a mixed absolute/relative comparison.
[[nodiscard]] inline bool near(double a, double b, double tolerance) {
  if (a == b) return true;
  return std::abs(a - b) <= tolerance * (1.0 + std::max(std::abs(a), std::abs(b)));
}

template <typename Derived>
[[nodiscard]] bool all_finite(const Eigen::DenseBase<Derived>& m) {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (!std::isfinite(static_cast<double>(m.derived().coeff(r, c)))) return false;
    }
  }
  return true;
}

// A number for a message, %.6g.
inline std::string text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

// SENSORIMOTOR_FUZZ_VERBOSE=1 prints every InvalidArgument a target accepts (to triage a
// crash input: what was rejected before the violation).
inline bool verbose() {
  static const bool on = std::getenv("SENSORIMOTOR_FUZZ_VERBOSE") != nullptr;
  return on;
}

// max |v_i|, 0 for an empty vector or matrix (Eigen's maxCoeff() needs a coefficient).
template <typename Derived>
[[nodiscard]] double max_abs(const Eigen::DenseBase<Derived>& m) {
  return m.size() == 0 ? 0.0 : static_cast<double>(m.derived().cwiseAbs().maxCoeff());
}

// The library's message format: "<function>: <argument> <what was expected>, got <what came>".
inline void require_message_format(const std::string& message) {
  const std::size_t colon = message.find(": ");
  require(colon != std::string::npos && colon > 0, "InvalidArgument message lacks '<function>: '", message);
  require(message.find_first_of(" \n", 0) > colon - 1, "InvalidArgument message: the function name holds a space",
          message);
  const std::size_t got = message.find(", got ", colon + 2);
  require(got != std::string::npos, "InvalidArgument message lacks ', got <what came>'", message);
  const std::size_t argument_end = message.find(' ', colon + 2);
  require(argument_end != std::string::npos && argument_end > colon + 2 && argument_end < got,
          "InvalidArgument message lacks '<argument> <what was expected>'", message);
}

// Runs `call`. Returns true when it returned, false when it threw sensorimotor::InvalidArgument
// with a well-formed message whose function starts with one of `functions` (any function when
// the list is empty); the message goes to `what` when given. Any other exception, or an
// InvalidArgument naming another function, is a contract violation.
template <typename Call>
bool attempt(Call&& call, std::initializer_list<std::string_view> functions = {}, std::string* what = nullptr) {
  try {
    call();
    return true;
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    if (what != nullptr) *what = message;
    if (verbose()) std::fprintf(stderr, "InvalidArgument: %s\n", message.c_str());
    require_message_format(message);
    if (functions.size() > 0) {
      const bool named = std::any_of(functions.begin(), functions.end(), [&](std::string_view f) {
        return message.compare(0, f.size(), f) == 0 && message.size() > f.size() &&
               (message[f.size()] == ':' || message.compare(f.size(), 2, "::") == 0);
      });
      require(named, "InvalidArgument names a function the entry point does not document", message);
    }
    return false;
  } catch (const std::exception& e) {
    fail("an exception other than sensorimotor::InvalidArgument escaped",
         std::string(typeid(e).name()) + ": " + e.what());
  } catch (...) {
    fail("a non-std exception escaped");
  }
}

// Reads arguments from the fuzzer's bytes; past the end every read returns zeros (so the
// smallest values and the first alternatives), which keeps short inputs meaningful.
class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  [[nodiscard]] bool empty() const { return pos_ >= size_; }
  [[nodiscard]] std::size_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  bool boolean() { return (byte() & 1) != 0; }
  // True with probability about numerator / 256.
  bool chance(int numerator) { return byte() < numerator; }

  std::uint64_t bits(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | byte();
    return v;
  }

  // An integer in [lo, hi] (lo <= hi), as few bytes as the span needs.
  long long integer(long long lo, long long hi) {
    const auto span = static_cast<unsigned long long>(hi) - static_cast<unsigned long long>(lo);
    if (span == 0) return lo;
    int bytes = 1;
    while (bytes < 8 && (span >> (8 * bytes)) != 0) ++bytes;
    const std::uint64_t v = bits(bytes);
    const unsigned long long offset = span == std::numeric_limits<unsigned long long>::max() ? v : v % (span + 1);
    return static_cast<long long>(static_cast<unsigned long long>(lo) + offset);
  }
  int integer(int lo, int hi) { return static_cast<int>(integer(static_cast<long long>(lo), static_cast<long long>(hi))); }

  // Index in [0, n), n >= 1.
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(integer(0LL, static_cast<long long>(n) - 1)); }

  template <typename T>
  T pick(std::initializer_list<T> values) {
    return *(values.begin() + index(values.size()));
  }

  // A count or size parameter: mostly in [lo, hi], sometimes an extreme (negative, zero,
  // huge) to probe validate() and allocations.
  long long count(long long lo, long long hi) {
    if (!chance(16)) return integer(lo, hi);
    return pick<long long>({-1, 0, lo - 1, hi + 1, 1000, 100000, 10000000, 1LL << 31, std::numeric_limits<int>::max(),
                            std::numeric_limits<int>::min(), std::numeric_limits<long long>::max(), -(1LL << 40)});
  }
  int count_int(int lo, int hi) {
    const long long v = count(lo, hi);
    return static_cast<int>(std::clamp<long long>(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  std::size_t count_size(std::size_t lo, std::size_t hi) {
    if (chance(4)) return pick<std::size_t>({std::numeric_limits<std::size_t>::max(), std::size_t{1} << 62,
                                             std::size_t{1} << 40, std::size_t{1} << 32});
    const long long v = count(static_cast<long long>(lo), static_cast<long long>(hi));
    return static_cast<std::size_t>(v);  // negative extremes wrap to huge values, as a caller's bug would
  }

  // Uniform in [lo, hi], 16 bits of resolution.
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(bits(2)) / 65535.0;
    return lo + (hi - lo) * u;
  }

  // Any double: mostly uniform in [lo, hi], sometimes a special value (NaN, ±Inf, the
  // extremes of double, denormals, −0, values whose square or sum overflows, the bounds
  // and just past them, a raw bit pattern).
  double number(double lo, double hi) {
    const std::uint8_t tag = byte();
    if (tag < 216) return uniform(lo, hi);
    constexpr double inf = std::numeric_limits<double>::infinity();
    switch (tag - 216) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return -std::numeric_limits<double>::quiet_NaN();
      case 2: return inf;
      case 3: return -inf;
      case 4: return std::numeric_limits<double>::max();
      case 5: return -std::numeric_limits<double>::max();
      case 6: return std::numeric_limits<double>::min();
      case 7: return -std::numeric_limits<double>::min();
      case 8: return std::numeric_limits<double>::denorm_min();
      case 9: return -std::numeric_limits<double>::denorm_min();
      case 10: return 0.0;
      case 11: return -0.0;
      case 12: return 1e300;
      case 13: return -1e300;
      case 14: return 1e-300;
      case 15: return 1e160;
      case 16: return -1e160;
      case 17: return 1e30;
      case 18: return -1e30;
      case 19: return 1e15;
      case 20: return lo;
      case 21: return hi;
      case 22: return std::nextafter(lo, -inf);
      case 23: return std::nextafter(hi, inf);
      case 24: return 1e-9;
      case 25: return -1e-9;
      case 26: return 1.0;
      case 27: return -1.0;
      case 28: return 0.5;
      case 29: return 1e7;
      case 30: return 1e9;
      case 31: return uniform(lo, hi) * 1e6;
      case 32: return uniform(lo, hi) * 1e-6;
      case 33: return std::ldexp(uniform(-1.0, 1.0), integer(-1074, 1023));
      default: {
        const std::uint64_t raw = bits(8);
        double v;
        std::memcpy(&v, &raw, sizeof v);
        return v;
      }
    }
  }

  // Always finite: uniform in [lo, hi] or one of its bounds.
  double finite(double lo, double hi) {
    const std::uint8_t tag = byte();
    if (tag < 240) return uniform(lo, hi);
    return tag < 248 ? lo : hi;
  }

  // A float, with float's own special values (the conversion from double is never out of range).
  float number_f(float lo, float hi) {
    const std::uint8_t tag = byte();
    if (tag < 220) return static_cast<float>(uniform(lo, hi));
    constexpr float inf = std::numeric_limits<float>::infinity();
    return pick<float>({std::numeric_limits<float>::quiet_NaN(), inf, -inf, std::numeric_limits<float>::max(),
                        -std::numeric_limits<float>::max(), std::numeric_limits<float>::min(),
                        std::numeric_limits<float>::denorm_min(), 0.0f, -0.0f, 1e30f, -1e30f, 1e20f, 255.0f,
                        256.0f, -1.0f, 65535.0f});
  }

  // n numbers (see number()).
  Eigen::VectorXd vector(Eigen::Index n, double lo, double hi) {
    Eigen::VectorXd v(std::max<Eigen::Index>(n, 0));
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = number(lo, hi);
    return v;
  }
  Eigen::VectorXd finite_vector(Eigen::Index n, double lo, double hi) {
    Eigen::VectorXd v(std::max<Eigen::Index>(n, 0));
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = finite(lo, hi);
    return v;
  }
  Eigen::MatrixXd matrix(Eigen::Index rows, Eigen::Index cols, double lo, double hi) {
    Eigen::MatrixXd m(std::max<Eigen::Index>(rows, 0), std::max<Eigen::Index>(cols, 0));
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      for (Eigen::Index r = 0; r < m.rows(); ++r) m(r, c) = number(lo, hi);
    }
    return m;
  }

  // A size that usually is `n` and sometimes another small one (a caller's size mistake).
  Eigen::Index size_like(Eigen::Index n, Eigen::Index max_other = 8) {
    return chance(12) ? static_cast<Eigen::Index>(integer(0LL, static_cast<long long>(max_other))) : n;
  }

  // An OpenCV type: usually `preferred`, otherwise any depth (8U … 16F) with 1–4 channels.
  int image_type(int preferred) {
    if (!chance(24)) return preferred;
    const int depth = integer(0, 7);
    return CV_MAKETYPE(depth, integer(1, 4));
  }

  // An image of `type` and `size`, filled by one of several patterns chosen by the input:
  // the input's own bytes, a constant, seeded noise, or a textured background with a few
  // rectangles and disks. With a small probability it is a view into a larger matrix (rows
  // not contiguous, data not at the allocation's start).
  cv::Mat image(int type, cv::Size size) {
    size.width = std::max(size.width, 0);
    size.height = std::max(size.height, 0);
    cv::Mat out;
    if (chance(24) && size.area() > 0) {
      const int left = integer(0, 3), top = integer(0, 2), right = integer(0, 5), bottom = integer(0, 2);
      cv::Mat big(size.height + top + bottom, size.width + left + right, type, cv::Scalar::all(0));
      out = big(cv::Rect(left, top, size.width, size.height));
    } else {
      out.create(size, type);
    }
    if (out.empty()) return out;
    fill(out);
    return out;
  }

  // Fills `m` (any type) with one of the patterns of image().
  void fill(cv::Mat& m) {
    const int mode = integer(0, 3);
    const std::size_t row_bytes = static_cast<std::size_t>(m.cols) * m.elemSize();
    if (mode == 0) {  // the input's bytes, repeated
      std::vector<std::uint8_t> pool(std::min<std::size_t>(remaining(), 64));
      for (auto& b : pool) b = byte();
      if (pool.empty()) pool.push_back(0);
      std::size_t k = 0;
      for (int y = 0; y < m.rows; ++y) {
        std::uint8_t* row = m.ptr<std::uint8_t>(y);
        for (std::size_t x = 0; x < row_bytes; ++x) row[x] = pool[k++ % pool.size()];
      }
      return;
    }
    if (mode == 1) {  // a constant
      m.setTo(cv::Scalar(byte(), byte(), byte(), byte()));
      return;
    }
    if (mode == 2) {  // seeded noise over every byte
      cv::RNG rng(bits(4) | 1);
      for (int y = 0; y < m.rows; ++y) {
        std::uint8_t* row = m.ptr<std::uint8_t>(y);
        for (std::size_t x = 0; x < row_bytes; ++x) row[x] = static_cast<std::uint8_t>(rng.next());
      }
      return;
    }
    // A blocky texture and shapes (natural-looking values for 8-bit images).
    const int cell = integer(1, 16);
    const std::uint32_t seed = static_cast<std::uint32_t>(bits(2));
    const int amplitude = byte();
    const int base = byte();
    cv::Mat block(m.size(), CV_MAKETYPE(CV_8U, m.channels()));
    for (int y = 0; y < m.rows; ++y) {
      std::uint8_t* row = block.ptr<std::uint8_t>(y);
      for (int x = 0; x < m.cols; ++x) {
        std::uint32_t h = (static_cast<std::uint32_t>(x / cell) * 73856093U) ^ (static_cast<std::uint32_t>(y / cell) * 19349663U) ^ seed;
        for (int c = 0; c < m.channels(); ++c) {
          h = h * 2654435761U + 0x9E3779B9U;
          row[x * m.channels() + c] = static_cast<std::uint8_t>(base + static_cast<int>((h >> 24) * amplitude / 255));
        }
      }
    }
    const int shapes = integer(0, 3);
    for (int s = 0; s < shapes; ++s) {
      const cv::Scalar colour(byte(), byte(), byte(), byte());
      const cv::Point p(integer(-4, m.cols + 4), integer(-4, m.rows + 4));
      const int r = integer(1, 24);
      if (boolean()) {
        cv::circle(block, p, r, colour, cv::FILLED);
      } else {
        cv::rectangle(block, cv::Rect(p.x - r, p.y - r / 2, 2 * r, r + 1), colour, cv::FILLED);
      }
    }
    block.convertTo(m, m.type());
  }

  // Every remaining byte.
  std::vector<std::uint8_t> rest() {
    std::vector<std::uint8_t> out(data_ + std::min(pos_, size_), data_ + size_);
    pos_ = size_;
    return out;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// A small synthetic scene for sequences of frames: a blocky background that the view may
// shift (a head turn) and up to three coloured shapes that move at their own speeds or with
// a posture (an arm), so that saliency, correlation and view-shift code see real motion.
class Scene {
 public:
  Scene(Input& in, cv::Size size) : size_(size) {
    cell_ = in.integer(2, 12);
    seed_ = static_cast<std::uint32_t>(in.bits(2));
    contrast_ = in.integer(0, 255);
    const int n = in.integer(0, 3);
    for (int i = 0; i < n; ++i) {
      Shape s;
      s.colour = cv::Scalar(in.byte(), in.byte(), in.byte());
      s.start = cv::Point2d(in.uniform(0, size.width), in.uniform(0, size.height));
      s.velocity = cv::Point2d(in.uniform(-8, 8), in.uniform(-8, 8));
      s.gain = cv::Point2d(in.uniform(-30, 30), in.uniform(-30, 30));
      s.radius = in.integer(2, std::max(2, std::min(size.width, size.height) / 3));
      s.disk = in.boolean();
      shapes_.push_back(s);
    }
    noise_ = in.integer(0, 12);
  }

  // Frame k with the view shifted by `view` px and the posture-driven shapes at `posture`.
  void render(int k, cv::Point2d view, double posture, cv::Mat& out) const {
    out.create(size_, CV_8UC3);
    const int vx = static_cast<int>(std::lround(std::clamp(view.x, -1e6, 1e6)));
    const int vy = static_cast<int>(std::lround(std::clamp(view.y, -1e6, 1e6)));
    std::uint32_t noise_state = seed_ * 747796405U + static_cast<std::uint32_t>(k) * 2891336453U + 1U;
    for (int y = 0; y < size_.height; ++y) {
      auto* row = out.ptr<cv::Vec3b>(y);
      for (int x = 0; x < size_.width; ++x) {
        const int gx = (x - vx) / cell_ - ((x - vx) < 0 ? 1 : 0), gy = (y - vy) / cell_ - ((y - vy) < 0 ? 1 : 0);
        std::uint32_t h = static_cast<std::uint32_t>(gx) * 73856093U ^ static_cast<std::uint32_t>(gy) * 19349663U ^ seed_;
        h = h * 2654435761U;
        int v = 128 + static_cast<int>((h >> 24) * static_cast<std::uint32_t>(contrast_) / 255) - contrast_ / 2;
        if (noise_ > 0) {
          noise_state = noise_state * 1664525U + 1013904223U;
          v += static_cast<int>(noise_state >> 28) % (noise_ + 1) - noise_ / 2;
        }
        const auto g = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
        row[x] = cv::Vec3b(g, static_cast<std::uint8_t>(std::clamp(v + 10, 0, 255)), g);
      }
    }
    const double p = std::isfinite(posture) ? std::clamp(posture, -1e3, 1e3) : 0.0;
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      const Shape& s = shapes_[i];
      // Shape 0 follows the posture (the arm); the others move on their own (distractors).
      const cv::Point2d at = i == 0 ? s.start + s.gain * p : s.start + s.velocity * k;
      const cv::Point c(static_cast<int>(std::lround(std::clamp(at.x, -1e4, 1e4))),
                        static_cast<int>(std::lround(std::clamp(at.y, -1e4, 1e4))));
      if (s.disk) {
        cv::circle(out, c, s.radius, s.colour, cv::FILLED);
      } else {
        cv::rectangle(out, cv::Rect(c.x - s.radius, c.y - s.radius / 2, 2 * s.radius, s.radius + 1), s.colour,
                      cv::FILLED);
      }
    }
  }

  [[nodiscard]] cv::Size size() const { return size_; }

 private:
  struct Shape {
    cv::Scalar colour;
    cv::Point2d start, velocity, gain;
    int radius = 2;
    bool disk = false;
  };
  cv::Size size_;
  int cell_ = 4;
  std::uint32_t seed_ = 0;
  int contrast_ = 0;
  int noise_ = 0;
  std::vector<Shape> shapes_;
};

// Bytewise equality of two images of the same size and type (views allowed).
[[nodiscard]] inline bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() && b.empty()) return true;
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const std::size_t row_bytes = static_cast<std::size_t>(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), row_bytes) != 0) return false;
  }
  return true;
}

// A scratch file of this process for a loader target: $TMPDIR (or /tmp) /
// sensorimotor_fuzz_<target>_<pid>_<tag><extension> (the extension picks cv::FileStorage's parser).
[[nodiscard]] inline std::string scratch_path(const char* target, const char* tag, const char* extension) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sensorimotor_fuzz_" + target + "_" +
         std::to_string(getpid()) + "_" + tag + extension;
}

// Writes the fuzzer's bytes to `path` (a loader target's input file).
inline void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  require(f != nullptr, "the fuzzer's scratch file can be written");
  if (size > 0) require(std::fwrite(data, 1, size, f) == size, "the fuzzer's scratch file can be written");
  std::fclose(f);
}

// Deep copy with contiguous rows (cv::Mat::clone of a view).
[[nodiscard]] inline cv::Mat snapshot(const cv::Mat& m) { return m.clone(); }

}  // namespace sensorimotor::fuzz
