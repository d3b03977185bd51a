// The `landscape._landscape` extension: the library's readers, filter, registration, pipelines,
// OctoMap writing and metrics on numpy arrays. python/landscape/__init__.py adds the Python
// face (type hints, dicts for the JSON summaries).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "landscape/classifier/scan_classifier.h"
#include "landscape/classifier/sequence_classifier.h"
#include "landscape/core/error.h"
#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/eval/evaluation.h"
#include "landscape/filters/landscape_filter.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/log_reader.h"
#include "landscape/map/occupancy_map.h"
#include "landscape/pipeline/log_classify.h"
#include "landscape/pipeline/log_map.h"
#include "landscape/pipeline/log_slam.h"
#include "landscape/pipeline/sequence_map.h"
#include "landscape/pipeline/sequence_slam.h"
#include "landscape/registration/registration.h"

namespace py = pybind11;
using namespace landscape;

namespace {

using PointsArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Matrix4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

/// (N, 3) array -> points. \throws std::invalid_argument (ValueError) for another shape.
std::vector<Eigen::Vector3f> toPoints(const PointsArray& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw std::invalid_argument(std::string(name) + " must be an (N, 3) array of points");
  std::vector<Eigen::Vector3f> points(static_cast<std::size_t>(a.shape(0)));
  const auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    points[static_cast<std::size_t>(i)] = Eigen::Vector3f(
        static_cast<float>(r(i, 0)), static_cast<float>(r(i, 1)), static_cast<float>(r(i, 2)));
  return points;
}

py::array_t<float> cloudPoints(const Cloud& cloud) {
  py::array_t<float> out({static_cast<py::ssize_t>(cloud.size()), static_cast<py::ssize_t>(3)});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    w(static_cast<py::ssize_t>(i), 0) = cloud[i].x;
    w(static_cast<py::ssize_t>(i), 1) = cloud[i].y;
    w(static_cast<py::ssize_t>(i), 2) = cloud[i].z;
  }
  return out;
}

Matrix4 cloudPose(const Cloud& cloud) { return sensorPose(cloud).matrix(); }

Eigen::Isometry3d toIsometry(const Matrix4& m, const char* name) {
  if (!m.allFinite() || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw std::invalid_argument(std::string(name) + " must be a finite 4x4 rigid transform");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = m;
  return T;
}

/// A cloud in its sensor frame at `pose` (what the filter takes).
pcl::PointCloud<pcl::PointXYZ>::Ptr sensorCloud(const PointsArray& points, const Matrix4& pose,
                                                const char* name) {
  const std::vector<Eigen::Vector3f> p = toPoints(points, name);
  const Eigen::Isometry3d T = toIsometry(pose, name);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(p.size());
  for (const auto& q : p) cloud->push_back({q.x(), q.y(), q.z()});
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  cloud->sensor_origin_ =
      Eigen::Vector4f(static_cast<float>(T.translation().x()), static_cast<float>(T.translation().y()),
                      static_cast<float>(T.translation().z()), 0.0f);
  cloud->sensor_orientation_ = Eigen::Quaternionf(T.rotation().cast<float>());
  return cloud;
}

/// A trajectory as an (N, 8) array of TUM rows: t x y z qx qy qz qw.
py::array_t<double> tumArray(const Trajectory3& trajectory) {
  py::array_t<double> out({static_cast<py::ssize_t>(trajectory.size()), static_cast<py::ssize_t>(8)});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    const Eigen::Quaterniond q(trajectory[i].pose.rotation());
    const Eigen::Vector3d t = trajectory[i].pose.translation();
    const double row[8] = {trajectory[i].t, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
    for (int c = 0; c < 8; ++c) w(k, c) = row[c];
  }
  return out;
}

Trajectory trajectoryFromArray(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 2 || a.shape(1) != 8)
    throw std::invalid_argument("a trajectory must be an (N, 8) array of TUM rows: t x y z qx qy qz qw");
  Trajectory t;
  const auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const Eigen::Quaterniond q(r(i, 7), r(i, 4), r(i, 5), r(i, 6));
    const Eigen::Vector3d x = q.normalized().toRotationMatrix().col(0);
    t.push_back({r(i, 0), {r(i, 1), r(i, 2), std::atan2(x.y(), x.x())}});
  }
  return t;
}

py::array_t<std::uint8_t> labelArray(const std::vector<Label>& labels) {
  py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(labels.size()));
  auto w = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < labels.size(); ++i)
    w(static_cast<py::ssize_t>(i)) = static_cast<std::uint8_t>(labels[i]);
  return out;
}

/// \brief Scans of a laser log, one at a time.
class LogScans {
 public:
  LogScans(const std::string& path, const std::string& format, const std::string& scan_topic,
           const std::string& odom_topic)
      : reader_(openLog(path, parseFormat(format), BagTopics{scan_topic, odom_topic})) {}
  std::optional<Scan> next() {
    Scan scan;
    if (!reader_->next(scan)) return std::nullopt;
    return scan;
  }

 private:
  std::unique_ptr<LogReader> reader_;
};

/// \brief Frames of a 3D sequence, one at a time.
class SequenceFrames {
 public:
  SequenceFrames(const std::string& path, const std::string& format, const std::string& points_frame)
      : reader_(path, parseFormat(format), {}, parsePointsFrame(points_frame)) {}
  std::optional<Frame> next() {
    Frame frame;
    if (!reader_.next(frame)) return std::nullopt;
    return frame;
  }
  std::size_t knownFrameCount() const { return reader_.knownFrameCount(); }

 private:
  FrameReader reader_;
};

/// \brief Every scan of a log with the label of every beam, streamed (memory: one window).
class ClassifiedScans {
 public:
  ClassifiedScans(const std::string& path, const std::string& format, std::size_t window, bool online,
                  const ClassifierParams& params)
      : reader_(openLog(path, parseFormat(format))), classifier_(params, window, online) {
    if (window == 0) throw std::invalid_argument("window must be at least 1");
  }
  std::optional<std::pair<Scan, py::array_t<std::uint8_t>>> next() {
    Scan scan;
    while (ready_.empty() && !done_) {
      if (reader_->next(scan)) {
        classifier_.push(scan, ready_);
      } else {
        classifier_.finish(ready_);
        done_ = true;
      }
    }
    if (ready_.empty()) return std::nullopt;
    ClassifiedScan c = std::move(ready_.front());
    ready_.erase(ready_.begin());
    return std::make_pair(std::move(c.scan), labelArray(c.beam_labels));
  }

 private:
  std::unique_ptr<LogReader> reader_;
  ScanStreamClassifier classifier_;
  std::vector<ClassifiedScan> ready_;
  bool done_ = false;
};

/// \brief LandscapeFilter on numpy clouds.
class NumpyFilter {
 public:
  explicit NumpyFilter(const SequenceClassifierParams& p) : filter_(false) { configureFilter(filter_, p); }
  /// True for the static points of `points` (sensor frame at `pose`), judged against `window`.
  py::array_t<bool> staticMask(const PointsArray& points, const Matrix4& pose,
                               const std::vector<std::pair<PointsArray, Matrix4>>& window) {
    auto input = sensorCloud(points, pose, "points");
    std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> clouds;
    for (const auto& [p, T] : window) clouds.push_back(sensorCloud(p, T, "a window cloud"));
    pcl::Indices kept;
    {
      py::gil_scoped_release release;
      filter_.setInputCloud(input);
      filter_.setWindow(clouds);
      filter_.filter(kept);
    }
    py::array_t<bool> mask(static_cast<py::ssize_t>(input->size()));
    auto w = mask.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < w.shape(0); ++i) w(i) = false;
    for (int k : kept) w(k) = true;
    return mask;
  }
  bool abstained() const { return filter_.isAbstained(); }
  void clearCache() { filter_.clearCache(); }

 private:
  LandscapeFilter<pcl::PointXYZ> filter_;
};

/// True where the tree's cell at each point is occupied.
py::array_t<bool> occupiedIn(const octomap::OcTree& tree, const PointsArray& points) {
  const std::vector<Eigen::Vector3f> p = toPoints(points, "points");
  py::array_t<bool> out(static_cast<py::ssize_t>(p.size()));
  auto w = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const octomap::OcTreeNode* n = tree.search(p[i].x(), p[i].y(), p[i].z());
    w(static_cast<py::ssize_t>(i)) = n != nullptr && tree.isNodeOccupied(n);
  }
  return out;
}

/// \brief An OctoMap built from numpy points.
class NumpyOccupancyMap {
 public:
  explicit NumpyOccupancyMap(const MapParams& settings) : builder_(settings) {}
  void insert(const PointsArray& points, const Eigen::Vector3d& origin) {
    if (!origin.allFinite()) throw std::invalid_argument("origin must be finite");
    const std::vector<Eigen::Vector3f> p = toPoints(points, "points");
    py::gil_scoped_release release;
    builder_.insert(p, {}, origin.cast<float>());
  }
  void write(const std::string& path) { writeOctree(builder_.tree(), path); }
  std::size_t leaves() { return builder_.tree().getNumLeafNodes(); }
  double resolution() { return builder_.tree().getResolution(); }
  py::array_t<bool> occupied(const PointsArray& points) { return occupiedIn(builder_.tree(), points); }

 private:
  OccupancyMapBuilder builder_;
};

py::dict dynamicMapDict(const DynamicMapMetrics& s) {
  py::dict d;
  d["sa"] = s.sa;
  d["da"] = s.da;
  d["aa"] = s.aa;
  d["ha"] = s.ha;
  d["static_points"] = s.static_points;
  d["dynamic_points"] = s.dynamic_points;
  d["kept_static"] = s.kept_static;
  d["removed_dynamic"] = s.removed_dynamic;
  return d;
}

MapOutputParams mapParams(std::optional<double> resolution, std::optional<double> max_range, bool png,
                          bool ot) {
  MapOutputParams m;
  m.resolution = resolution;
  m.max_range = max_range;
  m.png = png;
  m.ot = ot;
  return m;
}

}  // namespace

PYBIND11_MODULE(_landscape, m) {
  m.doc() = "landscape-slam: SLAM among moving people and cars (C++ core)";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<OutputError>(m, "OutputError", PyExc_OSError);

  // ---- readers ----
  py::class_<Scan>(m, "Scan", "One laser scan: ranges in metres, poses (x, y, theta) in the odometry frame")
      .def_readonly("index", &Scan::index)
      .def_readonly("timestamp", &Scan::timestamp)
      .def_property_readonly(
          "odometry",
          [](const Scan& s) { return py::make_tuple(s.odometry.x, s.odometry.y, s.odometry.theta); })
      .def_property_readonly(
          "sensor", [](const Scan& s) { return py::make_tuple(s.sensor.x, s.sensor.y, s.sensor.theta); })
      .def_readonly("angle_min", &Scan::angle_min)
      .def_readonly("angle_increment", &Scan::angle_increment)
      .def_readonly("range_max", &Scan::range_max)
      .def_property_readonly("ranges",
                             [](const Scan& s) {
                               return py::array_t<float>(static_cast<py::ssize_t>(s.ranges.size()),
                                                         s.ranges.data());
                             })
      .def_property_readonly("hit",
                             [](const Scan& s) {
                               py::array_t<bool> a(static_cast<py::ssize_t>(s.hit.size()));
                               auto w = a.mutable_unchecked<1>();
                               for (std::size_t i = 0; i < s.hit.size(); ++i)
                                 w(static_cast<py::ssize_t>(i)) = s.hit[i] != 0;
                               return a;
                             })
      .def("__len__", &Scan::size);
  py::class_<LogScans>(m, "LogScans")
      .def(py::init<const std::string&, const std::string&, const std::string&, const std::string&>(),
           py::arg("path"), py::arg("format") = "auto", py::arg("scan_topic") = "",
           py::arg("odom_topic") = "")
      .def("next", &LogScans::next);
  py::class_<Frame>(m, "Frame", "One frame of a 3D sequence: points in the sensor frame, the sensor pose")
      .def_readonly("index", &Frame::index)
      .def_readonly("timestamp", &Frame::timestamp)
      .def_property_readonly("points", [](const Frame& f) { return cloudPoints(f.cloud); })
      .def_property_readonly("pose", [](const Frame& f) { return cloudPose(f.cloud); });
  py::class_<SequenceFrames>(m, "SequenceFrames")
      .def(py::init<const std::string&, const std::string&, const std::string&>(), py::arg("path"),
           py::arg("format") = "auto", py::arg("points_frame") = "auto")
      .def("next", &SequenceFrames::next)
      .def("known_frame_count", &SequenceFrames::knownFrameCount);
  m.def(
      "read_cloud",
      [](const std::string& path, const std::string& format) {
        const Cloud c = loadCloud(path, parseFormat(format));
        return py::make_tuple(cloudPoints(c), cloudPose(c));
      },
      py::arg("path"), py::arg("format") = "auto");
  m.def("format_names", &formatNames);

  // ---- classification ----
  py::class_<ClassifierParams>(m, "ClassifierParams")
      .def(py::init<>())
      .def_readwrite("gate_radius", &ClassifierParams::gate_radius)
      .def_readwrite("consistency_floor", &ClassifierParams::consistency_floor)
      .def_readwrite("window_reach", &ClassifierParams::window_reach)
      .def_readwrite("min_window", &ClassifierParams::min_window)
      .def_readwrite("align_window", &ClassifierParams::align_window)
      .def_readwrite("margin", &ClassifierParams::margin);
  py::class_<SequenceClassifierParams>(m, "SequenceClassifierParams")
      .def(py::init<>())
      .def_readwrite("classifier", &SequenceClassifierParams::classifier)
      .def_readwrite("node_voxel", &SequenceClassifierParams::node_voxel)
      .def_readwrite("ground_threshold", &SequenceClassifierParams::ground_threshold)
      .def_readwrite("rings", &SequenceClassifierParams::rings)
      .def_readwrite("columns", &SequenceClassifierParams::columns)
      .def_readwrite("elevation_min", &SequenceClassifierParams::elevation_min)
      .def_readwrite("elevation_max", &SequenceClassifierParams::elevation_max)
      .def_readwrite("window", &SequenceClassifierParams::window);
  py::class_<ClassifiedScans>(m, "ClassifiedScans")
      .def(py::init<const std::string&, const std::string&, std::size_t, bool, const ClassifierParams&>(),
           py::arg("path"), py::arg("format"), py::arg("window"), py::arg("online"), py::arg("params"))
      .def("next", &ClassifiedScans::next);
  m.def(
      "classify_log",
      [](const std::string& path, const std::string& out, const std::string& format, std::size_t window,
         bool online, const ClassifierParams& params, const std::string& json) {
        LogClassifyParams p;
        p.format = parseFormat(format);
        p.window = window;
        p.online = online;
        p.classifier = params;
        p.json = json;
        py::gil_scoped_release release;
        return LogClassifyPipeline(p).run(path, out).summary_json;
      },
      py::arg("path"), py::arg("out"), py::arg("format"), py::arg("window"), py::arg("online"),
      py::arg("params"), py::arg("json"));
  py::class_<NumpyFilter>(m, "LandscapeFilter")
      .def(py::init<const SequenceClassifierParams&>(), py::arg("params"))
      .def("static_mask", &NumpyFilter::staticMask, py::arg("points"), py::arg("pose"), py::arg("window"))
      .def_property_readonly("abstained", &NumpyFilter::abstained)
      .def("clear_cache", &NumpyFilter::clearCache);
  m.def("label_names", [] {
    return std::vector<std::string>{labelName(Label::Static), labelName(Label::Dynamic),
                                    labelName(Label::Invalid)};
  });

  // ---- registration ----
  py::class_<RegistrationResult>(m, "RegistrationResult")
      .def_property_readonly("transformation",
                             [](const RegistrationResult& r) { return Matrix4(r.T_target_source.matrix()); })
      .def_readonly("converged", &RegistrationResult::converged)
      .def_readonly("iterations", &RegistrationResult::iterations)
      .def_readonly("fitness", &RegistrationResult::fitness)
      .def_readonly("residual_fitness", &RegistrationResult::residual_fitness)
      .def_readonly("inlier_ratio", &RegistrationResult::inlier_ratio)
      .def_readonly("source_points", &RegistrationResult::source_points)
      .def_readonly("target_points", &RegistrationResult::target_points)
      .def_readonly("no_returns", &RegistrationResult::no_returns)
      .def_readonly("milliseconds", &RegistrationResult::milliseconds);
  m.def(
      "register_clouds",
      [](const PointsArray& source, const PointsArray& target, const std::string& method,
         std::optional<double> voxel, std::optional<double> huber, double max_distance, int max_iterations,
         bool planar, const Matrix4& init) {
        const std::vector<Eigen::Vector3f> s = toPoints(source, "source"), t = toPoints(target, "target");
        RegistrationParams base = cloudRegistrationDefaults();
        base.method = parseRegistrationMethod(method);
        base.max_distance = max_distance;
        base.max_iterations = max_iterations;
        base.planar = planar;
        const RegistrationParams settings = chooseRegistrationParams(base, voxel, huber, s, t);
        const Eigen::Isometry3d T0 = toIsometry(init, "init");
        RegistrationResult result;
        {
          py::gil_scoped_release release;
          result = registerClouds(s, t, settings, T0);
        }
        return py::make_tuple(result, settings.voxel, settings.huber);
      },
      py::arg("source"), py::arg("target"), py::arg("method"), py::arg("voxel"), py::arg("huber"),
      py::arg("max_distance"), py::arg("max_iterations"), py::arg("planar"), py::arg("init"));
  m.def("registration_method_names", [] {
    std::vector<std::string> names;
    for (auto method : {RegistrationMethod::Icp, RegistrationMethod::Plane, RegistrationMethod::Gicp,
                        RegistrationMethod::Ndt})
      names.push_back(registrationMethodName(method));
    return names;
  });

  // ---- pipelines ----
  m.def(
      "slam_log",
      [](const std::string& path, const std::string& out, const std::string& format, bool filter,
         bool odometry_only, std::size_t window, std::optional<double> resolution,
         std::optional<double> max_range, bool png, bool ot) {
        LogSlamParams p;
        p.format = parseFormat(format);
        p.filter = filter;
        p.odometry_only = odometry_only;
        p.window = window;
        p.map = mapParams(resolution, max_range, png, ot);
        py::gil_scoped_release release;
        const LogSlamResult r = LogSlamPipeline(p).run(path, out);
        py::gil_scoped_acquire acquire;
        return py::make_tuple(tumArray(toTrajectory3(r.trajectory)), r.summary_json);
      },
      py::arg("path"), py::arg("out"), py::arg("format"), py::arg("filter"), py::arg("odometry_only"),
      py::arg("window"), py::arg("resolution"), py::arg("max_range"), py::arg("png"), py::arg("ot"));
  m.def(
      "slam_sequence",
      [](const std::string& path, const std::string& out, const std::string& format,
         const std::string& points_frame, bool filter, bool odometry_only, std::optional<double> resolution,
         bool png, bool ot) {
        SequenceSlamParams p;
        p.format = parseFormat(format);
        p.points_frame = parsePointsFrame(points_frame);
        p.filter = filter;
        p.odometry_only = odometry_only;
        p.map = mapParams(resolution, std::nullopt, png, ot);
        py::gil_scoped_release release;
        const SequenceSlamResult r = SequenceSlamPipeline(p).run(path, out);
        py::gil_scoped_acquire acquire;
        return py::make_tuple(tumArray(r.trajectory), r.summary_json);
      },
      py::arg("path"), py::arg("out"), py::arg("format"), py::arg("points_frame"), py::arg("filter"),
      py::arg("odometry_only"), py::arg("resolution"), py::arg("png"), py::arg("ot"));
  m.def(
      "map_sequence",
      [](const std::string& path, const std::string& out, const std::string& removal,
         const std::string& format, const std::string& points_frame, std::optional<double> resolution,
         bool png, bool ot, bool benchmark_output) {
        SequenceMapParams p;
        p.format = parseFormat(format);
        p.points_frame = parsePointsFrame(points_frame);
        p.removal = parseRemoval(removal);
        p.benchmark_output = benchmark_output;
        p.map = mapParams(resolution, std::nullopt, png, ot);
        py::gil_scoped_release release;
        return SequenceMapPipeline(p).run(path, out).summary_json;
      },
      py::arg("path"), py::arg("out"), py::arg("removal"), py::arg("format"), py::arg("points_frame"),
      py::arg("resolution"), py::arg("png"), py::arg("ot"), py::arg("benchmark_output"));
  m.def(
      "map_log",
      [](const std::string& path, const std::string& trajectory, const std::string& labels,
         const std::string& out, const std::string& format, std::optional<double> resolution,
         std::optional<double> max_range, bool png, bool ot) {
        LogMapParams p;
        p.format = parseFormat(format);
        p.map = mapParams(resolution, max_range, png, ot);
        py::gil_scoped_release release;
        return LogMapPipeline(p).run(path, trajectory, labels, out).summary_json;
      },
      py::arg("path"), py::arg("trajectory"), py::arg("labels"), py::arg("out"), py::arg("format"),
      py::arg("resolution"), py::arg("max_range"), py::arg("png"), py::arg("ot"));
  m.def("removal_names", &removalNames);

  // ---- maps ----
  py::class_<MapParams>(m, "MapParams")
      .def(py::init<>())
      .def_readwrite("resolution", &MapParams::resolution)
      .def_readwrite("prob_hit", &MapParams::prob_hit)
      .def_readwrite("prob_miss", &MapParams::prob_miss)
      .def_readwrite("clamping_min", &MapParams::clamping_min)
      .def_readwrite("clamping_max", &MapParams::clamping_max)
      .def_readwrite("max_range", &MapParams::max_range);
  py::class_<NumpyOccupancyMap>(m, "OccupancyMap")
      .def(py::init<const MapParams&>(), py::arg("settings"))
      .def("insert", &NumpyOccupancyMap::insert, py::arg("points"), py::arg("origin"))
      .def("write", &NumpyOccupancyMap::write, py::arg("path"))
      .def("occupied", &NumpyOccupancyMap::occupied, py::arg("points"))
      .def_property_readonly("leaves", &NumpyOccupancyMap::leaves)
      .def_property_readonly("resolution", &NumpyOccupancyMap::resolution);

  m.def(
      "read_octree",
      [](const std::string& path, const PointsArray& points) {
        const std::unique_ptr<octomap::OcTree> tree = readOctree(path);
        return py::make_tuple(static_cast<std::size_t>(tree->getNumLeafNodes()), tree->getResolution(),
                              occupiedIn(*tree, points));
      },
      py::arg("path"), py::arg("points"));

  // ---- metrics ----
  m.def(
      "evaluate_trajectory",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& estimate,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& reference, bool align) {
        const TrajectoryMetrics t =
            evaluateTrajectory(trajectoryFromArray(estimate), trajectoryFromArray(reference), align);
        py::dict d;
        d["matched"] = t.matched;
        d["unmatched"] = t.unmatched;
        d["ate_rmse"] = t.ate_rmse;
        d["ate_mean"] = t.ate_mean;
        d["ate_max"] = t.ate_max;
        return d;
      },
      py::arg("estimate"), py::arg("reference"), py::arg("align"));
  m.def(
      "evaluate_relations",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& estimate,
         const std::string& relations) {
        const RelationMetrics r = evaluateRelations(trajectoryFromArray(estimate), readRelations(relations));
        py::dict d;
        d["matched"] = r.matched;
        d["unmatched"] = r.unmatched;
        d["translation_mean"] = r.translation.mean;
        d["translation_std"] = r.translation.std;
        d["translation_max"] = r.translation.max;
        d["rotation_mean_deg"] = r.rotation_deg.mean;
        d["rotation_std_deg"] = r.rotation_deg.std;
        d["rotation_max_deg"] = r.rotation_deg.max;
        return d;
      },
      py::arg("estimate"), py::arg("relations"));
  m.def(
      "evaluate_labels",
      [](const std::string& predicted, const std::string& truth) {
        const LabelMetrics l = evaluateLabels(readLabels(predicted), readLabels(truth), predicted, truth);
        py::dict d;
        d["precision"] = l.precision;
        d["recall"] = l.recall;
        d["f1"] = l.f1;
        d["iou"] = l.iou;
        d["static_accuracy"] = l.static_accuracy;
        return d;
      },
      py::arg("predicted"), py::arg("truth"));
  m.def(
      "evaluate_dynamic_map",
      [](const PointsArray& output, const PointsArray& truth, const std::vector<bool>& truth_dynamic,
         double distance) {
        const std::vector<Eigen::Vector3f> o = toPoints(output, "output"), t = toPoints(truth, "truth");
        if (truth_dynamic.size() != t.size())
          throw std::invalid_argument("truth_dynamic must hold one flag per ground-truth point");
        return dynamicMapDict(evaluateDynamicMap(o, t, truth_dynamic, distance));
      },
      py::arg("output"), py::arg("truth"), py::arg("truth_dynamic"),
      py::arg("distance") = kDynamicMapDistance);
  m.def(
      "evaluate_dynamic_map_files",
      [](const std::string& output, const std::string& truth, double distance) {
        return dynamicMapDict(evaluateDynamicMapFiles(output, truth, distance));
      },
      py::arg("output"), py::arg("truth"), py::arg("distance") = kDynamicMapDistance);
}
