// Fuzz target: sensorimotor::VisuomotorMemory::load (memory/visuomotor_memory.hpp) on fuzzed
// file bytes. Built three times, with SENSORIMOTOR_FUZZ_EXTENSION ".yml", ".json" and ".xml",
// each with its own corpus of files written by save() (tests/fuzz/corpus/memory_load_<ext>/),
// since cv::FileStorage picks the parser from the extension.
//
// Contract: InvalidArgument, or a memory whose every record satisfies add()'s rules (finite
// numbers, |X_s| and |crop_offset| <= 1e7, speeds >= 0, correlation in [−1, 1], postures of the
// memory's joint counts, a non-empty CV_8UC3 image with a CV_8UC1 mask of its size), at most
// `capacity` of them — and that memory survives save() and load() again unchanged, in every
// format.

#include "fuzz_support.hpp"

#include <sensorimotor/memory/visuomotor_memory.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include <unistd.h>

#ifndef SENSORIMOTOR_FUZZ_EXTENSION
#error "define SENSORIMOTOR_FUZZ_EXTENSION (\".yml\", \".json\" or \".xml\")"
#endif

namespace fz = sensorimotor::fuzz;
using sensorimotor::VisuomotorMemory;
using sensorimotor::VisuomotorRecord;

namespace {

std::string scratch(const char* tag, const char* extension) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sensorimotor_fuzz_" + std::to_string(getpid()) + "_" +
         tag + extension;
}

const std::string& input_path() {
  static const std::string path = scratch("input", SENSORIMOTOR_FUZZ_EXTENSION);
  return path;
}

void check_record(const VisuomotorRecord& r, const VisuomotorMemory::Params& p) {
  const auto in_pixels = [](double v) { return std::isfinite(v) && std::abs(v) <= 1e7; };
  fz::require(in_pixels(r.salient_point.x) && in_pixels(r.salient_point.y), "a loaded X_s is finite, |X_s| <= 1e7");
  fz::require(std::isfinite(r.salient_speed) && r.salient_speed >= 0.0, "a loaded V_s is finite and >= 0");
  fz::require(in_pixels(r.crop_offset.x) && in_pixels(r.crop_offset.y), "a loaded crop offset is within 1e7 px");
  fz::require(r.head_posture.size() == p.head_joints && fz::all_finite(r.head_posture), "a loaded q_h is finite, head_joints long");
  fz::require(r.arm_posture.size() == p.arm_joints && fz::all_finite(r.arm_posture), "a loaded q_a is finite, arm_joints long");
  fz::require(std::isfinite(r.arm_speed) && r.arm_speed >= 0.0, "a loaded V_a is finite and >= 0");
  fz::require(std::isfinite(r.time_s), "a loaded time is finite");
  fz::require(r.correlation >= -1.0 && r.correlation <= 1.0, "a loaded correlation is in [-1, 1]");
  fz::require(!r.body_image.empty() && r.body_image.type() == CV_8UC3, "a loaded I_b is a non-empty CV_8UC3 image");
  fz::require(r.body_mask.type() == CV_8UC1 && r.body_mask.size() == r.body_image.size(),
              "a loaded mask is CV_8UC1 of I_b's size");
}

bool same(const VisuomotorMemory& a, const VisuomotorMemory& b) {
  if (a.size() != b.size() || a.capacity() != b.capacity() || a.params().head_joints != b.params().head_joints ||
      a.params().arm_joints != b.params().arm_joints) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    const VisuomotorRecord &x = a.record(i), &y = b.record(i);
    if (!(x.salient_point == y.salient_point && x.salient_speed == y.salient_speed && x.crop_offset == y.crop_offset &&
          x.head_posture == y.head_posture && x.arm_posture == y.arm_posture && x.arm_speed == y.arm_speed &&
          x.time_s == y.time_s && x.correlation == y.correlation && fz::same_pixels(x.body_image, y.body_image) &&
          fz::same_pixels(x.body_mask, y.body_mask))) {
      return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::FILE* f = std::fopen(input_path().c_str(), "wb");
    fz::require(f != nullptr, "the fuzzer's scratch file can be written");
    if (size > 0) fz::require(std::fwrite(data, 1, size, f) == size, "the fuzzer's scratch file can be written");
    std::fclose(f);
  }
  std::optional<VisuomotorMemory> memory;
  const bool ok = fz::attempt([&] { memory.emplace(VisuomotorMemory::load(input_path())); }, {"VisuomotorMemory::load", "VisuomotorMemory::Params::validate"});
  if (!ok) return 0;

  const VisuomotorMemory& m = *memory;
  const VisuomotorMemory::Params& p = m.params();
  fz::require(p.capacity >= 1 && p.head_joints >= 1 && p.arm_joints >= 1, "a loaded memory has valid Params");
  fz::require(m.size() <= m.capacity(), "a loaded memory holds at most capacity records");
  for (std::size_t i = 0; i < m.size(); ++i) check_record(m.record(i), p);

  // What was loaded is a valid memory: it saves and loads back bit for bit, in every format.
  for (const char* extension : {".yml", ".json", ".xml"}) {
    const std::string path = scratch("round_trip", extension);
    fz::require(fz::attempt([&] { m.save(path); }), "a loaded memory can be saved");
    std::optional<VisuomotorMemory> again;
    fz::require(fz::attempt([&] { again.emplace(VisuomotorMemory::load(path)); }), "a saved memory loads");
    fz::require(same(m, *again), "save() then load() gives the same memory");
    std::remove(path.c_str());
  }
  return 0;
}
