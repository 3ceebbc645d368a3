"""Frames in a real run: layout, ids that follow grains, both attempts, and a killed run resumed bit-identical."""

import shutil
import signal
import subprocess
import sys
import time as wallclock

import numpy as np
import pytest
import xarray as xr
from framed_scene import COMMAND

from granjump.chute.checkpoint import checkpoint_path
from granjump.chute.frames import FRAME_VARIABLES, kept_frame_count, kept_frames_path


def test_frames_are_in_sim_nc_with_their_layout(framed_run):
    with xr.open_dataset(framed_run) as ds:
        a = ds.attrs
        assert a["measure_attempts"] == 2 and a["particle_frames"] == 50 == ds.sizes["frame"]
        assert a["frame_values_unrecorded"] == 0
        for name, (dims, units, long_name, *_) in FRAME_VARIABLES.items():
            assert ds[name].dims == dims and ds[name].attrs["units"] == units, name
            assert ds[name].attrs["long_name"] == long_name
        assert ds["particle"].values.tolist() == list(range(ds.sizes["particle"]))
        attempt, t = ds["frame_measure_attempt"].values, ds["frame_time"].values
        assert attempt.tolist() == [1] * 25 + [2] * 25
        assert np.all(np.diff(t) > 0)
        # the last attempt's frames lie in its measurement and end with it, each on a snapshot
        last = attempt == 2
        assert t[last][0] > a["measure_start_s"] and t[last][-1] == pytest.approx(a["measure_end_s"])
        assert np.isin(np.round(t[last], 9), np.round(ds["snapshot_time"].values, 9)).all()
        # the gate's opening at each frame is where the moving gate stands then: it goes at
        # constant speed over each period from the opening at the period's start to the one
        # the time series records at its end (frames fall inside periods too)
        assert ds.attrs["gate_motion"] == "velocity"
        k = np.searchsorted(ds["time"].values, t)
        assert (ds["time"].values[k - 1] < t).all() and (t <= ds["time"].values[k]).all()
        inside = t < ds["time"].values[k]
        assert inside.sum() >= 10  # the test sees frames between the periods' ends
        expected = np.interp(t, ds["time"].values, ds["gate_opening"].values)
        assert np.allclose(ds["frame_gate_opening"].values, expected, rtol=0, atol=1e-9)


def test_no_grain_is_created_while_measuring_and_recycled_grains_keep_their_ids(framed_run):
    with xr.open_dataset(framed_run) as ds:
        x, z = ds["frame_x"].values, ds["frame_z"].values
        last = ds["frame_measure_attempt"].values == 2
        present = np.isfinite(x[last])
        assert present.all()  # every grain of the run is in every frame of the last attempt
        x_recycle, dt = ds.attrs["recycle_x_m"], np.diff(ds["frame_time"].values[last])
        width = ds.attrs["reservoir_width_m"]
        jumps = 0
        for k in range(1, last.sum()):
            xa, xb = x[last][k - 1], x[last][k]
            za, zb = z[last][k - 1], z[last][k]
            moved = np.hypot(xb - xa, zb - za)
            recycled = xb < xa - 1.0  # sent back upstream, into the reservoir or the store
            from_store = (xa < -width) & (xb >= -width) & (xb < 0.0)  # put from the store into the reservoir
            # a grain neither recycled nor taken from the store moves continuously: under 6 m/s
            steady = ~recycled & ~from_store
            assert np.all(moved[steady] < 6.0 * dt[k - 1]), (k, np.sort(moved[steady])[-3:])
            # a recycled one was past the recycling line, or near it, and lands behind the exit
            assert np.all(xa[recycled] > x_recycle - 6.0 * dt[k - 1]) and np.all(xb[recycled] < 0.0)
            jumps += int(recycled.sum())
        assert jumps > 10  # grains were recycled during the measurement, and kept their ids
        # the final state's ids are the frames' ids: the last frame is the state before the last recycling
        final = ds["particle_x"].values
        assert np.mean(np.abs(final - x[-1]) < 0.2) > 0.9


def test_a_run_killed_while_measuring_resumes_with_the_same_frames(framed_run, tmp_path):
    out = tmp_path / "sim.nc"
    command = [sys.executable, *COMMAND, "--set", "checkpoint_every_s=0.2", "-o", str(out)]
    proc = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
    ckpt = checkpoint_path(out)
    side = kept_frames_path(ckpt)
    kept = 0
    started = wallclock.time()
    log = []  # the run's progress lines, shown where it ends on its own
    for line in proc.stderr:
        log.append(line)
        if ckpt.exists() and side.exists() and ckpt.stat().st_mtime >= side.stat().st_mtime:
            # a copy is read, not the side file: HDF5 locks a file open for reading, and the run
            # appending to it then would fail (a torn copy reads as 0 frames: the next line retries)
            peek = tmp_path / "peek.frames"
            try:
                shutil.copyfile(side, peek)
            except OSError:
                continue
            kept = kept_frame_count(peek)
            if kept >= 5:
                proc.send_signal(signal.SIGKILL)
                break
        assert wallclock.time() - started < 600
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run ended before frames were kept:\n" + "".join(log[-20:])
    assert not out.exists() and ckpt.exists()
    finished = subprocess.run(command, capture_output=True, text=True)
    assert finished.returncode == 0, finished.stderr
    assert "resumed from" in finished.stderr
    assert not ckpt.exists() and not side.exists()
    with xr.open_dataset(out) as resumed, xr.open_dataset(framed_run) as whole:
        assert resumed.sizes["frame"] == whole.sizes["frame"] > kept
        for name in whole.variables:
            assert np.array_equal(resumed[name].values, whole[name].values, equal_nan=name != "wall_name"), name
        for key in ("particle_frames", "frame_values_unrecorded", "status", "measure_attempts"):
            assert resumed.attrs[key] == whole.attrs[key], key
