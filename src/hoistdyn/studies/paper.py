"""The paper's published numbers beside hoistdyn's (``hoistdyn paper``)."""

from __future__ import annotations

from dataclasses import dataclass

from ..model.case import paper_case
from ..results.simulate import simulate

#: (label, summary key, index or None, MATLAB value, ADAMS value or None, unit); Tables 4-6, Figs. 6-7.
#: The published values are kept as the text printed in the paper (85.6621, 82.1520, 126.46 kN).
PUBLISHED = [
    ("f1 (Table 4)", "frequencies_hz", 0, "10.6271", "10.5138", "Hz"),
    ("f2 (Table 4)", "frequencies_hz", 1, "40.7298", "39.5935", "Hz"),
    ("f3 (Table 4)", "frequencies_hz", 2, "85.6621", "82.1520", "Hz"),
    ("t1 (Table 5)", "lift_off_time", None, "0.304", None, "s"),
    ("y10 (Table 5)", "carriage_displacement_at_lift_off", 0, "-1.391e-3", None, "m"),
    ("y20 (Table 5)", "carriage_displacement_at_lift_off", 1, "-3.272e-3", None, "m"),
    ("v10 (Table 5)", "carriage_velocity_at_lift_off", 0, "-4.427e-3", None, "m/s"),
    ("v20 (Table 5)", "carriage_velocity_at_lift_off", 1, "-1.050e-2", None, "m/s"),
    ("D1 (Table 6)", "max_carriage_displacement", 0, "3.21e-3", "3.35e-3", "m"),
    ("D2 (Table 6)", "max_carriage_displacement", 1, "8.19e-3", "8.37e-3", "m"),
    ("D_girder (Table 6: D3)", "max_beam_deflection", None, "9.54e-3", "9.86e-3", "m"),
    ("x of D_girder (Section 6.2)", "max_beam_deflection_position", None, "9.316", None, "m"),
    ("F (Table 6)", "max_rope_force_sum", None, "126.46", "119.77", "kN"),
    ("φ1 (Table 6)", "phi1", None, "1.51", "1.56", ""),
    ("φ2 (Table 6)", "phi2", None, "1.29", "1.22", ""),
    ("payload velocity min (Fig. 6)", "payload_velocity_range", 0, "0.0", None, "m/s"),
    ("payload velocity max (Fig. 6)", "payload_velocity_range", 1, "0.26", None, "m/s"),
    ("payload angle min (Fig. 7)", "payload_angle_range_deg", 0, "-0.15", None, "deg"),
    ("payload angle max (Fig. 7)", "payload_angle_range_deg", 1, "0.35", None, "deg"),
    ("payload angle mean (Fig. 7)", "payload_angle_mean_deg", None, "0.12", None, "deg"),
]


#: hoistdyn's SI value times this is in the unit the paper prints
SCALE = {"kN": 1e-3}


def printed(v: str | None) -> str:
    """A published value as the paper prints it."""
    return "–" if v is None else v


@dataclass
class PaperComparison:
    models: dict[str, dict]  # model name -> summary

    def rows(self) -> list[dict]:
        out = []
        for label, key, i, matlab, adams, unit in PUBLISHED:
            matlab_v = float(matlab)
            row = {
                "quantity": label,
                "unit": unit,
                "published_matlab": matlab_v,
                "published_adams": None if adams is None else float(adams),
                "published_matlab_as_printed": matlab,
                "published_adams_as_printed": adams,
            }
            for name, s in self.models.items():
                v = (s[key] if i is None else s[key][i]) * SCALE.get(unit, 1.0)
                row[name] = v
                row[f"{name}_difference_percent"] = (
                    None if matlab_v == 0 else 100 * (v - matlab_v) / abs(matlab_v)
                )
            out.append(row)
        return out


def compare_with_paper(multibody: bool = True, progress: bool = False) -> PaperComparison:
    """Run the printed paper case in both formulations (and the Exudyn model) beside the published values."""
    case = paper_case()
    models = {
        "consistent": simulate(case, formulation="consistent").summary,
        "paper": simulate(case, formulation="paper").summary,
    }
    if multibody:
        from ..checks.multibody import simulate_multibody

        models["multibody"] = simulate_multibody(case, progress=progress).summary
    return PaperComparison(models)
