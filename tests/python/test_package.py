"""The Python package against the CLI and the real data (issue #19)."""
import math

import numpy as np
import pytest

import landscape


def read_labels_csv(path):
    rows = {}
    with open(path) as f:
        assert f.readline() == "scan,beam,label\n"
        for line in f:
            scan, beam, label = line.rstrip("\n").split(",")
            rows.setdefault(int(scan), []).append(label)
    return rows


def test_robotdata1_labels_through_python_equal_the_cli(data, run_cli, tmp_path):
    log = data / "cmu16833" / "robotdata1.log"
    run_cli("classify", log, "--out", tmp_path / "cli.csv")
    cli = read_labels_csv(tmp_path / "cli.csv")
    streamed = {scan.index: [landscape.LABELS[c] for c in labels] for scan, labels in landscape.classify_scans(str(log))}
    assert len(streamed) == 713
    assert streamed == cli
    dynamic = sum(label == "dynamic" for labels in streamed.values() for label in labels)
    assert dynamic > 0
    summary = landscape.classify_log(str(log), str(tmp_path / "py.csv"))
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    assert summary["scans"] == 713 and summary["dynamic_beams"] == dynamic


def test_koide_registration_within_5_cm_and_0_3_deg(data):
    pair = data / "registration-pairs" / "koide"
    source, _ = landscape.read_cloud(str(pair / "251371071.pcd"))
    target, _ = landscape.read_cloud(str(pair / "251370668.pcd"))
    reference = np.loadtxt(pair / "T_target_source.txt").reshape(4, 4)
    result = landscape.register(source, target)
    assert result.converged
    error = np.linalg.inv(reference) @ result.transformation
    translation = np.linalg.norm(error[:3, 3])
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(error[:3, :3]) - 1) / 2))))
    assert translation < 0.05, translation
    assert angle < 0.3, angle
    assert result.voxel > 0 and result.no_returns > 0  # the zeros at the origin were left out


def test_slam_on_the_sample_gives_the_cli_trajectory(source_dir, run_cli, tmp_path):
    sample = source_dir / "data" / "sample" / "sample.log"
    run_cli("slam", sample, "--out", tmp_path / "cli", "--no-png")
    result = landscape.slam(str(sample), str(tmp_path / "py"), png=False)
    assert (tmp_path / "py" / "trajectory.tum").read_bytes() == (tmp_path / "cli" / "trajectory.tum").read_bytes()
    assert (tmp_path / "py" / "map.bt").read_bytes() == (tmp_path / "cli" / "map.bt").read_bytes()
    cli = landscape.read_tum(str(tmp_path / "cli" / "trajectory.tum"))
    assert result.trajectory.shape == cli.shape == (300, 8)
    assert np.abs(result.trajectory - cli).max() < 1e-6
    truth = landscape.read_tum(str(source_dir / "data" / "sample" / "sample.tum"))
    metrics = landscape.evaluate_trajectory(result.trajectory, truth)
    assert metrics["matched"] == 300 and metrics["ate_rmse"] < 0.1
    assert result.summary["scans"] == 300


def test_the_filter_on_numpy_frames_finds_the_movers(run_cli, tmp_path):
    run_cli("simulate", "lidar", "--scene", "street", "--frames", "9", "--seed", "3", "--kitti", "--out", tmp_path / "s")
    frames = list(landscape.read_sequence(str(tmp_path / "s"), format="dynamicmap"))
    assert len(frames) == 9
    labels = np.fromfile(tmp_path / "s" / "labels" / "000004.label", dtype=np.uint32) & 0xFFFF
    moving = labels >= 252  # SemanticKITTI's moving classes
    ref = frames[4]
    assert len(labels) == len(ref.points) and moving.sum() > 100
    window = [(f.points, f.pose) for f in frames if f.index != 4]
    mask = landscape.LandscapeFilter().static_mask(ref.points, ref.pose, window)
    assert mask.dtype == bool and mask.shape == (len(ref.points),)
    recall = np.mean(~mask[moving])
    static_kept = np.mean(mask[~moving])
    assert recall > 0.85, recall  # 0.95 when written
    assert static_kept > 0.99, static_kept  # 0.9997
    lonely = landscape.LandscapeFilter()
    assert lonely.static_mask(ref.points, ref.pose, []).all() and lonely.abstained


def test_map_sequence_through_python_scores_as_the_cli(run_cli, tmp_path):
    run_cli("simulate", "lidar", "--scene", "hall", "--frames", "12", "--seed", "5", "--out", tmp_path / "s")
    run_cli("map", tmp_path / "s", "--out", tmp_path / "cli", "--no-png")
    summary = landscape.map_sequence(str(tmp_path / "s"), str(tmp_path / "py"), png=False)
    assert summary["removal"] == "combined" and summary["frames"] == 12
    for name in ("map.bt", "static_points.pcd", "removed_points.pcd"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    scores = landscape.evaluate_dynamic_map(str(tmp_path / "py" / "static_points.pcd"), str(tmp_path / "s" / "gt_cloud.pcd"))
    run_cli("eval", "dynamic-map", tmp_path / "cli" / "static_points.pcd", tmp_path / "s" / "gt_cloud.pcd",
            "--json", tmp_path / "eval.json")
    import json
    cli = json.loads((tmp_path / "eval.json").read_text())
    for key in ("sa", "da", "aa", "ha"):
        assert scores[key] == pytest.approx(cli[key], abs=1e-12), key
    assert scores["aa"] > 80  # 83.9 when written: 12 frames of the hall (60 frames: 96)


def test_an_octomap_written_from_numpy_reads_back(tmp_path):
    occupancy = landscape.OccupancyMap(resolution=0.1)
    wall = np.array([[5.0, y, z] for y in np.arange(-2, 2, 0.05) for z in np.arange(0, 2, 0.05)])
    occupancy.insert(wall, (0.0, 0.0, 1.0))
    assert occupancy.occupied(wall).mean() > 0.95
    assert not occupancy.occupied(np.array([[2.5, 0.0, 1.0]]))[0]  # the rays cleared it
    occupancy.write(str(tmp_path / "wall.bt"))
    assert (tmp_path / "wall.bt").read_bytes().startswith(b"# Octomap OcTree binary file")
    leaves, resolution, occupied = landscape.read_octree(str(tmp_path / "wall.bt"), wall)
    assert leaves == occupancy.leaves > 0 and resolution == pytest.approx(0.1)
    assert (occupied == occupancy.occupied(wall)).all()


def test_errors_are_exceptions_with_the_cli_sentence(tmp_path):
    bad = tmp_path / "bad.log"
    bad.write_text("FLASER 3 1.0 2.0\n")
    with pytest.raises(landscape.InputError, match="bad.log"):
        list(landscape.read_log(str(bad)))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        landscape.register(np.zeros((5, 2)), np.zeros((5, 3)))
    with pytest.raises(landscape.OutputError):
        landscape.classify_log(str(tmp_path / "bad.log"), "/proc/no/such/labels.csv")
