"""Reading TRIOS 5, TRIOS 4 and CSV exports: real files, known answers and bad input."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
from experiments_helpers import ARES, TRIOS4, osc_step, trios5_text

from sheared.experiments.errors import (
    DuplicateStepError,
    ExperimentDataError,
    ExportFormatError,
    ExportValueError,
    IdentityWarning,
    IngestWarning,
    PointCountError,
    UnknownUnitError,
)
from sheared.experiments.exports import read_export
from sheared.experiments.trios_writer import StepTable


def read_quietly(path, **kw):
    """Read an export, failing on any warning (genuine files satisfy the identities)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return read_export(path, **kw)


@pytest.fixture(scope="module")
def ares():
    return read_quietly(ARES)


@pytest.fixture(scope="module")
def trios4():
    return read_quietly(TRIOS4)


def write(tmp_path, text, name="export.txt"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def raises_at(exc_type, path, line, column, problem):
    """pytest.raises for an ExperimentDataError with exactly this location."""
    expected = f"{path}:{line}: column '{column}': "
    return pytest.raises(exc_type, match="^" + re.escape(expected) + ".*" + re.escape(problem))


# ---------------------------------------------------------------------------------- real files


def test_ares_trios5_file_parses(ares):
    assert ares.layout == "trios5"
    assert len(ares.steps) == 20
    assert all(step.n_points == step.declared_points == 17 for step in ares.steps)
    assert all(len(step.columns) == 57 for step in ares.steps)
    assert ares.steps[0].name == "Frequency sweep (150.0 °C)"
    assert ares.steps[-1].name == "Frequency sweep (-40.0 °C)"
    assert ares.header["Parameters: File Parameters/Instrument type"] == "AresG2"
    assert len(ares.sha256) == 64


def test_ares_first_point_identities(ares):
    """The identities quoted in tests/fixtures/trios/README.md, on the first ARES point."""
    step = ares.steps[0]

    def first(variable):
        return float(step.values(variable)[0])

    omega, gp, gpp = first("angular_frequency"), first("storage_modulus"), first("loss_modulus")
    gamma0 = first("strain_amplitude")
    assert omega == pytest.approx(0.62832, rel=1e-5)
    assert math.hypot(gp, gpp) == pytest.approx(10568.0, rel=1e-5)
    assert first("complex_modulus") == pytest.approx(10568.0, rel=1e-6)
    assert first("complex_viscosity") == pytest.approx(16819.5, rel=1e-5)
    assert first("complex_modulus") / omega == pytest.approx(16819.5, rel=1e-5)
    assert first("dynamic_viscosity") == pytest.approx(5229.1, rel=1e-5)
    assert gpp / omega == pytest.approx(5229.1, rel=1e-5)
    assert first("out_of_phase_viscosity") == pytest.approx(gp / omega, rel=1e-6)
    assert gamma0 == pytest.approx(0.0100105, rel=1e-5)  # 1.00105 % as a fraction
    assert first("strain_rate_amplitude") == pytest.approx(0.0062898, rel=1e-4)
    assert gamma0 * omega == pytest.approx(0.0062898, rel=1e-4)
    assert first("stress_amplitude") == pytest.approx(105.79, rel=1e-4)
    assert first("complex_modulus") * gamma0 == pytest.approx(105.79, rel=1e-4)
    assert first("tan_delta") == pytest.approx(0.32711, rel=1e-4)
    assert gpp / gp == pytest.approx(0.32711, rel=1e-4)


def test_ares_cells_converted_column_by_column(ares):
    step = ares.steps[0]
    torque = step.column("oscillation_torque")
    assert (torque.unit, torque.si_unit) == ("g.cm", "N m")
    assert torque.values[0] == pytest.approx(0.108450026649023 * 9.80665e-5)
    assert step.column("phase_angle").values[0] == pytest.approx(math.radians(18.1133201694153))
    assert step.column("temperature").si_unit == "degC"
    assert step.column("gap").values[0] == pytest.approx(1.02824240457267e-3)
    assert step.values("status_bits")[0] == 0xB6453
    assert step.values("status_bits_2")[0] == 0x110
    assert step.values("torque_transducer")[0] == "FRT"
    assert step.values("date_time")[0] == np.datetime64("2023-06-26T13:43:31")
    assert np.isnan(step.values("viscosity")).all()  # empty cells
    assert step.column("col_complex_compliance").values[0] == pytest.approx(94.6252839639783e-6)


def test_original_names_and_units_kept_in_attributes(ares):
    ds = ares.steps[0].to_dataset()
    attrs = ds["strain_amplitude"].attrs
    assert attrs["original_name"] == "Oscillation strain"
    assert attrs["original_units"] == "%"
    assert attrs["units"] == "1"
    assert ds["out_of_phase_viscosity"].attrs["original_name"] == "Out of phase component of η*"
    assert ds["source_line"].values[0] == 106
    assert ds.sizes["point"] == 17


def test_trios4_min_mpa_micronewton_metre_columns(trios4):
    assert trios4.layout == "trios4"
    assert [s.name for s in trios4.steps] == [
        "Amplitude sweep - 1",
        "Frequency sweep - 2",
        "Flow ramp - 3",
    ]
    assert [s.n_points for s in trios4.steps] == [29, 29, 223]
    amp = trios4.steps[0]
    assert amp.column("step_time").unit == "min"
    assert amp.values("step_time")[0] == pytest.approx(0.102874898910522 * 60.0)
    assert amp.column("storage_modulus").unit == "MPa"
    assert amp.values("storage_modulus")[0] == pytest.approx(18367.46484375)
    assert amp.values("stress_amplitude")[0] == pytest.approx(1.81945085525513)
    assert amp.column("torque").unit == "µN.m"
    assert amp.values("torque")[0] == pytest.approx(-4.90157981403172e-6)
    assert amp.values("gap")[0] == pytest.approx(1000.02996623516e-6)
    # identities hold once MPa and Pa.s are on one footing
    omega = amp.values("angular_frequency")[0]
    assert amp.values("complex_viscosity")[0] == pytest.approx(
        amp.values("complex_modulus")[0] / omega, rel=1e-6
    )
    flow = trios4.steps[2]
    assert flow.values("termination_reason")[0] == "Normal"
    assert flow.values("shear_stress")[0] == pytest.approx(5.30950021743774)
    assert flow.row_lines[0] == 238 and flow.row_lines[-1] == 460


def test_csv_with_bracketed_units(tmp_path):
    path = write(
        tmp_path,
        "# sample: test\n"
        "Shear rate [1/s],Viscosity [Pa.s],Stress [kPa],Normal stress difference N1 [Pa],Note\n"
        "0.1,10.0,0.001,-0.5,ok\n"
        "\n"
        "1.0,10.0,0.01,-5,\n",
        "flow.csv",
    )
    export = read_quietly(path)
    assert export.layout == "csv"
    (step,) = export.steps
    assert step.name == "flow"
    assert step.values("shear_stress").tolist() == pytest.approx([1.0, 10.0])
    assert step.values("first_normal_stress_difference").tolist() == [-0.5, -5.0]
    assert step.values("col_note").tolist() == ["ok", ""]
    assert step.row_lines.tolist() == [3, 5]
    assert export.header["sample"] == "test"


def test_csv_semicolon_separator(tmp_path):
    path = write(tmp_path, "Step time [min];Temperature [C]\n1;21.2\n", "t.csv")
    step = read_quietly(path).steps[0]
    assert step.values("step_time").tolist() == [60.0]
    assert step.column("temperature").si_unit == "degC"


def test_crlf_and_bom_are_accepted(tmp_path):
    text = trios5_text(osc_step())
    path = tmp_path / "win.txt"
    path.write_bytes(b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode("utf-8"))
    export = read_quietly(path)
    assert export.steps[0].n_points == 3


# ---------------------------------------------------------------------------------- identities


def test_identity_violation_warns_naming_file_and_row(tmp_path):
    step = osc_step(n=4)
    step.rows[2][6] = "999.0"  # Complex viscosity of the third data row
    text = trios5_text(step)
    path = write(tmp_path, text)
    row_line = text.split("\n").index("Data point\t" + "\t".join(step.rows[2])) + 1
    with pytest.warns(IdentityWarning) as record:
        read_export(path)
    (message,) = [str(w.message) for w in record]
    assert message.startswith(f"{path}:{row_line}: column 'Complex viscosity': ")
    assert "eta* = |G*|/omega" in message
    assert "1 of 4 rows" in message and "data point 3" in message


def test_identity_tolerance_is_adjustable(tmp_path):
    step = osc_step(n=2)
    step.rows[0][7] = f"{float(step.rows[0][7]) * 1.002:.9g}"  # eta' off by 0.2 %
    path = write(tmp_path, trios5_text(step))
    with pytest.warns(IdentityWarning, match="eta' = G''/omega"):
        read_export(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_export(path, rtol=0.01)


# ---------------------------------------------------------------------------------- bad input


def test_unknown_format(tmp_path):
    path = write(tmp_path, "\nhello world\tfoo\nmore\n")
    with raises_at(ExportFormatError, path, 2, "hello world", "unknown export format"):
        read_export(path)


def test_empty_file(tmp_path):
    path = write(tmp_path, "\n\n")
    with raises_at(ExportFormatError, path, 1, "-", "the file is empty"):
        read_export(path)


def test_unparseable_number(tmp_path):
    step = osc_step()
    step.rows[1][3] = "1.2.3"
    text = trios5_text(step)
    path = write(tmp_path, text)
    line = text.split("\n").index("Data point\t" + "\t".join(step.rows[1])) + 1
    with raises_at(ExportValueError, path, line, "Storage modulus", "cannot parse '1.2.3'"):
        read_export(path)


def test_decimal_comma_gets_a_hint(tmp_path):
    step = osc_step()
    step.rows[0][4] = "1000,5"
    path = write(tmp_path, trios5_text(step))
    with pytest.raises(ExportValueError, match=r"column 'Loss modulus'.*decimal comma"):
        read_export(path)


def test_malformed_status_word(tmp_path):
    step = osc_step()
    step.rows[0][9] = "0xZZ"
    path = write(tmp_path, trios5_text(step))
    with pytest.raises(ExportValueError, match=r"column 'Status bits': cannot parse '0xZZ'"):
        read_export(path)


def test_unknown_unit(tmp_path):
    step = osc_step()
    step.units[3] = "furlong"
    text = trios5_text(step)
    path = write(tmp_path, text)
    line = text.split("\n").index("Units\t" + "\t".join(step.units)) + 1
    with raises_at(UnknownUnitError, path, line, "Storage modulus", "unknown symbol 'furlong'"):
        read_export(path)


def test_unit_that_does_not_fit_the_quantity(tmp_path):
    step = osc_step()
    step.units[3] = "Pa.s"  # a viscosity unit on a modulus
    path = write(tmp_path, trios5_text(step))
    with pytest.raises(UnknownUnitError, match=r"'Storage modulus': unit 'Pa.s' does not fit"):
        read_export(path)


def test_number_of_points_disagrees_with_rows(tmp_path):
    text = trios5_text(osc_step(n=3)).replace("Number of points\t3", "Number of points\t4")
    path = write(tmp_path, text)
    line = text.split("\n").index("Number of points\t4") + 1
    with raises_at(PointCountError, path, line, "Number of points", "declares 4 points but has 3"):
        read_export(path)


def test_duplicated_step(tmp_path):
    text = trios5_text(osc_step("Oscillation time"), osc_step("Oscillation time"))
    path = write(tmp_path, text)
    lines = [i + 1 for i, s in enumerate(text.split("\n")) if s.startswith("Step name\t")]
    with raises_at(
        DuplicateStepError,
        path,
        lines[1],
        "Step name",
        f"duplicated step 'Oscillation time' (first defined at line {lines[0]})",
    ):
        read_export(path)


def test_row_that_is_not_a_data_point(tmp_path):
    text = trios5_text(osc_step()).replace("Data point\t2\t", "Datapoint\t2\t")
    path = write(tmp_path, text)
    with pytest.raises(ExportFormatError, match=r"column 'Datapoint': unexpected row"):
        read_export(path)


def test_short_and_long_rows(tmp_path):
    text = trios5_text(osc_step(n=1))
    short = text.replace("\t0xB6453\t6/26/2023 1:43:31 PM\n", "\n")
    path = write(tmp_path, short)
    with pytest.raises(ExportFormatError, match=r"column 'Status bits'.*row has 9 cells for 11"):
        read_export(path)
    path = write(tmp_path, text.replace("1:43:31 PM\n", "1:43:31 PM\t42\n"), "long.txt")
    with pytest.raises(ExportFormatError, match=r"column '#12'.*row has 12 cells for 11"):
        read_export(path)


def test_trios4_row_separated_from_its_step(tmp_path):
    text = TRIOS4.read_text(encoding="utf-8").split("\n")
    # a blank line inside the flow ramp would leave the rows after it outside any step
    text.insert(300, "")
    path = write(tmp_path, "\n".join(text))
    with pytest.raises(ExportFormatError, match=r":302: column '[0-9.]+': row after the blank"):
        read_export(path)


def test_trios4_unparseable_number_names_line(tmp_path):
    text = TRIOS4.read_text(encoding="utf-8").split("\n")
    cells = text[170].split("\t")  # line 171, second data row of the amplitude sweep
    cells[18] = "n/a"  # Loss modulus
    text[170] = "\t".join(cells)
    path = write(tmp_path, "\n".join(text))
    with raises_at(ExportValueError, path, 171, "Loss modulus", "cannot parse 'n/a'"):
        read_export(path)


def test_errors_carry_their_location():
    err = ExportValueError("x.txt", 12, "Storage modulus", "bad")
    assert isinstance(err, ValueError) and isinstance(err, ExperimentDataError)
    assert (err.path, err.line, err.column, err.problem) == ("x.txt", 12, "Storage modulus", "bad")
    assert str(err) == "x.txt:12: column 'Storage modulus': bad"


def test_windows_1252_export_is_read_with_a_warning(tmp_path):
    step = StepTable("Flow", ["Shear rate", "Viscosity", "Temperature"], ["1/s", "Pa.s", "°C"],
                     [["1", "10", "21.2"]])  # fmt: skip
    path = tmp_path / "ansi.txt"
    path.write_bytes(trios5_text(step).encode("cp1252"))
    with pytest.warns(IngestWarning, match=r"ansi\.txt:\d+: column '-': not UTF-8.*Windows-1252"):
        export = read_export(path)
    assert export.steps[0].column("temperature").unit == "°C"
