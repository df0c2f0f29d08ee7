"""Every row of the codes' tables against values worked out by hand (each test names its clause).

A slip in any coefficient, class limit, slope, cap or speed rule must fail here. Speeds: the
rated v_h,max = 8 m/min = 0.13333 m/s and the creep v_h,cs = 0.8 m/min; the products beta2 v_h are
written out (HC1-HC4: beta2 = 0.17, 0.34, 0.51, 0.68 s/m).
"""

import pytest

from hoistdyn.studies import codes

V_MAX, V_CS = 8.0 / 60.0, 0.8 / 60.0

# EN 13001-2:2014 4.2.2.2, Tables 2A (phi2,min, beta2) and 2B (v_h per drive class and combination)
AT_MAX = {"HC1": 1.072667, "HC2": 1.145333, "HC3": 1.218000, "HC4": 1.290667}  # phi2,min + beta2 v_max
AT_HALF = {"HC1": 1.061333, "HC2": 1.122667, "HC3": 1.184000, "HC4": 1.245333}  # 0.5 v_max
AT_CS = {"HC1": 1.052267, "HC2": 1.104533, "HC3": 1.156800, "HC4": 1.209067}  # v_cs
AT_CS_105 = {"HC1": 1.052267, "HC2": 1.054533, "HC3": 1.056800, "HC4": 1.059067}  # v_cs, phi2,min 1.05
AT_ZERO_105 = {"HC1": 1.05, "HC2": 1.05, "HC3": 1.05, "HC4": 1.05}  # v_h = 0, phi2,min 1.05
EN_TABLE = {
    ("HD1", "A1/B1"): AT_MAX,
    ("HD1", "C1"): AT_MAX,
    ("HD2", "A1/B1"): AT_CS,
    ("HD2", "C1"): AT_MAX,
    ("HD3", "A1/B1"): AT_CS_105,
    ("HD3", "C1"): AT_MAX,
    ("HD4", "A1/B1"): AT_HALF,
    ("HD4", "C1"): AT_MAX,
    ("HD5", "A1/B1"): AT_ZERO_105,
    ("HD5", "C1"): AT_HALF,
}


@pytest.mark.parametrize("drive, combination", list(EN_TABLE))
@pytest.mark.parametrize("hoisting", ["HC1", "HC2", "HC3", "HC4"])
def test_en13001_2_table_2a_2b_every_row(drive, combination, hoisting):
    """EN 13001-2:2014 4.2.2.2 Tables 2A/2B: phi2 = phi2,min + beta2 v_h at each class's v_h."""
    v = codes.CHARACTERISTIC_SPEED[drive][combination].speed(V_MAX, V_CS)
    phi2 = float(codes.en13001_phi2(v, hoisting, drive, combination))
    assert phi2 == pytest.approx(EN_TABLE[drive, combination][hoisting], abs=1e-6)


@pytest.mark.parametrize(
    "phi2, drive, combination, expected",
    [(1.0726, "HD1", "A1/B1", "HC1"), (1.0727, "HD1", "A1/B1", "HC2"), (1.2907, "HD1", "A1/B1", "above HC4"),
     (1.0545, "HD3", "A1/B1", "HC2"), (1.0591, "HD3", "A1/B1", "above HC4"),
     (1.14, "HD3", "C1", "HC2"), (1.2907, "HD5", "C1", "above HC4"), (1.1227, "HD4", "A1/B1", "HC3")],
)  # fmt: skip
def test_the_hoisting_class_reached(phi2, drive, combination, expected):
    """EN 13001-2:2014 4.2.2.2: the lowest class whose phi2 at v_h covers the simulated one."""
    v = codes.CHARACTERISTIC_SPEED[drive][combination].speed(V_MAX, V_CS)
    assert codes.hoisting_class_of(phi2, v, drive, combination) == expected


def test_the_hoisting_class_covers_its_own_phi2_and_the_defaults_are_hd1_a1_b1():
    """A simulated phi2 equal to a class's value is covered by that class (phi2 <= phi2(HC));
    left out, the drive class is HD1 and the combination A1/B1 (HD3 then takes phi2,min = 1.05)."""
    for hc in codes.HOISTING_CLASSES:
        assert codes.hoisting_class_of(float(codes.en13001_phi2(V_MAX, hc)), V_MAX) == hc
    assert codes.hoisting_class_of(1.0726, V_MAX) == "HC1"
    # (A1/B1 left out: phi2,min 1.05 for every class, so 1.056 needs HC3's 1.0568; with the classes'
    # own phi2,min it would be HC2's 1.1045)
    assert codes.hoisting_class_of(1.056, V_CS, "HD3") == "HC3"
    assert float(codes.en13001_phi2(V_CS, "HC2", "HD3")) == pytest.approx(1.054533, abs=1e-6)
    assert float(codes.en13001_phi2(V_MAX, "HC2")) == pytest.approx(1.145333, abs=1e-6)


@pytest.mark.parametrize(
    "speed, psi", [(0.1, 1.15), (0.25, 1.15), (0.3, 1.18), (0.5, 1.30), (1.0, 1.60), (2.0, 1.60)]
)
def test_fem_1001_psi_with_its_floor_and_cap(speed, psi):
    """FEM 1.001 (3rd ed. 1998) 2.2.2.1.1: psi = 1 + 0.6 V_L for overhead cranes, >= 1.15, V_L <= 1 m/s."""
    assert float(codes.fem_psi(speed)) == pytest.approx(psi, abs=1e-12)


DIN = {  # DIN 15018-1 (1984) Table 2 at 30, 90, 90.5 and 100 m/min
    "H1": (1.166, 1.298, 1.3, 1.3),
    "H2": (1.332, 1.596, 1.6, 1.6),
    "H3": (1.498, 1.894, 1.9, 1.9),
    "H4": (1.664, 2.192, 2.2, 2.2),
}


@pytest.mark.parametrize("lifting_class", list(DIN))
def test_din_15018_1_table_2_every_class(lifting_class):
    """DIN 15018-1 Table 2: psi = psi_0 + a v_h (v_h in m/min) up to 90 m/min, then the cap."""
    for m_per_min, psi in zip((30.0, 90.0, 90.5, 100.0), DIN[lifting_class]):
        assert float(codes.din_psi(m_per_min / 60.0, lifting_class)) == pytest.approx(psi, abs=1e-12)


@pytest.mark.parametrize("speed, factor", [(0.1, 1.15), (0.3048, 1.30), (0.5, 1.492126), (1.0, 1.5)])
def test_cmaa_70_hoist_load_factor_and_its_bounds(speed, factor):
    """CMAA 70 (2020) 3.3.2.1.1.3: 1 + HLF, HLF = 0.005 per ft/min within 0.15..0.5 (0.3048 m/s is 60 ft/min)."""
    assert float(codes.cmaa_factor(speed)) == pytest.approx(factor, abs=1e-6)


@pytest.mark.parametrize("release, phi3", [("rapid", -0.3), ("slow", 0.025)])
def test_en13001_2_phi3(release, phi3):
    """EN 13001-2:2014 4.2.2.3: phi3 = 1 - (Delta m / m)(1 + beta3), beta3 = 1 rapid, 0.5 slow."""
    assert codes.en13001_phi3(6.5e3, 1.0e4, release) == pytest.approx(phi3, abs=1e-12)
    if release == "rapid":  # the default: a rapid release (the larger drop)
        assert codes.en13001_phi3(6.5e3, 1.0e4) == pytest.approx(phi3, abs=1e-12)


def test_the_code_table_at_one_speed():
    """`hoistdyn codes` prints this table: every entry by hand at 0.5 m/s (30 m/min, 98.4 ft/min)."""
    expected = {
        "EN 13001-2 HC1": 1.05 + 0.17 * 0.5,
        "EN 13001-2 HC2": 1.10 + 0.34 * 0.5,
        "EN 13001-2 HC3": 1.15 + 0.51 * 0.5,
        "EN 13001-2 HC4": 1.20 + 0.68 * 0.5,
        "FEM 1.001 psi": 1.30,
        "DIN 15018-1 H1": 1.166,
        "DIN 15018-1 H2": 1.332,
        "DIN 15018-1 H3": 1.498,
        "DIN 15018-1 H4": 1.664,
        "CMAA 70 1 + HLF": 1.492126,
    }
    table = codes.code_table(0.5)
    assert list(table) == list(expected)
    for key, value in expected.items():
        assert table[key] == pytest.approx(value, abs=1e-6), key


@pytest.mark.parametrize(
    "drive, combination, text",
    [("HD1", "A1/B1", "v_h,max"), ("HD2", "A1/B1", "v_h,cs"), ("HD3", "A1/B1", "v_h,cs"),
     ("HD4", "A1/B1", "0.5 v_h,max"), ("HD5", "A1/B1", "v_h = 0"), ("HD5", "C1", "0.5 v_h,max"),
     ("HD3", "C1", "v_h,max")],
)  # fmt: skip
def test_the_characteristic_speed_as_the_design_note_prints_it(drive, combination, text):
    """EN 13001-2:2014 Table 2B's v_h of each drive class, in the words of the design note."""
    assert str(codes.CHARACTERISTIC_SPEED[drive][combination]) == text
