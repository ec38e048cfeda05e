"""The README's table of issue 21's targets, from a saved ``benchmarks/run.py --targets`` output.

Reads the output (a file, or standard input) and prints the Markdown table: each target, its
measured value with the figures beside it (the solve and the Python around it, the process
CPU time, pinned and CasADi's VM; the sweep on the VM; the small sweep's phases; the start-up
of each command) and whether it is met, as the output's closing table says; then the load
averages the output printed. Run with ``.venv/bin/python benchmarks/run.py --targets | tee
/tmp/targets.txt`` and ``.venv/bin/python benchmarks/readme_table.py /tmp/targets.txt``.
Prints; asserts nothing but that the output holds every row it reads.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

NUMBER = r"([-\d.]+)"
AROUND = re.compile(
    rf"^(plug|regen|hybrid)\s+(generated C, unpinned|generated C, pinned|CasADi VM, unpinned)"
    rf"\s+{NUMBER}\s+{NUMBER}\s+{NUMBER}\s+{NUMBER}(?:\s+{NUMBER})?$"
)
REFERENCE = re.compile(rf"^(plug|regen|hybrid)\s+{NUMBER}\s+{NUMBER}\s+{NUMBER}x\s+{NUMBER}x$")
SWEEP = re.compile(rf"^\s+(generated C|CasADi VM)\s+{NUMBER} s \(")
STARTUP = re.compile(rf"^\s+hbrake (.+?)\s+{NUMBER} s \(all")
MET = re.compile(r"\s(yes|no)$")
TARGETS = {"plug": 10, "regen": 15, "hybrid": 30}


def _one(pattern: str, text: str) -> tuple[str, ...]:
    found = re.search(pattern, text, re.MULTILINE)
    if found is None:
        raise SystemExit(f"benchmarks/readme_table.py: no line matching {pattern!r} in the output")
    return found.groups()


def _met(text: str, row: str) -> str:
    for line in text.splitlines():
        if line.startswith(row):
            found = MET.search(line)
            if found:
                return found.group(1)
    raise SystemExit(f"benchmarks/readme_table.py: no target row {row!r} in the output")


def table(text: str) -> str:
    """The Markdown table of ``text`` (a ``run.py --targets`` output).

    Parameters
    ----------
    text : str
        The benchmark's output.

    Returns
    -------
    str
        The table and the load averages, as Markdown lines.
    """
    lines = text.splitlines()
    around = {
        (m[1], m[2]): [float(x) if x is not None else float("nan") for x in m.groups()[2:]]
        for m in map(AROUND.match, lines)
        if m
    }
    ref = {m[1]: [float(x) for x in m.groups()[1:]] for m in map(REFERENCE.match, lines) if m}
    sweeps = {m[1]: float(m[2]) for m in map(SWEEP.match, lines) if m}
    starts = {m[1].strip(): float(m[2]) for m in map(STARTUP.match, lines) if m}
    (n_sweep,) = _one(r"^sweep of (\d+) hybrid samples", text)
    speedup, start, sweep_s, close = (
        *_one(r"speedup \(serial wall / 2-worker wall\): ([\d.]+)x", text),
        *_one(r"2 workers: cluster start ([\d.]+) s, sweep ([\d.]+) s, close ([\d.]+) s", text),
    )
    (speedup1,) = _one(r"speedup \(1-worker wall / 2-worker wall[^)]*\): ([\d.]+)x", text)
    rounds, ratios = _one(r"median of (\d+) rounds: ([\d., ]+)\)", text)
    (serial,) = _one(r"^\s+serial\s+([\d.]+)", text)
    (one,) = _one(r"^\s+1 worker\s+([\d.]+)", text)
    (two,) = _one(r"^\s+2 workers\s+([\d.]+)", text)
    (per,) = _one(r"per-sample time on the workers / serial: ([\d.]+)", text)
    out = ["| target | measured | met |", "| --- | --- | --- |"]
    for s, target in TARGETS.items():
        wall, solve, rest, frame, cpu = around[(s, "generated C, unpinned")]
        pinned, vm = around[(s, "generated C, pinned")][0], around[(s, "CasADi VM, unpinned")][0]
        label = (
            f"whole `run()`, `idaklu`, generated C, unpinned: {s} ≤ {target} ms"
            if s == "plug"
            else f"{s} ≤ {target} ms"
        )
        out.append(
            f"| {label} | {wall:.1f} ms (solve {solve:.1f}, around {rest:.1f}; CPU {cpu:.1f}; pinned "
            f"{pinned:.1f}; CasADi VM {vm:.1f}; `.frame` when read {frame:.2f}) | "
            f"{_met(text, f'run {s} idaklu (C')} |"
        )
    rests = " / ".join(f"{around[(s, 'generated C, unpinned')][2]:.1f}" for s in TARGETS)
    met = all(_met(text, f"run {s} idaklu: Python") == "yes" for s in TARGETS)
    out.append(f"| the Python around the solve ≤ 5 ms a run | {rests} ms | {'yes' if met else 'no'} |")
    out.append(
        f"| {int(n_sweep):,} hybrid samples of a sweep on one core (`idaklu`, the choices at their defaults) "
        f"≤ {30 * int(n_sweep) / 1000:g} s | {sweeps['generated C']:.1f} s "
        f"(CasADi VM: {sweeps['CasADi VM']:.1f} s) "
        f"| {_met(text, 'sweep: ')} |"
    )
    refs = ", ".join(f"{s} {o:.1f} → {n:.1f} ms ({x:.2f}×, CPU {c:.2f}×)" for s, (o, n, x, c) in ref.items())
    out.append(
        f"| reference path against 70a3f97 (≥ 1×, aim 2×; fresh processes, best of 5) | {refs} | "
        f"{'yes' if all(v[2] >= 1 for v in ref.values()) else 'no'} |"
    )
    out.append(
        f"| 24 hybrid samples, 2 workers against 1 (scipy, start included) ≥ 1.7× | {float(speedup1):.2f}× "
        f"(median of {rounds} rounds: {ratios}) against one local worker ({float(one):.2f} s, the last "
        f"round), {float(speedup):.2f}× against the serial run in "
        f"this process ({float(serial):.2f} s); 2 workers {float(two):.2f} s: start {start}, sweep "
        f"{sweep_s}, close {close} s; a sample on the workers {float(per):.2f}× the serial one | "
        f"{_met(text, 'small sweep: 24 hybrid samples, 2 workers vs 1')} |"
    )
    out.append(_workload_row(text))
    out.append(f"| the local cluster's fixed start ≤ 4 s | {start} s | {_met(text, 'small sweep: fixed')} |")
    for cmd, target in (("run plug", 1.0), ("params plug", 0.6), ("run hybrid --engine idaklu", 1.5)):
        label = f"fresh `hbrake {cmd}`{', warm cache,' if 'idaklu' in cmd else ''} ≤ {target} s (median of 5)"
        out.append(f"| {label} | {starts[cmd]:.2f} s | {_met(text, f'hbrake {cmd} (median')} |")
    loads = re.findall(r"load average(?: at the end| now)?:? ([\d.]+)", text)
    out.append("")
    out.append(f"Load averages printed during the run, in order: {', '.join(loads)}.")
    return "\n".join(out)


def _workload_row(text: str) -> str:
    """The row of the issue's own workload: the sweep whose one-worker run takes about the
    issue's 45.9 s (the part of the output after its header)."""
    (n,) = _one(r"^small sweep: benchmarks/sweep.py --n (\d+) --rounds 1 --no-serial", text)
    part = text.split(f"benchmarks/sweep.py --n {n} --rounds 1 --no-serial", 1)[1]
    (ratio,) = _one(r"speedup \(1-worker wall / 2-worker wall[^)]*\): ([\d.]+)x", part)
    (same,) = _one(r"speedup at the same work \(.*\): ([\d.]+)x", part)
    (one,) = _one(r"^\s+1 worker\s+([\d.]+)", part)
    (two,) = _one(r"^\s+2 workers\s+([\d.]+)", part)
    return (
        f"| the issue's workload: {int(n):,} hybrid samples (one worker ≈ the issue's 45.9 s), 2 workers "
        f"against 1 ≥ 1.7× | {float(ratio):.2f}× (1 worker {float(one):.1f} s, 2 workers {float(two):.1f} s; "
        f"{float(same):.2f}× at the same work) | {_met(text, f'small sweep: {n} hybrid samples')} |"
    )


def main() -> None:
    """Print the table of the output named on the command line (or read from standard input)."""
    text = Path(sys.argv[1]).read_text() if len(sys.argv) > 1 else sys.stdin.read()
    print(table(text))


if __name__ == "__main__":
    main()
