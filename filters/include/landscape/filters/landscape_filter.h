#pragma once
/// \file landscape_filter.h  landscape::LandscapeFilter: removes moving points (people, cars)
/// from a cloud, judged against a window of other clouds.

#include <pcl/filters/filter_indices.h>

#include <cstdint>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include "landscape/classifier/landscape_classifier.h"
#include "landscape/core/point_index.h"
#include "landscape/core/point_types.h"
#include "landscape/core/windowed_stream.h"

namespace landscape {

/** \brief LandscapeFilter keeps the static points of a cloud and removes the dynamic ones,
 * deciding from a window of other clouds of the same sensor.
 *
 * \details Every point is matched to its nearest neighbour in each window cloud (in the common
 * frame given by the clouds' sensor poses, within a gate radius). Pairs of points are then
 * compared: static points keep their mutual distances in every cloud's own sensor frame
 * (rigidity propensity), so a two-group partition of the signed graph of pair propensities
 * (the energy of the landscape theory of aggregation) separates the static structure from
 * the movers. Beams that now pass through a point's former place, and correspondences off
 * the static structure's rigid motion, mark it as moved. The published variant (Hua et al.,
 * J. Cent. South Univ. 23 (2016) 2587-2594, after Axelrod & Bennett, Brit. J. Pol. Sci. 23
 * (1993) 211-233) is available with setPropensity (Propensity::Hua2016).
 *
 * Every cloud (input and window) holds its points in its own sensor frame, and its
 * `sensor_origin_` / `sensor_orientation_` give that sensor frame's pose in the common frame
 * (what landscape::scanToCloud writes, and what a PCD's VIEWPOINT carries). For a planar
 * scanner, setBeamGeometry enables the free-space (see-through) evidence.
 *
 * \code
 * landscape::LandscapeFilter<pcl::PointXYZ> filter (true);  // true: collect removed indices
 * filter.setInputCloud (scan);                              // the cloud to filter
 * filter.setWindow ({previous_1, previous_2, previous_3});  // earlier clouds, nearest first
 * filter.setGateRadius (0.5);
 * pcl::PointCloud<pcl::PointXYZ> static_points;
 * filter.filter (static_points);                             // the static points
 * const pcl::IndicesConstPtr moving = filter.getRemovedIndices ();
 * filter.setNegative (true);
 * filter.filter (dynamic_points);                            // the dynamic points instead
 * \endcode
 *
 * The filter abstains (keeps every point, isAbstained()) when fewer than
 * ClassifierParams::min_window (4) window clouds have their sensor within
 * ClassifierParams::window_reach (1.5 m; 0: no limit) of the input's and align to it: clouds
 * taken far apart see other surfaces, and their disagreement is no evidence of motion.
 *
 * setIndices restricts the points that are classified and returned; correspondences are
 * still searched in the whole of every window cloud.
 *
 * NaN policy: points with a non-finite coordinate are never returned, in either mode; they
 * are listed in getRemovedIndices().
 *
 * Window clouds are indexed once and reused while they stay in the window (a stream passes each
 * cloud in many windows). The reuse is keyed on what the result depends on: the cloud's address,
 * its sensor pose and a fingerprint of its coordinates, so a cloud moved or edited in place (an
 * ICP correction of its pose) is indexed again. clearCache() drops every indexed cloud.
 *
 * \ingroup filters
 */
template <typename PointT>
class LandscapeFilter : public pcl::FilterIndices<PointT> {
 protected:
  using PointCloud = typename pcl::FilterIndices<PointT>::PointCloud;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;
  using pcl::FilterIndices<PointT>::negative_;
  using pcl::FilterIndices<PointT>::extract_removed_indices_;
  using pcl::FilterIndices<PointT>::removed_indices_;
  using pcl::FilterIndices<PointT>::input_;
  using pcl::FilterIndices<PointT>::indices_;
  using pcl::Filter<PointT>::getClassName;
  using pcl::Filter<PointT>::filter_name_;

 public:
  using Ptr = std::shared_ptr<LandscapeFilter<PointT>>;
  using ConstPtr = std::shared_ptr<const LandscapeFilter<PointT>>;

  /** \brief Constructor.
   * \param[in] extract_removed_indices Set to true to retrieve the removed (dynamic) indices. */
  explicit LandscapeFilter(bool extract_removed_indices = false)
      : pcl::FilterIndices<PointT>(extract_removed_indices) {
    filter_name_ = "LandscapeFilter";
  }

  /** \brief Set the window: other clouds of the same sensor, each with its sensor pose.
   * \param[in] clouds the clouds; by default cloud i is taken as i + 1 scans before the input
   * (setWindowOffsets says otherwise). */
  void setWindow(const std::vector<PointCloudConstPtr>& clouds) {
    window_ = clouds;
    offsets_.clear();
  }
  /** \brief Get the window clouds. */
  const std::vector<PointCloudConstPtr>& getWindow() const { return window_; }

  /** \brief Set how many scans each window cloud is from the input (negative: earlier).
   * \param[in] offsets one per window cloud; they scale the noise bounds. */
  void setWindowOffsets(const std::vector<int>& offsets) { offsets_ = offsets; }
  /** \brief Get the window offsets (the defaults -1, -2, ... when not set). */
  std::vector<int> getWindowOffsets() const;

  /** \brief Set the correspondence gate radius (m). \param[in] radius must be positive. */
  void setGateRadius(double radius) { params_.gate_radius = radius; }
  /** \brief Get the correspondence gate radius (m). */
  double getGateRadius() const { return params_.gate_radius; }

  /** \brief Set the propensity: Propensity::Rigidity (default) or Propensity::Hua2016. */
  void setPropensity(Propensity propensity) { params_.propensity = propensity; }
  /** \brief Get the propensity. */
  Propensity getPropensity() const { return params_.propensity; }

  /** \brief Set the energy: Energy::AxelrodBennett (default) or Energy::Eq12. */
  void setEnergy(Energy energy) { params_.energy = energy; }
  /** \brief Get the energy. */
  Energy getEnergy() const { return params_.energy; }

  /** \brief Set the solver: Solver::Spectral (default), Solver::Descent or Solver::Exact. */
  void setSolver(Solver solver) { params_.solver = solver; }
  /** \brief Get the solver. */
  Solver getSolver() const { return params_.solver; }

  /** \brief Set the floor of the pair consistency bound (m): the range noise of two points. */
  void setConsistencyFloor(double floor) { params_.consistency_floor = floor; }
  /** \brief Get the floor of the pair consistency bound (m). */
  double getConsistencyFloor() const { return params_.consistency_floor; }

  /** \brief Set the beam geometry of a planar scanner: beam i at angle_min + i * increment in the
   * sensor's x-y plane, `count` beams. Enables the free-space evidence; 0 beams disables it. */
  void setBeamGeometry(float angle_min, float angle_increment, std::size_t count) {
    beam_angle_min_ = angle_min;
    beam_angle_increment_ = angle_increment;
    beam_count_ = count;
    params_.angular_resolution =
        std::abs(angle_increment) > 0.0f ? std::abs(angle_increment) : params_.angular_resolution;
  }

  /** \brief Set the node voxel (m): with a positive size the classifier's nodes are voxels of a
   * grid fixed in the common frame, each at the centroid of its points, and every point takes
   * its voxel's label (METHOD.md 5: how a 3D scan of 1e5 points is classified). 0 (default):
   * every point is a node, as a planar scan wants. */
  void setNodeVoxelSize(double size) {
    node_voxel_ = size;
    cache_.clear();  // the window clouds were indexed at the old size
  }
  /** \brief Get the node voxel (m; 0: every point is a node). */
  double getNodeVoxelSize() const { return node_voxel_; }

  /** \brief Set the beam geometry of a spinning 3D LiDAR: `rings` beams spread evenly over
   * [elevation_min, elevation_max] (rad, in the sensor frame), each sampled at `columns`
   * azimuths over 360 degrees. Every cloud becomes a range image for the free-space evidence (a
   * later or earlier scan that sees through a point's place says it moved); 0 rings disables it. */
  void setRangeImage(std::size_t rings, float elevation_min, float elevation_max, std::size_t columns) {
    image_rows_ = rings > 1 && columns > 0 ? rings : 0;
    image_columns_ = columns;
    image_elevation_min_ = elevation_min;
    image_elevation_increment_ =
        rings > 1 ? (elevation_max - elevation_min) / static_cast<float>(rings - 1) : 0.0f;
    cache_.clear();
  }

  /** \brief Set the ground threshold (m): with a positive value, the points within it of the
   * ground plane under the sensor (landscape::groundMask) are static and are not nodes (the
   * ground cannot move, and its sparse rings make poor correspondences), except those at least
   * landscape::kGroundContactHeight above the plane whose nearest node (within a voxel
   * diagonal) is dynamic: the feet and wheels of movers (Evidence::GroundContact).
   * 0 (default): off. */
  void setGroundThreshold(double threshold) {
    ground_threshold_ = threshold;
    cache_.clear();
  }
  /** \brief Get the ground threshold (m; 0: off). */
  double getGroundThreshold() const { return ground_threshold_; }

  /** \brief Set every classifier parameter at once. */
  void setParams(const ClassifierParams& params) { params_ = params; }
  /** \brief Get every classifier parameter. */
  const ClassifierParams& getParams() const { return params_; }

  /** \brief Drop the indexed window clouds (they are indexed again when next used). */
  void clearCache() { cache_.clear(); }
  /** \brief How many clouds (the last input and its window) are held indexed for reuse. */
  std::size_t getCacheSize() const { return cache_.size(); }

  /** \brief What the last filter() call found (reliability, node counts, energy). */
  const WindowResult& getWindowResult() const { return result_; }
  /** \brief What decided the label of each point of the last input cloud (indexed like the cloud;
   * Evidence::None for the points not classified). */
  const std::vector<Evidence>& getEvidence() const { return evidence_; }
  /** \brief False when the last window had no clearly rigid group (e.g. a crowd filled the view). */
  bool isReliable() const { return result_.reliable; }
  /** \brief True when the last window gave no evidence (fewer than min_window clouds within
   * window_reach that align to the input): every point was kept. */
  bool isAbstained() const { return result_.abstained; }

 protected:
  /** \brief Filtered results are indexed by an indices array.
   * \param[out] indices The resultant indices. */
  void applyFilter(pcl::Indices& indices) override;

 private:
  /// The cloud as the classifier sees it: its finite points (`cloud_index` maps them back to the
  /// cloud), or with a node voxel their voxel nodes (`node_of_point`: each finite point's node,
  /// -1 for a ground point, which is no node; `ground_height`, with ground segmentation: each
  /// finite point's height above the ground plane).
  struct Indexed {
    std::shared_ptr<IndexedScan> scan;
    std::vector<int> cloud_index, node_of_point;
    std::vector<float> ground_height;
  };
  std::shared_ptr<const Indexed> index(const PointCloud& cloud) const;
  /// Whether a ground point (sensor frame) `height` above the plane is the foot or wheel of a
  /// mover: at least kGroundContactHeight high, its nearest node (within a voxel diagonal) dynamic.
  bool onDynamicNode(const IndexedScan& reference, const Eigen::Vector3f& sensor_point, float height,
                     const std::vector<int>& query_of_node) const;

  /// The beams of a planar scanner's points (sensor frame), as setBeamGeometry describes them.
  IndexedScan::Beams planarBeams(const std::vector<Eigen::Vector3f>& points) const;
  /// The range image of a cloud's points (sensor frame), as setRangeImage describes it.
  IndexedScan::Beams rangeImage(const std::vector<Eigen::Vector3f>& points) const;

  std::vector<PointCloudConstPtr> window_;
  std::vector<int> offsets_;
  ClassifierParams params_;
  WindowResult result_;
  std::vector<Evidence> evidence_;
  float beam_angle_min_ = 0.0f, beam_angle_increment_ = 0.0f;
  std::size_t beam_count_ = 0;
  double node_voxel_ = 0.0;
  double ground_threshold_ = 0.0;
  std::size_t image_rows_ = 0, image_columns_ = 0;
  float image_elevation_min_ = 0.0f, image_elevation_increment_ = 0.0f;
  /// What an indexed window cloud depends on: its address, its sensor pose, and its size and
  /// coordinates (fingerprinted).
  struct CacheKey {
    const PointCloud* cloud;
    std::uint64_t fingerprint;
    bool operator<(const CacheKey& o) const {
      return std::tie(cloud, fingerprint) < std::tie(o.cloud, o.fingerprint);
    }
  };
  static CacheKey cacheKey(const PointCloud& cloud);
  /// The clouds of the last call (its input and window) as indexed, kept while they stay in the
  /// window (a stream reuses them, its input among the next window's clouds).
  mutable std::map<CacheKey, std::shared_ptr<const Indexed>> cache_;
};

/** \brief Streaming helper: keeps the last `window` clouds of a sequence and filters each new
 * cloud against them (online: earlier clouds only).
 * \code
 * landscape::LandscapeStream<pcl::PointXYZ> stream (10);
 * for (const auto& cloud : sequence) {
 *   pcl::PointCloud<pcl::PointXYZ> static_points;
 *   stream.filter (cloud, static_points);  // then remembers `cloud`
 * }
 * \endcode */
template <typename PointT>
class LandscapeStream {
 public:
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;

  explicit LandscapeStream(std::size_t window = 10) : stream_(window, true) {}
  /** \brief The filter, to set its parameters. */
  LandscapeFilter<PointT>& filterObject() { return filter_; }
  /** \brief Filters `cloud` against the clouds seen before (the last `window`, nearest first),
   * then adds it to the window. */
  void filter(const PointCloudConstPtr& cloud, PointCloud& static_points) {
    stream_.push(cloud, [&](const PointCloudConstPtr& reference,
                            const typename WindowedStream<PointCloudConstPtr>::Window& w) {
      std::vector<PointCloudConstPtr> window;
      for (const auto* c : w.items) window.push_back(*c);
      filter_.setInputCloud(reference);
      filter_.setWindow(window);
      filter_.filter(static_points);
    });
  }

 private:
  WindowedStream<PointCloudConstPtr> stream_;  // online: each cloud filtered as it arrives
  LandscapeFilter<PointT> filter_{true};
};

}  // namespace landscape

#ifdef PCL_NO_PRECOMPILE
#include "landscape/filters/impl/landscape_filter.hpp"
#endif
