"""The khepera board's host link (firmware/board_khepera.c over hostlink.c), run off the robot.

A test double of the BIOS (tests/khepera_link/bios_stub.c) gives the serial line's bytes 48 per
period, as 9600 baud does in 50 ms, so lines arrive split across periods; the board must hand the
program exactly the commands the SIL board would, report what it drops, and stop on Q.  Built for
this machine and, where the cross tools are, for the CPU32 under qemu (32-bit long, big-endian).
"""

from __future__ import annotations

import csv
import os
import subprocess
import threading
import time
from pathlib import Path

import pytest

from fuzzyc import deploy, deploy_build as db, load
from fuzzyc.cli import main
from fuzzyc.khepera.tether import tether

REPO = Path(__file__).resolve().parents[1]
STUB = REPO / "tests" / "khepera_link" / "bios_stub.c"
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]

HOST_STREAM = (
    "P 1 2 3000000000\n"                       # a heading past half a turn wraps, as a binary angle
    "C 4 5 6 7\r\n"
    "W 3 -1 -2 3 4 32752 -32752\n"
    "\n"
    "M 9\n"
    "W 2 1 2 3\n"                               # a path one value short
    "Z 1\n"                                     # not a command
    "X " + " ".join(str(v) for v in range(1, 21)) + "\n"
    "W " + "1 " * 200 + "\n"                    # longer than a line may be
    "D -5 6\n"
    "P 1 2 99999999999\n"                       # beyond 32 bits
    "Q\n"
    "M 1\n"                                     # after Q: never read
)
JUNK = "S00F0000fuzzyc\nP 9 9 9\n"              # what the S-record download leaves behind


def _build(target: str, directory: Path) -> list[str]:
    fw = deploy.render(load(REPO / "rules" / "navigation.fuzzy"), "navigation", "navigation", "khepera")
    deploy.write(fw, directory)
    sources = [str(directory / s) for s in fw.board_sources] + [str(STUB)]
    include = ["-I", str(directory), "-I", str(directory / "bios")]
    binary = directory / f"link.{target}"
    if target == "host":
        subprocess.run(["cc", *STRICT, *include, "-o", str(binary), *sources], check=True)
        return [str(binary)]
    subprocess.run([db.GCC68, *STRICT, "-mcpu=cpu32", "-static", *include, "-o", str(binary), *sources], check=True)
    return [db.QEMU, "-cpu", "m68020", str(binary)]


@pytest.fixture(scope="module")
def host_link(tmp_path_factory) -> list[str]:
    return _build("host", tmp_path_factory.mktemp("link_host"))


@pytest.fixture(scope="module", params=["host", "cpu32"])
def run(request, tmp_path_factory, host_link):
    if request.param == "cpu32" and not db.available("cpu32"):
        pytest.skip("needs m68k-linux-gnu-gcc and qemu-m68k")
    command = host_link if request.param == "host" else _build("cpu32", tmp_path_factory.mktemp("link_cpu32"))
    done = subprocess.run(command, input=HOST_STREAM, capture_output=True, text=True, timeout=60,
                          env={"PATH": os.environ.get("PATH", ""), "KHEPERA_STUB_JUNK": JUNK})
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines(), done.stderr.splitlines()


def test_the_board_says_it_listens_after_draining_the_download(run):
    sent, program = run
    assert sent[0] == "E 14 0 0 0"
    assert not any(line.startswith("cmd 1 0 9 9 9") for line in program)


def test_every_command_reaches_the_program_whole_and_in_order(run):
    _, program = run
    commands = [line for line in program if line.startswith("cmd ")]
    assert commands == [
        "cmd 1 0 1 2 -1294967296",
        "cmd 3 0 4 5 6 7",
        "cmd 2 3 -1 -2 3 4 32752 -32752",
        "cmd 4 0 9",
        "cmd 6 0 " + " ".join(str(v) for v in range(1, 21)),
        "cmd 5 0 -5 6",
    ]


def test_lines_it_cannot_take_are_dropped_and_reported(run):
    sent, _ = run
    dropped = [line for line in sent if line.startswith("E 15 ")]
    assert dropped == [f"E 15 {status} {ord(letter)} 0" for status, letter in
                       ((-3, "W"), (1, "Z"), (-5, "W"), (-1, "P"))]


def test_events_are_the_sil_boards_lines(run):
    sent, _ = run
    assert "E 2 9 -9 4000000000" in sent and "E 7 -7 8 -9" in sent
    assert sent[sent.index("E 2 1 2 3000000000") + 1] == "I 0 12 300 900 1023 40 0 7"   # its first path's Replan


def test_q_stops_the_program_with_the_motors_off(run):
    _, program = run
    assert program[-2:] == ["speeds 0 0", program[-1]] and program[-1].startswith("stopped after ")
    assert "cmd 4 0 1" not in program


# ------------------------------------------------------------------ fuzzyc tether, the host on the PC


def _tether_against_the_board(host_link, scenario: str, log=None) -> tuple[int, list[str], list[str]]:
    """tether on one end of a pty, the board (with the stub's program) on the other, started once
    the port is open: (tether's exit code, what it said, what the program wrote)."""
    master, slave = os.openpty()
    port = os.ttyname(slave)
    said: list[str] = []
    result: list[int] = []
    thread = threading.Thread(target=lambda: result.append(
        tether(REPO / "scenarios" / scenario, port, seconds=60, ready_seconds=60, log_path=log, say=said.append)))
    thread.start()
    try:
        deadline = time.monotonic() + 60
        while not said and time.monotonic() < deadline:     # the port is open: start the robot
            time.sleep(0.05)
        os.set_blocking(master, False)
        robot = subprocess.Popen(host_link, stdin=master, stdout=master, stderr=subprocess.PIPE, text=True,
                                 env={"PATH": os.environ.get("PATH", "")})
        thread.join(timeout=60)
        _, program = robot.communicate(timeout=30)
    finally:
        os.close(master)
        os.close(slave)
    return result[0] if result else None, said, program.splitlines()


def test_tether_hosts_the_navigation_program_until_it_reports_the_goal(host_link, tmp_path):
    """The start lines go out on the ready line, a Replan is answered with a path, the goal ends
    the run with Q; the log has every line both ways."""
    code, said, program = _tether_against_the_board(host_link, "path_tracking.toml", tmp_path / "run.csv")
    assert code == 0, said
    commands = [line.split()[1] for line in program if line.startswith("cmd ")]
    assert commands == ["1", "3", "2", "2"]             # P, C, W, and the W that answered the Replan
    assert program[-2] == "speeds 0 0"                  # Q: the board stopped the motors
    assert any("Replan" in line for line in said) and "replans 1" in said[-1]
    rows = list(csv.reader((tmp_path / "run.csv").open()))
    assert [(who, line.split()[0]) for _, who, line in rows] == [
        ("robot", "E"), ("host", "P"), ("host", "C"), ("host", "W"), ("robot", "E"), ("robot", "I"), ("host", "W"),
        ("robot", "E"), ("host", "Q")]
    assert [float(t) for t, _, _ in rows] == sorted(float(t) for t, _, _ in rows)


def test_tether_hosts_the_exploration_program_until_it_is_done(host_link):
    code, said, program = _tether_against_the_board(host_link, "exploration.toml")
    assert code == 0, said
    assert [line.split()[1] for line in program if line.startswith("cmd ")] == ["1", "6"]     # P, X
    assert any("a side measured 66.8 mm" in line for line in said) and any("task done" in line for line in said)


def test_tether_says_when_the_robot_never_gets_ready(tmp_path, capsys):
    master, slave = os.openpty()
    try:
        code = tether(REPO / "scenarios" / "path_tracking.toml", os.ttyname(slave), ready_seconds=0.3)
    finally:
        os.close(master)
        os.close(slave)
    assert code == 1
    assert "did not say it is ready (E 14) within 0.3 s" in capsys.readouterr().err


def test_tether_says_why_it_cannot_start(capsys):
    assert main(["tether", str(REPO / "scenarios" / "path_tracking.toml"), "--port", "/nonexistent/tty"]) == 1
    assert "port /nonexistent/tty: cannot open" in capsys.readouterr().err


# ------------------------------------------------------------------ the same parser on the SIL board


@pytest.fixture(scope="module")
def sil_host(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("sil_link")
    fw = deploy.render(load(REPO / "rules" / "navigation.fuzzy"), "navigation", "navigation", "sil")
    deploy.write(fw, directory)
    return db.build_sil(fw, directory, "host")


@pytest.mark.parametrize("lines, reason", [
    # 5 + 6 + 22 + 5 + 6 + 3 words queued; the drop's 4 do not fit, nor the 3 after it
    (["P 0 0 0", "C 1 2 3 4", "X " + " ".join(["1"] * 20), "P 0 0 0", "C 1 2 3 4", "M 1", "D 0 0", "M 2"],
     "too many commands in one period: D 0 0"),
    (["P 1 2 99999999999"], "bad line: P 1 2 99999999999"),
    (["W 17 " + " ".join(["1"] * 34)], "bad path: W 17"),
    (["C 1 2 3"], "wrong number of values: C 1 2 3"),
    (["Z 1"], "unknown line: Z 1"),
])
def test_the_sil_board_stops_on_a_line_it_cannot_take(sil_host, lines, reason):
    done = subprocess.run([str(sil_host)], input="\n".join(lines + ["S 0 0 0 0 0 0 0 0 0 0"]) + "\n",
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 3
    assert done.stderr.startswith(f"sil board: {reason}")
