// TopologicalMap::save / load: round trips in YAML, JSON and XML (pixel-equal images, identical
// links with their dual flags and order, identical out_links), empty maps and maps without links,
// a loaded map that plans and localises as the saved one, and every kind of bad file →
// InvalidArgument naming TopologicalMap::load and the field.
#include <sensorimotor/topomap.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

namespace topo = sensorimotor::topomap;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sm_topomap_storage_" + std::to_string(::getpid()) + "_" + name)).string();
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

cv::Mat noise(cv::Size size, std::uint64_t seed) {
  cv::Mat m(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// Five 7 × 5 nodes; learned links with and without duals, a relabelled link and a dual that does
// not replace a learned one, so that links() and out_links() are not in the order of the ids.
topo::TopologicalMap sample_map() {
  topo::TopologicalMap map({7, 5});
  for (std::uint64_t i = 0; i < 5; ++i) (void)map.add_node(noise({7, 5}, 100 + i));
  map.add_link(3, 4, 7, 8);
  map.add_link(0, 1, 0, 1);
  map.add_link(1, 2, 0);
  map.add_link(4, 3, 9);      // relabels the dual 4 → 3, which becomes learned
  map.add_link(2, 1, 5, 6);   // the dual 1 → 2 does not replace the learned link
  map.add_link(0, 1, 1048575);  // relabelled, keeps its index
  map.add_link(4, 0, 2, 3);
  return map;
}

void expect_same_map(const topo::TopologicalMap& a, const topo::TopologicalMap& b, const std::string& what) {
  ASSERT_EQ(a.image_size(), b.image_size()) << what;
  ASSERT_EQ(a.size(), b.size()) << what;
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b.node(i).id, i) << what;
    ASSERT_EQ(b.node(i).image.type(), CV_8UC1) << what;
    ASSERT_EQ(b.node(i).image.size(), a.image_size()) << what;
    EXPECT_EQ(cv::norm(a.node(i).image, b.node(i).image, cv::NORM_INF), 0.0) << what << " node " << i;
    EXPECT_EQ(a.out_links(i), b.out_links(i)) << what << " node " << i;
  }
  ASSERT_EQ(a.links().size(), b.links().size()) << what;
  for (std::size_t l = 0; l < a.links().size(); ++l) {
    const topo::Link &x = a.links()[l], &y = b.links()[l];
    EXPECT_EQ(x.from, y.from) << what << " link " << l;
    EXPECT_EQ(x.to, y.to) << what << " link " << l;
    EXPECT_EQ(x.word, y.word) << what << " link " << l;
    EXPECT_EQ(x.dual, y.dual) << what << " link " << l;
  }
}

topo::TopologicalMap round_trip(const topo::TopologicalMap& map, const std::string& name) {
  const std::string path = temp_path(name);
  map.save(path);
  topo::TopologicalMap loaded = topo::TopologicalMap::load(path);
  std::remove(path.c_str());
  return loaded;
}

// load(path) throws InvalidArgument whose message starts with "TopologicalMap::load: " and holds
// every needle (the field it names).
void expect_load_error(const std::string& path, std::initializer_list<const char*> needles, const char* what) {
  try {
    (void)topo::TopologicalMap::load(path);
  } catch (const sensorimotor::InvalidArgument& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("TopologicalMap::load: ", 0), 0u) << what << ": " << message;
    for (const char* needle : needles) EXPECT_NE(message.find(needle), std::string::npos) << what << ": " << message << " lacks " << needle;
    EXPECT_NE(message.find(", got "), std::string::npos) << what << ": " << message;
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": threw another exception: " << e.what();
    return;
  }
  ADD_FAILURE() << what << ": loaded";
}

// Writes `text` with one occurrence of `from` replaced by `to` (which must occur) and expects load
// to fail naming the needles.
class Mutator {
 public:
  Mutator(std::string text, std::string extension) : text_(std::move(text)), path_(temp_path("bad" + extension)) {}
  ~Mutator() { std::remove(path_.c_str()); }
  Mutator(const Mutator&) = delete;
  Mutator& operator=(const Mutator&) = delete;

  void expect(const std::string& from, const std::string& to, std::initializer_list<const char*> needles, const char* what) const {
    const std::size_t at = text_.find(from);
    ASSERT_NE(at, std::string::npos) << what << ": '" << from << "' not in the file";
    std::string bad = text_;
    bad.replace(at, from.size(), to);
    expect_text(bad, needles, what);
  }
  void expect_text(const std::string& text, std::initializer_list<const char*> needles, const char* what) const {
    write_file(path_, text);
    expect_load_error(path_, needles, what);
  }
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  std::string text_;
  std::string path_;
};

}  // namespace

TEST(TopologicalMapStorage, RoundTripsInEveryFormat) {
  const topo::TopologicalMap map = sample_map();
  ASSERT_EQ(map.links().size(), 8u);
  ASSERT_TRUE(!map.links()[1].dual && map.links()[3].dual && map.links()[7].dual);  // 4 → 3 relabelled, learned now
  ASSERT_EQ(map.out_links(0), (std::vector<std::size_t>{2, 7}));
  for (const char* ext : {".yml", ".json", ".xml", ".yml.gz", ".yaml"}) {
    const topo::TopologicalMap loaded = round_trip(map, std::string("round") + ext);
    expect_same_map(map, loaded, ext);
    // The loaded map goes on as the saved one would.
    topo::TopologicalMap a = map, b = loaded;
    EXPECT_EQ(a.add_link(1, 2, 4, 0), b.add_link(1, 2, 4, 0)) << ext;
    EXPECT_EQ(a.add_node(noise({7, 5}, 1)), b.add_node(noise({7, 5}, 1))) << ext;
    expect_same_map(a, b, std::string(ext) + " after edits");
  }
}

TEST(TopologicalMapStorage, RoundTripsEmptyMapsAndMapsWithoutLinks) {
  for (const char* ext : {".yml", ".json", ".xml"}) {
    const topo::TopologicalMap empty({166, 166});
    expect_same_map(empty, round_trip(empty, std::string("empty") + ext), std::string("empty ") + ext);

    topo::TopologicalMap unlinked({3, 2});
    for (std::uint64_t i = 0; i < 3; ++i) (void)unlinked.add_node(noise({3, 2}, i));
    expect_same_map(unlinked, round_trip(unlinked, std::string("unlinked") + ext), std::string("unlinked ") + ext);

    // One node and one link: sequences of one item; 1 × 1 images, whose data XML writes as one
    // number (not a sequence); the extreme pixels 0 and 255.
    topo::TopologicalMap tiny({1, 1});
    (void)tiny.add_node(cv::Mat(1, 1, CV_8UC1, cv::Scalar(255)));
    expect_same_map(tiny, round_trip(tiny, std::string("tiny1") + ext), std::string("one 1x1 node ") + ext);
    (void)tiny.add_node(cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)));
    tiny.add_link(1, 0, 3);
    expect_same_map(tiny, round_trip(tiny, std::string("tiny2") + ext), std::string("two 1x1 nodes ") + ext);
  }
}

TEST(TopologicalMapStorage, LoadedMapPlansAndLocalisesAsTheSavedOne) {
  topo::TopologicalMap map({16, 12});
  cv::RNG rng(4);
  for (std::uint64_t i = 0; i < 21; ++i) (void)map.add_node(noise({16, 12}, 300 + i));  // node 20 stays unlinked
  for (int l = 0; l < 40; ++l) {
    const int from = rng.uniform(0, 20), to = rng.uniform(0, 20);
    if (from != to) map.add_link(from, to, rng.uniform(0, 6), rng.uniform(0, 2) == 0 ? std::optional<int>(rng.uniform(0, 6)) : std::nullopt);
  }
  for (const char* ext : {".yml", ".json", ".xml"}) {
    const topo::TopologicalMap loaded = round_trip(map, std::string("navigate") + ext);
    int reachable = 0;
    for (int from = 0; from < map.size(); ++from) {
      for (int to = 0; to < map.size(); ++to) {
        const topo::Plan p = topo::plan(map, from, to), q = topo::plan(loaded, from, to);
        EXPECT_EQ(p.status, q.status) << ext << " " << from << " -> " << to;
        EXPECT_EQ(p.nodes, q.nodes) << ext << " " << from << " -> " << to;
        EXPECT_EQ(p.links, q.links) << ext << " " << from << " -> " << to;
        reachable += p.reachable() ? 1 : 0;
      }
    }
    EXPECT_GT(reachable, 20) << ext;                    // not just the from == to routes
    EXPECT_LE(reachable, map.size() * map.size() - 2 * (map.size() - 1)) << ext;  // node 20 is unreachable
    for (std::uint64_t k = 0; k < 20; ++k) {
      // Noisy views of the places, and unrelated images.
      cv::Mat live = k < 10 ? map.node(static_cast<int>(k)).image.clone() : noise({16, 12}, 900 + k);
      cv::Mat grain(live.size(), CV_8UC1);
      cv::RNG(k).fill(grain, cv::RNG::UNIFORM, 0, 40);
      cv::add(live, grain, live);
      for (const bool remove_mean : {false, true}) {
        const std::optional<topo::Localization> a = topo::localize(map, live, remove_mean), b = topo::localize(loaded, live, remove_mean);
        ASSERT_TRUE(a && b) << ext;
        EXPECT_EQ(a->node, b->node) << ext << " view " << k;
        EXPECT_EQ(a->ssd, b->ssd) << ext << " view " << k;
        EXPECT_EQ(a->second_ssd, b->second_ssd) << ext << " view " << k;
        if (k < 10 && !remove_mean) {
          EXPECT_EQ(b->node, static_cast<int>(k)) << ext;
        }
      }
    }
  }
}

TEST(TopologicalMapStorage, MissingAndForeignFilesAreInvalidArguments) {
  expect_load_error(temp_path("missing.yml"), {"path", "missing.yml"}, "missing file");
  const std::string path = temp_path("foreign.yml");
  write_file(path,
             "%YAML:1.0\n---\nformat: \"sensorimotor.MotorVocabulary\"\nversion: 1\nmean:\n   - 1.\n   - 0.\nscale:\n   - 1.\n"
             "   - 1.\nzero_band:\n   - 2.5000000000000000e-01\n   - 0.\noutlier_distance: 0.\ncompactness: 0.\n"
             "training_outliers: 0.\nwords:\n   -\n      label: front\n      t_y: 1.\n      omega_z: 0.\n      support: 1.\n");
  expect_load_error(path, {"format", "sensorimotor.TopologicalMap", "sensorimotor.MotorVocabulary"}, "a MotorVocabulary file");
  write_file(path, "It was a bright cold day in April, and the clocks were striking thirteen.\n");
  expect_load_error(path, {"path"}, "random text");
  write_file(path, "");
  expect_load_error(path, {"path"}, "an empty file");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.TopologicalMap\"\n");
  expect_load_error(path, {"version"}, "no version");
  std::remove(path.c_str());
  const topo::TopologicalMap map = sample_map();
  sensorimotor::test::expect_invalid_argument([&] { map.save("/nonexistent_dir/map.yml"); }, {"TopologicalMap::save", "path"}, "unwritable");
}

TEST(TopologicalMapStorage, CorruptYamlFilesAreInvalidArgumentsNamingTheField) {
  // Node 0's first pixel is 123 and node 2's image is all 7, so the mutations below find them.
  topo::TopologicalMap map({7, 5});
  cv::Mat first = noise({7, 5}, 1);
  first.at<uchar>(0, 0) = 123;
  (void)map.add_node(first);
  (void)map.add_node(noise({7, 5}, 2));
  (void)map.add_node(cv::Mat(5, 7, CV_8UC1, cv::Scalar(7)));
  map.add_link(0, 1, 5);
  map.add_link(1, 2, 6, 4);
  const std::string good = temp_path("good.yml");
  map.save(good);
  const Mutator m(read_file(good), ".yml");
  std::remove(good.c_str());
  const std::string& text = m.text();
  ASSERT_NE(text.find("data: [ 123,"), std::string::npos) << text;

  m.expect("version: 1", "version: 2", {"version", "must be 1", "2"}, "wrong version");
  m.expect("version: 1", "version: \"1\"", {"version", "integer"}, "a string version");
  m.expect_text(text.substr(0, text.size() / 2), {}, "truncated in the middle");
  m.expect_text(text.substr(0, text.find("links:")), {"links"}, "truncated before the links");
  m.expect("image_width: 7", "image_width: 0", {"image_width", "[1, 4096]"}, "width 0");
  m.expect("image_height: 5", "image_height: 4097", {"image_height", "[1, 4096]"}, "height 4097");
  m.expect("image_width: 7", "image_width: 7.5", {"image_width", "integer"}, "a real width");
  m.expect("image_width: 7\n", "", {"image_width", "none"}, "no width");
  m.expect("cols: 7", "cols: 6", {"nodes[0].image", "5x7 CV_8UC1", "5x6"}, "an image of another size");
  m.expect("rows: 5", "rows: 6", {"nodes[0].image", "6x7"}, "an image of another height");
  m.expect("dt: u", "dt: f", {"nodes[0].image", "'f'"}, "a float image");
  m.expect("data: [ 123,", "data: [ 300,", {"nodes[0].image.data[0]", "[0, 255]", "300"}, "a pixel 300");
  m.expect("data: [ 123,", "data: [ -1,", {"nodes[0].image.data[0]", "-1"}, "a pixel -1");
  m.expect("data: [ 123,", "data: [ 1.5,", {"nodes[0].image.data[0]", "a real"}, "a pixel 1.5");
  m.expect("data: [ 123,", "data: [ \"x\",", {"nodes[0].image.data[0]", "a string"}, "a string pixel");
  m.expect("data: [ 123,", "data: [", {"nodes[0].image.data", "35 numbers", "34"}, "a pixel short");
  m.expect("data: [ 123,", "data: [ 1, 123,", {"nodes[0].image.data", "36"}, "a pixel too many");
  m.expect("id: 1", "id: 2", {"nodes[1].id", "must be 1"}, "ids out of order");
  m.expect("image: !!opencv-matrix", "image: 3\n      unused: !!opencv-matrix", {"nodes[0].image", "an integer"}, "an image that is a number");
  m.expect("nodes:\n", "nodes: 3\nnodes_was:\n", {"nodes", "sequence"}, "nodes not a sequence");
  m.expect("      to: 1\n", "      to: 99\n", {"links[0].to", "node id in [0, 3)", "99"}, "a link to node 99");
  m.expect("      from: 0\n", "      from: -1\n", {"links[0].from", "-1"}, "a link from node -1");
  m.expect("      to: 1\n", "      to: 0\n", {"links[0].to", "differ", "0"}, "a self link");
  m.expect("      from: 1\n      to: 2\n", "      from: 0\n      to: 1\n", {"links[1]", "only link 0 -> 1", "links[0]"}, "a duplicated link");
  m.expect("      word: 5\n", "      word: 1048576\n", {"links[0].word", "[0, 2^20)"}, "a word 2^20");
  m.expect("      word: 5\n", "      word: -3\n", {"links[0].word", "-3"}, "a negative word");
  m.expect("      word: 5\n", "", {"links[0].word", "none"}, "no word");
  m.expect("      dual: 0\n", "      dual: 2\n", {"links[0].dual", "0 or 1", "2"}, "a dual flag 2");
  m.expect("links:\n", "links: \"none\"\nlinks_was:\n", {"links", "sequence", "a string"}, "links a string");
  m.expect("sensorimotor.TopologicalMap", "sensorimotor.VisuomotorMemory", {"format", "VisuomotorMemory"}, "another format");
  m.expect("%YAML:1.0", "%YAML:1.0\nx: [", {"path"}, "broken YAML");

  // More nodes than max_nodes: refused from the count, before any image is read.
  std::string many = "%YAML:1.0\n---\nformat: \"sensorimotor.TopologicalMap\"\nversion: 1\nimage_width: 1\nimage_height: 1\nnodes: [ 0";
  for (int i = 0; i < topo::TopologicalMap::max_nodes; ++i) many += ", 0";
  m.expect_text(many + " ]\nlinks: []\n", {"nodes", "at most 100000", "100001"}, "100001 nodes");
}

TEST(TopologicalMapStorage, CorruptJsonAndXmlFilesAreInvalidArgumentsNamingTheField) {
  topo::TopologicalMap map({3, 2});
  cv::Mat first(2, 3, CV_8UC1, cv::Scalar(9));
  first.at<uchar>(0, 0) = 123;
  (void)map.add_node(first);
  (void)map.add_node(cv::Mat(2, 3, CV_8UC1, cv::Scalar(8)));
  map.add_link(0, 1, 2, 3);
  for (const char* ext : {".json", ".xml"}) {
    const std::string good = temp_path(std::string("good") + ext);
    map.save(good);
    const Mutator m(read_file(good), ext);
    std::remove(good.c_str());
    const bool json = std::string(ext) == ".json";
    m.expect(json ? "[ 123," : "123 ", json ? "[ 300," : "300 ", {"nodes[0].image.data[0]", "300"}, "a pixel 300");
    m.expect(json ? "\"to\": 1" : "<to>1</to>", json ? "\"to\": 99" : "<to>99</to>", {"links[0].to", "99"}, "a link to node 99");
    m.expect(json ? "\"to\": 1" : "<to>1</to>", json ? "\"to\": 0" : "<to>0</to>", {"links[0].to", "differ"}, "a self link");
    m.expect(json ? "\"version\": 1" : "<version>1</version>", json ? "\"version\": 7" : "<version>7</version>", {"version", "7"}, "wrong version");
    m.expect(json ? "\"cols\": 3" : "<cols>3</cols>", json ? "\"cols\": 2" : "<cols>2</cols>", {"nodes[0].image", "2x2"}, "an image of another size");
    m.expect_text(m.text().substr(0, m.text().size() - 20), {"path"}, "truncated");
  }
}
