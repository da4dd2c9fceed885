#pragma once
/// \file
/// Building the topological map while the robot follows a demonstrator (003 §3-4): egomotion
/// from the omnidirectional flow, classified into motor words, feeds the map builder.

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/egomotion/egomotion_estimator.hpp>
#include <sensorimotor/egomotion/flow_tracker.hpp>
#include <sensorimotor/egomotion/spherical_flow.hpp>
#include <sensorimotor/egomotion/unified_camera.hpp>
#include <sensorimotor/navigate/map_image.hpp>
#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/topomap/compass.hpp>
#include <sensorimotor/topomap/map_builder.hpp>
#include <sensorimotor/topomap/topological_map.hpp>
#include <sensorimotor/vocabulary/motor_vocabulary.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <vector>

namespace sensorimotor::navigate {

/// The motor sample (T_y, ω_z) of each frame interval from an omnidirectional camera (003 §2-3):
/// Lucas–Kanade flow in the mirror's ring between consecutive grey frames (FlowTracker),
/// remapped to the sphere with dt the difference of the frames' stamps (eq. 3, to_sphere), and
/// the planar Bruss–Horn estimate (eq. 5). T_y is the forward component of the unit translation
/// (0 when the estimate is rotation_only or no_motion), ω_z the yaw rate in rad/s. An estimate
/// with too few vectors or a degenerate geometry gives no sample.
class EgomotionSampler {
 public:
  struct Params {
    egomotion::FlowTracker::Params flow{};
    egomotion::EgomotionEstimator::Params estimator = planar();
    static egomotion::EgomotionEstimator::Params planar() {
      egomotion::EgomotionEstimator::Params p;
      p.mode = egomotion::EgomotionEstimator::Mode::planar;
      return p;
    }
  };

  /// A sampler for frames of `camera`'s image size (the camera's calibration).
  /// \throws InvalidArgument on invalid params.
  EgomotionSampler(const egomotion::UnifiedCamera& camera, const Params& params);

  /// Feeds a frame (CV_8UC3 BGR or CV_8UC1, stamps increasing); returns (T_y, ω_z) of the
  /// interval since the previous frame, or nothing (the first frame, an estimate without answer).
  /// \throws InvalidArgument on an empty or other-type image, one smaller than the flow window
  ///         + 2 px or larger than 16384 px a side, a size that changes, or a stamp that is not
  ///         finite or not 1e-9 s to 1e308 s after the previous one.
  std::optional<Eigen::Vector2d> observe(const robot::Frame& frame);

  /// The estimate of the last interval (too_few_vectors before the second frame).
  [[nodiscard]] const egomotion::Egomotion& last() const { return estimate_; }
  /// Forgets the previous frame (the next observe() starts a new run).
  void reset() { has_prev_ = false; }

 private:
  egomotion::UnifiedCamera camera_;
  egomotion::FlowTracker tracker_;
  egomotion::EgomotionEstimator estimator_;
  egomotion::SphereFlow sphere_;
  egomotion::Egomotion estimate_;
  DeepMat prev_, next_;  // deep on copy: a copy observes on its own
  double prev_stamp_ = 0.0;
  bool has_prev_ = false;
};

/// Parameters of Mapper.
struct MapperParams {
  EgomotionSampler::Params egomotion{};
  MapImageParams image{};
  topomap::MapBuilderParams builder{};
  /// Node insertion by place, not heading (an addition to 003): rule (i) of MapBuilder compares
  /// builder.ssd_threshold with the compass-aligned strip SSD (CompassReading::ssd) of the
  /// frame to the last node instead of ssd(), so a turn in place adds no node by itself (set
  /// max_angle to π: any rotation). Nothing: ssd(), as in 003, and a node every few degrees of
  /// a turn.
  std::optional<topomap::PanoramicCompass::Params> compass;
};

/// Builds the topological map of a guided run (003 §4): each frame's motor sample is classified
/// by the vocabulary (an outlier votes for nothing) and, with the frame's map image, goes to a
/// topomap::MapBuilder whose links get the vocabulary's dual words backwards.
class Mapper {
 public:
  using Params = MapperParams;

  /// \throws InvalidArgument on invalid params, an empty vocabulary, or a compass whose
  ///         image_size is not image.size.
  Mapper(const egomotion::UnifiedCamera& camera, const vocabulary::MotorVocabulary& vocabulary, const Params& params = Params());

  /// One frame of the guided run; returns the id of the node it inserted, if any.
  /// \throws InvalidArgument as EgomotionSampler::observe.
  std::optional<int> observe(const robot::Frame& frame);

  /// Ends the run at the last frame observed (a last node when words were voted since the
  /// previous one); returns that node's id, if any.
  std::optional<int> finish();

  /// Observes every frame of `camera` until its stream ends or max_frames, then finish();
  /// returns the frames observed.
  std::size_t run(robot::Camera& camera, std::size_t max_frames);

  [[nodiscard]] const topomap::TopologicalMap& map() const { return builder_.map(); }
  /// For each node, the observe() call (0-based) whose frame it holds (MapBuilder::node_frames).
  [[nodiscard]] const std::vector<long long>& node_frames() const { return builder_.node_frames(); }
  [[nodiscard]] const vocabulary::MotorVocabulary& vocabulary() const { return vocabulary_; }
  /// The word of the last frame (nothing for an outlier or the first frame).
  [[nodiscard]] std::optional<int> last_word() const { return word_; }

 private:
  vocabulary::MotorVocabulary vocabulary_;
  EgomotionSampler sampler_;
  MapImager imager_;
  topomap::MapBuilder builder_;
  std::optional<topomap::PanoramicCompass> compass_;
  DeepMat last_image_, node_strip_, live_strip_;
  std::optional<int> word_;
};

}  // namespace sensorimotor::navigate
