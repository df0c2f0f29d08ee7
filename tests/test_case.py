"""Case files: the paper case reads as the contract says; every bad input gives a clear error."""

import math

import pytest

import hoistdyn as hd
from conftest import edit
from hoistdyn.model.case import BoxSection, Rope


def test_paper_case_values(paper):
    assert paper.beam.span == 19.5 and paper.beam.mass == 1.0e4
    assert paper.beam.bending_stiffness == pytest.approx(2.06e11 * 9.0e-3)
    assert [c.position for c in paper.carriage] == [2.0, 5.7]
    assert paper.arms == pytest.approx((2.3, 1.4))
    assert paper.analysis.formulation == "consistent" and paper.analysis.solver == "exact"
    assert paper.analysis.modes == 3 and paper.analysis.duration == 3.0


def test_paper_case_text_round_trips():
    assert hd.loads_case(hd.paper_case_text()) == hd.paper_case()


def test_eq31_rope_stiffness():
    r = Rope(length=14.25, diameter=0.018, elastic_modulus=2.06e11, wire_lay_angle=16, strand_lay_angle=18)
    ref = math.pi * 0.018**2 * 2.06e11 * math.cos(math.radians(16)) ** 4 * math.cos(math.radians(18)) ** 4
    assert r.spring_rate == pytest.approx(ref / (4 * 14.25), rel=1e-14)
    assert r.spring_rate == pytest.approx(2.5e6, rel=0.03)  # the paper's k = 2.5e6 N/m (Table 3)


def test_eq29_box_section():
    s = BoxSection(h=1.2, h1=0.01, h2=0.01, h3=0.02, h4=0.02, b=0.5)
    ref = ((0.02) * 1.2**3 + (2 * 0.02**3) * 0.5) / 12 + 0.5 * 0.04 * 0.6**2
    assert s.second_moment == pytest.approx(ref, rel=1e-14)


def test_section_instead_of_second_moment(paper):
    data = paper.model_dump(exclude_none=True)
    del data["beam"]["second_moment"]
    data["beam"]["section"] = {"h": 1.2, "h1": 0.01, "h2": 0.01, "h3": 0.02, "h4": 0.02, "b": 0.5}
    case = hd.case_from_dict(data)
    assert case.beam.bending_stiffness == pytest.approx(
        2.06e11 * BoxSection(**data["beam"]["section"]).second_moment
    )


def test_carriage_without_rope_is_a_lumped_mass(paper):
    data = paper.model_dump(exclude_none=True)
    data["carriage"].append({"position": 12.0, "mass": 500.0})
    case = hd.case_from_dict(data)
    assert case.roped_carriages == (0, 1)


BAD = [
    (lambda d: d["beam"].update(spna=19.5), "beam.spna: unknown key; allowed here: span, mass"),
    (lambda d: d.update(colour="red"), "colour: unknown key"),
    (lambda d: d["beam"].pop("span"), "beam.span: required value is missing"),
    (lambda d: d["beam"].update(mass=-1.0), "beam.mass: Input should be greater than 0"),
    (lambda d: d["beam"].update(elastic_modulus=float("nan")), "beam.elastic_modulus"),
    (lambda d: d["carriage"][0]["rope"].update(stiffness=0), "carriage[0].rope.stiffness"),
    (
        lambda d: d["carriage"][1].update(position=25.0),
        "carriage[1].position = 25 m must lie strictly inside",
    ),
    (lambda d: d["carriage"][1].update(position=2.0), "two carriages at the same position"),
    (lambda d: d["payload"].update(centre=6.0), "payload.centre = 6 m must lie strictly between"),
    (lambda d: d["carriage"][1].pop("rope"), "exactly two roped carriages"),
    (lambda d: d["analysis"].update(modes=0), "analysis.modes: Input should be greater than or equal to 1"),
    (lambda d: d["analysis"].update(modes=51), "analysis.modes: Input should be less than or equal to 50"),
    (lambda d: d["analysis"].update(solver="euler"), "analysis.solver: Input should be 'exact' or 'rk4'"),
    (lambda d: d["analysis"].update(formulation="other"), "analysis.formulation"),
    (lambda d: d["analysis"].update(duration=-3), "analysis.duration: Input should be greater than 0"),
    (lambda d: d["analysis"].update(time_step=0), "analysis.time_step: Input should be greater than 0"),
    (lambda d: d["analysis"].update(time_step=5.0), "must be smaller than analysis.duration"),
    (
        lambda d: d["beam"].update(section={"h": 1, "h1": 1, "h2": 1, "h3": 1, "h4": 1, "b": 1}),
        "exactly one of",
    ),
    (lambda d: d["carriage"][0]["rope"].update(diameter=0.018), "either rope.stiffness or the construction"),
    (
        lambda d: d["carriage"][0].update(rope={"length": 14.25, "diameter": 0.018}),
        "give rope.stiffness, or all",
    ),
    (lambda d: d["payload"].update(mass="heavy"), "payload.mass: Input should be a valid number"),
    (lambda d: d.update(carriage=[]), "carriage: List should have at least 2 items"),
]


@pytest.mark.parametrize("mutate, message", BAD)
def test_bad_input_names_the_field(paper, mutate, message):
    data = paper.model_dump(exclude_none=True)
    mutate(data)
    with pytest.raises(hd.CaseError) as exc:
        hd.case_from_dict(data)
    assert message in str(exc.value)


def test_malformed_toml_reports_the_line(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('name = "x"\n[beam]\nspan = = 3\n')
    with pytest.raises(hd.CaseError, match="line 3"):
        hd.load_case(f)


def test_missing_file():
    with pytest.raises(hd.CaseError, match="cannot read case file"):
        hd.load_case("/nonexistent/case.toml")


def test_unstable_rk4_step_is_refused_with_a_working_step(paper):
    case = edit(paper, analysis={"solver": "rk4", "time_step": 0.02})
    with pytest.raises(hd.CaseError) as exc:
        hd.simulate(case)
    msg = str(exc.value)
    assert "analysis.time_step" in msg and "must be below" in msg
    step = float(msg.split("must be below ")[1].split(" s")[0])
    hd.simulate(edit(paper, analysis={"solver": "rk4", "time_step": 0.9 * step, "duration": 0.5}))


def test_rope_length_warning(paper):
    with pytest.warns(hd.AssumptionWarning, match="assumption 4"):
        hd.simulate(edit(paper, analysis={"duration": 6.0}))
