// Fuzz target: sensorimotor::detail::storage::check_text (core/storage.hpp), the gate in front
// of OpenCV's cv::FileStorage readers that every module's load() goes through. The seed corpus
// holds files written by the modules' save() in YAML, JSON and XML.
//
// Contract: check_text refuses with an InvalidArgument naming its caller, or the text is one
// OpenCV 4.6 reads without hanging, crashing or throwing anything but cv::Exception; the whole
// node tree it builds can then be walked.

#include "fuzz_support.hpp"

#include <sensorimotor/core/storage.hpp>

#include <opencv2/core/persistence.hpp>

#include <cstdint>
#include <string>

namespace fz = sensorimotor::fuzz;

namespace {

// Reads every node once: type, name, scalar value, children.
std::size_t walk(const cv::FileNode& node, int depth) {
  fz::require(depth <= sensorimotor::detail::storage::max_storage_depth + 2, "the accepted tree is at most 64 deep");
  std::size_t n = 1;
  if (node.isString()) (void)node.string();
  if (node.isReal() || node.isInt()) (void)static_cast<double>(node);
  if (node.isMap() || node.isSeq()) {
    for (const cv::FileNode& child : node) {
      (void)child.name();
      n += walk(child, depth + 1);
    }
  }
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (!fz::attempt([&] { sensorimotor::detail::storage::check_text(text, "Fuzz::load", "input"); }, {"Fuzz::load"})) return 0;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (fs.isOpened()) (void)walk(fs.root(), 0);
  } catch (const cv::Exception&) {
    // OpenCV's own refusal of an accepted text: load() turns it into InvalidArgument.
  }
  return 0;
}
