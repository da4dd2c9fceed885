// 01_motion_saliency: the 30 Hz vision core of body definition (000 §III-A).
//
// Runs MotionSaliency (eq. 1–3, plus tracked moving regions) over a sequence, and segments
// the blob around the tracked arm region with LogPolarSegmenter (eq. 4–7). By default the
// sequence is the testbed's arm-and-ball scene: an arm-like link swinging from the lower left
// and a green ball (the distractor) moving on the right, 4 s at 30 Hz, with ground truth. A
// video file given as argument is processed instead (its first --frames frames).
//
//   01_motion_saliency [--out DIR] [--frames N] [VIDEO]
//
// Writes DIR/01_motion_saliency_track.png (last frame: salient-point track, regions with ids,
// blob outline) and DIR/01_motion_saliency_logpolar.png (the log-polar window, its cut and
// I_b, as Fig. 4–5), and prints `result` lines.
#include <sensorimotor/logpolar.hpp>
#include <sensorimotor/saliency.hpp>
#include <sensorimotor/testbed.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

struct Options {
  std::filesystem::path out = ".";
  std::string video;
  int frames = 150;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      o.out = argv[++i];
    } else if (a == "--frames" && i + 1 < argc) {
      o.frames = std::max(2, std::atoi(argv[++i]));
    } else {
      o.video = a;
    }
  }
  return o;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i] / n;
    mb += b[i] / n;
  }
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

cv::Scalar id_colour(int id) {
  static const cv::Scalar palette[] = {{255, 120, 0}, {0, 200, 255}, {255, 0, 200}, {0, 255, 120}, {120, 120, 255}};
  return palette[static_cast<std::size_t>(id) % 5];
}

// Fig. 4(b)–(c') and 5 (I3, I4): the log-polar window, the same with the cut (outer part
// dimmed, raw split points in red, the smoothed border ξ_s(θ) in yellow), and I_b; θ down,
// ξ to the right.
cv::Mat logpolar_figure(const sm::LogPolarBlob& blob, double xi_step) {
  const int scale = 3;
  cv::Mat window;
  cv::resize(blob.logpolar, window, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::Mat cut = window.clone();
  const int rows = blob.logpolar.rows;
  std::vector<cv::Point> border;
  for (int j = 0; j < rows; ++j) {
    const int inner = blob.border_bins[static_cast<std::size_t>(j)];
    cv::Mat outer = cut(cv::Rect(inner * scale, j * scale, cut.cols - inner * scale, scale));
    outer *= 0.3;
    cut.at<cv::Vec3b>(j * scale + scale / 2, std::min(cut.cols - 1, inner * scale)) = cv::Vec3b(0, 0, 255);
    const double u = std::log(blob.border_radius[static_cast<std::size_t>(j)]) / xi_step + 0.5;  // bins
    border.emplace_back(static_cast<int>(std::lround(u * scale)), j * scale + scale / 2);
  }
  cv::polylines(cut, border, false, cv::Scalar(0, 255, 255), 1);
  cv::Mat ib(window.rows, std::max(1, blob.image.cols * 2), CV_8UC3, cv::Scalar::all(40));
  if (!blob.image.empty()) {
    cv::Mat big;
    cv::resize(blob.image, big, cv::Size(), 2, 2, cv::INTER_NEAREST);
    const int h = std::min(big.rows, ib.rows);
    big(cv::Rect(0, 0, big.cols, h)).copyTo(ib(cv::Rect(0, 0, big.cols, h)));
  }
  const cv::Mat gap(window.rows, 8, CV_8UC3, cv::Scalar::all(255));
  cv::Mat figure;
  cv::hconcat(std::vector<cv::Mat>{window, gap, cut, gap, ib}, figure);
  cv::putText(figure, "log-polar window", {4, 14}, cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255), 1);
  cv::putText(figure, std::string("cut on channel ") + sm::to_string(blob.channel), {window.cols + 12, 14},
              cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255), 1);
  cv::putText(figure, "I_b", {2 * window.cols + 20, 14}, cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255), 1);
  return figure;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  std::filesystem::create_directories(opt.out);

  // The sequence: the testbed scene (with ground truth) or a video.
  std::optional<tb::MovingShapes> scene;
  std::vector<sm::robot::Frame> frames;
  if (opt.video.empty()) {
    scene = tb::MovingShapes::arm_and_ball({320, 240}, 1);
    frames = scene->record(0.0, 30.0, std::min(opt.frames, 120));
  } else {
    cv::VideoCapture video(opt.video);
    if (!video.isOpened()) {
      std::fprintf(stderr, "cannot open %s\n", opt.video.c_str());
      return 1;
    }
    const double fps = video.get(cv::CAP_PROP_FPS) > 0 ? video.get(cv::CAP_PROP_FPS) : 30.0;
    cv::Mat image;
    while (static_cast<int>(frames.size()) < opt.frames && video.read(image)) {
      if (image.type() == CV_8UC3) frames.push_back({image.clone(), static_cast<double>(frames.size()) / fps});
    }
    if (frames.size() < 2) {
      std::fprintf(stderr, "%s: fewer than two frames\n", opt.video.c_str());
      return 1;
    }
  }
  tb::RecordedCamera camera(std::move(frames));

  sm::MotionSaliency saliency;
  sm::LogPolarSegmenter segmenter;
  std::vector<cv::Point2d> track;
  std::map<int, std::vector<std::pair<double, double>>> region_speed;  // id → (stamp, speed) when seen
  std::map<int, int> region_frames;
  std::vector<double> centre_error, hand_speed_at;
  double update_us = 0.0;
  int updates = 0, fresh = 0;
  cv::Mat last;
  double last_stamp = 0.0;
  while (auto frame = camera.grab()) {
    const auto t0 = std::chrono::steady_clock::now();
    const sm::SaliencyResult& r = saliency.update(frame->image, frame->stamp);
    update_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    ++updates;
    last = frame->image;
    last_stamp = frame->stamp;
    if (!r.fresh) continue;
    ++fresh;
    track.push_back(r.position);
    for (const sm::MotionRegion& reg : r.regions) {
      if (!reg.fresh) continue;
      ++region_frames[reg.id];
      if (reg.age > 0) region_speed[reg.id].emplace_back(frame->stamp, reg.speed);
    }
    if (scene) {
      // eq. (2) with two movers: how far the single centre of mass is from the nearer one.
      const double to_hand = cv::norm(r.position - scene->centre(0, frame->stamp));
      const double to_ball = cv::norm(r.position - scene->centre(1, frame->stamp));
      centre_error.push_back(std::min(to_hand, to_ball));
    }
  }
  std::printf("result frames=%d fresh=%d mean_update_us=%.1f (MotionSaliency::update, %dx%d)\n", updates, fresh,
              update_us / updates, last.cols, last.rows);

  // The arm region: the one whose speed correlates best with the hand's (ground truth), as the
  // body-definition loop will do with the arm's joint speed; for a video, the longest track.
  int arm_id = 0;
  double arm_corr = -2.0;
  for (const auto& [id, series] : region_speed) {
    if (series.size() < 10) continue;
    if (!scene) {
      if (arm_id == 0 || series.size() > region_speed[arm_id].size()) arm_id = id;
      continue;
    }
    std::vector<double> a, b;
    for (const auto& [t, v] : series) {
      a.push_back(v);
      b.push_back(cv::norm(scene->centre_velocity(0, t)));
    }
    const double c = pearson(a, b);
    if (c > arm_corr) {
      arm_corr = c;
      arm_id = id;
    }
  }
  std::printf("result regions_tracked=%zu longest_track_frames=%d\n", region_frames.size(),
              region_frames.empty() ? 0 : std::max_element(region_frames.begin(), region_frames.end(),
                                                           [](auto& x, auto& y) { return x.second < y.second; })->second);
  if (scene) {
    std::printf("result single_centre_of_mass_to_nearer_mover_px median=%.1f (pulled between arm and ball)\n",
                median(centre_error));
    std::printf("result arm_region id=%d frames=%d speed_correlation_with_hand=%.2f\n", arm_id, region_frames[arm_id],
                arm_corr);
  }

  // The blob around the arm region (else the salient point) in the last frame.
  cv::Point2d centre = saliency.result().position;
  for (const sm::MotionRegion& reg : saliency.result().regions) {
    if (reg.id == arm_id) centre = reg.position;
  }
  const sm::LogPolarBlob& blob = segmenter.segment(last, centre);
  if (scene) {
    const cv::Mat arm = scene->visible_mask(0, last_stamp);
    const int on_arm = cv::countNonZero(blob.mask & arm);
    std::printf("result blob channel=%s error=%.2f area=%d on_arm_fraction=%.2f\n", sm::to_string(blob.channel),
                blob.error, blob.area, blob.area > 0 ? static_cast<double>(on_arm) / blob.area : 0.0);
  } else {
    std::printf("result blob channel=%s error=%.2f area=%d\n", sm::to_string(blob.channel), blob.error, blob.area);
  }

  // Picture 1: track, regions, blob outline.
  cv::Mat view = last.clone();
  for (std::size_t i = 1; i < track.size(); ++i) {
    cv::line(view, track[i - 1], track[i], cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  for (const sm::MotionRegion& reg : saliency.result().regions) {
    cv::rectangle(view, reg.bbox, id_colour(reg.id), 1);
    cv::putText(view, std::to_string(reg.id) + (reg.id == arm_id ? " arm" : ""), reg.bbox.tl() + cv::Point(2, 11),
                cv::FONT_HERSHEY_PLAIN, 0.9, id_colour(reg.id), 1);
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(blob.mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(view, contours, -1, cv::Scalar(0, 255, 0), 1);
  cv::circle(view, saliency.result().position, 3, cv::Scalar(0, 0, 255), cv::FILLED);
  cv::Mat diff;
  cv::cvtColor(saliency.difference() * 3, diff, cv::COLOR_GRAY2BGR);
  cv::Mat picture;
  cv::hconcat(view, diff, picture);
  const std::filesystem::path track_png = opt.out / "01_motion_saliency_track.png";
  cv::imwrite(track_png.string(), picture);
  const std::filesystem::path lp_png = opt.out / "01_motion_saliency_logpolar.png";
  cv::imwrite(lp_png.string(), logpolar_figure(blob, segmenter.xi_step()));
  std::printf("wrote %s and %s\n", track_png.string().c_str(), lp_png.string().c_str());
  return 0;
}
