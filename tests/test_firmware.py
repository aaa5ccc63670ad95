"""The robot's firmware: boards, the navigation program, `fuzzyc firmware`, and the SIL loop."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fuzzyc import deploy, deploy_build as db, load
from fuzzyc.cli import main
from fuzzyc.sim import sil, tasks
from fuzzyc.sim.scenario import Run, load_scenario

REPO = Path(__file__).resolve().parents[1]
NAV = REPO / "rules" / "navigation.fuzzy"
SCENARIOS = REPO / "scenarios"
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]

needs_m68k = pytest.mark.skipif(not db.available("cpu32"), reason="needs m68k-linux-gnu-gcc and qemu-m68k")


def _written(board: str, directory: Path, program: str = "navigation") -> deploy.Firmware:
    fw = deploy.render(load(NAV), "navigation", program, board)
    deploy.write(fw, directory)
    return fw


@pytest.fixture(scope="module")
def host_firmware(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("sil_host")
    return db.build_sil(_written("sil", directory), directory, "host")


@pytest.fixture(scope="module")
def cpu32_firmware(tmp_path_factory):
    if not db.available("cpu32"):
        pytest.skip("needs m68k-linux-gnu-gcc and qemu-m68k")
    directory = tmp_path_factory.mktemp("sil_cpu32")
    fw = _written("sil", directory)
    return db.build_sil(fw, directory, "cpu32"), db.counting(fw, directory)


# ------------------------------------------------------------------ boards compile strict, integers only

@pytest.mark.parametrize("board", deploy.BOARDS)
def test_boards_compile_strict_on_the_host(board, tmp_path):
    fw = _written(board, tmp_path)
    include = ["-I", str(tmp_path), "-I", str(tmp_path / "bios")]
    for source in fw.sources:
        subprocess.run(["cc", *STRICT, *include, "-c", str(tmp_path / source), "-o", str(tmp_path / "x.o")],
                       check=True, capture_output=True)


@needs_m68k
@pytest.mark.parametrize("board", deploy.BOARDS)
def test_boards_compile_strict_for_cpu32_without_float(board, tmp_path):
    fw = _written(board, tmp_path)
    objects = db.build_objects(fw, tmp_path)
    sizes = db.sizes(fw, objects)
    assert sizes.float_symbols == ()
    assert sizes.rom < db.ROM_BUDGET and sizes.ram + sizes.stack < db.RAM_BUDGET
    for obj in objects:
        undefined = subprocess.run(["m68k-linux-gnu-nm", "-u", str(obj)], capture_output=True, text=True).stdout
        assert not re.search(r"__\w*[sd]f\d?\b|\b(sin|cos|atan2|sqrt)\b", undefined), (obj.name, undefined)
    for source in fw.own_sources:      # the robot's own code decodes as CPU32 instructions only
        dump = subprocess.run(["m68k-linux-gnu-objdump", "-d", "-m", "m68k:cpu32",
                               str(tmp_path / source.replace(".c", ".o"))], capture_output=True, text=True).stdout
        assert "\t.short" not in dump, source


def test_khepera_board_says_where_each_bios_call_came_from():
    text = (REPO / "firmware" / "board_khepera.c").read_text()
    for call in ("mot_new_speed_2m", "mot_get_position", "tim_suspend_task", "tim_get_ticcount",
                 "sens_get_pointer", "install_task"):
        assert call in text.split("*/")[0], call       # named in the header comment with its source
    assert "NOT confirmed" in text
    assert "NOT K-TEAM'S HEADER" in (REPO / "firmware" / "bios" / "sys" / "kos.h").read_text()


# ------------------------------------------------------------------ fixed-point trigonometry

def test_fixmath_against_numpy(tmp_path):
    fw = _written("sil", tmp_path)
    assert "fixmath.c" in fw.files
    (tmp_path / "probe.c").write_text("""
#include <stdio.h>
#include "fixmath.h"
int main(void) {
    long a, x, y; unsigned long n;
    while (scanf("%ld %ld %ld %lu", &a, &x, &y, &n) == 4)
        printf("%ld %ld %lu %lu\\n", (long)fx_sin((uint32_t)a), (long)fx_cos((uint32_t)a),
               (unsigned long)fx_atan2((int32_t)y, (int32_t)x), (unsigned long)fx_isqrt((uint32_t)n));
    return 0;
}
""")
    binary = tmp_path / "probe"
    subprocess.run(["cc", *STRICT, "-I", str(tmp_path), "-o", str(binary), str(tmp_path / "probe.c"),
                    str(tmp_path / "fixmath.c")], check=True)
    rng = np.random.default_rng(1)
    count = 4000
    angle = rng.integers(0, 2 ** 32, count)
    x = rng.integers(-32000, 32000, count)
    y = rng.integers(-32000, 32000, count)
    n = rng.integers(0, 2 ** 31, count)
    text = "\n".join(f"{a} {xi} {yi} {ni}" for a, xi, yi, ni in zip(angle, x, y, n)) + "\n"
    out = np.array([[int(v) for v in line.split()] for line in
                    subprocess.run([str(binary)], input=text, capture_output=True, text=True,
                                   check=True).stdout.splitlines()])
    theta = angle / 2 ** 32 * 2 * np.pi
    assert np.abs(out[:, 0] - 32768 * np.sin(theta)).max() <= 1.5
    assert np.abs(out[:, 1] - 32768 * np.cos(theta)).max() <= 1.5
    got = out[:, 2] / 2 ** 32 * 2 * np.pi
    error = np.abs((got - np.arctan2(y, x) + np.pi) % (2 * np.pi) - np.pi)
    assert error.max() < 2e-5                        # radians: 0.001 deg
    assert (out[:, 3] == np.round(np.sqrt(n.astype(float)))).all()


# ------------------------------------------------------------------ the SIL loop

def _firmware_run(name: str, target: str, seed: int, binary: Path, counting=None):
    scenario = load_scenario(SCENARIOS / f"{name}.toml")
    run = sil.FirmwareRun(scenario, target, seed=seed, binary=binary, counting=counting)
    return run, run.run()


@pytest.mark.parametrize("name", ["path_tracking", "integrated", "avoid_obstacle"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sil_host_meets_the_navigation_scenarios(name, seed, host_firmware):
    run, metrics = _firmware_run(name, "host", seed, host_firmware)
    assert metrics["task_met"] and metrics["collisions"] == 0
    assert metrics["firmware"]["controller_mismatches"] == 0
    assert metrics["firmware"]["periods"] == run.steps > 100
    python = Run(run.scenario, 1, seed=seed)
    python.run()
    differences = sil.compare(run, python)
    assert differences["max_position_difference_mm"] < 10.0      # fixed point vs float, one program
    assert differences["steps"]["firmware"] == differences["steps"]["python"]


@needs_m68k
@pytest.mark.parametrize("name", ["path_tracking", "integrated"])
def test_sil_cpu32_gives_the_host_run_and_counts_instructions(name, host_firmware, cpu32_firmware):
    binary, counting = cpu32_firmware
    _, on_host = _firmware_run(name, "host", 0, host_firmware)
    _, on_cpu32 = _firmware_run(name, "cpu32", 0, binary, counting)
    assert on_cpu32["task_met"] and on_cpu32["firmware"]["controller_mismatches"] == 0
    assert 1000 < on_cpu32["firmware"]["insn_per_period_max"] < db.INSN_BUDGET
    on_host["firmware"].pop("target"), on_cpu32["firmware"].pop("target")
    on_host["firmware"].pop("insn_per_period_max"), on_cpu32["firmware"].pop("insn_per_period_max")
    assert on_host == on_cpu32                                     # one program, two instruction sets


def test_replan_raised_by_the_firmware_is_answered_by_the_host(host_firmware):
    """No paper scenario raises Replan (README); with the threshold at 0.2 the integrated scenario
    does, and the firmware's Replan events (with their readings) give the Python task's replans,
    the marks and the turns toward the new paths on the same seed.  3 s: in period 61 a subgoal
    comes within 40.0 mm to a hair, which the float task and the fixed-point program then decide
    a period apart, and the runs part from there."""
    scenario = load_scenario(SCENARIOS / "integrated.toml")
    scenario = dataclasses.replace(scenario, task=dict(scenario.task, replan_threshold=0.2, time_limit=3))
    run = sil.FirmwareRun(scenario, "host", seed=0, binary=host_firmware)
    metrics = run.run()
    python = Run(scenario, 1, seed=0)
    expected = python.run()[0]
    assert metrics["replans"] == expected["replans"] > 2
    assert metrics["firmware"]["controller_mismatches"] == 0
    assert sil.compare(run, python)["max_position_difference_mm"] < 1.0


def test_the_firmware_gets_round_the_dead_end_with_the_gap_rows():
    """scenarios/dead_end_gaps.toml (the gap rows, NOT the paper's): the firmware raises Replan
    at the mouth, sends its readings, and backs out, turns and drives round the pocket the host
    marked, as the Python task does on the same seed (seed 1 parts by about 15 mm, a decision a
    period apart, and meets it too)."""
    scenario = load_scenario(SCENARIOS / "dead_end_gaps.toml")
    run = sil.FirmwareRun(scenario, "host", seed=0)
    metrics = run.run()
    python = Run(scenario, 1, seed=0)
    expected = python.run()[0]
    assert metrics["task_met"] and metrics["collisions"] == 0 and metrics["replans"] == expected["replans"] == 1
    assert metrics["firmware"]["controller_mismatches"] == 0
    assert sil.compare(run, python)["max_position_difference_mm"] < 1.0


def test_the_firmware_guard_turns_as_the_python_task(monkeypatch):
    """scenarios/avoid_box.toml (the paper's rules): the guard (tasks.py, a front sensor at 900 or
    more turns the robot on the spot) acts for some periods and takes the robot round the box;
    the firmware's guard does it the same way, on the same seed, within a millimetre."""
    scenario = load_scenario(SCENARIOS / "avoid_box.toml")
    run = sil.FirmwareRun(scenario, "host", seed=0)
    metrics = run.run()
    turns = []
    guard_one = tasks.Navigation._guard_one
    monkeypatch.setattr(tasks.Navigation, "_guard_one", lambda self, g: turns.append(guard_one(self, g)) or turns[-1])
    python = Run(scenario, 1, seed=0)
    expected = python.run()[0]
    assert sum(1 for t in turns if t) > 5
    assert metrics["task_met"] and expected["task_met"] and metrics["collisions"] == 0
    assert metrics["firmware"]["controller_mismatches"] == 0
    assert sil.compare(run, python)["max_position_difference_mm"] < 1.0


def test_the_firmware_stall_replan_gets_round_the_dead_end(host_firmware):
    """scenarios/dead_end.toml (the paper's rules): at the pocket's mouth no rule fires; after
    tasks.STALL_REPLAN periods the firmware reports the stall replan (E 17) with its readings, the
    host marks what they see and sends a path, and the firmware backs out, turns and drives round,
    as the Python task does on the same seed, within a millimetre."""
    scenario = load_scenario(SCENARIOS / "dead_end.toml")
    run, metrics = _firmware_run("dead_end", "host", 0, host_firmware)
    python = Run(scenario, 1, seed=0)
    expected = python.run()[0]
    assert metrics["task_met"] and metrics["collisions"] == 0
    assert metrics["stall_replans"] == metrics["replans"] == expected["stall_replans"] >= 1
    assert metrics["firmware"]["controller_mismatches"] == 0
    assert sil.compare(run, python)["max_position_difference_mm"] < 1.0


def test_mismatch_counter_catches_an_altered_table(tmp_path):
    fw = _written("sil", tmp_path)
    source = tmp_path / "navigation.c"     # the controller: its wheel table, left speed at full Speed straight ahead
    text = source.read_text()
    altered = re.sub(r"(static const int16_t table_0_0\[\d+\] = \{ )((?:-?\d+, ){109})(-?\d+)",
                     lambda m: m.group(1) + m.group(2) + str(int(m.group(3)) + 7), text, count=1)
    assert altered != text
    source.write_text(altered)
    binary = db.build_sil(fw, tmp_path, "host")
    _, metrics = _firmware_run("path_tracking", "host", 0, binary)
    assert metrics["firmware"]["controller_mismatches"] > 0


BAD = {
    "crash": "*(volatile int *)0 = 1;",
    "hang": "for (;;) { }",
    "garbage": "puts(\"hello robot\"); fflush(stdout); for (;;) { if (!board_wait_period()) return; }",
}


@pytest.mark.parametrize("behaviour", sorted(BAD))
def test_bad_firmware_stops_the_run_with_a_clear_error(behaviour, tmp_path):
    program = tmp_path / f"{behaviour}.c"
    program.write_text('#include <stdio.h>\n#include "board.h"\nvoid program_run(void)\n{\n'
                       f"    board_init();\n    if (board_wait_period()) {{\n        {BAD[behaviour]}\n    }}\n}}\n")
    fw = deploy.render(load(NAV), "navigation", str(program), "sil")
    build = tmp_path / "build"
    deploy.write(fw, build)
    binary = db.build_sil(fw, build, "host")
    run = sil.FirmwareRun(load_scenario(SCENARIOS / "path_tracking.toml"), "host", seed=0, binary=binary,
                          timeout=1.0)
    with pytest.raises(sil.FirmwareFault) as fault:
        run.run()
    message = str(fault.value)
    assert "in period 0" in message and re.search(r"last sent: .*S( \d+){10}", message)
    assert {"crash": "was killed by SIGSEGV", "hang": "no answer within 1 s",
            "garbage": "answered garbage"}[behaviour] in message
    if behaviour == "garbage":
        assert "last received: hello robot" in message
    assert run.steps == 0


# ------------------------------------------------------------------ the CLI

def test_cli_firmware_builds_and_reports(tmp_path, capsys):
    out = tmp_path / "fw"
    code = main(["firmware", str(NAV), "--controller", "navigation", "--program", "navigation",
                 "--board", "sil", "-o", str(out), "--build", "host"])
    text = capsys.readouterr().out
    assert code == 0
    assert (out / "firmware.host").exists() and (out / "Makefile").exists() and (out / "program_navigation.c").exists()
    assert re.search(r"ROM  \.text \+ \.rodata +\d+ of  16384 bytes", text)
    assert "float helpers needed: none" in text
    if db.available("cpu32"):
        assert re.search(r"instructions per period .*: max \d+, mean \d+, budget 20000", text)


def test_cli_firmware_failed_build_writes_nothing(tmp_path, capsys):
    program = tmp_path / "broken.c"
    program.write_text("void program_run(void) { undeclared(); }\n")
    out = tmp_path / "fw"
    code = main(["firmware", str(NAV), "--controller", "navigation", "--program", str(program),
                 "--board", "sil", "-o", str(out), "--build", "host"])
    assert code == 2 and not out.exists()
    assert "undeclared" in capsys.readouterr().err


def test_cli_firmware_names_what_the_program_needs(tmp_path, capsys):
    code = main(["firmware", str(REPO / "rules" / "exploration.fuzzy"), "--controller", "exploration",
                 "--program", "navigation", "--board", "khepera", "-o", str(tmp_path / "x")])
    assert code == 2
    assert "the navigation program needs a controller with inputs d a" in capsys.readouterr().err


def test_cli_simulate_firmware_json(capsys):
    code = main(["simulate", str(SCENARIOS / "avoid_obstacle.toml"), "--firmware", "host", "--seed", "3",
                 "--json"])
    result = json.loads(capsys.readouterr().out)
    assert code == 0 and result["task_met"]
    assert result["firmware"]["target"] == "host" and result["firmware"]["controller_mismatches"] == 0
    assert set(result["firmware"]) == {"target", "periods", "insn_per_period_max", "controller_mismatches"}
    assert "max_position_difference_mm" in result["versus_python_task"]



def test_cli_firmware_writes_the_khepera_sources(tmp_path, capsys):
    out = tmp_path / "khepera"
    code = main(["firmware", str(NAV), "--controller", "navigation", "--program", "navigation",
                 "--board", "khepera", "-o", str(out)])
    assert code == 0
    assert (out / "bios" / "sys" / "kos.h").exists() and (out / "board_khepera.c").exists()
    assert not (out / "board_sil.c").exists()
    assert "-Ibios" in (out / "Makefile").read_text()
    assert f"wrote {out / 'program_navigation.c'}" in capsys.readouterr().out


# ------------------------------------------------------------------ the exploration program

EXPLORATION = REPO / "rules" / "exploration.fuzzy"


@pytest.fixture(scope="module")
def exploration_sil(tmp_path_factory):
    directory = tmp_path_factory.mktemp("sil_exploration")
    fw = deploy.render(load(EXPLORATION), "exploration", "exploration", "sil")
    deploy.write(fw, directory)
    return fw, directory


@pytest.fixture(scope="module")
def exploration_host(exploration_sil) -> Path:
    fw, directory = exploration_sil
    return db.build_sil(fw, directory, "host")


@needs_m68k
def test_exploration_compiles_strict_for_cpu32_without_float(exploration_sil):
    fw, directory = exploration_sil
    objects = db.build_objects(fw, directory)
    for obj in objects:
        symbols = subprocess.run(["m68k-linux-gnu-nm", "-u", str(obj)], capture_output=True, text=True).stdout
        assert not re.search(r"__(add|sub|mul|div|fix|float|extend|trunc)[sd]f", symbols), obj
    assert "fx_atan2(int32_t y" not in fw.files["fixmath.c"]       # no geometry: its table stays out
    assert "int board_grasp(void);" in fw.files["board.h"] and "void board_release(void);" in fw.files["board.h"]


def test_exploration_firmware_follows_the_python_task_step_for_step(exploration_host):
    """40 s of seed 1 (search, the first outline, its first sides): the firmware's run is the
    Python task's to the bit (the same poses), with the same sides measured."""
    from fuzzyc.sim.sil_exploration import ExplorationRun

    scenario = load_scenario(SCENARIOS / "exploration.toml")
    scenario = dataclasses.replace(scenario, task=dict(scenario.task, time_limit=40))
    run = ExplorationRun(scenario, "host", seed=1, binary=exploration_host)
    metrics = run.run()
    python = Run(scenario, 1, seed=1)
    expected = python.run()[0]
    assert metrics["firmware"]["controller_mismatches"] == 0
    assert sil.compare(run, python)["max_position_difference_mm"] == 0.0
    assert metrics["objects_found"] == expected["objects_found"] != []
    assert [e["event"] for e in metrics["events"]] == [e["event"] for e in expected["events"]]
    assert metrics["guard_turns"] == expected["guard_turns"]


def test_exploration_settings_take_the_task_clock():
    """The float clock of tasks.py (0.05 added per period) reaches 40 s at its own period count."""
    from fuzzyc.sim.sil_exploration import periods

    t, k = 0.0, 0
    while t < 40.0:
        t, k = t + 0.05, k + 1
    assert periods(40.0, 0.05, False) == k
    assert periods(1.5, 0.05, True) in (30, 31) and periods(1.5, 0.05, True) > 1.5 / 0.05 - 1


def test_cli_firmware_exploration_names_what_it_needs(tmp_path, capsys):
    code = main(["firmware", str(NAV), "--controller", "navigation", "--program", "exploration",
                 "--board", "sil", "-o", str(tmp_path / "x")])
    assert code == 2 and not (tmp_path / "x").exists()
    assert "the exploration program needs a controller with inputs SL85 SL45 SLR0 SR45 SR85 mode" in \
        capsys.readouterr().err
