// core/storage.hpp: the text gate accepts what cv::FileStorage's own emitters write (in each
// of YAML, JSON and XML, read back by OpenCV unchanged) and refuses, with the line named, the
// inputs on which OpenCV 4.6's readers hang, crash or throw outside cv::Exception.
#include <sensorimotor/core/error.hpp>
#include <sensorimotor/core/storage.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

namespace {

namespace st = sensorimotor::detail::storage;

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "sensorimotor_storage_" + name; }

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_all(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Every construct the modules' save() functions use, written by OpenCV itself.
void write_sample(cv::FileStorage& fs) {
  fs << "format" << "sensorimotor.Test";
  fs << "version" << 1;
  fs << "negative" << -3;
  fs << "real" << -2.0000000000000001e-01;
  fs << "tiny" << 4.9406564584124654e-324;
  fs << "not_finite" << "[" << std::numeric_limits<double>::quiet_NaN() << std::numeric_limits<double>::infinity()
     << -std::numeric_limits<double>::infinity() << "]";
  cv::Mat holes(1, 3, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  holes.at<float>(1) = 2.5f;
  fs << "holes" << holes;
  fs << "word" << "front";
  fs << "spaced" << "turn left";
  fs << "quoted" << "a \"b\" & <c>";
  fs << "empty_text" << "";
  cv::Mat m(3, 4, CV_64F);
  for (int i = 0; i < m.rows * m.cols; ++i) m.at<double>(i) = 0.1 * i - 0.5;
  fs << "matrix" << m;
  cv::Mat rgb(2, 3, CV_8UC3, cv::Scalar(3, 5, 200));
  fs << "image" << rgb;
  fs << "empty_seq" << "[" << "]";
  fs << "points" << "[" << 1.25 << 7.25 << "]";
  fs << "records" << "[";
  for (int k = 0; k < 2; ++k) {
    fs << "{" << "id" << k << "label" << ("w" + std::to_string(k)) << "pose" << "[" << 0.5 * k << -1 << "]" << "}";
  }
  fs << "]";
  fs << "nested" << "{" << "inner" << "{" << "x" << 1 << "}" << "list" << "[" << "[" << 1 << 2 << "]" << "]" << "}";
}

void expect_sample(const cv::FileStorage& fs) {
  EXPECT_EQ(static_cast<std::string>(fs["format"]), "sensorimotor.Test");
  EXPECT_EQ(static_cast<int>(fs["negative"]), -3);
  EXPECT_EQ(static_cast<double>(fs["real"]), -2.0000000000000001e-01);
  EXPECT_EQ(static_cast<std::string>(fs["spaced"]), "turn left");
  EXPECT_EQ(static_cast<std::string>(fs["quoted"]), "a \"b\" & <c>");
  cv::Mat m;
  fs["matrix"] >> m;
  ASSERT_EQ(m.size(), cv::Size(4, 3));
  EXPECT_EQ(m.at<double>(2, 3), 0.1 * 11 - 0.5);
  EXPECT_EQ(fs["records"].size(), 2u);
  EXPECT_EQ(static_cast<std::string>(fs["records"][1]["label"]), "w1");
  EXPECT_EQ(static_cast<int>(fs["nested"]["inner"]["x"]), 1);
  EXPECT_TRUE(std::isnan(static_cast<double>(fs["not_finite"][0])));
  EXPECT_EQ(static_cast<double>(fs["not_finite"][2]), -std::numeric_limits<double>::infinity());
  cv::Mat holes;
  fs["holes"] >> holes;
  ASSERT_EQ(holes.size(), cv::Size(3, 1));
  EXPECT_TRUE(std::isnan(holes.at<float>(0)));
  EXPECT_EQ(holes.at<float>(1), 2.5f);
}

std::string refusal(const std::string& text) {
  try {
    st::check_text(text, "Test::load", "f");
  } catch (const sensorimotor::InvalidArgument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Storage, AcceptsWhatOpenCvWritesInEachFormat) {
  for (const char* ext : {".yml", ".yaml", ".json", ".xml"}) {
    SCOPED_TRACE(ext);
    const std::string path = temp_path(std::string("sample") + ext);
    {
      cv::FileStorage fs(path, cv::FileStorage::WRITE);
      ASSERT_TRUE(fs.isOpened());
      write_sample(fs);
    }
    const std::string text = read_all(path);
    EXPECT_EQ(refusal(text), "accepted") << text;
    cv::FileStorage fs;
    ASSERT_NO_THROW(st::open_for_reading(fs, path, "Test::load"));
    expect_sample(fs);
    std::remove(path.c_str());
  }
}

TEST(Storage, CompressedFilesGoToOpenCv) {
  const std::string path = temp_path("sample.yml.gz");
  {
    cv::FileStorage fs;
    st::open_for_writing(fs, path, "Test::save");
    write_sample(fs);
  }
  cv::FileStorage fs;
  ASSERT_NO_THROW(st::open_for_reading(fs, path, "Test::load"));
  expect_sample(fs);
  std::remove(path.c_str());
}

// Each of these hangs OpenCV 4.6's YAML reader (found by fuzz_vocabulary_load): a root
// collection that does not start in column 0, then a line to its left.
TEST(Storage, RefusesTheYamlThatHangsOpenCv) {
  EXPECT_NE(refusal("%YAML:1.\n---L:0\nf---\n").find("line 1: the first line must be %YAML:1.0"), std::string::npos);
  EXPECT_NE(refusal("%YAML:1.0\n---L:0\nf---\n").find("line 2: the second line must be ---"), std::string::npos);
  EXPECT_NE(refusal("%YAML:1.0\n---\n   a: 1\nf---\n").find("line 3: the root map must start in column 0"), std::string::npos);
  EXPECT_NE(refusal("%YAML:1.0\n---\n   x: 1\na: -1\n").find("line 3: the root map must start in column 0"), std::string::npos);
  EXPECT_NE(refusal("%YAML:1.0\n---\na: 1\nf---\n").find("line 4: a line must be '- value', 'key: value'"), std::string::npos);
  EXPECT_NE(refusal("%YAML:1.0\n--- a: 1\nf---\n").find("line 2"), std::string::npos);
}

TEST(Storage, RefusesYamlOutsideTheEmittedSubset) {
  const std::string head = "%YAML:1.0\n---\n";
  EXPECT_EQ(refusal(head + "a: 1\nb:\n   - 2\n   - [ 1, 2 ]\nc: \"x\"\n"), "accepted");
  EXPECT_NE(refusal(head + "a: 1\n---\nb: 2\n").find("line 4: a second document marker"), std::string::npos);
  EXPECT_NE(refusal(head + "a:\n\t- 1\n").find("line 4: a tab in the indentation"), std::string::npos);
  EXPECT_NE(refusal(head + ":t: 1\n").find("line 3: a root line must start with a key"), std::string::npos);
  EXPECT_NE(refusal(head + "a: !!binary |\n").find("a tag other than"), std::string::npos);
  EXPECT_NE(refusal(head + "a: &x 1\n").find("a plain value starting with '&'"), std::string::npos);
  EXPECT_NE(refusal(head + "a: [ 1, 2\n").find("not closed at the end of the file"), std::string::npos);
  EXPECT_NE(refusal(head + "a: [ 1 2 ]\n").find("a missing comma"), std::string::npos);
  EXPECT_NE(refusal(head + "a: [ 1, 2 }\n").find("does not match"), std::string::npos);
  EXPECT_NE(refusal(head + "a: \"x\\q\"\n").find("an escape other than"), std::string::npos);
  EXPECT_NE(refusal(head + "a: \"open\n").find("not closed on its line"), std::string::npos);
  EXPECT_NE(refusal(head + "a: x: y\n").find("a ':' inside a plain value"), std::string::npos);
  EXPECT_NE(refusal(head + "suppo  : 1.\n").find("line 3: a line must be"), std::string::npos);
  std::string deep = head + "a: ";
  for (int i = 0; i <= st::max_storage_depth; ++i) deep += "[ ";
  EXPECT_NE(refusal(deep + "\n").find("nested deeper than 64"), std::string::npos);
}

TEST(Storage, RefusesXmlOutsideTheEmittedSubset) {
  const std::string head = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  EXPECT_EQ(refusal(head + "<a>1</a>\n<m type_id=\"opencv-matrix\"><rows>1</rows></m>\n<s>&lt;x&amp;</s>\n</opencv_storage>\n"), "accepted");
  EXPECT_NE(refusal("<?xml version=\"1.1\"?>\n<opencv_storage></opencv_storage>").find("must start with <?xml version"), std::string::npos);
  EXPECT_NE(refusal(head + "<a>1</b>\n</opencv_storage>\n").find("line 3: end tag </b> does not match"), std::string::npos);
  EXPECT_NE(refusal(head + "<!-- c -->\n</opencv_storage>\n").find("line 3: a comment"), std::string::npos);
  EXPECT_NE(refusal(head + "<a>&#0;</a>\n</opencv_storage>\n").find("an '&' that is not"), std::string::npos);
  EXPECT_NE(refusal(head + "<a x=\"1\">1</a>\n</opencv_storage>\n").find("one type_id attribute at most"), std::string::npos);
  EXPECT_NE(refusal(head + "<a>1</a>\n").find("not closed"), std::string::npos);
  EXPECT_NE(refusal(head + "</opencv_storage>\n<b/>").find("text after </opencv_storage>"), std::string::npos);
  EXPECT_NE(refusal("<?xml version=\"1.0\"?>\n<root></root>").find("the root element must be <opencv_storage>"), std::string::npos);
}

TEST(Storage, RefusesJsonOutsideTheEmittedSubset) {
  EXPECT_EQ(refusal("{\n \"a\": [ 1, -2.5e-3, { \"b\": \"x\\n\" } ],\n \"c\": {}\n}\n"), "accepted");
  EXPECT_NE(refusal("{ \"a\": true }").find("a string, number, array or object, not 't'"), std::string::npos);
  EXPECT_NE(refusal("{ \"a\": \"\\u0000\" }").find("an escape other than"), std::string::npos);
  EXPECT_NE(refusal("{ \"a\": 01 }").find("a ',' or '}' after an object member"), std::string::npos);
  EXPECT_NE(refusal("{ \"a\": 1, }").find("a quoted string"), std::string::npos);
  EXPECT_NE(refusal("{ \"a\": 1 } x").find("text after the top-level object"), std::string::npos);
  EXPECT_EQ(refusal("{ \"a\": [ .Nan, .Inf, -.Inf, 1.5 ] }"), "accepted");  // OpenCV's spelling
  EXPECT_NE(refusal("{ \"a\": .5 }").find("not '.'"), std::string::npos);
}

TEST(Storage, RefusesBytesNoEmitterWrites) {
  EXPECT_NE(refusal(std::string("%YAML:1.0\n---\na: 1\0\n", 20)).find("line 3: a NUL byte at offset 18"), std::string::npos);
  EXPECT_NE(refusal("%YAML:1.0\n---\na: \x01\n").find("control byte 1"), std::string::npos);
  EXPECT_NE(refusal("{ \"a\": \"$base64$AAAA\" }").find("a $base64$ payload"), std::string::npos);
  EXPECT_NE(refusal("").find("the file is empty"), std::string::npos);
  EXPECT_NE(refusal("a: 1\n").find("must start with <?xml, %YAML or {"), std::string::npos);
}

TEST(Storage, OpenNamesTheFunctionAndThePath) {
  cv::FileStorage fs;
  try {
    st::open_for_reading(fs, temp_path("missing.yml"), "Test::load");
    FAIL() << "no throw";
  } catch (const sensorimotor::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("Test::load: path must name a readable"), std::string::npos) << e.what();
  }
  const std::string hang = temp_path("hang.yml");
  write_all(hang, "%YAML:1.0\n---\n   a: 1\nf---\n");
  try {
    st::open_for_reading(fs, hang, "Test::load");
    FAIL() << "no throw";
  } catch (const sensorimotor::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("Test::load: path must name a file in the subset cv::FileStorage writes, got '" + hang + "' line 3"),
              std::string::npos)
        << e.what();
  }
  std::remove(hang.c_str());
  EXPECT_THROW(st::open_for_writing(fs, "/nonexistent-dir/x.yml", "Test::save"), sensorimotor::InvalidArgument);
}

// The header every loader checks first: the message quotes what the file holds instead.
TEST(Storage, CheckHeaderQuotesTheFormatAndVersionFound) {
  const auto message = [](const std::string& body) -> std::string {
    cv::FileStorage fs("%YAML:1.0\n---\n" + body, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    try {
      st::check_header(fs, "sensorimotor.Test", 2, "Test::load");
    } catch (const sensorimotor::InvalidArgument& e) {
      return e.what();
    }
    return "no throw";
  };
  EXPECT_EQ(message("format: sensorimotor.Test\nversion: 2\n"), "no throw");
  EXPECT_NE(message("version: 2\n").find("Test::load: format must be 'sensorimotor.Test', got none"), std::string::npos);
  EXPECT_NE(message("format: other\nversion: 2\n").find("got 'other'"), std::string::npos);
  EXPECT_NE(message("format: 7\nversion: 2\n").find("got an integer"), std::string::npos);
  EXPECT_NE(message("format: [1, 2]\nversion: 2\n").find("got a sequence"), std::string::npos);
  EXPECT_NE(message("format: sensorimotor.Test\n").find("version must be an integer, got none"), std::string::npos);
  EXPECT_NE(message("format: sensorimotor.Test\nversion: 2.5\n").find("version must be an integer, got a real"), std::string::npos);
  EXPECT_NE(message("format: sensorimotor.Test\nversion: 3\n").find("version must be 2, got 3"), std::string::npos);
  EXPECT_NE(message("format: sensorimotor.Test\nversion: { a: 1 }\n").find("got a map"), std::string::npos);
}

}  // namespace
