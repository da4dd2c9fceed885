// Fuzz target: sensorimotor::Discretizer::load and sensorimotor::NaiveBayesNet::load
// (bayes/discretizer.hpp, bayes/naive_bayes_net.hpp) on fuzzed YAML files; the seed corpus
// (tests/fuzz/corpus/bayes_load/) holds files written by save().
//
// Contract: InvalidArgument naming the loader (or a check it calls), or a valid object —
// ascending finite prototypes of 2 … max_levels per feature; CPT rows that are distributions
// of the stated level counts, a prior in [0, 1] — that survives save() and load() again
// unchanged.

#include "fuzz_support.hpp"

#include <sensorimotor/bayes/discretizer.hpp>
#include <sensorimotor/bayes/naive_bayes_net.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include <unistd.h>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

namespace {

std::string scratch(const char* tag) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sensorimotor_fuzz_bayes_" + std::to_string(getpid()) + "_" + tag + ".yml";
}

void check_rows(const Eigen::MatrixXd& cpt, Eigen::Index cols, const char* what) {
  fz::require(cpt.rows() == 2 && cpt.cols() == cols, what, "wrong shape");
  for (Eigen::Index r = 0; r < 2; ++r) {
    fz::require(std::abs(cpt.row(r).sum() - 1.0) <= 1e-9, what, "a row does not sum to 1");
    for (Eigen::Index c = 0; c < cols; ++c) fz::require(cpt(r, c) >= 0.0 && cpt(r, c) <= 1.0, what, "an entry outside [0, 1]");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch("input"), again_path = scratch("again");
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    fz::require(f != nullptr, "the fuzzer's scratch file can be written");
    if (size > 0) fz::require(std::fwrite(data, 1, size, f) == size, "the fuzzer's scratch file can be written");
    std::fclose(f);
  }
  std::optional<sm::Discretizer> d;
  if (fz::attempt([&] { d.emplace(sm::Discretizer::load(path)); }, {"Discretizer::load", "Discretizer"})) {
    fz::require(d->features() >= 1 && d->features() <= sm::Discretizer::max_features, "a loaded discretiser has 1 … max_features features");
    for (std::size_t i = 0; i < d->features(); ++i) {
      const std::vector<double>& p = d->prototypes(i);
      fz::require(p.size() >= 2 && p.size() <= static_cast<std::size_t>(sm::Discretizer::max_levels), "2 … max_levels prototypes");
      for (std::size_t k = 0; k < p.size(); ++k) {
        fz::require(std::isfinite(p[k]), "loaded prototypes are finite");
        if (k > 0) fz::require(p[k - 1] <= p[k], "loaded prototypes ascend");
      }
    }
    fz::require(fz::attempt([&] { d->save(again_path); }), "a loaded discretiser can be saved");
    const sm::Discretizer again = sm::Discretizer::load(again_path);
    for (std::size_t i = 0; i < d->features(); ++i) fz::require(again.prototypes(i) == d->prototypes(i), "save() then load() gives the same prototypes");
    fz::require(again.features() == d->features(), "save() then load() keeps the feature count");
  }
  std::optional<sm::NaiveBayesNet> net;
  if (fz::attempt([&] { net.emplace(sm::NaiveBayesNet::load(path)); }, {"NaiveBayesNet::load", "NaiveBayesNet"})) {
    fz::require(net->features() >= 1, "a loaded net has a feature");
    fz::require(net->prior() >= 0.0 && net->prior() <= 1.0, "a loaded prior is a probability");
    for (std::size_t i = 0; i < net->features(); ++i) {
      check_rows(net->b_given_object(i), 2, "a loaded P(B_i | Object)");
      check_rows(net->o_given_b(i), net->levels(i), "a loaded P(O_i | B_i)");
    }
    fz::require(fz::attempt([&] { net->save(again_path); }), "a loaded net can be saved");
    const sm::NaiveBayesNet again = sm::NaiveBayesNet::load(again_path);
    fz::require(again.features() == net->features() && again.prior() == net->prior(), "save() then load() keeps the prior");
    for (std::size_t i = 0; i < net->features(); ++i) {
      fz::require(again.b_given_object(i) == net->b_given_object(i) && again.o_given_b(i) == net->o_given_b(i),
                  "save() then load() gives the same CPTs");
    }
  }
  return 0;
}
