// 04_snapshot_segmentation: snapshot acquisition of 001 §III–IV on the testbed — per-pixel EM
// figure/ground segmentation of a held object (eq. 12–22), the observe loop that rotates the
// object in depth and keeps a warped snapshot every few degrees of view change (Fig. 5, 8),
// the accuracy peers (MOG2, grabCut), and Table I: recognition of the six objects from the
// snapshots the loop collected, on views it did not see.
//
// Per seed and object: an ObjectWorld (the seed sets the background texture, the lighting
// phase and the camera noise) learns a short-term background from 20 frames with the robot
// hidden and the hand's colour mixture from three views of the hand (testbed::fit_hand_model,
// leaving out the hand pixels next to the object); the segmenter runs with its outline test
// and lighting gain (both beyond the paper, docs/segmentation.md);
// then ObjectObserver (servo method 3) brings the object to the image centre at 40 % of the
// image height, rotates it in depth and takes a snapshot every 10° of view change when the
// segmentation's fill is at least 0.85 (training views). The arm then returns to its home
// posture, the background is learned again (the lighting has drifted), and a second run
// with the object at the same 40 %, other rotation rates (another path over the view sphere),
// other snapshot angles and later frames (other noise draws) keeps a snapshot every 7°
// (test views). Every snapshot's object label (P(Θ_o) > 0.5) is compared with the
// ground-truth mask. The classifier is the nearest neighbour of a test snapshot among all
// objects' training snapshots (example() below: a probability-weighted thumbnail compared
// both ways round, since the warp leaves a half turn, plus a colour histogram).
//
//   04_snapshot_segmentation [--seeds A-B] [--out DIR]
//     prints per seed `result seed=<s> iou_min=… iou_mean=… recognition_rate=…`, then
//     `result iou_min=<x> iou_mean=<x> ms_per_frame=<x> snapshots=<n>`,
//     `result experiment=peers iou_ours=<x> iou_mog2=<x> iou_grabcut=<x> ms_grabcut=<x>` and
//     `result experiment=table1 objects=<n> train_views=<n> test_views=<n> recognition_rate=<x>`;
//     writes DIR/segmentation_probability.png, DIR/segmentation_ellipse.png and
//     DIR/segmentation_snapshots.png (the first seed).
#include <sensorimotor/observe.hpp>
#include <sensorimotor/segmentation.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/object_world.hpp>
#include <sensorimotor/testbed/seeds.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

constexpr int kBackgroundFrames = 20;
constexpr int kThumb = 24;

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The classifier's features of a snapshot, both weighted by the object probability of its
// window: a 24×24 colour thumbnail (unit norm; compared both ways round, since the warp
// leaves a half turn) and a hue × saturation × value histogram (12 × 3 × 3 bins, unit sum),
// which no in-plane rotation changes.
struct Example {
  int object;
  cv::Mat thumb, thumb_turned, histogram;
};

cv::Mat thumbnail(const cv::Mat& weighted) {
  cv::Mat small, f;
  cv::resize(weighted, small, cv::Size(kThumb, kThumb), 0, 0, cv::INTER_AREA);
  f = small.reshape(1, 1).clone();
  const double n = cv::norm(f);
  if (n > 0) f /= n;
  return f;
}

Example example(int object, const sm::Snapshot& snap) {
  const cv::Mat window = snap.window, p = snap.window_probability;
  cv::Mat colour, p3, weighted, turned;
  window.convertTo(colour, CV_32FC3);
  cv::merge(std::vector<cv::Mat>{p, p, p}, p3);
  cv::multiply(colour, p3, weighted);
  cv::rotate(weighted, turned, cv::ROTATE_180);
  Example e{object, thumbnail(weighted), thumbnail(turned), cv::Mat::zeros(1, 12 * 3 * 3, CV_32F)};
  cv::Mat hsv;
  cv::cvtColor(window, hsv, cv::COLOR_BGR2HSV);  // H in [0, 180), S and V in [0, 256)
  double total = 0.0;
  for (int y = 0; y < hsv.rows; ++y) {
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b c = hsv.at<cv::Vec3b>(y, x);
      const float w = p.at<float>(y, x);
      const int bin = (c[0] * 12 / 180) * 9 + (c[1] * 3 / 256) * 3 + c[2] * 3 / 256;
      e.histogram.at<float>(0, bin) += w;
      total += w;
    }
  }
  if (total > 0) e.histogram /= total;
  return e;
}

// Label of the nearest training example: the thumbnails' squared distance (either way round)
// plus the histograms' L1 distance, each in [0, 2] for unit-norm / unit-sum vectors.
int nearest(const std::vector<Example>& train, const Example& e) {
  double best = std::numeric_limits<double>::infinity();
  int label = -1;
  for (const Example& t : train) {
    const double d = std::min(cv::norm(t.thumb, e.thumb, cv::NORM_L2SQR), cv::norm(t.thumb, e.thumb_turned, cv::NORM_L2SQR)) +
                     cv::norm(t.histogram, e.histogram, cv::NORM_L1);
    if (d < best) {
      best = d;
      label = t.object;
    }
  }
  return label;
}

struct Totals {
  double iou_min = 1.0, iou_sum = 0.0;
  long iou_count = 0;
  double segment_ms = 0.0;
  long segment_count = 0;
  long snapshots = 0;
  double peer_ours = 0.0, peer_mog2 = 0.0, peer_grabcut = 0.0, grabcut_ms = 0.0;
  long peer_count = 0;
  long train_views = 0, test_views = 0, correct = 0;
  int objects = 0;

  Totals& operator+=(const Totals& o) {
    iou_min = std::min(iou_min, o.iou_min);
    iou_sum += o.iou_sum;
    iou_count += o.iou_count;
    segment_ms += o.segment_ms;
    segment_count += o.segment_count;
    snapshots += o.snapshots;
    peer_ours += o.peer_ours;
    peer_mog2 += o.peer_mog2;
    peer_grabcut += o.peer_grabcut;
    grabcut_ms += o.grabcut_ms;
    peer_count += o.peer_count;
    train_views += o.train_views;
    test_views += o.test_views;
    correct += o.correct;
    objects = o.objects;
    return *this;
  }
};

// Accuracy peers on one frame: MOG2 trained on the same background frames (then frozen) and
// grabCut from the bounding box of our first ellipse.
void peers(const std::vector<cv::Mat>& background, const tb::ObjectView& v, const cv::Mat& ours, const cv::RotatedRect& ellipse,
           Totals& totals) {
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2();
  cv::Mat fg;
  for (const cv::Mat& f : background) mog2->apply(f, fg);
  mog2->apply(v.image, fg, 0.0);
  const cv::Mat mog2_label = fg == 255;  // 127 = shadow
  const cv::Rect rect = ellipse.boundingRect() & cv::Rect(0, 0, v.image.cols, v.image.rows);
  cv::Mat mask, bgd, fgd;
  const auto t0 = std::chrono::steady_clock::now();
  cv::grabCut(v.image, mask, rect, bgd, fgd, 5, cv::GC_INIT_WITH_RECT);
  totals.grabcut_ms += ms_since(t0);
  const cv::Mat grabcut_label = (mask == cv::GC_FGD) | (mask == cv::GC_PR_FGD);
  totals.peer_ours += iou(ours, v.object_mask);
  totals.peer_mog2 += iou(mog2_label, v.object_mask);
  totals.peer_grabcut += iou(grabcut_label, v.object_mask);
  ++totals.peer_count;
}

struct Pictures {
  bool wanted = false;
  cv::Mat probability, overlay;
  std::vector<cv::Mat> rows;  // one mosaic row of snapshots per object
};

// One seed and object: learn, observe (training views), observe again (test views).
void run_object(long seed, int object_index, std::vector<Example>& train, std::vector<Example>& test, Totals& totals,
                Pictures& pictures) {
  const auto object = static_cast<tb::HeldObject>(object_index);
  tb::DeterministicClock clock;
  tb::ObjectWorld::Params wp;
  wp.seed = static_cast<std::uint64_t>(seed);
  wp.object = object;
  tb::ObjectWorld world(clock, wp);

  // A short-term background (001 §IV: "short term background models"), learned with the robot
  // out of view just before each run: the testbed's lighting drifts by ±4 % over 40 s, more
  // than the background model's variance floor allows over a whole run.
  std::vector<cv::Mat> background_frames;
  const auto learn_background = [&] {
    world.set_robot_visible(false);
    sm::BackgroundModel model;
    sm::robot::Frame f;
    background_frames.clear();
    for (int k = 0; k < kBackgroundFrames; ++k) {
      clock.advance(1.0 / 30);
      world.camera().grab_into(f);
      model.add(f.image, world.last_view().disparity);
      background_frames.push_back(f.image.clone());
    }
    model.freeze();
    world.set_robot_visible(true);
    return model;
  };
  const sm::BackgroundModel background = learn_background();

  // The hand's colours from three views at other postures and noise draws than the loop's,
  // less the hand pixels within 1 px of the object (their smoothed colours blend skin with the
  // object's, and a component fitted to them took the ball's shaded rim for the hand).
  const sm::ColorGmm hand = tb::fit_hand_model(world, background.params().smoothing_sigma, 1);

  // The object's outline refined (beyond the paper: the mixed pixels of the blurred camera),
  // and the lighting gain tracked (beyond the paper: the light drifts during a run).
  sm::SnapshotSegmenter::Params sp;
  sp.refine_outline = true;
  sp.track_gain = true;
  sm::SnapshotSegmenter segmenter(background, hand, sp);
  // The arm's image from proprioception (its capsules + 4 px), less the pixels the frame's
  // stereo puts more than 2 cm in front of the arm (the object or the hand).
  const auto arm_mask = [&world](const Eigen::VectorXd& q, cv::Mat& excluded) {
    world.arm_exclusion(q, 4.0, world.last_view().disparity, 0.02, excluded);
  };

  sm::ObjectObserver::Params op;
  op.rotation_time = 16.0;
  op.frame_interval = 1.0 / 15;
  op.min_fill = 0.85;
  // The frame's disparity (eq. 13), from the testbed's stereo.
  const auto disparity = [&world](const sm::robot::Frame&, cv::Mat& out) { world.last_view().disparity.copyTo(out); };
  sm::ObjectObserver learn(world.camera(), world.arm(), world.kinematics(), clock, segmenter, world.pinhole().calibration(), op,
                           arm_mask, disparity);
  bool first = true;
  cv::Mat row;
  int in_row = 0;
  double object_iou_min = 1.0;
  const auto score = [&](const sm::Snapshot&, const sm::Segmentation& s) {
    const cv::Mat label = s.probability > 0.5f;
    const double v = iou(label, world.last_view().object_mask);
    object_iou_min = std::min(object_iou_min, v);
    totals.iou_min = std::min(totals.iou_min, v);
    totals.iou_sum += v;
    ++totals.iou_count;
    ++totals.snapshots;
    return label;
  };
  const sm::ObservationReport& training = learn.run([&](const sm::Snapshot& snap, const sm::Segmentation& s) {
    const cv::Mat label = score(snap, s);
    if (first) {
      first = false;
      peers(background_frames, world.last_view(), label, s.ellipse, totals);
      if (pictures.wanted && object_index == 0) {
        cv::Mat p8;
        cv::Mat(s.probability).convertTo(p8, CV_8U, 255.0);
        pictures.probability = p8;
        pictures.overlay = world.last_view().image.clone();
        cv::ellipse(pictures.overlay, s.ellipse, cv::Scalar(0, 255, 255), 2);
      }
    }
    if (pictures.wanted && in_row < 12) {
      cv::Mat w;
      cv::resize(cv::Mat(snap.window), w, cv::Size(64, 64));
      if (row.empty()) {
        row = w;
      } else {
        cv::Mat wider;
        cv::hconcat(row, w, wider);
        row = wider;
      }
      ++in_row;
    }
  });
  for (const sm::Snapshot& s : training.snapshots) train.push_back(example(object_index, s));
  totals.train_views += static_cast<long>(training.snapshots.size());
  if (pictures.wanted && !row.empty()) {
    if (row.cols < 12 * 64) {
      cv::Mat wider;
      cv::hconcat(row, cv::Mat(cv::Mat::zeros(64, 12 * 64 - row.cols, CV_8UC3)), wider);
      row = wider;
    }
    pictures.rows.push_back(row);
  }

  // Test views: back to the home posture, then at other rates (another path over the view
  // sphere), snapshots at other angles, later frames (other noise draws).
  world.arm().command_positions(world.kinematics().home());
  sm::SnapshotSegmenter retest(learn_background(), hand, sp);
  sm::ObjectObserver::Params tp = op;  // the same goal size (0.4)
  tp.fast_rate = 0.15;
  tp.slow_rate = 0.04;
  tp.snapshot_angle_deg = 7.0;
  sm::ObjectObserver check(world.camera(), world.arm(), world.kinematics(), clock, retest, world.pinhole().calibration(), tp,
                           arm_mask, disparity);
  const sm::ObservationReport& testing = check.run([&](const sm::Snapshot& snap, const sm::Segmentation& s) { score(snap, s); });
  for (const sm::Snapshot& s : testing.snapshots) test.push_back(example(object_index, s));
  totals.test_views += static_cast<long>(testing.snapshots.size());

  // The segmenter's time per frame, on the last test frame, started from scratch and tracked.
  const cv::Mat frame = world.last_view().image.clone();
  cv::Mat excluded;
  arm_mask(world.arm().positions(), excluded);
  for (int k = 0; k < 5; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    retest.segment(frame, world.last_view().disparity, excluded);
    totals.segment_ms += ms_since(t0);
    ++totals.segment_count;
  }
  std::printf("object seed=%ld %-6s train_views=%zu test_views=%zu frames=%zu lost=%zu reversals=%d placement_error_px=%.2f iou_min=%.3f\n",
              seed, tb::object_name(object), training.snapshots.size(), testing.snapshots.size(), training.frames + testing.frames,
              training.lost_frames + testing.lost_frames, training.reversals, training.placement_error_px, object_iou_min);
}

}  // namespace

int main(int argc, char** argv) {
  long first_seed = 1, last_seed = 5;
  std::string out_dir = ".";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) {
      const std::optional<tb::SeedRange> range = tb::seeds_option("04_snapshot_segmentation", argv[++i]);
      if (!range) return 2;
      first_seed = range->first;
      last_seed = range->last;
    } else if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: 04_snapshot_segmentation [--seeds A-B] [--out DIR]\n");
      return 2;
    }
  }
  std::filesystem::create_directories(out_dir);

  Totals all;
  Pictures pictures;
  for (long seed = first_seed; seed <= last_seed; ++seed) {
    Totals totals;
    std::vector<Example> train, test;
    pictures.wanted = seed == first_seed;
    for (int o = 0; o < tb::kHeldObjectCount; ++o) run_object(seed, o, train, test, totals, pictures);
    for (const Example& e : test) totals.correct += nearest(train, e) == e.object ? 1 : 0;
    totals.objects = tb::kHeldObjectCount;
    std::printf("result seed=%ld iou_min=%.3f iou_mean=%.3f snapshots=%ld train_views=%ld test_views=%ld recognition_rate=%.3f\n", seed,
                totals.iou_min, totals.iou_sum / std::max(1L, totals.iou_count), totals.snapshots, totals.train_views,
                totals.test_views, static_cast<double>(totals.correct) / std::max(1L, totals.test_views));
    std::fflush(stdout);
    all += totals;
    if (seed == first_seed) {
      if (!pictures.probability.empty()) {
        cv::imwrite(out_dir + "/segmentation_probability.png", pictures.probability);
        cv::imwrite(out_dir + "/segmentation_ellipse.png", pictures.overlay);
      }
      if (!pictures.rows.empty()) {
        cv::Mat mosaic;
        cv::vconcat(pictures.rows, mosaic);
        cv::imwrite(out_dir + "/segmentation_snapshots.png", mosaic);
      }
    }
  }
  const double n = static_cast<double>(std::max(1L, all.peer_count));
  std::printf("result iou_min=%.3f iou_mean=%.3f ms_per_frame=%.2f snapshots=%ld\n", all.iou_min, all.iou_sum / std::max(1L, all.iou_count),
              all.segment_ms / std::max(1L, all.segment_count), all.snapshots);
  std::printf("result experiment=peers iou_ours=%.3f iou_mog2=%.3f iou_grabcut=%.3f ms_grabcut=%.1f\n", all.peer_ours / n, all.peer_mog2 / n,
              all.peer_grabcut / n, all.grabcut_ms / n);
  std::printf("result experiment=table1 objects=%d train_views=%ld test_views=%ld recognition_rate=%.3f\n", all.objects, all.train_views,
              all.test_views, static_cast<double>(all.correct) / std::max(1L, all.test_views));
  return 0;
}
