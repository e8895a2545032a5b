#!/usr/bin/env python3
"""Steady lift slope of undulate's tapered planforms from PteraSoftware 5.1.0's steady
horseshoe vortex lattice (an independent code, standard strips at constant y).

undulate's tapered lattice covers {0 <= x <= 1, |y| <= l_Y(x)} with l_Y piecewise linear,
leading edge x = 0 and trailing edge x = 1 straight. For an l_Y growing along the body the
same planform in PteraSoftware's cross sections is: full chord 1 from y = 0 to l_Y(0), then
the swept side edge as its leading edge, out to the tip y = l_Y(1) where the chord would
vanish; PteraSoftware needs a chord there, so the tip section has chord `--tip` (default
1e-3, its area error is below 1e-3 of the planform's).

Prints C_L_alpha (per radian, on the planform's area) for each planform and mesh.

Usage:
    pip install pterasoftware==5.1.0
    python3 bench/ptera_steady_tapered.py [--tip 1e-3]
"""

import argparse
import math

PLANFORMS = {
    # name: (l_Y(0), l_Y(1))
    "delta-ar0.18": (0.005, 0.05),
    "delta-ar0.36": (0.01, 0.1),
    "taper-0.5-1": (0.5, 1.0),
}
ALPHA_DEG = 1.0


def lift_slope(l0, l1, n_chord, n_span, tip):
    import pterasoftware as ps

    airfoil = ps.geometry.airfoil.Airfoil(name="naca0012")  # flat camber line

    def section(lp, chord, n):
        # lp: this section's leading edge relative to the previous section's.
        return ps.geometry.wing_cross_section.WingCrossSection(
            airfoil=airfoil,
            num_spanwise_panels=n,
            chord=chord,
            Lp_Wcsp_Lpp=lp,
            control_surface_symmetry_type="symmetric",
            spanwise_spacing="uniform" if n else None,
        )

    # Spanwise panels split between the straight part and the swept part by their widths.
    n_root = max(1, round(n_span * l0 / l1))
    sections = [
        section((0.0, 0.0, 0.0), 1.0, n_root),
        section((0.0, l0, 0.0), 1.0, n_span - n_root),
        section((1.0 - tip, l1 - l0, 0.0), tip, None),
    ]
    wing = ps.geometry.wing.Wing(
        wing_cross_sections=sections,
        name="planform",
        symmetric=True,
        mirror_only=False,
        symmetryNormal_G=(0.0, 1.0, 0.0),
        symmetryPoint_G_Cg=(0.0, 0.0, 0.0),
        num_chordwise_panels=n_chord,
        chordwise_spacing="uniform",
    )
    airplane = ps.geometry.airplane.Airplane(wings=[wing], name="planform")
    op = ps.operating_point.OperatingPoint(rho=1.0, vCg__E=1.0, alpha=ALPHA_DEG)
    problem = ps.problems.SteadyProblem(airplanes=[airplane], operating_point=op)
    solver = ps.steady_horseshoe_vortex_lattice_method.SteadyHorseshoeVortexLatticeMethodSolver(
        steady_problem=problem
    )
    solver.run()
    f = [0.0, 0.0, 0.0]
    for panel in airplane.wings[0].panels.ravel():
        for k in range(3):
            f[k] += panel.forces_GP1[k]
    a = math.radians(ALPHA_DEG)
    lift = f[2] * math.cos(a) - f[0] * math.sin(a)
    area = 2.0 * 0.5 * (l0 + l1)  # 2 int_0^1 l_Y dx
    return lift / (0.5 * area) / a


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--tip", type=float, default=1e-3)
    args = p.parse_args()
    for name, (l0, l1) in PLANFORMS.items():
        for n_chord, n_span in [(8, 8), (16, 16), (32, 32)]:
            cla = lift_slope(l0, l1, n_chord, n_span, args.tip)
            print(f"{name} {n_chord} x {n_span} (half span): C_L_alpha {cla:.5f}", flush=True)


if __name__ == "__main__":
    main()
