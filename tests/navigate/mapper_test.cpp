// navigate: the mapper on a demonstration in the rendered arena whose motion changes are known
// frame by frame (forward 1.5 m, a quarter turn left in place, forward 1 m): the vocabulary
// learned from the run's own samples names front and left turn, nodes lie at the frames where
// the motion changed, links carry the word driven between their nodes (and the vocabulary's
// duals backwards), the compass option adds no node inside the turn in place and plain SSD
// adds several; bad input.
#include <sensorimotor/navigate/mapper.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/testbed/omni_robot.hpp>
#include <sensorimotor/topomap/compass.hpp>
#include <sensorimotor/vocabulary/motor_vocabulary.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace nav = sensorimotor::navigate;
namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;
namespace topo = sensorimotor::topomap;
namespace voc = sensorimotor::vocabulary;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.25;    // s between frames
constexpr double kSpeed = 0.2;  // m/s
constexpr double kTurn = 0.4;   // rad/s

// The demonstration: frame 0 at rest, then kForward1 frames forward (1.5 m), kTurnFrames
// turning left in place (16 · 0.25 s · 0.4 rad/s = 1.6 rad, 92°), kForward2 frames forward (1 m).
// Frame k is taken after the k-th interval, so frames 1 … 30 end forward intervals, 31 … 46
// turning ones, 47 … 66 forward ones: the turn starts at the pose of frame 30 (the first
// turning frame is 31) and ends at the pose of frame 46 (the first forward frame is 47).
constexpr int kForward1 = 30, kTurnFrames = 16, kForward2 = 20;
constexpr int kTurnFirst = kForward1 + 1;                        // 31
constexpr int kForwardAgain = kForward1 + kTurnFrames + 1;       // 47
constexpr int kLastFrame = kForward1 + kTurnFrames + kForward2;  // 66
// Rule (i)'s threshold of the map tests: a node every 0.5-1 m of travel, and every 4 frames
// (23°) of a turn by plain SSD.
constexpr double kSmallThreshold = 0.004;

using Demo = tb::RecordedRun;

Demo demonstrate(const tb::OmniArena& arena) {
  tb::OmniRobot::Params rp;
  rp.dt = kDt;
  tb::OmniRobot robot(arena, {1.5, 1.5, -kPi / 2}, rp);  // facing +x
  return tb::drive_legs(robot, {{kSpeed, 0.0, kForward1}, {0.0, kTurn, kTurnFrames}, {kSpeed, 0.0, kForward2}});
}

// The fixture: one arena, one demonstration and its vocabulary for all tests.
class Mapper : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    arena_ = new tb::OmniArena(tb::OmniArena::small());
    run_ = new Demo(demonstrate(*arena_));
    nav::EgomotionSampler sampler(arena_->camera(), nav::EgomotionSampler::Params{});
    std::vector<Eigen::Vector2d> samples;
    for (const sm::robot::Frame& f : run_->frames) {
      if (const auto s = sampler.observe(f)) samples.push_back(*s);
    }
    Eigen::MatrixXd data(static_cast<Eigen::Index>(samples.size()), 2);
    for (std::size_t i = 0; i < samples.size(); ++i)
      data.row(static_cast<Eigen::Index>(i)) = samples[i].transpose();
    vocabulary_ = new voc::MotorVocabulary(voc::MotorVocabulary::learn(data, 2, 1));
  }
  static void TearDownTestSuite() {
    delete vocabulary_;
    delete run_;
    delete arena_;
  }

  static topo::PanoramicCompass::Params compass() {
    const sm::egomotion::UnifiedCamera::Params& c = arena_->camera().params();
    topo::PanoramicCompass::Params cp;
    cp.image_size = nav::MapImageParams{}.size;
    cp.centre = {c.cx, c.cy};
    cp.r_min = c.ring_inner + 4.0;
    cp.r_max = c.ring_outer - 4.0;
    cp.max_angle = kPi;
    return cp;
  }

  static nav::Mapper map(const nav::Mapper::Params& p) {
    nav::Mapper mapper(arena_->camera(), *vocabulary_, p);
    for (const sm::robot::Frame& f : run_->frames) mapper.observe(f);
    mapper.finish();
    return mapper;
  }

  static tb::OmniArena* arena_;
  static Demo* run_;
  static voc::MotorVocabulary* vocabulary_;
};

tb::OmniArena* Mapper::arena_ = nullptr;
Demo* Mapper::run_ = nullptr;
voc::MotorVocabulary* Mapper::vocabulary_ = nullptr;

// The commanded motion of interval k (from frame k − 1 to frame k): "front" or "left turn".
std::string driven(long long k) {
  return k >= kTurnFirst && k < kForwardAgain ? "left turn" : "front";
}

// The word driven most over the intervals (a, b], or "" on a tie.
std::string majority(long long a, long long b) {
  int turn = 0, front = 0;
  for (long long k = a + 1; k <= b; ++k) (driven(k) == "front" ? front : turn) += 1;
  return turn == front ? "" : (turn > front ? "left turn" : "front");
}

// The node frame nearest `frame`.
long long nearest(const std::vector<long long>& frames, long long frame) {
  long long best = frames.front();
  for (long long f : frames) {
    if (std::llabs(f - frame) < std::llabs(best - frame)) best = f;
  }
  return best;
}

// What every map of the demonstration must show: nodes in frame order from frame 0 to the
// last (finish()), at least 3; each learned link from a to b carries the word driven most
// between frames a and b; its dual backwards exists exactly when the vocabulary has one.
void expect_map_of_the_demonstration(const nav::Mapper& mapper, const voc::MotorVocabulary& vocabulary) {
  const topo::TopologicalMap& map = mapper.map();
  const std::vector<long long>& frames = mapper.node_frames();
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(map.size()));
  ASSERT_GE(map.size(), 3);
  EXPECT_EQ(frames.front(), 0);
  EXPECT_EQ(frames.back(), kLastFrame);
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_LT(frames[i - 1], frames[i]) << "node " << i;
  int learned = 0;
  for (const topo::Link& l : map.links()) {
    if (l.dual) continue;
    ++learned;
    EXPECT_EQ(l.to, l.from + 1) << "a chain in the run's order";
    const long long a = frames[static_cast<std::size_t>(l.from)], b = frames[static_cast<std::size_t>(l.to)];
    const std::string expected = majority(a, b);
    if (!expected.empty()) {
      EXPECT_EQ(vocabulary.word(l.word).label, expected) << "link " << l.from << " -> " << l.to;
    }
    const std::optional<int> dual = vocabulary.dual(l.word);
    int backwards = 0;
    for (const topo::Link& d : map.links()) {
      if (d.from != l.to || d.to != l.from) continue;
      ++backwards;
      EXPECT_TRUE(d.dual);
      if (dual) {
        EXPECT_EQ(d.word, *dual);
      }
    }
    EXPECT_EQ(backwards, dual ? 1 : 0) << "link " << l.from << " -> " << l.to;
  }
  EXPECT_EQ(learned, map.size() - 1);
}

// Replays the demonstration's frames, then ends.
class Replay final : public sm::robot::Camera {
 public:
  explicit Replay(const std::vector<sm::robot::Frame>& frames) : frames_(frames) {}
  bool grab_into(sm::robot::Frame& frame) override {
    if (next_ >= frames_.size()) return false;
    frames_[next_++].image.copyTo(frame.image);
    frame.stamp = frames_[next_ - 1].stamp;
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return frames_.front().image.size(); }

 private:
  const std::vector<sm::robot::Frame>& frames_;
  std::size_t next_ = 0;
};

}  // namespace

// k = 2 on the run's samples: the two motions driven, front (T_y = 1, no turn) and left turn
// (no translation, +0.4 rad/s), neither with a dual (the run never went back or turned right).
TEST_F(Mapper, TheRunsVocabularyIsFrontAndLeftTurnWithoutDuals) {
  const voc::MotorVocabulary& v = *vocabulary_;
  ASSERT_EQ(v.size(), 2);
  const std::optional<int> front = v.find("front"), left = v.find("left turn");
  ASSERT_TRUE(front && left);
  EXPECT_GT(v.word(*front).centroid.x(), 0.95);
  EXPECT_LT(std::abs(v.word(*front).centroid.y()), kPi / 180.0);
  EXPECT_LT(std::abs(v.word(*left).centroid.x()), 0.1);
  EXPECT_NEAR(v.word(*left).centroid.y(), kTurn, 0.1 * kTurn);
  EXPECT_FALSE(v.dual(*front).has_value());
  EXPECT_FALSE(v.dual(*left).has_value());
}

// With the compass (max_angle π) rule (i) sees places, not headings (the same threshold as the
// plain SSD test below, which puts nodes inside the turn): nodes where the turn began and
// ended, each within a frame of the first turning frame 31 and the first forward frame 47,
// and none between them. (The first interval of each new motion is an outlier, 0.47 rad/s
// and −0.08 rad/s: a frame's exposure starts at its pose, so frame 31's adds 0.02 rad of turn
// that frame 30's lacks; the change node is then the next frame.) Both nodes stand within a
// frame's travel of where the motion changed. run() reads the whole stream.
TEST_F(Mapper, WithTheCompassNodesMarkTheTurnsEndsAndNoneLiesInside) {
  nav::Mapper::Params p;
  p.builder.ssd_threshold = kSmallThreshold;
  p.compass = compass();
  nav::Mapper mapper(arena_->camera(), *vocabulary_, p);
  Replay camera(run_->frames);
  EXPECT_EQ(mapper.run(camera, 1000), run_->frames.size());
  expect_map_of_the_demonstration(mapper, *vocabulary_);
  const std::vector<long long>& frames = mapper.node_frames();
  const long long began = nearest(frames, kTurnFirst), ended = nearest(frames, kForwardAgain);
  EXPECT_LE(std::llabs(began - kTurnFirst), 1);
  EXPECT_LE(std::llabs(ended - kForwardAgain), 1);
  for (long long f : frames)
    EXPECT_FALSE(f > began && f < ended) << "node at frame " << f << " inside the turn";
  // Within one frame's travel (5 cm) of where the motion changed.
  for (const auto& [node, change] : {std::pair<long long, int>{began, kTurnFirst}, {ended, kForwardAgain}}) {
    const tb::GroundPose& at = run_->poses[static_cast<std::size_t>(node)];
    const tb::GroundPose& truth = run_->poses[static_cast<std::size_t>(change)];
    EXPECT_LT(std::hypot(at.x - truth.x, at.y - truth.y), 0.06) << "node at frame " << node;
  }
  for (const topo::Link& l : mapper.map().links()) EXPECT_FALSE(l.dual) << "no word has a dual";
}

// Plain SSD (003) with the same threshold: the node where the turn began, and a node every
// few degrees of the turn, all at the turn's place and linked by left turn. (The turn's end gets
// no rule (ii) node here: the last rule (i) node fell fewer than change_persistence turning
// frames before it.)
TEST_F(Mapper, WithoutTheCompassATurnInPlaceAddsSeveralNodes) {
  nav::Mapper::Params p;
  p.builder.ssd_threshold = kSmallThreshold;
  const nav::Mapper mapper = map(p);
  expect_map_of_the_demonstration(mapper, *vocabulary_);
  const std::vector<long long>& frames = mapper.node_frames();
  const long long began = nearest(frames, kTurnFirst);
  EXPECT_LE(std::llabs(began - kTurnFirst), 1);
  const tb::GroundPose& turn = run_->poses[kForward1];
  int inside = 0;
  for (std::size_t n = 0; n < frames.size(); ++n) {
    if (frames[n] <= began || frames[n] >= kForwardAgain) continue;
    ++inside;
    const tb::GroundPose& at = run_->poses[static_cast<std::size_t>(frames[n])];
    EXPECT_LT(std::hypot(at.x - turn.x, at.y - turn.y), 0.01) << "node " << n;
    for (const topo::Link& l : mapper.map().links()) {
      if (l.to == static_cast<int>(n) && !l.dual) {
        EXPECT_EQ(vocabulary_->word(l.word).label, "left turn") << "link into node " << n;
      }
    }
  }
  EXPECT_GE(inside, 2);
}

// A vocabulary made by hand with the four motions (front, back, left turn, right turn at the
// run's rates): the links get the duals the vocabulary defines, back for front and right turn
// for left turn.
TEST_F(Mapper, LinksGetTheVocabularysDualsBackwards) {
  std::vector<voc::MotorWord> words(4);
  words[0] = {{1.0, 0.0}, "front", 0};
  words[1] = {{-1.0, 0.0}, "back", 0};
  words[2] = {{0.0, kTurn}, "left turn", 0};
  words[3] = {{0.0, -kTurn}, "right turn", 0};
  const voc::MotorVocabulary v(words, {0.0, 0.0}, {1.0, kTurn}, {0.25, 0.1}, 0.5);
  ASSERT_EQ(v.dual(0), 1);
  ASSERT_EQ(v.dual(2), 3);
  nav::Mapper::Params p;
  p.builder.ssd_threshold = 0.006;
  p.compass = compass();
  nav::Mapper mapper(arena_->camera(), v, p);
  for (const sm::robot::Frame& f : run_->frames) mapper.observe(f);
  mapper.finish();
  expect_map_of_the_demonstration(mapper, v);
  int duals = 0;
  for (const topo::Link& l : mapper.map().links()) {
    if (!l.dual) continue;
    ++duals;
    const std::string forward_label = majority(mapper.node_frames()[static_cast<std::size_t>(l.to)],
                                               mapper.node_frames()[static_cast<std::size_t>(l.from)]);
    if (!forward_label.empty()) {
      EXPECT_EQ(v.word(l.word).label, forward_label == "front" ? "back" : "right turn");
    }
  }
  EXPECT_EQ(duals, mapper.map().size() - 1);
}

TEST_F(Mapper, ObservesTheFirstFrameAsNodeZeroAndFinishesOnlyAfterFrames) {
  nav::Mapper mapper(arena_->camera(), *vocabulary_);
  EXPECT_FALSE(mapper.finish().has_value()) << "no frame yet";
  EXPECT_EQ(mapper.map().size(), 0);
  EXPECT_EQ(mapper.observe(run_->frames[0]), 0);
  EXPECT_FALSE(mapper.last_word().has_value()) << "the first frame has no motion";
  EXPECT_FALSE(mapper.observe(run_->frames[1]).has_value());
  EXPECT_EQ(mapper.last_word(), vocabulary_->find("front"));
  EXPECT_EQ(mapper.finish(), 1) << "a word was voted since node 0";
  EXPECT_EQ(mapper.node_frames(), (std::vector<long long>{0, 1}));
}

TEST_F(Mapper, BadInputThrowsNamingTheFunctionAndArgument) {
  nav::Mapper::Params p;
  p.compass = compass();
  p.compass->image_size = {120, 120};
  SM_EXPECT_INVALID(nav::Mapper(arena_->camera(), *vocabulary_, p), "Mapper: ", "params.compass.image_size");
  p.compass.reset();
  p.builder.ssd_threshold = 0.0;
  SM_EXPECT_INVALID(nav::Mapper(arena_->camera(), *vocabulary_, p), "MapBuilder::Params::validate",
                    "ssd_threshold");
  p.builder.ssd_threshold = 0.01;
  p.image.blur_sigma = -1.0;
  SM_EXPECT_INVALID(nav::Mapper(arena_->camera(), *vocabulary_, p), "MapImageParams::validate", "blur_sigma");
  nav::Mapper mapper(arena_->camera(), *vocabulary_);
  SM_EXPECT_INVALID((void)mapper.observe(sm::robot::Frame{}), "EgomotionSampler::observe", "frame.image");
  ASSERT_EQ(mapper.observe(run_->frames[0]), 0);
  SM_EXPECT_INVALID((void)mapper.observe(run_->frames[0]), "EgomotionSampler::observe", "frame.stamp");
  EXPECT_EQ(mapper.map().size(), 1) << "a rejected frame adds nothing";
}
