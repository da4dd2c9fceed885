// Fuzz target: sensorimotor::vocabulary::MotorVocabulary::load (vocabulary/motor_vocabulary.hpp)
// on fuzzed YAML bytes; the seed corpus holds files written by save().
//
// Contract: InvalidArgument naming MotorVocabulary::load, or a vocabulary of 1 to 64 words with
// finite centroids and normalised centroids, unique non-empty labels, scales > 0 and an outlier
// distance >= 0 — which saves and loads back unchanged, and classifies its own centroids.

#include "fuzz_support.hpp"

#include <sensorimotor/vocabulary.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>

#include <unistd.h>

namespace fz = sensorimotor::fuzz;
using sensorimotor::vocabulary::MotorVocabulary;

namespace {

std::string scratch(const char* tag) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sensorimotor_fuzz_vocabulary_" +
         std::to_string(getpid()) + "_" + tag + ".yml";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string input = scratch("input");
  static const std::string again_path = scratch("again");
  {
    std::FILE* f = std::fopen(input.c_str(), "wb");
    fz::require(f != nullptr, "the fuzzer's scratch file can be written");
    if (size > 0) fz::require(std::fwrite(data, 1, size, f) == size, "the fuzzer's scratch file can be written");
    std::fclose(f);
  }
  std::optional<MotorVocabulary> v;
  if (!fz::attempt([&] { v.emplace(MotorVocabulary::load(input)); }, {"MotorVocabulary::load"})) return 0;

  fz::require(v->size() >= 1 && v->size() <= MotorVocabulary::max_words, "a loaded vocabulary has 1 to 64 words");
  fz::require(v->scale().x() > 0.0 && v->scale().y() > 0.0 && fz::all_finite(v->scale()), "scales are > 0 and finite");
  fz::require(std::isfinite(v->outlier_distance()) && v->outlier_distance() >= 0.0, "the outlier distance is >= 0");
  std::set<std::string> labels;
  for (int w = 0; w < v->size(); ++w) {
    const auto& word = v->word(w);
    fz::require(fz::all_finite(word.centroid) && fz::all_finite(v->normalise(word.centroid)), "centroids are finite");
    fz::require(!word.label.empty() && labels.insert(word.label).second, "labels are non-empty and unique");
    fz::require(v->nearest(word.centroid).distance <= 1e-9 * (1.0 + v->normalise(word.centroid).norm()) ||
                    v->normalise(v->word(v->nearest(word.centroid).word).centroid) == v->normalise(word.centroid),
                "a centroid is nearest to itself (or to an equal one)");
    (void)v->dual(w);
  }
  fz::require(fz::attempt([&] { v->save(again_path); }), "a loaded vocabulary can be saved");
  std::optional<MotorVocabulary> w;
  fz::require(fz::attempt([&] { w.emplace(MotorVocabulary::load(again_path)); }), "a saved vocabulary loads");
  bool same = w->size() == v->size() && w->mean() == v->mean() && w->scale() == v->scale() &&
              w->outlier_distance() == v->outlier_distance() && w->training_outliers() == v->training_outliers();
  for (int k = 0; same && k < v->size(); ++k) {
    same = w->word(k).centroid == v->word(k).centroid && w->word(k).label == v->word(k).label &&
           w->word(k).support == v->word(k).support;
  }
  fz::require(same, "save() then load() gives the same vocabulary");
  std::remove(again_path.c_str());
  return 0;
}
