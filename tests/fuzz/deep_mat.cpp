// Fuzz target: sensorimotor::DeepMat (core/deep_mat.hpp), the image type of every result.
//
// Four DeepMat slots and a model of each (a compact cv::Mat clone of what the slot must hold)
// go through a fuzzed sequence of the operations a result's copies do: construction from a
// fuzzed image (any depth, 1–4 channels, empty, or a view with a row stride), copy
// construction, copy assignment (into itself, into a slot that shares its buffer, into a
// smaller, larger or differently typed buffer, from a region of another slot), moves, release,
// and making a slot share another's pixels as a cv::Mat does. Contract, after every operation:
// each slot holds exactly its model's pixels, size and type; a DeepMat copied from another
// never shares memory with it; a buffer that another slot still references is never written
// (so every model stays valid); a reused buffer is the slot's own; nothing leaks.

#include "fuzz_support.hpp"

#include <sensorimotor/core/deep_mat.hpp>

#include <array>
#include <cstdint>
#include <utility>

namespace fz = sensorimotor::fuzz;
using sensorimotor::DeepMat;

namespace {

constexpr int kSlots = 4;

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return a.empty() && b.empty();
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const std::size_t row = static_cast<std::size_t>(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return false;
  }
  return true;
}

// The bytes a view spans, [first, last).
bool overlap(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return false;
  const std::uint8_t* a0 = a.ptr(0);
  const std::uint8_t* a1 = a.ptr(a.rows - 1) + static_cast<std::size_t>(a.cols) * a.elemSize();
  const std::uint8_t* b0 = b.ptr(0);
  const std::uint8_t* b1 = b.ptr(b.rows - 1) + static_cast<std::size_t>(b.cols) * b.elemSize();
  return a0 < b1 && b0 < a1;
}

cv::Rect fuzz_region(fz::Input& in, cv::Size size) {
  const int x = in.integer(0, size.width - 1), y = in.integer(0, size.height - 1);
  return {x, y, in.integer(1, size.width - x), in.integer(1, size.height - y)};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  std::array<DeepMat, kSlots> slot;
  std::array<cv::Mat, kSlots> model;
  const int steps = in.integer(1, 40);
  for (int k = 0; k < steps && !in.empty(); ++k) {
    const int i = in.integer(0, kSlots - 1), j = in.integer(0, kSlots - 1);
    switch (in.integer(0, 8)) {
      case 0: {  // from a fuzzed cv::Mat: shares it, which then goes out of scope
        const int type = in.image_type(in.pick<int>({CV_8UC1, CV_8UC3, CV_32FC1}));
        const cv::Mat image = in.image(type, cv::Size(in.integer(0, 40), in.integer(0, 30)));
        slot[i] = image;
        model[i] = image.clone();
        break;
      }
      case 1:  // copy assignment, i == j included
        slot[i] = slot[j];
        model[i] = model[j].clone();
        if (i != j) fz::require(!overlap(slot[i], slot[j]), "a copy-assigned DeepMat shares no pixels with its source");
        break;
      case 2: {  // copy construction, then a move in
        DeepMat copy(slot[j]);
        fz::require(!overlap(copy, slot[j]), "a copy-constructed DeepMat shares no pixels with its source");
        fz::require(copy.empty() || copy.isContinuous(), "a copy-constructed DeepMat is compact");
        fz::require(same_pixels(copy, model[j]), "a copy-constructed DeepMat holds its source's pixels");
        slot[i] = std::move(copy);
        model[i] = model[j].clone();
        break;
      }
      case 3: {  // a region of another slot, deep-copied in (the result of a crop)
        if (slot[j].empty()) break;
        const cv::Rect r = fuzz_region(in, slot[j].size());
        const DeepMat region(slot[j](r));  // shares slot[j]'s pixels
        const cv::Mat expected = model[j](r).clone();
        slot[i] = region;  // DeepMat → DeepMat: deep
        model[i] = expected;
        if (i != j) fz::require(!overlap(slot[i], slot[j]), "a region copied in shares no pixels with its source");
        break;
      }
      case 4:  // share another slot's pixels, as a cv::Mat assignment does
        slot[i] = static_cast<const cv::Mat&>(slot[j]);
        model[i] = model[j].clone();
        break;
      case 5: {  // share a region of another slot
        if (slot[j].empty()) break;
        const cv::Rect r = fuzz_region(in, slot[j].size());
        const cv::Mat expected = model[j](r).clone();
        slot[i] = static_cast<cv::Mat>(slot[j](r));
        model[i] = expected;
        break;
      }
      case 6:  // release
        if (in.boolean()) {
          slot[i].release();
        } else {
          slot[i] = DeepMat();
        }
        model[i] = cv::Mat();
        break;
      case 7: {  // a copy assignment must reuse the slot's own buffer when it can
        if (slot[j].empty() || i == j) break;
        const cv::Mat before = static_cast<const cv::Mat&>(slot[i]);  // holds a reference: no reuse
        slot[i] = slot[j];
        model[i] = model[j].clone();
        fz::require(before.empty() || !overlap(before, slot[i]), "a buffer still referenced elsewhere is not written");
        break;
      }
      case 8: {  // a result-like struct copied and assigned as a whole
        std::array<DeepMat, kSlots> copies = slot;
        for (int n = 0; n < kSlots; ++n) {
          fz::require(same_pixels(copies[n], model[n]), "an array copy holds each slot's pixels");
          for (int m = 0; m < kSlots; ++m) {
            fz::require(!overlap(copies[n], slot[m]), "an array copy shares no pixels with the original");
          }
        }
        slot = copies;
        break;
      }
      default: break;
    }
    for (int n = 0; n < kSlots; ++n) {
      fz::require(same_pixels(slot[n], model[n]), "every slot holds its model's pixels", "slot " + std::to_string(n));
    }
  }
  return 0;
}
