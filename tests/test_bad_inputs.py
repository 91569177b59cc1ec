"""Bad input through the command line: one line on stderr, exit status 2, no traceback."""

from __future__ import annotations

import re

import pytest

from cellact import designs

PROTOTYPE = designs.path("paper_prototype").read_text()


def _without(key: str, text: str = PROTOTYPE) -> str:
    return "\n".join(line for line in text.splitlines() if not line.startswith(f"{key} ="))


# (id, file text or None for the built-in prototype, extra CLI args, expected message)
CASES = [
    ("wrong dimension", None, ["--set", 'layer2.k_x="12 N"'],
     "layer2.k_x = 12 N: expected a stiffness ([force]/[length])"),
    ("theta0 above 90", None, ["--set", "layer2.theta0=95 deg"],
     "layer2.theta0 = 95 deg: expected an angle in (0 deg, 90 deg)"),
    ("theta0 zero", None, ["--set", "layer2.theta0=0 deg"],
     "layer2.theta0 = 0 deg: expected an angle in (0 deg, 90 deg)"),
    ("theta0 negative", None, ["--set", "layer2.theta0=-8 deg"],
     "layer2.theta0 = -8 deg: expected an angle in (0 deg, 90 deg)"),
    ("unit missing", None, ["--set", 'layer2.theta0="8"'],
     "layer2.theta0 = 8: the unit is missing; expected an angle"),
    ("bare number", None, ["--set", "layer2.theta0=8"],
     "layer2.theta0 = 8: expected an angle with its unit, as a string"),
    ("negative mass", None, ["--set", "layer2.oblique_link_mass=-0.345 g"],
     "layer2.oblique_link_mass = -0.345 g: expected a mass greater than zero"),
    ("zero mass", None, ["--set", "layer1.mass=0 g"],
     "layer1.mass = 0 g: expected a mass greater than zero"),
    ("zero length", None, ["--set", "layer2.body_length=0 mm"],
     "layer2.body_length = 0 mm: expected a length greater than zero"),
    ("negative inertia", None, ["--set", "layer2.oblique_link_inertia=-1 g*mm^2"],
     "layer2.oblique_link_inertia = -1 g·mm²: expected a moment of inertia zero or more"),
    ("thick flexure", None, ["--set", "layer2.flexure.thickness=4 mm"],
     "layer2.flexure.thickness = 4 mm: expected less than the flexure length (3.51 mm)"),
    ("flexure as thick as long", None, ["--set", "layer2.flexure.thickness=3.51 mm"],
     "layer2.flexure.thickness = 3.51 mm: expected less than the flexure length"),
    ("zero count", None, ["--set", "layer2.units_in_series=0"],
     "layer2.units_in_series = 0: expected a positive whole number"),
    ("fractional count", None, ["--set", "layer2.units_in_series=2.5"],
     "layer2.units_in_series = 2.5: expected a positive whole number"),
    ("count as string", None, ["--set", 'layer2.units_in_series="6"'],
     "layer2.units_in_series = '6': expected a positive whole number"),
    ("negative chain", None, ["--set", "chain.units=-1"],
     "chain.units = -1: expected a positive whole number"),
    ("boolean chain", None, ["--set", "chain.units=true"],
     "chain.units = True: expected a positive whole number"),
    ("unknown key", None, ["--set", "layer2.thetta0=8 deg"],
     "layer2.thetta0: unknown key; did you mean 'theta0'?"),
    ("unknown table", None, ["--set", "layr2.theta0=8 deg"],
     "layr2: unknown key; did you mean 'layer2'?"),
    ("unknown flexure key", None, ["--set", "layer2.flexure.thicknes=1 mm"],
     "layer2.flexure.thicknes: unknown key; did you mean 'thickness'?"),
    ("missing key", _without("theta0"), [], "layer2.theta0: missing"),
    ("missing stack", PROTOTYPE.replace("[stack]", "[stak]"), [],
     "stak: unknown key; did you mean 'stack'?"),
    ("layer gap", PROTOTYPE.replace("[layer2]", "[layer3]").replace("[layer2.", "[layer3."), [],
     "layer2: missing; layers are numbered from 1 without gaps"),
    ("malformed toml", PROTOTYPE.replace('theta0 = "8 deg"', "theta0 = 8 deg"), [],
     "not valid TOML: "),
    ("bad layer kind", None, ["--set", "layer2.kind=triangle"],
     "layer2.kind = 'triangle': expected 'rhombus' or 'lumped'"),
    ("rhombus keys in a lumped layer", None, ["--set", "layer2.kind=lumped"],
     "layer2.units_in_series: unknown key"),
    ("both stack forms", None, ["--set", "stack.stiffness=38 N/um"],
     "stack.blocked_force: give either blocked_force or stiffness, not both"),
    ("wrong modulus dimension", None, ["--set", "layer2.flexure.modulus=110 GPa/m"],
     "layer2.flexure.modulus = 110 GPa/m: expected an elastic modulus ([pressure])"),
    ("yield as force", None, ["--set", "layer2.flexure.yield_strength=400 N"],
     "layer2.flexure.yield_strength = 400 N: expected a stress ([pressure])"),
    ("inertia without area", None, ["--set", "layer2.oblique_link_inertia=4.3 kg*m"],
     "layer2.oblique_link_inertia = 4.3 kg*m: expected a moment of inertia ([mass]*[length]^2)"),
    ("set without equals", None, ["--set", "chain.units"],
     "--set 'chain.units': expected KEY=VALUE"),
    ("set through a value", None, ["--set", "layer2.theta0.x=1"],
     "--set layer2.theta0.x: layer2.theta0 is a value, not a table"),
    ("unknown unit", None, ["--set", "layer2.k_x=12 furlongz/mm"],
     "layer2.k_x = '12 furlongz/mm': cannot read it as a quantity"),
    ("bad choice", None, ["--set", "layer1.output_motion=sideways"],
     "layer1.output_motion = 'sideways': expected one of 'contracts', 'extends'"),
    ("bad compensator", None, ["--set", "servo.compensator=(s+1"],
     "servo.compensator = '(s+1': compensator '(s+1': the expression ends too soon"),
    ("compensator not text", None, ["--set", "servo.compensator=3"],
     "servo.compensator = 3: expected a string"),
    ("load without kind", None, ["--set", "load.mass=1 g"],
     "load.kind: missing; expected one of 'flapping_wing', 'mass', 'spring', 'chain'"),
    ("load list without units", None,
     ["--set", "load.kind=chain", "--set", "load.masses=[1, 2]", "--set",
      'load.stiffnesses=["1 N/m", "2 N/m"]'],
     "load.masses[0] = 1: expected a mass with its unit, as a string"),
    ("load lists of unequal length", None,
     ["--set", "load.kind=chain", "--set", 'load.masses=["1 g"]', "--set",
      'load.stiffnesses=["1 N/m", "2 N/m"]'],
     "load.stiffnesses: 2 values; expected one for each of the 1 masses"),
    ("name not text", None, ["--set", "name=3"], "name = 3: expected a string"),
    ("part not a table", None, ["--set", "layer2.flexure=5"],
     "layer2.flexure = 5: expected a table [layer2.flexure]"),
    ("lumped keys in a rhombus layer", None, ["--set", "layer1.kind=rhombus"],
     "layer1.free_displacement: unknown key"),
    ("flexure longer than link", None,
     ["--set", "layer2.oblique_link_thickness=2 mm", "--set", "layer2.oblique_link_length=7 mm"],
     "layer2.oblique_link_length = 7 mm: expected more than the two flexure lengths"),
]


@pytest.mark.parametrize(("text", "args", "message"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
@pytest.mark.parametrize("command", ["validate", "statics"])
def test_bad_design_input(cli, tmp_path, command, text, args, message):
    files = []
    if text is not None:
        path = tmp_path / "design.toml"
        path.write_text(text)
        files = [str(path)]
    run = cli(command, *files, *args)
    assert run.code == 2
    assert run.stdout == ""
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1, run.stderr
    assert lines[0].startswith("error: ")
    assert message in lines[0]
    assert "Traceback" not in run.stderr


def test_malformed_toml_names_the_line(cli, tmp_path):
    path = tmp_path / "d.toml"
    path.write_text(PROTOTYPE.replace('theta0 = "8 deg"', "theta0 = 8 deg"))
    line = PROTOTYPE.splitlines().index('theta0 = "8 deg"') + 1
    run = cli("validate", str(path))
    assert run.code == 2 and f"line {line}" in run.stderr


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: p / "missing.toml", "no such design file"),
        (lambda p: p, "is a directory, expected a design file"),
        (lambda p: (p / "bin.toml").write_bytes(b"\xff\xfe\x00\x81") and p / "bin.toml",
         "not a text file"),
    ],
    ids=["missing file", "directory", "binary file"],
)
def test_unreadable_files(cli, tmp_path, make, message):
    run = cli("validate", str(make(tmp_path)))
    assert run.code == 2
    assert message in run.stderr and len(run.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("voltage", "message"),
    [("200 V", "--voltage = 200 V: expected a voltage from 0 V to the stack's maximum of 150 V"),
     ("200 N", "--voltage = 200 N: expected a voltage ([electric potential])")],
)
def test_bad_voltage(cli, voltage, message):
    run = cli("statics", "--voltage", voltage)
    assert run.code == 2 and message in run.stderr


def test_suspended_mass_cannot_be_derived(tmp_path, cli):
    text = designs.path("three_layer").read_text().replace('mass = "1.9 g"\n', "")
    path = tmp_path / "d.toml"
    path.write_text(text)
    run = cli("validate", str(path))
    assert run.code == 2
    assert "layer1.suspended_mass: missing; give it, or give stack.mass" in run.stderr


def test_case_table_is_large():
    assert len(CASES) >= 30


@pytest.mark.parametrize(
    ("args", "message"),
    [(["statics", "--points", "x"], "error (cellact statics): No such option: --points"),
     (["nosuch"], "error (cellact): No such command 'nosuch'."),
     (["bode", "--points", "x"], "error (cellact bode): Invalid value for '--points'"),
     (["fit", "paper_prototype"], "error (cellact fit): Missing argument 'data'.")],
)
def test_usage_errors_are_one_line(args, message):
    """The installed command (not the in-process runner): usage errors end in one line, 2."""
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-m", "cellact", *args], capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), run.stderr


# Schema checks (issue 11 item 2), in-process: every value's type is checked against the
# field its key names before anything reads it; nesting, sizes and counts are bounded.
SCHEMA = [
    ("kind array", ["layer2.kind=['a']"],
     "layer2.kind = ['a']: expected a string, 'rhombus' or 'lumped'"),
    ("kind table", ["layer2.kind={a=1}"], "layer2.kind = {'a': 1}: expected a string"),
    ("load kind array", ["load.kind=[1]"], "load.kind = [1]: expected a string, one of"),
    ("table where a string belongs", ["name={a=1}"], "name = {'a': 1}: expected a string"),
    ("string where a table belongs", ["stack='pzt'"], "stack = 'pzt': expected a table [stack]"),
    ("boolean count", ["chain.units=true"], "chain.units = True: expected a positive whole"),
    ("boolean number", ["damping.ratio=true"],
     "damping.ratio = True: expected a number without a unit"),
    ("count too large", ["chain.units=100000000000"],
     "chain.units = 100000000000: expected a positive whole number of at most 1000000"),
    ("count of 400 digits", ["chain.units=" + "9" * 400],
     "chain.units = <an integer of about 401 digits>: expected a positive whole number"),
    ("nan number", ["damping.ratio=nan"],
     "damping.ratio = nan: expected a finite number without a unit"),
    ("number of 400 digits", ["damping.ratio=" + "9" * 400],
     "expected a finite number without a unit"),
    ("empty name", ["name=''"], "name = '': expected a name that is not empty"),
    ("huge description", ["description='" + "x" * 15_000 + "'"],
     "description = 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx'… (15000 characters): expected a "
     "string of at most 10000 characters"),
    ("deep array", ["layer2.theta0=" + "[" * 500 + "]" * 500],
     "--set layer2.theta0: line 1: arrays or inline tables nested deeper than 8 levels"),
    ("long key", [".".join(["a"] * 5000) + "=1"], "a key of 5000 parts"),
    ("long value", ["description=" + "z" * 30_000], "longer than 20000 characters"),
    ("datetime", ["layer2.theta0=1979-05-27"],
     "layer2.theta0 = datetime.date(1979, 5, 27): expected an angle ([angle]) as a string"),
]


@pytest.mark.parametrize(("sets", "message"), [c[1:] for c in SCHEMA],
                         ids=[c[0] for c in SCHEMA])
def test_schema_checks_before_use(sets, message):
    from cellact.design.file import loads_design
    from cellact.errors import DesignError

    with pytest.raises(DesignError) as info:
        loads_design(PROTOTYPE, overrides=sets)
    assert message in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("text", "message"),
    [("x = " + "[" * 500 + "]" * 500, "<string>: line 1: arrays or inline tables nested deeper "
      "than 8 levels; a design file needs at most 2"),
     ("x = " + "{a = " * 300 + "1" + "}" * 300, "nested deeper than 8 levels"),
     ('s = "[[[[[[[[[[[[[["\n' + "x = '{{{{{{{{{{{{'\n" + "# [[[[[[[[[[[[[[[[\n" +
      's2 = """\n[[[[[[[[[[[[[[[[\n"""\n', "s: unknown key"),  # read by tomllib, not refused
     (".".join(["a"] * 10_000) + " = 1", "a dotted key of more than 8 parts"),
     ("x = " + "9" * 5000, "not valid TOML: an integer of more than 4300 digits"),
     ("[" + "a." * 20 + "b]", "a dotted key of more than 8 parts")],
    ids=["deep array", "deep inline tables", "brackets in strings and comments",
         "long dotted key", "huge integer", "deep header"],
)
def test_toml_nesting_is_bounded_before_tomllib(text, message):
    from cellact.design.file import loads_design
    from cellact.errors import CellactError

    with pytest.raises(CellactError, match=re.escape(message)):
        loads_design(text)


def test_design_file_size_and_kind_are_checked_before_reading(tmp_path):
    import os

    from cellact.design.file import MAX_FILE_BYTES, load_design
    from cellact.errors import DesignFileError

    big = tmp_path / "big.toml"
    big.write_text(PROTOTYPE + "#" * MAX_FILE_BYTES)
    with pytest.raises(DesignFileError, match=r"big.toml: \d+ bytes; a design file is at most "
                                              "1000000 bytes"):
        load_design(big)
    os.mkfifo(tmp_path / "pipe.toml")
    with pytest.raises(DesignFileError, match="pipe.toml: not a regular file"):
        load_design(tmp_path / "pipe.toml")
    latin = tmp_path / "latin.toml"
    latin.write_bytes(PROTOTYPE.encode() + b"\n# \xb5m\n")
    with pytest.raises(DesignFileError, match="not a text file .expected UTF-8 TOML; byte"):
        load_design(latin)
