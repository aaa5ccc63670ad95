"""The Khepera simulator (fuzzyc.sim): geometry, sensors, planner, the generated controller, scenarios."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from fuzzyc.sim import geometry as g  # noqa: E402
from fuzzyc.sim import robot as kh  # noqa: E402
from fuzzyc.sim import tasks  # noqa: E402
from fuzzyc.sim.controller import Controller, load_controller  # noqa: E402
from fuzzyc.sim.engine import Batch, Noise  # noqa: E402
from fuzzyc.sim.planner import Planner  # noqa: E402
from fuzzyc.sim.scenario import Run, load_scenario  # noqa: E402
from fuzzyc.sim.world import World, obstacle_from_spec  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
SEEDS = range(10)


# ---------------------------------------------------------------------- sensors and geometry
def test_ir_response_model():
    x = np.array([0.0, 8.0, 10.0, 20.0, 35.0, 50.0, 50.1, 80.0])
    r = kh.ir_response(x)
    assert r[0] == r[1] == 1023
    assert abs(r[2] - 870) < 5 and abs(r[3] - 376) < 5 and abs(r[4] - 108) < 3 and abs(r[5] - 31) < 2
    assert r[6] == 0 and r[7] == 0
    assert np.all(np.diff(r) <= 0)
    assert np.allclose(kh.ir_distance(kh.ir_response([12.0, 30.0])), [12.0, 30.0])


@pytest.mark.parametrize("gap", [5.0, 10.0, 20.0, 35.0, 49.0, 60.0])
def test_front_sensors_read_a_wall_ahead(gap):
    wall_x = 500.0 + kh.RADIUS + gap
    world = World(1000, 1000, [obstacle_from_spec({"kind": "box", "center": [wall_x + 50, 500], "size": [100, 600]}, 0)])
    b = Batch(world, [500, 500, 0.0], 1, Noise())
    b.clearance_now[:] = 0.0
    r = b.sense()[0]
    logical = kh.logical_inputs(b.sense())[0]
    # the +-10 deg sensors' cones reach the wall at about gap (their mounting is 10 deg off axis)
    expected = kh.ir_response(gap)
    assert logical[2] == max(r[2], r[3])
    assert abs(logical[2] - expected) <= max(0.12 * expected, 2)
    assert r[6] == r[7] == 0          # the rear sensors see nothing
    assert r[0] == r[5] == 0          # nor do the side sensors


def test_left_obstacle_is_seen_on_the_left():
    world = World(1000, 1000, [obstacle_from_spec({"kind": "circle", "center": [500, 500 + kh.RADIUS + 40], "radius": 30}, 0)])
    b = Batch(world, [500, 500, 0.0], 1, Noise())
    b.clearance_now[:] = 0.0
    logical = kh.logical_inputs(b.sense())[0]
    assert logical[0] > 100 and logical[4] == 0     # SL85 sees it, SR85 does not


def test_d_and_a_signs_and_steer_back():
    sc = load_scenario(SCENARIOS / "path_tracking.toml")
    run = Run(sc, 4, seed=0, noise=False)
    task = run.task
    A, B = task.A[0].copy(), task.B[0].copy()
    u = (B - A) / np.hypot(*(B - A))
    left = np.array([-u[1], u[0]])
    heading = np.arctan2(u[1], u[0])
    poses = np.array([
        [*(A + 0.3 * (B - A) + 30 * left), heading],              # left of the path, parallel
        [*(A + 0.3 * (B - A) - 30 * left), heading],              # right of it
        [*(A + 0.3 * (B - A)), heading + np.radians(15)],          # on it, heading turned left (ccw)
        [*(A + 0.3 * (B - A)), heading - np.radians(15)],          # turned right
    ])
    run.batch.odometry[:] = poses
    d, a = task.geometry()
    assert d[0] == pytest.approx(-30, abs=0.01) and d[1] == pytest.approx(30, abs=0.01)
    assert a[2] == pytest.approx(-15, abs=0.01) and a[3] == pytest.approx(15, abs=0.01)
    out = run.controller(task.inputs(np.zeros((4, 5))))
    steer = out["Steer"]
    assert steer[0] > 0 and steer[1] < 0 and steer[2] > 0 and steer[3] < 0   # back toward the path
    assert np.all(out["left"][[0, 2]] > out["right"][[0, 2]])                 # Steer > 0 turns right


def test_kinematics_straight_and_turn():
    world = World(2000, 2000, [])
    b = Batch(world, [1000, 1000, 0.0], 1, Noise())
    for _ in range(20):
        b.step(np.array([10.0]), np.array([10.0]))     # 80 mm/s for 1 s
    assert b.pose[0, 0] == pytest.approx(1080, abs=1e-6) and b.pose[0, 1] == pytest.approx(1000)
    assert b.encoders[0, 0] == pytest.approx(80 * kh.PULSES_PER_MM, abs=1)
    b2 = Batch(world, [1000, 1000, 0.0], 1, Noise())
    for _ in range(20):
        b2.step(np.array([-5.0]), np.array([5.0]))     # turn on the spot, ccw
    assert np.hypot(*(b2.pose[0, :2] - 1000)) < 1e-6
    assert b2.pose[0, 2] == pytest.approx(2 * 40 / kh.WHEEL_BASE, rel=1e-6)
    assert np.allclose(b2.odometry, b2.pose, atol=0.05)


def test_collision_stops_the_robot():
    world = World(1000, 1000, [obstacle_from_spec({"kind": "box", "center": [600, 500], "size": [40, 400]}, 0)])
    b = Batch(world, [500, 500, 0.0], 1, Noise())
    for _ in range(40):
        b.step(np.array([10.0]), np.array([10.0]))
    assert b.collisions[0] == 1
    assert b.pose[0, 0] <= 580 - kh.RADIUS + 1e-9
    assert b.min_clearance[0] == 0.0


def test_planner_avoids_known_obstacles():
    block = obstacle_from_spec({"kind": "box", "center": [500, 500], "size": [200, 400]}, 0)
    pillar = obstacle_from_spec({"kind": "circle", "center": [800, 300], "radius": 60}, 1)
    planner = Planner(1000, 1000, [block, pillar], kh.RADIUS + 20)
    path = planner.plan([100, 500], [900, 500])
    assert path is not None and len(path) > 2
    pts = np.array(path)
    # sample the path densely: every point keeps the robot radius + margin clear of both obstacles
    samples = np.concatenate([np.linspace(p, q, 200) for p, q in zip(pts[:-1], pts[1:])])
    world = World(1000, 1000, [block, pillar])
    clear = world.clearance(samples[None], np.zeros((1, 0, 2)), np.zeros((1, 0), bool))[0]
    assert clear.min() >= kh.RADIUS + 20 - 1e-6
    assert np.sum(np.hypot(*np.diff(pts, axis=0).T)) > 800
    # an unknown obstacle is not given to the planner: the straight line stays
    assert Planner(1000, 1000, [], kh.RADIUS + 20).plan([100, 500], [900, 500]) == [pytest.approx([100, 500]),
                                                                                    pytest.approx([900, 500])]


# ---------------------------------------------------------------------- the generated controller
def test_simulator_runs_the_generated_module(monkeypatch):
    from fuzzyc import reference

    def forbidden(*args, **kwargs):
        raise AssertionError("the simulator must not call the reference engine")

    monkeypatch.setattr(reference.ReferenceEngine, "evaluate", forbidden)
    monkeypatch.setattr(reference.ReferenceEngine, "__init__", forbidden)
    sc = load_scenario(SCENARIOS / "avoid_obstacle.toml")
    module = load_controller(sc.controller_file, "navigation")
    from fuzzyc.sim.controller import generated_text
    assert module.__name__ == "navigation" and "eval_raw" in generated_text(sc.controller_file, "navigation")
    calls = []
    original = module.eval_raw

    def counting(x):
        calls.append(np.asarray(x).shape)
        return original(x)

    module.eval_raw = counting
    run = Run(sc, 1, seed=0, controller=module)
    run.run()
    assert len(calls) == run.steps > 0
    assert all(shape == (7,) for shape in calls)
    run4 = Run(sc, 4, seed=0, controller=module)
    calls.clear()
    run4.step()
    assert calls == [(4, 7)]                      # a batch of robots takes one batch call


def test_controller_text_is_the_compile_output(tmp_path):
    from fuzzyc.cli import main
    from fuzzyc.sim.controller import generated_text

    assert main(["compile", str(ROOT / "rules" / "navigation.fuzzy"), "--target", "python", "-o", str(tmp_path)]) == 0
    assert (tmp_path / "navigation.py").read_text() == generated_text(ROOT / "rules" / "navigation.fuzzy", "navigation")


def test_controller_wrapper_converts_units():
    module = load_controller(ROOT / "rules" / "navigation.fuzzy", "navigation")
    ctrl = Controller(module)
    ins = {"d": np.array([-25.0]), "a": np.array([0.0]), **{n: np.array([0.0]) for n in kh.LOGICAL}}
    out = ctrl(ins)
    direct = module.evaluate(**{k: float(v[0]) for k, v in ins.items()})
    for name in ctrl.outputs:
        assert out[name][0] == pytest.approx(direct[name], abs=1e-9)


# ---------------------------------------------------------------------- scenarios
@pytest.mark.parametrize("name", ["path_tracking", "avoid_obstacle", "avoid_box", "integrated", "dead_end",
                                  "dead_end_gaps"])
def test_navigation_scenarios_meet_their_task(name):
    sc = load_scenario(SCENARIOS / f"{name}.toml")
    assert sc.noise.ir_sigma > 0 and sc.noise.slip_sigma > 0
    failures = []
    for seed in SEEDS:
        m = Run(sc, 1, seed=seed, record=False).run()[0]
        if not m["task_met"] or m["collisions"]:
            failures.append((seed, m))
    assert not failures


def test_without_the_stall_replan_dead_end_stands_at_the_mouth(monkeypatch):
    """The paper's LCA base has no rule for the situation at the mouth of a pocket: the robot stops
    (K = 1, Speed = 0), the stall is reported, and Replan never rises.  What gets it round
    (dead_end meets its task above) is the main program's stall replan (tasks.STALL_REPLAN):
    out of reach, the robot stands at the mouth, with no replan.  (avoid_box and dead_end were
    the known failures until the guard and the stall replan.)"""
    sc = load_scenario(SCENARIOS / "dead_end.toml")
    sc = dataclasses.replace(sc, task=dict(sc.task, time_limit=10))
    now = Run(sc, 1, seed=0, record=False).run()[0]
    assert now["stall_replans"] == now["replans"] == 1 and now["collisions"] == 0
    monkeypatch.setattr(tasks, "STALL_REPLAN", 10 ** 9)
    m = Run(sc, 1, seed=0, record=False).run()[0]
    assert not m["goal_reached"] and m["collisions"] == 0
    assert m["uncovered_stalls"] == ["VL LOW VL LOW VL"]
    assert m["replans"] == 0 and m["max_replan"] <= 0.5


def test_the_stall_replan_is_the_same_in_the_batch_and_the_one_robot_path():
    """tasks.Navigation counts the periods stood with every output at its default twice, in
    _control_one and in the batch control: fed the same outputs, the two count the same and raise
    the stall replan in the same period, STALL_REPLAN periods into a run of defaults, and neither
    counts while the robot turns toward a path or the guard turns it."""
    sc = load_scenario(SCENARIOS / "dead_end.toml")
    one = Run(sc, 1, seed=0, record=False).task
    batch = Run(sc, 1, seed=0, record=False).task
    batch.b.one = False                 # the same task through its batch path
    idle = {"K": np.array([1.0]), "Speed": np.array([0.0]), "Steer": np.array([0.0]),
            "Replan": np.array([0.0]), "left": np.array([0.0]), "right": np.array([0.0])}
    moving = {**idle, "Speed": np.array([1.0]), "K": np.array([0.5])}
    free = {n: np.array([30.0]) for n in kh.LOGICAL}
    near = {**free, "SLR0": np.array([1000.0])}          # the guard's level
    n = tasks.STALL_REPLAN
    periods = [(idle, free)] * 5 + [(moving, free)] + [(idle, near)] * 3 + [(idle, free)] * (2 * n + 3)
    raised = []
    for out, readings in periods:
        for task in (one, batch):
            task.last_inputs = {"d": np.array([0.0]), "a": np.array([0.0]), **readings}
            task.control(out)
            task.turning[0] = False       # (the turn toward the new path is not under test)
        assert one.stand_run[0] == batch.stand_run[0] and one.replan_count[0] == batch.replan_count[0]
        raised.append(int(one.stood[0]))
    # the guard turns in periods 6-8 (not counted) and releases in period 9: n in a row from there
    assert raised.index(1) == 8 + n and raised[-1] == 2 and one.stood[0] == one.replan_count[0] == 2


def test_the_navigation_guard_is_the_same_in_the_batch_and_the_one_robot_path():
    """tasks.Navigation's guard (a front sensor at GUARD_LEVEL or more turns the robot on the
    spot until the three read below GUARD_RELEASE) exists twice, in _control_one and in the batch
    control: fed the same readings and outputs, the two give the same wheels and the same turn."""
    sc = load_scenario(SCENARIOS / "avoid_box.toml")
    one = Run(sc, 1, seed=0, record=False).task
    batch = Run(sc, 1, seed=0, record=False).task
    batch.b.one = False                 # the same task through its batch path
    rng = np.random.default_rng(3)
    levels = np.concatenate([np.linspace(0, 1023, 25), np.linspace(1023, 0, 25)] * 3)
    out = {"K": np.array([1.0]), "Speed": np.array([1.0]), "Steer": np.array([30.0]),
           "Replan": np.array([0.0]), "left": np.array([1.2]), "right": np.array([0.4])}
    turns = []
    for k, level in enumerate(levels):
        x = rng.integers(0, 400, 5).astype(float)
        x[1 + k % 3] = level            # SL45, SLR0 or SR45 sweeps up and down
        ins = {"d": np.array([0.0]), "a": np.array([20.0]), **{n: np.array([v]) for n, v in zip(kh.LOGICAL, x)}}
        one.last_inputs = batch.last_inputs = ins
        assert [float(w[0]) for w in one.control(out)] == [float(w[0]) for w in batch.control(out)]
        assert one.guard[0] == batch.guard[0]
        turns.append(float(one.guard[0]))
    assert {-1.0, 0.0, 1.0} <= set(turns)


def test_replan_rises_inside_a_narrow_pocket():
    """Appendix C's nine "dead end" rows (Replan HIGH) need both side sensors at HIGH or VH and the
    45-deg ones about VH: the robot inside a pocket at most about 90 mm wide.  There the generated
    controller does raise Replan; the robot cannot drive in (test above, docs/simulation.md)."""
    w, back = 70.0, 550.0                 # inner width, inner face of the pocket's back wall
    world = World(1000, 600, [obstacle_from_spec(o, k) for k, o in enumerate([
        {"kind": "box", "center": [back + 10, 300], "size": [20, w + 40]},
        {"kind": "box", "center": [back - 75, 300 + w / 2 + 10], "size": [170, 20]},
        {"kind": "box", "center": [back - 75, 300 - w / 2 - 10], "size": [170, 20]}])])
    poses = np.array([[back - kh.RADIUS - gap, 300 + dy, 0.0] for gap in (3, 8, 20, 30) for dy in (0, 4)])
    b = Batch(world, poses[0], len(poses), Noise())
    b.pose[:] = poses
    b.clearance_now[:] = 0.0
    logical = kh.logical_inputs(b.sense())
    ins = {n: logical[:, k].astype(float) for k, n in enumerate(kh.LOGICAL)}
    ins.update(d=np.zeros(len(poses)), a=np.zeros(len(poses)))
    out = Controller(load_controller(ROOT / "rules" / "navigation.fuzzy", "navigation"))(ins)
    assert (logical[:, [0, 4]] >= 380).all()          # both side sensors HIGH or more
    assert (out["Replan"] > 0.5).all() and (out["K"] > 0.85).all()


def _exploration(seed):
    sc = load_scenario(SCENARIOS / "exploration.toml")
    return Run(sc, 1, seed=seed, record=False).run()[0]


@pytest.fixture(scope="module")
def exploration_runs():
    return {seed: _exploration(seed) for seed in SEEDS}


def _cycles(m):
    return [(e["event"], e.get("object")) for e in m["events"] if e["event"] in ("grasp", "drop")]


def test_exploration_repeats_find_measure_grasp_carry_drop(exploration_runs):
    """Issue 4, scenario 4: find, follow and measure, grasp, carry, drop on command, repeat: at
    least min_grasps (2) full cycles, each a different object (never the one just put down), and no
    collision in any of them."""
    sc = load_scenario(SCENARIOS / "exploration.toml")
    assert sc.task["min_grasps"] >= 2 and sc.noise.ir_sigma > 0 and sc.noise.slip_sigma > 0
    for seed, m in exploration_runs.items():
        cycles = _cycles(m)
        grasped = [o for e, o in cycles if e == "grasp"]
        assert len(grasped) >= 2 and m["drops"] >= 2, (seed, m["events"])
        assert [e for e, _ in cycles[:4]] == ["grasp", "drop", "grasp", "drop"], (seed, cycles)
        assert all(cycles[k][1] == cycles[k + 1][1] for k in range(0, 4, 2)), cycles    # drops what it took
        assert len(set(grasped)) == len(grasped), (seed, grasped)
        assert m["collisions"] == 0, seed


def test_exploration_measures_sides_within_10_percent(exploration_runs):
    for seed, m in exploration_runs.items():
        grasped = {o for e, o in _cycles(m) if e == "grasp"}
        assert {s["object"] for s in m["sides"] if s["decision"] == "grasp"} == grasped, seed
        assert m["sides"] and all(s["true_mm"] for s in m["sides"])
        assert m["max_side_error"] <= 0.10, (seed, m["sides"])


def test_exploration_decides_by_the_measured_size(exploration_runs):
    """Objects with a side longer than max_side are measured and left (too big), the others taken;
    the big one is met and rejected in some of the runs, its deciding side measured within 10%."""
    sc = load_scenario(SCENARIOS / "exploration.toml")
    limit = sc.task["max_side"]
    big = {o.name for o in sc.world.movable if max(o.sides()) > limit}
    assert big and len(big) < len(sc.world.movable)
    rejected = []
    for seed, m in exploration_runs.items():
        for e in m["events"]:
            if e["event"] == "grasp":
                assert e["object"] not in big, (seed, e)
            if e["event"] == "reject" and e["object"] is not None:
                assert e["object"] in big, (seed, e)
        rejected += [s for s in m["sides"] if s["decision"] == "reject"]
    assert rejected
    assert all(s["object"] in big and s["measured_mm"] > limit for s in rejected)
    assert all(abs(s["measured_mm"] - s["true_mm"]) <= 0.10 * s["true_mm"] for s in rejected)


def test_exploration_meets_its_task_for_every_seed(exploration_runs):
    failures = {seed: (m["grasps"], m["drops"], m["collisions"], m["max_side_error"])
                for seed, m in exploration_runs.items() if not m["task_met"]}
    assert not failures


@pytest.mark.parametrize("name, seconds", [("exploration", 150), ("integrated", 60)])
def test_one_robot_paths_match_the_batch_paths(name, seconds):
    """One robot takes scalar code paths (sensors, physics, task logic) for speed; they must give
    the very numbers of the vectorised batch paths."""
    def run(one):
        sc = load_scenario(SCENARIOS / f"{name}.toml")
        sc.task["time_limit"] = seconds
        r = Run(sc, 1, seed=3)
        r.batch.one = one
        metrics = r.run()[0]
        return np.array(r.trajectory), metrics

    (fast, m_fast), (batch, m_batch) = run(True), run(False)
    assert len(fast) > 100 and np.array_equal(fast, batch)
    assert m_fast == m_batch


def test_a_dropped_object_is_seen_at_once():
    """The world changes outside the physics when an object is put down: the robot's clearance is
    recomputed, so the sensors read the object in the very next period (they used to skip the ray
    cast on the stale clearance, and the robot drove blind into what it had just dropped)."""
    sc = load_scenario(SCENARIOS / "exploration.toml")
    run = Run(sc, 1, seed=0, noise=False)
    task, b = run.task, run.batch
    b.active[0, 0] = False                  # as if grasped
    task.carrying[0] = 0
    from fuzzyc.sim.tasks import CARRY
    task.state[0] = CARRY
    b.pose[0] = [500.0, 800.0, 0.0]      # room ahead for the object (drop_room from the others)
    b.refresh_clearance()
    assert b.clearance_now[0] > 100
    assert task._drop(0)
    assert b.clearance_now[0] < 30
    assert kh.logical_inputs(b.sense())[0, 2] > 200


# ---------------------------------------------------------------------- commands
def test_simulate_and_plot_commands(tmp_path, capsys):
    from fuzzyc.sim.commands import plot_surface, simulate

    png = tmp_path / "pt.png"
    assert simulate(SCENARIOS / "path_tracking.toml", seed=1, plot=png, as_json=True, progress=False) == 0
    assert png.stat().st_size > 10_000
    assert '"goal_reached": true' in capsys.readouterr().out
    short = tmp_path / "short.toml"     # dead_end, too short to get round: not met, exit code 1
    text = (SCENARIOS / "dead_end.toml").read_text().replace("time_limit = 60", "time_limit = 5")
    short.write_text(text.replace('"../rules/navigation.fuzzy"', repr(str(ROOT / "rules" / "navigation.fuzzy"))))
    assert simulate(short, seed=0, progress=False) == 1
    surf = tmp_path / "surface.png"
    assert plot_surface(ROOT / "rules" / "contour_tracking.fuzzy", "contour_tracking", "SL85", "SR85", "Steer",
                        {"SL45": 0, "SLR0": 0, "SR45": 0}, surf) == 0
    assert surf.stat().st_size > 10_000
    assert plot_surface(ROOT / "rules" / "contour_tracking.fuzzy", "contour_tracking", "SL85", "nope", "Steer",
                        {}, surf) == 1


def test_replan_marks_the_dead_end_and_plans_round_it():
    sc = load_scenario(SCENARIOS / "integrated.toml")
    run = Run(sc, 1, seed=0, noise=False)
    task = run.task
    for _ in range(60):                 # drive a little way along the first segment
        run.step()
    before = [p.copy() for p in task.paths[0]]
    ctrl = run.controller

    def replan_high(inputs):
        out = ctrl.__class__.__call__(ctrl, inputs)
        out["Replan"] = np.ones_like(out["Replan"])
        return out

    run.controller = replan_high
    for _ in range(task.replan_steps):
        run.step()
    assert task.replan_count[0] == 1
    mark = task.planners[0].polygons[-1]
    after = np.array(task.paths[0])
    assert not np.allclose(after[1], before[1]) or len(after) != len(before)
    planner = task.planners[0]
    # standing within the mark's margin, the robot first retreats straight back, out of it
    first = 1 if planner.blocked_by(after[0]) else 0
    assert not planner.blocked_by(after[first])
    assert planner.free(after[first], after[first + 1])
    assert g.point_in_convex(mark.mean(0), mark)


def test_ray_casts_against_segments_and_circles():
    """The one ray cast: exact distances, +inf for a miss, 0 from inside a circle, and the same
    numbers whether the shapes are taken all at once or one at a time (CHUNK)."""
    ox, oy = np.array([0.0, 0.0, 0.0, 5.0]), np.array([0.0, 0.0, 0.0, 0.0])
    dx, dy = np.array([1.0, 0.0, -1.0, 1.0]), np.array([0.0, 1.0, 0.0, 0.0])
    # a vertical segment x = 10, y in [-5, 5], and one at y = 20, x in [-1, 1]
    t = g.ray_segments(ox, oy, dx, dy, [10.0, -1.0], [-5.0, 20.0], [0.0, 2.0], [10.0, 0.0])
    assert t.tolist() == [10.0, 20.0, np.inf, 5.0]
    c = g.ray_circles(ox, oy, dx, dy, [20.0, 5.0], [0.0, 0.0], [2.0, 1.0])
    assert c.tolist() == [4.0, np.inf, np.inf, 0.0]
    rng = np.random.default_rng(0)
    rays = [rng.uniform(-50, 50, (30, 40)) for _ in range(2)]
    ang = rng.uniform(-np.pi, np.pi, (30, 40))
    seg = [rng.uniform(-60, 60, 25) for _ in range(4)]
    circ = [rng.uniform(-60, 60, 7), rng.uniform(-60, 60, 7), rng.uniform(1, 20, 7)]
    whole = (g.ray_segments(*rays, np.cos(ang), np.sin(ang), *seg), g.ray_circles(*rays, np.cos(ang), np.sin(ang), *circ))
    chunk, g.CHUNK = g.CHUNK, 1
    try:
        single = (g.ray_segments(*rays, np.cos(ang), np.sin(ang), *seg), g.ray_circles(*rays, np.cos(ang), np.sin(ang), *circ))
    finally:
        g.CHUNK = chunk
    assert np.array_equal(whole[0], single[0]) and np.array_equal(whole[1], single[1])
    assert np.isfinite(whole[0]).any() and np.isinf(whole[0]).any()
