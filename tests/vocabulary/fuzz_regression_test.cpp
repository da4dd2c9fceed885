// Regression tests of the vocabulary fuzz targets' findings (tests/fuzz/vocabulary_*.cpp).
#include <sensorimotor/vocabulary.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

namespace sm = sensorimotor;
using sensorimotor::vocabulary::MotorVocabulary;

// vocabulary_learn: learn_auto with fewer samples than auto_k_min + 1 returned a k below
// auto_k_min; it is now an InvalidArgument, and k stays in [auto_k_min, auto_k_max].
TEST(VocabularyFuzzRegression, LearnAutoNeedsMoreSamplesThanTheSmallestK) {
  MotorVocabulary::Params p;
  p.auto_k_min = 4;
  p.auto_k_max = 8;
  Eigen::MatrixXd s(4, 2);
  s << 1, 0, -1, 0, 0, 4, 0, -4;
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn_auto(s, 1, 2, p); },
                                    {"MotorVocabulary::learn_auto", "samples"}, "4 rows, auto_k_min 4");
  Eigen::MatrixXd five(5, 2);
  five << 1, 0, -1, 0, 0, 4, 0, -4, 0, 0;
  const MotorVocabulary v = MotorVocabulary::learn_auto(five, 1, 2, p);
  EXPECT_EQ(v.size(), 4);
}
