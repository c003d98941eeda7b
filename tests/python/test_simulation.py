"""granshear.Simulation against `granshear run`: the same trajectories and outputs, numpy
state at the current time, changes between runs, checkpoints both ways (docs/python.md)."""
import re
import signal
import threading
import tomllib

import numpy as np
import pytest

import granshear
from conftest import SMALL, assert_same_run, cli


def frames(run_dir):
    return granshear.RunDir(run_dir).frames()


def test_toml_in_pieces_equals_cli(small_toml, small_cli_run, tmp_path):
    """Run in odd pieces and by stages from Python: every output byte for byte the CLI's."""
    sim = granshear.Simulation.from_toml(small_toml, out=tmp_path / "py")
    assert sim.run(collisions=7001) == "limit"
    assert sim.collisions == 7001
    assert sim.run(time=0.37) == "limit"
    assert sim.run_stage() == "stage_end"
    assert sim.stage == 1 and sim.collisions == 20000
    assert sim.run(collisions=12345) == "limit"
    assert sim.run() == "finished"
    assert sim.finished and sim.collisions == 50000
    last = frames(small_cli_run)
    assert np.array_equal(sim.positions, last["position"][-1])
    assert np.array_equal(sim.velocities, last["velocity"][-1])
    sim.close()
    assert_same_run(tmp_path / "py", small_cli_run)


def test_dict_equals_toml(small_cli_run, tmp_path):
    """Simulation(config: dict) is the same run as the TOML file."""
    sim = granshear.Simulation(tomllib.loads(SMALL), out=tmp_path / "py")
    sim.run()
    sim.close()
    assert_same_run(tmp_path / "py", small_cli_run)


def test_numpy_state_equals_h5md_frame(small_toml, small_cli_run, tmp_path):
    """positions/velocities at 10000 collisions (mid-stage, grains on their own clocks) equal the
    frame `granshear run` wrote at that instant; shapes, dtypes, copies."""
    sim = granshear.Simulation.from_toml(small_toml)
    sim.run(collisions=10000)
    f = frames(small_cli_run)
    k = list(f["step"]).index(10000)
    x, v = sim.positions, sim.velocities
    assert x.shape == (256, 3) and x.dtype == np.float64 and v.shape == (256, 3)
    assert np.array_equal(x, f["position"][k])
    assert np.array_equal(v, f["velocity"][k])
    assert sim.time == f["time"][k]
    assert sim.lees_edwards_offset == f["offset"][k]
    assert np.array_equal(np.diag(f["box_edges"][k]), [sim.box] * 3)
    x[:] = 0  # a copy: the engine is untouched
    assert np.array_equal(sim.positions, f["position"][k])
    # in the sheared stage: peculiar velocities remove a y
    sim.run(collisions=20000)
    f2 = frames(small_cli_run)
    k = list(f2["step"]).index(30000)
    assert np.array_equal(sim.positions, f2["position"][k])
    a = sim.shear_rate
    assert a > 0
    V = sim.peculiar_velocities
    assert np.array_equal(V[:, 0], f2["velocity"][k][:, 0] - a * f2["position"][k][:, 1])
    assert np.array_equal(V[:, 1:], f2["velocity"][k][:, 1:])
    sim.close()


def test_observables(small_toml, small_cli_run):
    sim = granshear.Simulation.from_toml(small_toml)
    sim.run(collisions=25000)
    sim.observe()  # start the window
    sim.run(collisions=5000)  # at 30000: a sample of timeseries.csv
    o = sim.observe()
    ts = granshear.RunDir(small_cli_run).timeseries
    row = list(ts["collisions"]).index(30000)
    v = o["values"]
    for name in ("T", "T_local", "Txx", "Txy", "shear_rate", "alpha", "mode_ux_amp",
                 "Pxy", "Z", "collision_rate"):
        # the same window (the previous sample was at 25000) gives the CLI's values
        assert v[name] == pytest.approx(ts[name][row], rel=1e-12, abs=1e-15), name
    assert sim.temperature() == pytest.approx(v["T"], rel=1e-12)
    P = sim.pressure_tensors()  # empty window right after observe(): NaN
    assert np.isnan(P["total"]).all()
    sim.run(collisions=2000)
    P = sim.pressure_tensors()
    assert P["total"].shape == (3, 3) and np.isfinite(P["total"]).all()
    assert np.allclose(P["total"], P["total"].T)
    assert P["total"][0, 1] < 0  # shear stress opposes the shear
    assert np.allclose(sim.kinetic_pressure_tensor(), sim.kinetic_pressure_tensor().T)
    m = sim.fourier_modes()
    assert sorted(m) == [1, 2, 3] and m[1]["k"] == pytest.approx(2 * np.pi / sim.box)
    prof = sim.profiles("z")
    assert len(prof["T"]) == 8 and prof["count"].sum() == 256
    with pytest.raises(ValueError, match="axis"):
        sim.profiles("q")
    sim.close()


def test_interrupt_then_continue_equals_uninterrupted(tmp_path):
    """SIGINT from a timer thread while run() holds no GIL: KeyboardInterrupt at an event
    boundary; continuing gives exactly the uninterrupted run."""
    text = SMALL.replace("collisions = 30000", "collisions = 3000000").replace(
        "every_collisions = 5000", "every_collisions = 50000", 1)
    cfg = tmp_path / "long.toml"
    cfg.write_text(text)
    cli("run", cfg, "--out", tmp_path / "ref", "--quiet")
    sim = granshear.Simulation.from_toml(cfg, out=tmp_path / "py")
    sim.run_stage()
    timer = threading.Timer(0.3, signal.raise_signal, (signal.SIGINT,))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    timer.join()
    c = sim.collisions
    assert 20000 < c < 3020000  # stopped in the middle of the long stage
    st = granshear.RunDir(tmp_path / "py").status
    assert st["state"] == "interrupted"
    sim.positions  # the state is consistent and can be looked at
    assert sim.run() == "finished"
    sim.close()
    assert_same_run(tmp_path / "py", tmp_path / "ref")


def test_changed_shear_rate_equals_two_stage_run(tmp_path):
    """set(shear_rate=..., alpha=...) mid-stage continues like a two-stage TOML run changed at the
    same collision."""
    two = SMALL.replace('shear_rate = "energy-balance"', "shear_rate = 0.3")
    cfg = tmp_path / "two.toml"
    cfg.write_text(two)
    cli("run", cfg, "--out", tmp_path / "ref", "--quiet")
    one = tomllib.loads(SMALL)
    one["stage"] = [{"name": "all", "alpha": 1.0, "collisions": 50000}]
    sim = granshear.Simulation(one)
    sim.run(collisions=20000)
    sim.set(alpha=0.8, shear_rate=0.3)
    assert sim.alpha == 0.8 and sim.shear_rate == 0.3
    sim.run()
    f = frames(tmp_path / "ref")
    assert f["step"][-1] == 50000
    assert np.array_equal(sim.positions, f["position"][-1])
    assert np.array_equal(sim.velocities, f["velocity"][-1])
    # and the TC time (a different rule): runs, is recorded
    sim2 = granshear.Simulation(one)
    sim2.run(collisions=1000)
    sim2.tc = 1e-3
    sim2.run(collisions=1000)
    assert sim2.tc == 1e-3 and sim2.collisions == 2000
    with pytest.raises(ValueError, match=r"alpha = 1.5 is out of range: must be in \(0, 1\]"):
        sim2.set(alpha=1.5)
    with pytest.raises(ValueError, match="shear_rate"):
        sim2.shear_rate = "fast"
    sim.close()
    sim2.close()


def test_checkpoint_python_to_cli_and_back(small_toml, small_cli_run, tmp_path):
    # Python -> CLI: save mid-stage, `granshear run --resume` finishes it
    sim = granshear.Simulation.from_toml(small_toml)
    sim.run(collisions=26789)
    saved = sim.save(tmp_path / "saved")
    sim.close()
    cli("run", "--resume", saved, "--quiet")
    assert_same_run(saved, small_cli_run)
    # CLI -> Python: a CLI run stopped (as if signalled) at 13000, continued by Simulation.load
    cli("run", small_toml, "--out", tmp_path / "stopped", "--quiet", "--stop-at-collisions",
        "13000", check=False)
    sim = granshear.Simulation.load(tmp_path / "stopped")
    assert sim.collisions == 13000
    assert sim.run() == "finished"
    sim.close()
    assert_same_run(tmp_path / "stopped", small_cli_run)


def test_changed_alpha_survives_checkpoint(small_toml, tmp_path):
    """A change is in the checkpoint: the CLI's resume continues with it."""
    a = granshear.Simulation.from_toml(small_toml, out=tmp_path / "a")
    a.run(collisions=22000)
    a.set(alpha=0.6)
    a.save()
    b = granshear.Simulation.from_toml(small_toml, out=tmp_path / "b")
    b.run(collisions=22000)
    b.set(alpha=0.6)
    b.run()
    xb = b.positions
    a.close()
    b.close()
    cli("run", "--resume", tmp_path / "a", "--quiet")
    assert np.array_equal(frames(tmp_path / "a")["position"][-1], xb)


def cli_message(tmp_path, text):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    r = cli("run", cfg, "--out", tmp_path / "never", "--quiet", check=False)
    assert r.returncode == 2, r.stderr
    assert not (tmp_path / "never").exists()
    return cfg, r.stderr.strip()


BAD = [
    SMALL.replace("N = 256", 'N = "abc"'),
    SMALL.replace("alpha = 0.8", "alpha = 1.3"),
    SMALL.replace("seed = 7", "seed = 7\nNn = 3"),
    SMALL.replace("N = 256", "N = 1000"),
    SMALL.replace("density = 0.25", "density = 0.25\nbox = 10"),
    SMALL.replace("collisions = 30000", "collisions = 30000\ntime = 3"),
    SMALL.replace("profile_bins = 8", "profile_bins = 0"),
    SMALL.replace("[output]", "[outptu]"),
]


@pytest.mark.parametrize("text", BAD)
def test_errors_are_the_cli_messages(tmp_path, text):
    cfg, msg = cli_message(tmp_path, text)
    with pytest.raises(ValueError) as e:
        granshear.Simulation.from_toml(cfg)
    assert str(e.value) == msg
    # from a dict: the same message without the file position "(at bad.toml:L:C)"
    with pytest.raises(ValueError) as e:
        granshear.Simulation(tomllib.loads(text))
    assert str(e.value) == re.sub(r" \(at [^)]*\)", "", msg)


def test_setup_errors_are_the_cli_messages(small_toml, small_cli_run, tmp_path):
    r = cli("run", small_toml, "--out", small_cli_run, "--quiet", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        granshear.Simulation.from_toml(small_toml, out=small_cli_run)
    assert str(e.value) == r.stderr.strip()
    r = cli("run", "--resume", tmp_path / "nothing", "--quiet", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        granshear.Simulation.load(tmp_path / "nothing")
    assert str(e.value) == r.stderr.strip()
    with pytest.raises(ValueError, match="collisions = -1"):
        granshear.Simulation.from_toml(small_toml).run(collisions=-1)


def test_rundir_reads_every_output(small_cli_run):
    rd = granshear.RunDir(small_cli_run)
    ts = rd.timeseries
    # every 5000 collisions, and both ends of each stage (20000 twice: melt's end, shear's start)
    assert list(ts["collisions"]) == sorted(list(range(0, 50001, 5000)) + [20000])
    assert rd.config["system"]["N"] == 256
    assert rd.summary and rd.status["state"] == "finished"
    assert rd.stage_names == ["melt", "shear"]
    s = rd.snapshot(-1)
    f = rd.frames()
    assert s.pos.shape == (256, 3) and f["position"].shape[1:] == (256, 3)
    np.testing.assert_allclose(s.pos, f["position"][-1], atol=1e-9)
    step, t, T = rd.observable("T")
    assert np.array_equal(T, ts["T"])
    assert rd.profile(50000, "z")["T"].shape == (8,)


def test_gil_released_while_running(small_toml):
    """Another Python thread runs while the engine does."""
    sim = granshear.Simulation.from_toml(small_toml)
    sim.collisions  # set-up done
    ticks, done = [], threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=count)
    t.start()
    t0 = len(ticks)
    sim.run()  # 50000 collisions: tens of milliseconds at least
    during = len(ticks) - t0
    done.set()
    t.join()
    sim.close()
    assert during >= 3  # with the GIL held the other thread could not have ticked


def test_limit_at_a_stage_end_ends_the_stage(small_toml):
    sim = granshear.Simulation.from_toml(small_toml)
    assert sim.run(collisions=20000) == "limit"
    assert sim.stage == 1  # melt ended (its end-of-stage outputs written), shear begun
    assert sim.run(collisions=30000) == "finished" and sim.finished
    assert sim.run(collisions=10) == "finished" and sim.collisions == 50000
    with pytest.raises(RuntimeError, match="no stage left"):
        sim.set(alpha=0.5)
    sim.close()
