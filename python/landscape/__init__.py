"""landscape-slam from Python: SLAM among moving people and cars.

Readers yield scans and frames one at a time as numpy arrays; ``LandscapeFilter`` takes numpy
clouds with their sensor poses and returns a boolean mask of the static points; ``register``
aligns two clouds; ``slam``, ``map_sequence`` and ``classify_log`` run the same pipelines as the
``landscape`` command line and write the same files; ``OccupancyMap`` writes OctoMap ``.bt``
files; the ``evaluate_*`` functions are the metrics of ``landscape eval``.

Units are metres and radians. Errors in the input raise ``InputError`` (a ``ValueError``) and
errors writing outputs ``OutputError`` (an ``OSError``), with the CLI's one-sentence messages.

Example::

    import landscape, numpy as np
    for scan in landscape.read_log("robotdata1.log"):
        print(scan.index, scan.ranges.shape)
    result = landscape.slam("data/sample/sample.log", "out/")
    print(result.trajectory[:3])          # t x y z qx qy qz qw
    source, _ = landscape.read_cloud("a.pcd")
    target, _ = landscape.read_cloud("b.pcd")
    reg = landscape.register(source, target)
    print(reg.transformation, reg.converged)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from ._landscape import (  # noqa: F401  (re-exported)
    ClassifierParams,
    Frame,
    InputError,
    MapParams,
    OutputError,
    RegistrationResult,
    Scan,
    SequenceClassifierParams,
)
from . import _landscape as _core

__all__ = [
    "InputError", "OutputError", "Scan", "Frame", "ClassifierParams", "SequenceClassifierParams",
    "MapParams", "RegistrationResult", "read_log", "read_sequence", "read_cloud", "classify_scans",
    "classify_log", "LandscapeFilter", "register", "slam", "SlamResult", "map_sequence", "map_log",
    "OccupancyMap", "evaluate_trajectory", "evaluate_relations", "evaluate_labels",
    "evaluate_dynamic_map", "read_tum", "read_octree", "LABELS",
]

#: Label codes of ``classify_scans``: index into this tuple (0 static, 1 dynamic, 2 invalid).
LABELS: Tuple[str, ...] = tuple(_core.label_names())


def _iterate(source) -> Iterator:
    while True:
        item = source.next()
        if item is None:
            return
        yield item


def read_log(path: str, format: str = "auto", scan_topic: str = "", odom_topic: str = "") -> Iterator[Scan]:
    """Yields the scans of a laser log (CMU, CARMEN, DP-SLAM, ROS 1 bag) one at a time.

    ``scan.ranges`` (float32, m) and ``scan.hit`` (bool) hold one entry per beam;
    ``scan.odometry`` and ``scan.sensor`` are (x, y, theta) in the odometry frame.
    """
    return _iterate(_core.LogScans(path, format, scan_topic, odom_topic))


def read_sequence(path: str, format: str = "auto", points_frame: str = "auto") -> Iterator[Frame]:
    """Yields the frames of a 3D sequence (DynamicMap, KITTI or cloud folder) one at a time.

    ``frame.points`` is an (N, 3) float32 array in the sensor frame, ``frame.pose`` the 4x4 sensor
    pose in the sequence's frame.
    """
    return _iterate(_core.SequenceFrames(path, format, points_frame))


def read_cloud(path: str, format: str = "auto") -> Tuple[np.ndarray, np.ndarray]:
    """Reads a PCD, PLY, CSV or KITTI cloud: its (N, 3) float32 points and the 4x4 VIEWPOINT pose."""
    return _core.read_cloud(path, format)


def _classifier_params(**overrides) -> ClassifierParams:
    params = ClassifierParams()
    for name, value in overrides.items():
        if value is not None:
            setattr(params, name, value)
    return params


def classify_scans(path: str, window: int = 20, online: bool = False, format: str = "auto",
                   **params) -> Iterator[Tuple[Scan, np.ndarray]]:
    """Yields every scan of a log with the label code of every beam (see ``LABELS``), streamed.

    Keyword arguments set ``ClassifierParams`` fields (gate_radius, window_reach, min_window, ...).
    """
    return _iterate(_core.ClassifiedScans(path, format, window, online, _classifier_params(**params)))


def classify_log(path: str, out: str, window: int = 20, online: bool = False, format: str = "auto",
                 json_path: Optional[str] = None, **params) -> Dict:
    """``landscape classify``: writes the labels CSV ``out`` (scan,beam,label); returns the summary."""
    return json.loads(_core.classify_log(path, out, format, window, online, _classifier_params(**params),
                                         json_path or ""))


class LandscapeFilter:
    """The landscape filter on numpy clouds: which points of a cloud are static, judged against a
    window of other clouds of the same sensor.

    Every cloud is an (N, 3) array in its own sensor frame with a 4x4 sensor pose in a common
    frame. Defaults are those of a spinning 3D LiDAR (the 3D pipelines'); give ``rings=0`` for no
    range image.
    """

    def __init__(self, node_voxel: Optional[float] = None, ground_threshold: Optional[float] = None,
                 rings: Optional[int] = None, columns: Optional[int] = None,
                 elevation_min: Optional[float] = None, elevation_max: Optional[float] = None, **params):
        p = SequenceClassifierParams()
        for name, value in dict(node_voxel=node_voxel, ground_threshold=ground_threshold, rings=rings,
                                columns=columns, elevation_min=elevation_min,
                                elevation_max=elevation_max).items():
            if value is not None:
                setattr(p, name, value)
        c = p.classifier
        for name, value in params.items():
            setattr(c, name, value)
        p.classifier = c
        self._filter = _core.LandscapeFilter(p)

    def static_mask(self, points: np.ndarray, pose: np.ndarray,
                    window: Sequence[Tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
        """True for the static points of ``points`` (sensor frame at ``pose``)."""
        return self._filter.static_mask(points, np.asarray(pose, dtype=np.float64),
                                        [(p, np.asarray(T, dtype=np.float64)) for p, T in window])

    @property
    def abstained(self) -> bool:
        """Whether the last call kept every point for lack of window evidence."""
        return self._filter.abstained

    def clear_cache(self) -> None:
        """Forgets the indexed window clouds."""
        self._filter.clear_cache()


def register(source: np.ndarray, target: np.ndarray, method: str = "gicp", voxel: Optional[float] = None,
             huber: Optional[float] = None, max_distance: float = 1.0, max_iterations: int = 64,
             planar: bool = False, init: Optional[np.ndarray] = None) -> RegistrationResult:
    """``landscape register``: the rigid transform T_target_source between two (N, 3) clouds.

    ``voxel`` None chooses it from the clouds' ranges, ``huber`` None makes it the voxel, as the
    CLI's defaults. Returns the result with ``transformation`` (4x4), ``converged``, ``fitness``,
    ``inlier_ratio``, ``iterations`` ...; its ``voxel`` and ``huber`` attributes give the values used.
    """
    if method not in _core.registration_method_names():
        raise ValueError(f"unknown registration method '{method}'")
    T0 = np.eye(4) if init is None else np.asarray(init, dtype=np.float64)
    result, used_voxel, used_huber = _core.register_clouds(source, target, method, voxel, huber, max_distance,
                                                           max_iterations, planar, T0)
    return _Registered(result, used_voxel, used_huber)


class _Registered:
    """A RegistrationResult with the voxel and Huber width it used."""

    def __init__(self, result: RegistrationResult, voxel: float, huber: float):
        self._result, self.voxel, self.huber = result, voxel, huber

    def __getattr__(self, name):
        return getattr(self._result, name)


@dataclass
class SlamResult:
    """What ``slam`` produced: the trajectory as (N, 8) TUM rows and the run summary."""

    trajectory: np.ndarray
    summary: Dict
    out: str


def _is_sequence(path: str, format: str) -> bool:
    import os
    if format != "auto":
        return format in ("dynamicmap", "kitti", "clouds")
    return os.path.isdir(path)


def slam(path: str, out: str, filter: bool = True, odometry_only: bool = False, window: int = 20,
         resolution: Optional[float] = None, max_range: Optional[float] = None, png: bool = True,
         ot: bool = False, format: str = "auto", points_frame: str = "auto") -> SlamResult:
    """``landscape slam``: a 2D log or a 3D sequence; writes trajectory.tum, the map products and
    summary.json into ``out`` (as the CLI), and returns the trajectory and the summary."""
    if _is_sequence(path, format):
        trajectory, summary = _core.slam_sequence(path, out, format, points_frame, filter, odometry_only,
                                                  resolution, png, ot)
    else:
        trajectory, summary = _core.slam_log(path, out, format, filter, odometry_only, window, resolution,
                                             max_range, png, ot)
    return SlamResult(trajectory, json.loads(summary), out)


def map_sequence(path: str, out: str, removal: str = "combined", resolution: Optional[float] = None,
                 png: bool = True, ot: bool = False, benchmark_output: bool = False, format: str = "auto",
                 points_frame: str = "auto") -> Dict:
    """``landscape map SEQUENCE``: a 3D OctoMap with the dynamic points removed (octomap, landscape
    or combined); returns map.json's summary."""
    if removal not in _core.removal_names():
        raise ValueError(f"unknown removal '{removal}' (one of {', '.join(_core.removal_names())})")
    return json.loads(_core.map_sequence(path, out, removal, format, points_frame, resolution, png, ot,
                                         benchmark_output))


def map_log(path: str, trajectory: str, out: str, labels: Optional[str] = None,
            resolution: Optional[float] = None, max_range: Optional[float] = None, png: bool = True,
            ot: bool = False, format: str = "auto") -> Dict:
    """``landscape map LOG --trajectory TUM [--labels CSV]``; returns map.json's summary."""
    return json.loads(_core.map_log(path, trajectory, labels or "", out, format, resolution, max_range, png, ot))


class OccupancyMap:
    """An OctoMap built from numpy points: ``insert(points, origin)`` casts rays from ``origin``
    to every point (world frame); ``write("map.bt")`` (or ``.ot``) saves it."""

    def __init__(self, resolution: float = 0.1, prob_hit: Optional[float] = None,
                 prob_miss: Optional[float] = None, max_range: Optional[float] = None):
        s = MapParams()
        s.resolution = resolution
        for name, value in dict(prob_hit=prob_hit, prob_miss=prob_miss, max_range=max_range).items():
            if value is not None:
                setattr(s, name, value)
        if not (0.01 <= resolution <= 10.0):
            raise ValueError("resolution must be between 0.01 and 10 m")
        self._map = _core.OccupancyMap(s)

    def insert(self, points: np.ndarray, origin: Sequence[float]) -> None:
        self._map.insert(points, np.asarray(origin, dtype=np.float64))

    def occupied(self, points: np.ndarray) -> np.ndarray:
        """True where the map's cell at the point is occupied."""
        return self._map.occupied(points)

    def write(self, path: str) -> None:
        self._map.write(path)

    @property
    def leaves(self) -> int:
        return self._map.leaves

    @property
    def resolution(self) -> float:
        return self._map.resolution


def read_octree(path: str, points: np.ndarray) -> Tuple[int, float, np.ndarray]:
    """Reads an OctoMap ``.bt`` / ``.ot`` file: its leaves, its resolution (m) and whether the cell
    at each of ``points`` is occupied."""
    return _core.read_octree(path, points)


def read_tum(path: str) -> np.ndarray:
    """A TUM trajectory file as an (N, 8) array: t x y z qx qy qz qw."""
    rows = []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            values = line.split()
            if len(values) != 8:
                raise InputError(f"{path}:{number}: a TUM line holds 8 numbers, not {len(values)}")
            try:
                rows.append([float(v) for v in values])
            except ValueError:
                raise InputError(f"{path}:{number}: not a number in '{line}'") from None
    return np.asarray(rows, dtype=np.float64).reshape(-1, 8)


def evaluate_trajectory(estimate: np.ndarray, reference: np.ndarray, align: bool = True) -> Dict:
    """ATE of two (N, 8) TUM arrays, poses matched by stamp (``landscape eval traj``)."""
    return _core.evaluate_trajectory(estimate, reference, align)


def evaluate_relations(estimate: np.ndarray, relations: str) -> Dict:
    """The Freiburg relation error (Kuemmerle et al. 2009) of an (N, 8) TUM array against a
    ``.relations`` file (``landscape eval relations``)."""
    return _core.evaluate_relations(estimate, relations)


def evaluate_labels(predicted: str, truth: str) -> Dict:
    """Precision, recall, IoU of the dynamic class between two labels CSVs (``landscape eval labels``)."""
    return _core.evaluate_labels(predicted, truth)


def evaluate_dynamic_map(output, truth, truth_dynamic: Optional[Sequence[bool]] = None,
                         distance: float = 0.05) -> Dict:
    """SA, DA, AA, HA (percent) of the DynamicMap benchmark (``landscape eval dynamic-map``).

    ``output`` and ``truth`` are (N, 3) arrays with ``truth_dynamic`` one flag per truth point, or
    two file paths (the cleaned map; the ground-truth map whose intensity marks the dynamic points).
    """
    if isinstance(output, str):
        if not isinstance(truth, str) or truth_dynamic is not None:
            raise ValueError("give two file paths, or two arrays and truth_dynamic")
        return _core.evaluate_dynamic_map_files(output, truth, distance)
    if truth_dynamic is None:
        raise ValueError("truth_dynamic is needed with arrays")
    return _core.evaluate_dynamic_map(output, truth, [bool(v) for v in truth_dynamic], distance)
