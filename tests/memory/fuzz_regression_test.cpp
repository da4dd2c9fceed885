// Regression tests of what tests/fuzz found in the memory module (docs/fuzzing.md).

#include <sensorimotor/memory.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

namespace sm = sensorimotor;
using sm::test::vec;

// fuzz_visuomotor_memory: head_joints + arm_joints overflowed (undefined) in validate() for
// joint counts near 2^63; capacities and joint counts that pass `capacity · joints <= INT_MAX`
// still asked for gigabytes (std::bad_alloc); SIZE_MAX was reported as "-1".
TEST(FuzzRegression, MemoryParamsAreBounded) {
  using P = sm::VisuomotorMemory::Params;
  SM_EXPECT_INVALID(sm::VisuomotorMemory(P{1, std::numeric_limits<Eigen::Index>::max(), 1}), "VisuomotorMemory::Params::validate",
                    "head_joints", "1000");
  SM_EXPECT_INVALID(sm::VisuomotorMemory(P{1000001, 1, 1}), "VisuomotorMemory::Params::validate", "capacity", "1000000");
  SM_EXPECT_INVALID(sm::VisuomotorMemory(P{std::numeric_limits<std::size_t>::max(), 1, 1}), "VisuomotorMemory::Params::validate",
                    "capacity", "got 18446744073709551615");
  SM_EXPECT_INVALID(sm::VisuomotorMemory(P{20000, 1000, 1}), "VisuomotorMemory::Params::validate",
                    "capacity * (head_joints + arm_joints)", "10000000");
  EXPECT_NO_THROW(P({1000, 6, 7}).validate());
}

// fuzz_visuomotor_memory: anticipate() allocated an image of any frame_size (100000 x 100000:
// 30 GB, a cv::Exception or std::bad_alloc instead of InvalidArgument).
TEST(FuzzRegression, MemoryAnticipationFrameIsBounded) {
  sm::VisuomotorMemory memory(sm::VisuomotorMemory::Params{4, 1, 1});
  sm::VisuomotorRecord r;
  r.body_image = cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(7));
  r.body_mask = cv::Mat(2, 2, CV_8UC1, cv::Scalar::all(255));
  r.head_posture = vec({0.0});
  r.arm_posture = vec({0.0});
  memory.add(r);
  SM_EXPECT_INVALID((void)memory.anticipate(vec({0.0}), vec({0.0}), cv::Size(100000, 100000)), "VisuomotorMemory::anticipate",
                    "frame_size", "67108864");
  SM_EXPECT_INVALID((void)memory.anticipate_compensated(vec({0.0}), vec({0.0}), Eigen::MatrixXd::Zero(2, 1), cv::Size(40000, 40000)),
                    "VisuomotorMemory::anticipate_compensated", "frame_size");
  EXPECT_TRUE(memory.anticipate(vec({0.0}), vec({0.0}), cv::Size(8192, 8192)).has_value());
}

// fuzz_visuomotor_memory: postures near ±1e308 overflowed q^c − q^k in anticipate_linear
// (X^p Inf or NaN, pasted through cvRound's INT_MIN), and a corrected point far outside the
// frame overflowed cvRound(X^p) + crop_offset (undefined; the sanitizers stop there).
TEST(FuzzRegression, MemoryLinearAnticipationBeyondDouble) {
  const auto memory_with_head = [](double q_h) {
    sm::VisuomotorMemory memory(sm::VisuomotorMemory::Params{8, 1, 1});
    for (int i = 0; i < 5; ++i) {
      sm::VisuomotorRecord r;
      r.body_image = cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(7));
      r.body_mask = cv::Mat(2, 2, CV_8UC1, cv::Scalar::all(255));
      r.crop_offset = {-1, -1};
      r.head_posture = vec({q_h});
      r.arm_posture = vec({static_cast<double>(i)});
      r.salient_point = {10.0 * i, 5.0};  // X = 10 q_a: a slope of 10 px per unit
      memory.add(r);
    }
    return memory;
  };
  const sm::VisuomotorMemory huge = memory_with_head(-1.7e308);
  SM_EXPECT_INVALID((void)huge.anticipate_linear(vec({1.7e308}), vec({1.0}), {64, 48}), "VisuomotorMemory::anticipate_linear",
                    "q_h_command", "finite predicted point");
  // 1e12 px away: pasted nowhere, no overflow.
  const sm::VisuomotorMemory memory = memory_with_head(0.0);
  const auto far = memory.anticipate_linear(vec({0.0}), vec({1e11}), {64, 48});
  ASSERT_TRUE(far.has_value());
  EXPECT_GT(far->predicted_point.x, 1e11);
  EXPECT_EQ(cv::countNonZero(far->mask), 0);
}

// fuzz_memory_load_*: an empty memory saved as XML did not load back ("records must be a
// sequence"): OpenCV writes the empty sequence as an empty element.
TEST(FuzzRegression, MemoryEmptyRoundTripsInEveryFormat) {
  const sm::VisuomotorMemory empty(sm::VisuomotorMemory::Params{3, 2, 1});
  for (const char* extension : {".yml", ".json", ".xml"}) {
    const std::string path = ::testing::TempDir() + "sensorimotor_empty_memory" + extension;
    empty.save(path);
    const sm::VisuomotorMemory loaded = sm::VisuomotorMemory::load(path);
    EXPECT_TRUE(loaded.empty()) << extension;
    EXPECT_EQ(loaded.capacity(), 3u) << extension;
    EXPECT_EQ(loaded.params().head_joints, 2) << extension;
    std::remove(path.c_str());
  }
}

// fuzz_memory_load_yml/xml: a mutated matrix size (rows, cols) made cv::read allocate rows x
// cols before reading its data (17 GB for a few bytes of file): load now requires every
// element to be present.
TEST(FuzzRegression, MemoryLoadChecksMatrixSizesAgainstTheirData) {
  sm::VisuomotorMemory memory(sm::VisuomotorMemory::Params{2, 1, 1});
  sm::VisuomotorRecord r;
  r.body_image = cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(9));
  r.body_mask = cv::Mat(1, 1, CV_8UC1, cv::Scalar::all(255));
  r.head_posture = vec({0.5});
  r.arm_posture = vec({-0.5});
  memory.add(r);
  const std::string path = ::testing::TempDir() + "sensorimotor_mutated_memory.yml";
  memory.save(path);
  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t image = text.find("body_image");
  ASSERT_NE(image, std::string::npos);
  const std::size_t rows = text.find("rows: 1", image), cols = text.find("cols: 1", image);
  ASSERT_NE(rows, std::string::npos);
  ASSERT_NE(cols, std::string::npos);
  text.replace(cols, 7, "cols: 20000");
  text.replace(rows, 7, "rows: 20000");
  std::ofstream(path) << text;
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load", "records[0].body_image", "rows * cols");
  std::remove(path.c_str());
}

namespace {

// A memory of one record saved to `path`, its text returned.
std::string saved_text(const std::string& path) {
  sm::VisuomotorMemory memory(sm::VisuomotorMemory::Params{2, 1, 1});
  sm::VisuomotorRecord r;
  r.body_image = cv::Mat(1, 2, CV_8UC3, cv::Scalar::all(9));
  r.body_mask = cv::Mat(1, 2, CV_8UC1, cv::Scalar::all(255));
  r.head_posture = vec({0.5});
  r.arm_posture = vec({-0.5});
  memory.add(r);
  memory.save(path);
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

// The issue's "std::length_error (basic_string::_M_create)" on mutated files, found by
// fuzz_memory_load_yml: OpenCV's YAML parser throws it from FileStorage::open on a key that
// starts with ':' (here "dt" mutated to ":t"). core/storage.hpp's gate now refuses the line
// before OpenCV reads it.
TEST(FuzzRegression, MemoryLoadOfAMutatedYamlKey) {
  const std::string path = ::testing::TempDir() + "sensorimotor_mutated_key.yml";
  std::string text = saved_text(path);
  const std::size_t dt = text.find("dt: d");
  ASSERT_NE(dt, std::string::npos);
  text.replace(dt, 5, ":t: d");
  std::ofstream(path, std::ios::binary) << text;
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load", "path", "subset cv::FileStorage writes",
                    "a line must be '- value', 'key: value'");
  std::remove(path.c_str());
}

// fuzz_memory_load_xml: a NUL byte in the XML prolog made OpenCV's XML parser dereference NULL
// (SEGV inside FileStorage::open).
TEST(FuzzRegression, MemoryLoadOfAFileWithANulByte) {
  const std::string path = ::testing::TempDir() + "sensorimotor_nul.xml";
  std::string text = saved_text(path);
  ASSERT_EQ(text.compare(0, 14, "<?xml version="), 0);
  text.replace(14, 8, std::string(8, '\0'));
  std::ofstream(path, std::ios::binary) << text;
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load", "path", "line 1: a NUL byte",
                    "offset 14");
  std::remove(path.c_str());
}

// fuzz_memory_load_json (stop 20, 10^6-run sweep): an arm posture written as a 0 x 3 matrix.
// cv::Mat calls it empty but keeps cols = 3, and read_vector read three elements of it
// (UBSan: reference binding to a null pointer; a release build reads through a null data
// pointer). It is now a vector of no elements, and the record (the fuzzer's, cut short after
// arm_posture) is rejected with a message instead.
TEST(FuzzRegression, MemoryLoadOfAZeroRowPosture) {
  const std::string path = ::testing::TempDir() + "sensorimotor_zero_row_posture.json";
  std::ofstream(path, std::ios::binary) << R"({
    "format": "sensorimotor.VisuomotorMemory",
    "version": 1,
    "capacity": 4,
    "head_joints": 2,
    "arm_joints": 3,
    "records": [
        {
            "salient_point": [ 1.2500000000000000e+01, 7.2500000000000000e+00 ],
            "salient_speed": 31.0,
            "crop_offset": [ -1, -1 ],
            "head_posture": { "type_id": "opencv-matrix", "rows": 1, "cols": 2, "dt": "d", "data": [ 0.0, -0.2 ] },
            "arm_posture": { "type_id": "opencv-matrix", "rows": 0, "cols": 3, "dt": "d", "data": [ ] }
        }
    ]
}
)";
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load", "records[0]", "");
  std::remove(path.c_str());
}
