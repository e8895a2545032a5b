#!/usr/bin/env python3
"""undulate against PteraSoftware 5.1.0 on the heaving AR 8 plate (spec lattice3d.md 6.3).

One script, one machine, one go: PteraSoftware's unsteady ring vortex lattice with a free
and with a prescribed wake, and `undulate run heave-ar8` free and with
`--set wake.rollup=false`, on the same case: AR 8 rectangular flat plate, c = 1, U = 1,
heave h0 = 0.05 c at omega = 2 (k = omega c / 2U = 1), 8 x 16 uniform rings on the full span
(undulate: 8 x 8 on the half span with images), 25 steps a period, 4 periods.

For each run it prints the wall time (the solver alone, and the whole process), the
last-period mean C_T, the difference from the other code in %, and the speed ratio.

C_T is computed the same way for both codes: the plain mean over the last period's 25
steps (t = 76 dt ... 100 dt) of the thrust over (1/2) rho U^2 c b, b = 8 c the full span
(spec 4.45 / 6.3). PteraSoftware's thrust is taken as minus the x component, in its
geometry axes (x aft, z up), of the sum of the forces of every panel of every wing of the
airplane: both halves of the symmetric wing are meshed and summed, so neither its wind-axes
sign nor its reference area (s_ref, the subject of its issue #314) enters. Its own
coefficient in wind axes (x_W points forward: +C_X^W is thrust) times s_ref / (c b) is
checked against this every step. undulate's is `/loads` `ct`
from its recording (`undulate export`), which undulate normalises the same way.

PteraSoftware compiles its kernels with numba on first use: each PteraSoftware run is a
child process which first runs a 3-step warm-up problem of the same case (same kernels,
same array shapes' types), so the solver time excludes the JIT compile. The process time
includes interpreter start, imports, the warm-up, meshing and the run.

Usage:
    pip install pterasoftware==5.1.0
    python3 bench/ptera_heave_ar8.py [--undulate PATH] [--repeats 3]

Without --undulate it runs `cargo run --release --` (build first). Timings on a shared
machine are noisy: each run is repeated (--repeats) and the minimum is reported.
"""

import argparse
import csv
import io
import json
import math
import os
import subprocess
import sys
import tempfile
import time

# The case (src/case/builtin/heave-ar8.toml).
CHORD = 1.0
SPAN = 8.0  # full span, AR 8
SPEED = 1.0
H0 = 0.05
OMEGA = 2.0
N_CHORD = 8
N_SPAN_HALF = 8
STEPS_PER_PERIOD = 25
PERIODS = 4
PERIOD = 2.0 * math.pi / OMEGA
DT = PERIOD / STEPS_PER_PERIOD
STEPS = STEPS_PER_PERIOD * PERIODS  # after t = 0
RHO = 1.0
Q_REF = 0.5 * RHO * SPEED**2 * CHORD * SPAN


def last_period_mean(series):
    """Plain mean over exactly the last period's steps (25 distinct phases)."""
    tail = series[-STEPS_PER_PERIOD:]
    assert len(tail) == STEPS_PER_PERIOD
    return sum(tail) / len(tail)


# ---------------------------------------------------------------- PteraSoftware (child)


def ptera_problem(num_steps):
    import pterasoftware as ps

    airfoil = ps.geometry.airfoil.Airfoil(name="naca0012")  # symmetric: flat camber line
    root = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=airfoil,
        num_spanwise_panels=N_SPAN_HALF,
        chord=CHORD,
        Lp_Wcsp_Lpp=(0.0, 0.0, 0.0),
        control_surface_symmetry_type="symmetric",  # required by its symmetry type 4
        spanwise_spacing="uniform",
    )
    tip = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=airfoil,
        num_spanwise_panels=None,
        chord=CHORD,
        Lp_Wcsp_Lpp=(0.0, SPAN / 2.0, 0.0),
        control_surface_symmetry_type="symmetric",
    )
    wing = ps.geometry.wing.Wing(
        wing_cross_sections=[root, tip],
        name="plate",
        symmetric=True,
        mirror_only=False,
        symmetryNormal_G=(0.0, 1.0, 0.0),
        symmetryPoint_G_Cg=(0.0, 0.0, 0.0),
        num_chordwise_panels=N_CHORD,
        chordwise_spacing="uniform",
    )
    airplane = ps.geometry.airplane.Airplane(wings=[wing], name="heave-ar8")
    csms = [
        ps.movements.wing_cross_section_movement.WingCrossSectionMovement(
            base_wing_cross_section=wcs
        )
        for wcs in wing.wing_cross_sections
    ]
    wing_movement = ps.movements.wing_movement.WingMovement(
        base_wing=wing,
        wing_cross_section_movements=csms,
        ampLer_Gs_Cgs=(0.0, 0.0, H0),
        periodLer_Gs_Cgs=(0.0, 0.0, PERIOD),
        spacingLer_Gs_Cgs=("sine", "sine", "sine"),
    )
    airplane_movement = ps.movements.airplane_movement.AirplaneMovement(
        base_airplane=airplane, wing_movements=[wing_movement]
    )
    op = ps.operating_point.OperatingPoint(rho=RHO, vCg__E=SPEED, alpha=0.0)
    op_movement = ps.movements.operating_point_movement.OperatingPointMovement(
        base_operating_point=op
    )
    movement = ps.movements.movement.Movement(
        airplane_movements=[airplane_movement],
        operating_point_movement=op_movement,
        delta_time=DT,
        num_steps=num_steps,
    )
    problem = ps.problems.UnsteadyProblem(movement=movement, only_final_results=False)
    return ps, problem


def ptera_solve(num_steps, prescribed):
    ps, problem = ptera_problem(num_steps)
    solver = ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(
        unsteady_problem=problem
    )
    start = time.perf_counter()
    solver.run(prescribed_wake=prescribed, calculate_streamlines=False, show_progress=False)
    return solver, problem, time.perf_counter() - start


def ptera_child(wake):
    prescribed = wake == "prescribed"
    start = time.perf_counter()
    ptera_solve(3, prescribed)  # warm-up: numba JIT compile (or its cache load)
    warm = time.perf_counter() - start
    start = time.perf_counter()
    solver, problem, solve_s = ptera_solve(STEPS + 1, prescribed)
    setup_s = time.perf_counter() - start - solve_s
    ct, ct_own, cl, panels, s_ref = [], [], [], 0, None
    for step in range(1, STEPS + 1):
        airplane = problem.steady_problems[step].airplanes[0]
        f = [0.0, 0.0, 0.0]
        panels = 0
        for wing in airplane.wings:
            for panel in wing.panels.ravel():
                panels += 1
                for k in range(3):
                    f[k] += panel.forces_GP1[k]
        ct.append(-f[0] / Q_REF)
        cl.append(f[2] / Q_REF)
        # Its own coefficient, wind axes (x_W forward, so +F_X^W is thrust), over its own
        # s_ref: kept to check the sign and the reference area.
        ct_own.append(airplane.forceCoefficients_W[0] * airplane.s_ref / (CHORD * SPAN))
        s_ref = airplane.s_ref
    json.dump(
        {
            "solve_s": solve_s,
            "setup_s": setup_s,
            "warmup_s": warm,
            "ct": ct,
            "ct_own": ct_own,
            "cl": cl,
            "panels": panels,
            "s_ref": s_ref,
            "own_mean": float(problem.finalMeanForceCoefficients_W[0][0]),
        },
        sys.stdout,
    )


# ---------------------------------------------------------------- undulate


def undulate_cmd(binary):
    if binary:
        return [binary]
    return ["cargo", "run", "--release", "--quiet", "--"]


def undulate_run(binary, wake, tmp):
    out = os.path.join(tmp, f"heave-ar8-{wake}.mcap")
    sets = [] if wake == "free" else ["--set", "wake.rollup=false"]
    start = time.perf_counter()
    subprocess.run(
        undulate_cmd(binary) + ["run", "heave-ar8", "--out", out] + sets,
        check=True,
        stdout=subprocess.DEVNULL,
    )
    process_s = time.perf_counter() - start
    text = subprocess.run(
        undulate_cmd(binary) + ["export", out, "--topic", "/loads", "--fields", "t,ct,cl"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    rows = list(csv.DictReader(io.StringIO(text)))
    steps = [r for r in rows if float(r["t"]) > 0.5 * DT]
    assert len(steps) == STEPS, f"undulate recorded {len(steps)} steps after t = 0"
    # The solver alone: `undulate bench` times the steps without sinks (ms/step).
    bench = subprocess.run(
        undulate_cmd(binary) + ["bench", "heave-ar8"] + sets,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    per_step = None
    for line in bench.splitlines():
        if "ms/step without sinks" in line:
            n = int(line.split(":")[1].split("steps")[0])
            per_step = float(line.split("steps,")[1].split("ms/step")[0])
            solve_s = 1e-3 * per_step * n
    return {
        "process_s": process_s,
        "solve_s": solve_s,
        "ct": [float(r["ct"]) for r in steps],
        "cl": [float(r["cl"]) for r in steps],
    }


# ---------------------------------------------------------------- driver


def ptera_run(wake):
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, os.path.abspath(__file__), "--ptera-child", wake],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    result = json.loads(out)
    result["process_s"] = time.perf_counter() - start
    return result


def fastest(runs):
    best = min(runs, key=lambda r: r["solve_s"])
    best["solve_min_s"] = min(r["solve_s"] for r in runs)
    best["process_min_s"] = min(r["process_s"] for r in runs)
    best["solve_all_s"] = [r["solve_s"] for r in runs]
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--undulate", help="path to the undulate binary (default: cargo run --release)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--ptera-child", choices=["free", "prescribed"], help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.ptera_child:
        ptera_child(args.ptera_child)
        return
    try:
        import pterasoftware  # noqa: F401
        from importlib.metadata import version

        ptera_version = version("pterasoftware")
    except ImportError:
        sys.exit("PteraSoftware is missing: pip install pterasoftware==5.1.0")
    if ptera_version != "5.1.0":
        print(f"warning: PteraSoftware {ptera_version}, the spec's figures are for 5.1.0")
    print(
        f"heave-ar8: AR {SPAN / CHORD:.0f}, {N_CHORD} x {2 * N_SPAN_HALF} full span, "
        f"k = 1, h0 = {H0} c, {STEPS_PER_PERIOD} steps/period, {PERIODS} periods, "
        f"dt = {DT:.6f}; min of {args.repeats} runs each; cores: {os.cpu_count()}"
    )
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for wake in ["free", "prescribed"]:
            results[("ptera", wake)] = fastest([ptera_run(wake) for _ in range(args.repeats)])
            results[("undulate", wake)] = fastest(
                [undulate_run(args.undulate, wake, tmp) for _ in range(args.repeats)]
            )
    for wake in ["free", "prescribed"]:
        p, u = results[("ptera", wake)], results[("undulate", wake)]
        ctp, ctu = last_period_mean(p["ct"]), last_period_mean(u["ct"])
        own = max(abs(a - b) for a, b in zip(p["ct"], p["ct_own"]))
        print(f"\n{wake} wake:")
        print(
            f"  PteraSoftware: solver {p['solve_min_s']:.3f} s (all {', '.join(f'{s:.3f}' for s in p['solve_all_s'])}), "
            f"process {p['process_min_s']:.3f} s (JIT warm-up {p['warmup_s']:.2f} s, meshing {p['setup_s']:.2f} s); "
            f"{p['panels']} panels, s_ref {p['s_ref']}"
        )
        print(
            f"     last-period mean C_T {ctp:.7f}; its own wind-axes coefficient agrees to {own:.1e} "
            f"every step; its finalMeanForceCoefficients_W[0] {p['own_mean']:.7f} (its trapezoid rule over the last 25 samples, which half-weights two distinct phases)"
        )
        print(
            f"  undulate:      solver {u['solve_min_s']:.3f} s (all {', '.join(f'{s:.3f}' for s in u['solve_all_s'])}), "
            f"process {u['process_min_s']:.3f} s"
        )
        print(f"     last-period mean C_T {ctu:.7f}")
        print(
            f"  C_T difference (undulate - Ptera) / Ptera: {100 * (ctu - ctp) / ctp:+.2f}% (goal |.| < 3%); "
            f"peak C_L last period: Ptera {max(p['cl'][-STEPS_PER_PERIOD:]):.4f}, undulate {max(u['cl'][-STEPS_PER_PERIOD:]):.4f}"
        )
        print(
            f"  speed ratio Ptera / undulate: solver {p['solve_min_s'] / u['solve_min_s']:.1f}x, "
            f"process {p['process_min_s'] / u['process_min_s']:.1f}x (goal >= 20x)"
        )


if __name__ == "__main__":
    main()
