"""Why the paper's published numbers do not follow from its printed parameters (evidence for the README).

Run:  python studies/paper_readings.py      (about 20 s)

Each block tests one reading of the paper against the published values; nothing here is used
to tune hoistdyn's inputs.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

import hoistdyn as hd
from hoistdyn.model.beam import MassLoadedBeam
from hoistdyn.model.statics import hanging_rope_forces, static_deflection

PUBLISHED_HZ = np.array([10.6271, 40.7298, 85.6621])


def with_changes(case, rope_stiffness=None, ei_factor=1.0):
    d = case.model_dump(exclude_none=True)
    if rope_stiffness is not None:
        for c in d["carriage"]:
            c["rope"]["stiffness"] = rope_stiffness
    d["beam"]["second_moment"] *= ei_factor
    return hd.case_from_dict(d)


def main():
    case = hd.paper_case()
    b = case.beam
    f = hd.beam_modes(case).frequencies_hz
    print("1. Table 4 frequencies")
    print(f"   printed parameters: {np.round(f, 4)} Hz; published {PUBLISHED_HZ} Hz")
    print(
        f"   ratio f3/f1: ours {f[2] / f[0]:.3f}, published {PUBLISHED_HZ[2] / PUBLISHED_HZ[0]:.3f} "
        "(EI or rho A alone scale all frequencies alike and cannot change it)"
    )
    xi = [c.position / b.span for c in case.carriage]

    def model(p):
        s, M = np.exp(p)
        beta = MassLoadedBeam.from_arrays(xi, [M, M]).roots(3)
        return beta**2 * np.sqrt(b.bending_stiffness * s / (b.mass_per_length * b.span**4)) / (2 * np.pi)

    fits = [
        least_squares(lambda p: np.log(model(p) / PUBLISHED_HZ), np.log([2.0, m0]))
        for m0 in (0.02, 0.1, 0.2, 0.5, 1.0, 3.0)
    ]
    best = min(fits, key=lambda r: r.cost)
    s, M = np.exp(best.x)
    print(
        f"   best fit of EI and both carriage masses to all three: EI x {s:.3f}, carriage mass "
        f"{M * b.mass:.0f} kg -> {np.round(model(best.x), 3)} Hz, residuals "
        f"{np.round(100 * (model(best.x) / PUBLISHED_HZ - 1), 1)} %"
    )
    print(f"   EI needed for f1 alone with the printed masses: x {(PUBLISHED_HZ[0] / f[0]) ** 2:.3f}")

    print(
        "2. Lift-off (Table 5: t1 = 0.304 s, y10 = -1.391 mm, y20 = -3.272 mm, "
        "v10 = -4.43 mm/s, v20 = -10.5 mm/s)"
    )
    rows = [
        ("printed parameters", case),
        ("rope stiffness halved (k1 = k2 = 1.25e6)", with_changes(case, 1.25e6)),
        (
            "ropes halved and EI x 2.381 (Table 4's f1)",
            with_changes(case, 1.25e6, (PUBLISHED_HZ[0] / f[0]) ** 2),
        ),
    ]
    for label, c in rows:
        for form in ("consistent", "paper"):
            r = hd.simulate(c, formulation=form).summary
            y, v = r["carriage_displacement_at_lift_off"], r["carriage_velocity_at_lift_off"]
            print(
                f"   {label:<44} {form:<10} t1 = {r['lift_off_time']:.4f} s, y = {1e3 * y[0]:.3f}, "
                f"{1e3 * y[1]:.3f} mm, v = {1e3 * v[0]:.2f}, {1e3 * v[1]:.2f} mm/s, phi2 = {r['phi2']:.3f}"
            )

    print("3. phi1 and D3 (Table 6: D3 = 9.54 mm, phi1 = 1.51, x = 9.316 m)")
    ys = abs(static_deflection(case, 9.316, hanging_rope_forces(case)))
    print(
        f"   static deflection at x = 9.316 m with the printed EI: {1e3 * ys:.3f} mm; "
        "the published pair implies "
        f"y_s = 9.54 / 1.51 = {9.54 / 1.51:.3f} mm, i.e. EI x {1e3 * ys / (9.54 / 1.51):.3f} "
        "(Table 4 implies a stiffer girder, not a softer one)"
    )

    print("4. phi2 (Table 6: 1.29 MATLAB, 1.22 ADAMS)")
    m, g, v0 = case.payload.mass, case.analysis.gravity, case.hoist.speed
    for k in (5.0e6, 2.5e6):
        print(
            f"   rigid girder, symmetric payload, k1 + k2 = {k:.2g}: "
            f"1 + v0 sqrt(k/m)/g = {1 + v0 * np.sqrt(k / m) / g:.3f}"
        )


if __name__ == "__main__":
    main()
