"""The protocol-effects product (inertia and pre-shear, from committed benchmark results):
known answers from hand-made tiny files, errors naming the file and key for malformed input,
and the report macros made from it."""

from __future__ import annotations

import hashlib
import json
import math
import re

import numpy as np
import pytest
import xarray as xr

from sheared.analysis import AnalysisError
from sheared.analysis.protocol_effects import protocol_effects_product
from sheared.report.numbers import protocol_macros
from sheared.report.results import extract_protocol_effects


def run(name: str, sr: str, **fields) -> dict:
    base = {
        "name": name,
        "Sr": sr,
        "periods": 8,
        "first_contact_period": None,
        "active_fraction": [0.0] * 8,
        "active_fraction_late": 0.0,
        "contacts_per_sample": [0.0] * 8,
        "msd_per_period": [0.0] * 8,
        "diffusivity_late": 1e-20,
        "eta_prime_late": 6.0,
        "eta_double_prime_late": -1e-10,
        "cpu_s_per_period": 0.1,
    }
    return {**base, **fields}


def inertia_file(tmp_path, **top) -> dict:
    """A tiny inertia_onset.py result (no N: an old file, N = 500). The ratios of the finite-Sr
    inertial run are left out, so they are computed; the overdamped one carries its own."""
    data = {
        "phi": 0.4,
        "gamma0": 0.05,
        "St": 0.005,
        "inertial_steps_per_period": 100,
        "inertial_lubrication_taper": 0.02,
        "samples_per_period": 50,
        "runs": [
            run(
                "inertial",
                "inf",
                first_contact_period=5,
                active_fraction_late=0.02,
                diffusivity_late=2e-8,
                eta_double_prime_late=-0.07,
            ),
            run(
                "inertial",
                "10",
                first_contact_period=3,
                active_fraction_late=0.05,
                diffusivity_late=3e-8,
                eta_double_prime_late=-0.08,
            ),
            run("overdamped", "inf", diffusivity_ratio=1.0, active_fraction_ratio=None),
            run(
                "overdamped",
                "10",
                first_contact_period=7,
                active_fraction_late=0.01,
                diffusivity_late=4e-13,
                diffusivity_ratio=4e7,
                active_fraction_ratio=None,
            ),
        ],
        "machine": {"cores": 2},
    }
    data.update(top)
    return data


def pre_shear_file() -> dict:
    """A tiny pre_shear.py result: fresh and pre-sheared at Sr = inf and 10."""
    return {
        "phi": 0.4,
        "N": 100,
        "packing": "random, seed 2, min gap 0.01",
        "gamma0": 0.05,
        "pre_shear_strain": 3,
        "runs": [
            run("fresh", "inf", pre_shear_strain=0),
            run(
                "pre-sheared",
                "inf",
                pre_shear_strain=3,
                first_contact_period=1,
                active_fraction_late=0.6,
            ),
            run(
                "fresh", "10", pre_shear_strain=0, first_contact_period=6, active_fraction_late=0.1
            ),
            run(
                "pre-sheared",
                "10",
                pre_shear_strain=3,
                first_contact_period=1,
                active_fraction_late=0.9,
            ),
        ],
    }


def partial_file() -> dict:
    """The hand-made partial format of data/simulations/pre_shear_partial.json."""
    config = {"N": 500, "Sr": "inf", "phi": 0.4, "gamma0": 0.05, "length": {"strain": 1.0}}
    stage = {**config, "length": {"strain": 3.0}, "protocol": "steady"}
    return {
        "description": "PARTIAL",
        "fresh": {
            "periods": 100,
            "active_fraction_per_period_max": 0.0,
            "first_contact_period": None,
        },
        "pre_sheared": {
            "periods_simulated": 4,
            "active_fraction_per_period": [0.0, 0.8, 0.5, 0.7],
        },
        "config_json_pre_shear_stage": json.dumps(stage),
        "config_json_fresh": json.dumps(config),
    }


def write(tmp_path, name: str, data: dict):
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def test_inertia_product_known_answers(tmp_path):
    path = write(tmp_path, "inertia.json", inertia_file(tmp_path))
    ds = protocol_effects_product(path, None)
    assert list(ds["scheme"].values) == ["inertial", "inertial", "overdamped", "overdamped"]
    assert math.isinf(ds["Sr"].values[0]) and ds["Sr"].values[1] == 10.0
    assert list(ds["first_contact_period"].values[:2]) == [5.0, 3.0]
    assert math.isnan(ds["first_contact_period"].values[2])
    # computed: the finite-Sr run over the Sr = inf run of the same scheme
    assert ds["active_fraction_ratio"].values[1] == pytest.approx(2.5)
    assert ds["diffusivity_ratio"].values[1] == pytest.approx(1.5)
    assert ds["diffusivity_ratio"].values[0] == pytest.approx(1.0)
    # given by the file: null as NaN; and D/D^inf over a control that never touched (the
    # overdamped Sr = inf run) is the numerical floor's ratio, NaN although the file gives 4e7
    assert math.isnan(ds["diffusivity_ratio"].values[3])
    assert math.isnan(ds["active_fraction_ratio"].values[3])
    assert float(ds["inertia_N"]) == 500 and float(ds["inertia_St"]) == 0.005
    assert ds["eta_double_prime_late"].values[1] == -0.08
    for name, var in ds.variables.items():
        assert {"units", "long_name"} <= set(var.attrs), name
    assert ds.attrs["inertia_file"] == str(path)
    assert ds.attrs["inertia_file_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert ds.attrs["pre_shear_file"] == "" and "pre_shear_run" not in ds.dims


def test_pre_shear_product_known_answers_both_formats(tmp_path):
    ds = protocol_effects_product(None, write(tmp_path, "pre.json", pre_shear_file()))
    assert ds.attrs["pre_shear_format"] == "pre_shear.py"
    assert ds.attrs["pre_shear_packing"] == "random, seed 2, min gap 0.01"
    assert list(ds["pre_shear_state"].values) == ["fresh", "pre-sheared", "fresh", "pre-sheared"]
    assert list(ds["pre_shear_run_strain"].values) == [0, 3, 0, 3]
    assert float(ds["pre_shear_N"]) == 100 and float(ds["pre_shear_strain"]) == 3
    # f_a ratio over the Sr = inf run of the same start: 0.9 / 0.6; the fresh one has f_a 0
    assert ds["pre_shear_active_fraction_ratio"].values[3] == pytest.approx(1.5)
    assert math.isnan(ds["pre_shear_active_fraction_ratio"].values[2])

    ds = protocol_effects_product(None, write(tmp_path, "partial.json", partial_file()))
    assert ds.attrs["pre_shear_format"] == "partial"
    assert list(ds["pre_shear_state"].values) == ["fresh", "pre-sheared"]
    # late f_a: the mean over the second half of the 4 periods, (0.5 + 0.7) / 2
    assert ds["pre_shear_active_fraction_late"].values[1] == pytest.approx(0.6)
    assert ds["pre_shear_first_contact_period"].values[1] == 2.0
    assert math.isnan(ds["pre_shear_first_contact_period"].values[0])
    assert list(ds["pre_shear_periods"].values) == [100, 4]
    assert float(ds["pre_shear_strain"]) == 3.0 and float(ds["pre_shear_N"]) == 500
    assert math.isnan(ds["pre_shear_diffusivity_late"].values[1])  # not recorded


def test_cli_writes_the_product_with_provenance(tmp_path, capsys):
    from sheared.cli import main

    inertia = write(tmp_path, "inertia.json", inertia_file(tmp_path))
    pre = write(tmp_path, "pre.json", pre_shear_file())
    out = tmp_path / "fits" / "protocol_effects.nc"
    argv = ["protocol-effects", "--inertia", str(inertia), "--pre-shear", str(pre), "-o", str(out)]
    assert main(argv) == 0
    ds = xr.load_dataset(out)
    assert ds.attrs["pre_shear_file_sha256"] == hashlib.sha256(pre.read_bytes()).hexdigest()
    assert str(inertia) in ds.attrs["config_json"]
    assert ds["first_contact_period"].values[1] == 3.0
    assert main(["protocol-effects", "-o", str(tmp_path / "none.nc")]) == 0
    assert xr.load_dataset(tmp_path / "none.nc").attrs["inertia_file"] == ""


def _drop(data: dict, key: str, index: int | None = None) -> dict:
    if index is None:
        data.pop(key)
    else:
        data["runs"][index].pop(key)
    return data


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (_drop(inertia_file(None), "St"), "missing key 'St'"),
        (_drop(inertia_file(None), "runs"), "missing key 'runs'"),
        (
            _drop(inertia_file(None), "diffusivity_late", 1),
            r"runs\[1\]: missing key 'diffusivity_late'",
        ),
        (inertia_file(None, runs=[run("inertial", "fast")]), r"runs\[0\]: key 'Sr' = 'fast'"),
        (inertia_file(None, runs=[run("verlet", "inf")]), r"key 'name' = 'verlet'"),
        (inertia_file(None, St="small"), "key 'St' = 'small' is not a number"),
        (inertia_file(None, runs=[run("inertial", "inf"), run("inertial", "inf")]), "two runs"),
    ],
)
def test_malformed_inertia_names_the_file_and_key(tmp_path, data, match):
    path = write(tmp_path, "bad.json", data)
    with pytest.raises(AnalysisError, match=match) as err:
        protocol_effects_product(path, None)
    assert str(path) in str(err.value)


def test_malformed_pre_shear_and_unreadable_files(tmp_path, capsys):
    data = pre_shear_file()
    data["runs"][1]["pre_shear_strain"] = 0
    path = write(tmp_path, "pre.json", data)
    with pytest.raises(AnalysisError, match=r"runs\[1\]: name 'pre-sheared' with pre_shear_strain"):
        protocol_effects_product(None, path)
    partial = partial_file()
    partial["pre_sheared"]["periods_simulated"] = 5
    with pytest.raises(AnalysisError, match="periods_simulated"):
        protocol_effects_product(None, write(tmp_path, "partial.json", partial))
    partial = partial_file()
    del partial["config_json_fresh"]
    with pytest.raises(AnalysisError, match="missing key 'config_json_fresh'"):
        protocol_effects_product(None, write(tmp_path, "partial2.json", partial))
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    with pytest.raises(AnalysisError, match=r"broken\.json: cannot read the inertia results"):
        protocol_effects_product(broken, None)
    from sheared.cli import main

    assert main(["protocol-effects", "--inertia", str(broken), "-o", str(tmp_path / "x.nc")]) == 2
    assert "broken.json" in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()


MACRO = re.compile(r"^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$", re.M | re.S)


def macros(lines: list[str]) -> dict[str, str]:
    out = {}
    for line in lines:
        name, body = MACRO.match(line).groups()
        assert name not in out
        out[name] = body
    return out


def test_macros_from_the_product(tmp_path):
    ds = protocol_effects_product(
        write(tmp_path, "inertia.json", inertia_file(tmp_path)),
        write(tmp_path, "pre.json", pre_shear_file()),
    )
    m = macros(protocol_macros(extract_protocol_effects(ds)))
    assert m["NumInertiaSt"] == "0.005" and m["NumInertiaN"] == "500"
    assert m["NumInertiaPeriods"] == "8" and m["NumInertiaRuns"] == "2"
    assert m["NumInertiaRunsContact"] == "2"
    assert (m["NumInertiaFirstContactMin"], m["NumInertiaFirstContactMax"]) == ("3", "5")
    assert m["NumInertiaFirstContactInf"] == "its first contact in period 5"
    assert m["NumOverdampedFirstContactInf"] == "no contact in 8 periods"
    assert m["RunInertiaVerdict"] == "with inertia, contacts come without attraction"
    assert m["NumInertiaDinf"] == r"\ensuremath{2.0\times10^{-8}}"
    assert m["NumOverdampedDinf"] == r"\ensuremath{1.0\times10^{-20}}"
    assert m["NumInertiaEtaDoublePrime"] == r"\ensuremath{-0.070}"
    assert m["NumInertiaFaRatioMin"] == m["NumInertiaFaRatioMax"] == "2.5"
    assert m["NumInertiaDRatioMax"] == "1.5"
    assert m["NumInertiaSrMin"] == m["NumInertiaSrMax"] == "10"
    table = m["RunInertiaTable"].split(r"\tabularnewline")[1:-1]
    assert len(table) == 4  # one row per run
    assert "overdamped & 10 & 7 &" in table[3]
    # D/D^inf and f_a/f_a^inf over an absorbing control are n/a (not the file's 4e7)
    assert "4.00" not in table[3] and table[3].count(r"\mbox{n/a}") == 2
    assert m["NumPreShearStrain"] == "3" and m["NumPreShearN"] == "100"
    assert m["NumPreShearSr"] == r"\ensuremath{\infty}, 10"
    assert m["NumPreShearFaPreInf"] == "0.60" and m["NumPreShearFaFreshInf"] == "0"
    assert m["NumPreShearFirstContactFreshInf"] == "no contact in 8 periods"
    assert m["RunPreShearVerdict"] == (
        "most particles of the pre-sheared start are in contact from the first period on, "
        "where the fresh start has none"
    )
    assert m["RunPreShearRecord"] == "the benchmark's result"
    rows = m["RunPreShearTable"].split(r"\tabularnewline")[1:-1]
    # Sr = inf first, fresh before pre-sheared
    assert len(rows) == 4
    assert rows[0].endswith(r"\ensuremath{\infty} & fresh & 0 & 8 & none in 8 & 0")
    assert rows[3].endswith("10 & pre-sheared & 3 & 8 & 1 & 0.90")


def test_macros_follow_the_data(tmp_path):
    """A changed measurement changes the words: no contact without attraction, few contacts
    after pre-shear, and nothing measured at all."""
    data = inertia_file(tmp_path)
    data["runs"][0].update(first_contact_period=None, active_fraction_late=0.0)
    pre = pre_shear_file()
    pre["runs"][1].update(active_fraction_late=0.2, first_contact_period=4)
    ds = protocol_effects_product(write(tmp_path, "i.json", data), write(tmp_path, "p.json", pre))
    m = macros(protocol_macros(extract_protocol_effects(ds)))
    assert (
        m["RunInertiaVerdict"] == "without attraction the inertial run stayed free of contacts too"
    )
    assert m["NumInertiaRunsContact"] == "1" and m["NumInertiaFirstContactMax"] == "3"
    assert m["NumInertiaFaRatioMax"] == r"\mbox{n/a}"  # f_a^inf = 0
    assert m["RunPreShearVerdict"] == (
        "some particles of the pre-sheared start are in contact, where the fresh start has none"
    )
    empty = macros(protocol_macros(None))
    assert empty["NumInertiaSt"] == r"\mbox{n/a}" and empty["RunInertiaTable"] == r"\mbox{n/a}"
    assert empty["RunPreShearRecord"] == "not measured"
    assert empty["NumOverdampedFirstContactInf"] == "not in this record"
    assert set(empty) == set(m)


def test_numbers_tex_carries_the_protocol_macros(tmp_path):
    from sheared.report.claims import evaluate_claims
    from sheared.report.numbers import numbers_tex
    from sheared.report.results import Results

    ds = protocol_effects_product(
        write(tmp_path, "inertia.json", inertia_file(tmp_path)),
        write(tmp_path, "partial.json", partial_file()),
    )
    results = Results(protocol_effects=extract_protocol_effects(ds))
    text = numbers_tex(evaluate_claims(results), results, config_sha256="0" * 64)
    assert r"\newcommand{\NumInertiaFirstContactMin}{3}" in text
    assert r"\newcommand{\NumPreShearFaPreInf}{0.60}" in text
    assert r"\newcommand{\RunPreShearRecord}{a partial record" in text
    mine = [
        line
        for line in text.splitlines()
        if line.startswith((r"\newcommand{\NumInertia", r"\newcommand{\NumPreShear"))
    ]
    assert len(mine) > 20
    assert not any("nan" in line.lower().replace("n/a", "") for line in mine)


def test_late_standard_error_and_the_rate_dependence_phrase(tmp_path):
    """The late f_a's batch-means error (second half, 10 blocks) and the ratio's error from
    both runs; the phrase names the Sr where the ratio is more than 3 errors from 1."""
    transient = [0.0] * 20

    def series(low, high):  # second half: ten blocks of two, alternating low and high
        return transient + [low, low, high, high] * 5

    data = inertia_file(tmp_path)
    data["runs"] = [
        run("inertial", "inf", periods=40, active_fraction=series(0.4, 0.6),
            active_fraction_late=0.5),
        run("inertial", "100", periods=40, active_fraction=series(0.4, 0.6),
            active_fraction_late=0.5),
        run("inertial", "10", periods=40, active_fraction=series(0.79, 0.81),
            active_fraction_late=0.8),
    ]  # fmt: skip
    ds = protocol_effects_product(write(tmp_path, "i.json", data), None)
    # blocks 0.4, 0.6, ... : standard deviation 0.1 sqrt(10 / 9), over sqrt(10) blocks
    assert ds["active_fraction_late_se"].values == pytest.approx([0.1 / 3, 0.1 / 3, 0.01 / 3])
    assert math.isnan(ds["active_fraction_ratio_se"].values[0])  # the control itself
    assert ds["active_fraction_ratio_se"].values[1] == pytest.approx(math.hypot(0.2 / 3, 0.2 / 3))
    expected = 1.6 * math.hypot(0.01 / 3 / 0.8, 0.1 / 3 / 0.5)
    assert ds["active_fraction_ratio_se"].values[2] == pytest.approx(expected)
    m = macros(protocol_macros(extract_protocol_effects(ds)))
    assert m["RunInertiaRateDependence"] == (
        r"$f_a/f_a^\infty$ differs from 1 by more than 3 standard errors at $\mathrm{Sr}$ = 10"
        r" and not at 100: the rate dependence sets in between $\mathrm{Sr}$ = 10 and 100"
    )
    # every Sr changed: the onset lies at the largest measured or above
    data["runs"][1]["active_fraction"] = series(0.79, 0.81)
    data["runs"][1]["active_fraction_late"] = 0.8
    ds = protocol_effects_product(write(tmp_path, "i2.json", data), None)
    m = macros(protocol_macros(extract_protocol_effects(ds)))
    assert m["RunInertiaRateDependence"].endswith(
        "at $\\mathrm{Sr}$ = 100, 10: the rate dependence reaches the largest Sr measured "
        "(100), so its onset lies there or above"
    )
    # a file without per-period f_a has no error bars
    for r in data["runs"]:
        del r["active_fraction"]
    ds = protocol_effects_product(write(tmp_path, "i3.json", data), None)
    m = macros(protocol_macros(extract_protocol_effects(ds)))
    assert m["RunInertiaRateDependence"].startswith("the runs carry no error bar")


def test_extrapolated_periods_are_left_out_of_the_late_error(tmp_path):
    """A run with period skipping writes null for its extrapolated periods: the late error is
    that of the simulated periods alone; anything else in the series is refused."""
    transient = [0.0] * 20
    simulated = [0.4, 0.4, 0.6, 0.6] * 5
    # the late half of 40 periods: simulated[:10] interleaved with nulls, 10 values
    with_gaps = transient + [x for v in simulated[:10] for x in (v, None)]
    data = inertia_file(tmp_path)
    data["runs"] = [
        run("overdamped", "inf", periods=40, active_fraction=transient + simulated,
            active_fraction_late=0.5),
        run("overdamped", "10", periods=40, active_fraction=with_gaps, active_fraction_late=0.5),
    ]  # fmt: skip
    ds = protocol_effects_product(write(tmp_path, "gaps.json", data), None)
    late = np.array(with_gaps[20:], dtype=float)
    late = late[np.isfinite(late)]
    expected = float(np.std(late.reshape(10, -1).mean(axis=1), ddof=1) / math.sqrt(10))
    assert ds["active_fraction_late_se"].values[1] == pytest.approx(expected)
    data["runs"][1]["active_fraction"] = [*with_gaps[:-1], "x"]
    with pytest.raises(AnalysisError, match=r"runs\[1\]: key 'active_fraction' must be a list"):
        protocol_effects_product(write(tmp_path, "bad.json", data), None)
