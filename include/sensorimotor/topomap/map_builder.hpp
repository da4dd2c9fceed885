#pragma once
/// \file
/// Map building while the robot is guided (003 §4): a node when the image has changed enough or
/// the motion changes abruptly, the link labelled with the most frequent word since the last node.

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/topomap/ssd.hpp>
#include <sensorimotor/topomap/topological_map.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sensorimotor::topomap {

/// Parameters of MapBuilder.
struct MapBuilderParams {
  double ssd_threshold = 0.02;  ///< a node when ssd(image, last node's image) exceeds this, in (0, 1]
  bool remove_mean = true;      ///< the SSD without the mean difference (lighting)
  int change_persistence = 3;   ///< frames of one new word that make an abrupt motion change, in [1, 1000]
  void validate() const {
    constexpr const char* fn = "MapBuilder::Params::validate";
    if (!(ssd_threshold > 0.0 && ssd_threshold <= 1.0)) check::fail(fn, "ssd_threshold", "must be in (0, 1]", check::to_text(ssd_threshold));
    if (change_persistence < 1 || change_persistence > 1000) {
      check::fail(fn, "change_persistence", "must be in [1, 1000]", std::to_string(change_persistence));
    }
  }
};

/// Builds a TopologicalMap from the guided run's frames (003 §4). The first frame is node 0.
/// Each later frame votes for its recognised motor word (an outlier, nothing, does not vote). A
/// node is inserted at the frame when
///  (i)  ssd(image, last node's image) > ssd_threshold and some word was voted since that node:
///       the link from the last node gets the most voted word ("the most frequently recognized
///       motor word", ties to the lower id); or
///  (ii) the motion changes abruptly: the last change_persistence frames all voted one word w
///       that is not the most voted word of the frames before them (of which there were at least
///       change_persistence): the node holds the image of the first frame of w's run, where the
///       motion changed (kept in a ring of the last 2 · change_persistence frames), the link
///       gets that earlier majority, and w's frames start the next link's votes.
/// Each link gets, backwards, the dual of its word when duals[word] holds one.
class MapBuilder {
 public:
  using Params = MapBuilderParams;

  /// A builder of a map of `image_size` images over words 0 … duals.size() − 1, duals[w] being
  /// w's dual word (vocabulary::MotorVocabulary::dual), if any.
  /// \throws InvalidArgument on an invalid size, no words, a dual outside the words, bad params.
  MapBuilder(cv::Size image_size, std::vector<std::optional<int>> duals, const Params& params = Params())
      : map_(image_size), duals_(std::move(duals)), p_(params), votes_(duals_.size(), 0) {
    constexpr const char* fn = "MapBuilder";
    p_.validate();
    if (duals_.empty() || duals_.size() > 4096) check::fail(fn, "duals", "must hold 1 to 4096 words", std::to_string(duals_.size()));
    for (std::size_t w = 0; w < duals_.size(); ++w) {
      if (duals_[w] && (*duals_[w] < 0 || *duals_[w] >= static_cast<int>(duals_.size()))) {
        check::fail(fn, "duals[" + std::to_string(w) + "]", "must be a word id in [0, " + std::to_string(duals_.size()) + ")",
                    std::to_string(*duals_[w]));
      }
    }
  }

  [[nodiscard]] const TopologicalMap& map() const { return map_; }
  [[nodiscard]] const Params& params() const { return p_; }
  /// For each node, the observe() call (0-based) whose image it holds; finish() counts as
  /// its image's frame being the last observed one.
  [[nodiscard]] const std::vector<long long>& node_frames() const { return node_frames_; }

  /// One guided frame: the CV_8UC1 image and the word recognised from its egomotion (nothing for
  /// an outlier). Returns the id of the node inserted at this frame, if any.
  /// \throws InvalidArgument on an image of another type or size than the map's, or an unknown word.
  std::optional<int> observe(const cv::Mat& image, std::optional<int> word) { return observe_with(image, word, nullptr); }

  /// As observe(image, word), with the caller's distance from `image` to the last node's image
  /// in place of ssd() in rule (i), in ssd_threshold's units (e.g. a distance that discounts a
  /// turn in place: PanoramicCompass's aligned SSD). Ignored for the first frame.
  /// \throws InvalidArgument as observe(), and when distance is not finite or negative.
  std::optional<int> observe(const cv::Mat& image, std::optional<int> word, double distance) {
    check::finite(distance, "MapBuilder::observe", "distance");
    check::non_negative(distance, "MapBuilder::observe", "distance");
    return observe_with(image, word, &distance);
  }

  /// Ends the run: a last node at `image` when words were voted since the last node, unless
  /// that node already is at the last observed frame (a motion change whose run began there,
  /// change_persistence 1): the run ends at it.
  /// \throws InvalidArgument as observe().
  std::optional<int> finish(const cv::Mat& image) {
    check::image_type_size(image, CV_8UC1, map_.image_size(), "MapBuilder::finish", "image");
    if (frame_ < 0) frame_ = 0;
    if (!last_) return insert_first(image);
    if (voted_ == 0 || node_frames_.back() == frame_) return std::nullopt;
    const int id = link_to(image, majority(-1, 0), frame_);
    clear_votes();
    return id;
  }

 private:
  std::optional<int> observe_with(const cv::Mat& image, std::optional<int> word, const double* distance) {
    constexpr const char* fn = "MapBuilder::observe";
    check::image_type_size(image, CV_8UC1, map_.image_size(), fn, "image");
    if (word && (*word < 0 || *word >= static_cast<int>(duals_.size()))) {
      check::fail(fn, "word", "must be a word id in [0, " + std::to_string(duals_.size()) + ")", std::to_string(*word));
    }
    ++frame_;
    remember(image);
    if (!last_) return insert_first(image);
    if (word) {
      ++votes_[static_cast<std::size_t>(*word)];
      ++voted_;
      if (run_word_ == *word) {
        ++run_;
      } else {
        run_word_ = *word;
        run_ = 1;
        run_start_ = frame_;
      }
    }
    if (voted_ > 0 && (distance ? *distance : ssd(image, map_.node(*last_).image, p_.remove_mean)) > p_.ssd_threshold) {
      const int id = link_to(image, majority(-1, 0), frame_);
      clear_votes();
      return id;
    }
    if (word && run_ >= p_.change_persistence && voted_ - run_ >= p_.change_persistence) {
      const int before = majority(run_word_, run_);
      if (before != run_word_) {
        // The node is the place where the new motion began: the run's first frame (or the
        // oldest one kept, when outliers stretched the run past the history).
        const long long at = std::max(run_start_, frame_ - static_cast<long long>(history_.size()) + 1);
        const int id = link_to(history_[static_cast<std::size_t>(at % static_cast<long long>(history_.size()))], before, at);
        const int w = run_word_, n = run_;
        const long long start = run_start_;
        clear_votes();
        votes_[static_cast<std::size_t>(w)] = n;
        voted_ = n;
        run_word_ = w;
        run_ = n;
        run_start_ = start;
        return id;
      }
    }
    return std::nullopt;
  }

  std::optional<int> insert_first(const cv::Mat& image) {
    last_ = map_.add_node(image);
    node_frames_.push_back(frame_);
    return last_;
  }

  // Keeps a copy of the frame in the ring of the last 2 · change_persistence frames.
  void remember(const cv::Mat& image) {
    if (history_.empty()) history_.resize(2 * static_cast<std::size_t>(p_.change_persistence));
    image.copyTo(history_[static_cast<std::size_t>(frame_ % static_cast<long long>(history_.size()))]);
  }

  // The most voted word, ignoring `run` votes of `except` (ties to the lower id).
  [[nodiscard]] int majority(int except, int run) const {
    int best = 0, best_votes = -1;
    for (std::size_t w = 0; w < votes_.size(); ++w) {
      const int v = votes_[w] - (static_cast<int>(w) == except ? run : 0);
      if (v > best_votes) {
        best_votes = v;
        best = static_cast<int>(w);
      }
    }
    return best;
  }

  int link_to(const cv::Mat& image, int word, long long frame) {
    const int id = map_.add_node(image);
    node_frames_.push_back(frame);
    map_.add_link(*last_, id, word, duals_[static_cast<std::size_t>(word)]);
    last_ = id;
    return id;
  }

  void clear_votes() {
    std::fill(votes_.begin(), votes_.end(), 0);
    voted_ = 0;
    run_ = 0;
    run_word_ = -1;
  }

  TopologicalMap map_;
  std::vector<std::optional<int>> duals_;
  Params p_;
  std::vector<int> votes_;
  int voted_ = 0;
  int run_word_ = -1;
  int run_ = 0;
  long long run_start_ = 0;         // frame at which the current run of run_word_ began
  long long frame_ = -1;            // index of the current frame (observe() calls − 1)
  std::vector<cv::Mat> history_;    // the last frames, frame i at i % size
  std::vector<long long> node_frames_;
  std::optional<int> last_;
};

}  // namespace sensorimotor::topomap
