"""The hostile cases of issue 11, as data: a command line and the files it finds.

Each case is run through the real command line in a folder of its own (see
``test_cli_fuzz.py``), and must end as a user error does: exit status 2, exactly one line on
stderr, no traceback, no file created or changed, within a time limit. Cases are generated
by families (every dimensional option x a list of bad quantities, every reader x a list of
bad records), not written one by one.

``python -m tests.fuzz.cases`` prints the number of cases in each family.
"""

from __future__ import annotations

import functools
import io
import json
import math
import re
import tempfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Case", "CASES", "FAMILIES", "WAITING", "counts"]

#: The families of issue 11, in its order.
FAMILIES = ("units", "structure", "compensator", "data", "options", "outputs", "resources")


@dataclass(frozen=True)
class Case:
    """One hostile command line.

    Parameters
    ----------
    family, name : str
        The family of issue 11 and a short name; ``id`` joins them.
    args : tuple of str
        The arguments after ``cellact``.
    files : tuple of (str, bytes or None)
        Files to create in the case's folder before the run (``None``: a folder).
    expect : tuple of str
        Fragments the one line on stderr must hold (the key, what was expected).
    setup : tuple of str
        Special set-ups: ``"fifo:NAME"`` (a named pipe), ``"readonly:NAME"`` (a folder the
        command may not write in; not checkable as root).
    timeout : float
        Seconds the command may take.
    """

    family: str
    name: str
    args: tuple[str, ...]
    files: tuple[tuple[str, bytes | None], ...] = ()
    expect: tuple[str, ...] = ()
    setup: tuple[str, ...] = ()
    timeout: float = 20.0
    tags: tuple[str, ...] = field(default=())

    @property
    def id(self) -> str:
        return f"{self.family}-{self.name}"


def _prototype() -> str:
    from cellact import designs

    return designs.path("paper_prototype").read_text(encoding="utf-8")


PROTOTYPE = _prototype()


def _with(key: str, value: str, text: str = PROTOTYPE) -> str:
    """The prototype with ``key = ...`` (the first such line) given ``value`` (TOML text)."""
    pattern = re.compile(rf"^{re.escape(key)} = .*$", re.MULTILINE)
    assert pattern.search(text), key
    return pattern.sub(lambda _: f"{key} = {value}", text, count=1)


def _top(line: str, text: str = PROTOTYPE) -> str:
    """The prototype with a top-level ``line`` before its first table."""
    at = text.index("\n[")
    return text[:at] + "\n" + line + text[at:]


def _toml_string(text: str) -> str:
    """``text`` as a TOML basic string (JSON's escapes are TOML's)."""
    return json.dumps(text, ensure_ascii=False)


# --- units: the quantity grammar ------------------------------------------------------------

#: Quantities that must be refused wherever a quantity is read (name, text).
BAD_QUANTITIES: tuple[tuple[str, str], ...] = (
    ("power tower", "10**10**10 N/mm"),
    ("caret tower", "10^10^10 N/mm"),
    ("division by zero", "1/0 N/mm"),
    ("open parenthesis", "(12 N/mm"),
    ("unclosed unit parenthesis", "12 N/(mm"),
    ("stray close parenthesis", "12 N/mm)"),
    ("nested parentheses", "12 N/((mm))"),
    ("5000 digits", "9" * 5000 + " N/mm"),
    ("unicode minus", "13\u22121 N/mm"),
    ("leading unicode minus", "\u221212 N/mm"),
    ("two numbers", "12 3 N/mm"),
    ("empty", ""),
    ("blank", "   "),
    ("nan", "nan N/mm"),
    ("inf", "inf N/mm"),
    ("minus inf", "-inf N/mm"),
    ("overflow", "1e999 N/mm"),
    ("four-digit exponent", "1e1000 N/mm"),
    ("underflow", "1e-400 N/mm"),
    ("large power", "12 N/mm^100"),
    ("huge power", "12 N/mm^99999999999999999999"),
    ("fractional power", "12 N/mm^0.5"),
    ("double caret", "12 N/mm^^2"),
    ("double slash", "12 N//mm"),
    ("trailing operator", "12 N/mm*"),
    ("unknown unit", "12 furlongz/mm"),
    ("python call", "__import__('os').system('true') N/mm"),
    ("lambda", "lambda: 12"),
    ("arabic digits", "\u0661\u0662 N/mm"),
    ("fullwidth digits", "\uff11\uff12 N/mm"),
    ("hex number", "0x10 N/mm"),
    ("underscored digits", "1_000 N/mm"),
    ("arithmetic", "2*6 N/mm"),
    ("sum", "6+6 N/mm"),
    ("unit only", "N/mm"),
    ("number power", "12^2 N/mm"),
    ("semicolon", "12 N/mm; 3"),
    ("new line", "12 N/mm\n3"),
    ("long text", "12 N/mm" + " * N / N" * 40),
    ("long unit name", "12 " + "m" * 60),
    ("unit cancels", "12 mm/mm"),
    ("wrong dimension", "12 kg"),
)

#: Where a quantity is read: (name, argument builder, fragments of the message). The value
#: is a stiffness where the target is one; other kinds are given the same text (a bad text is
#: refused before its dimension is looked at).
def _unit_targets() -> list[tuple[str, object, tuple[str, ...]]]:
    return [
        ("set", lambda v: ("validate", "--set", f"layer2.k_x={v}"), ("layer2.k_x", "expected")),
        ("set-quoted", lambda v: ("validate", "--set", f"layer2.k_y={_toml_string(v)}"),
         ("layer2.k_y", "expected")),
        ("voltage", lambda v: ("statics", "--voltage", v.replace("N/mm", "V")),
         ("--voltage", "expected")),
        ("bias", lambda v: ("modes", "--bias", v.replace("N/mm", "V")), ("--bias",)),
    ]


def _units() -> list[Case]:
    cases = []
    for target, build, expect in _unit_targets():
        for name, text in BAD_QUANTITIES:
            if target in ("voltage", "bias") and name in ("unit cancels",):
                continue
            args = build(text)  # type: ignore[operator]
            cases.append(Case("units", f"{target}-{name}", tuple(args), expect=expect))
    for name, text in BAD_QUANTITIES[:24]:
        file_text = _with("theta0", _toml_string(text.replace("N/mm", "deg")))
        cases.append(Case("units", f"file-{name}", ("validate", "d.toml"),
                          (("d.toml", file_text.encode()),), ("layer2.theta0", "expected")))
    for name, text in BAD_QUANTITIES[:12]:
        cases.append(Case("units", f"vary-{name}", (
            "sweep", "--vary", f"layer2.k_x={text}..20 N/mm:3"), expect=("--vary",)))
        cases.append(Case("units", f"sample-{name}", (
            "sample", "--vary", f"layer2.k_x=12 N/mm ± {text}"), expect=("--vary",)))
    for name, text in BAD_QUANTITIES[:8]:
        cases.append(Case("units", f"frf-fmin-{name}", (
            "frf", "d.csv", "--fmin", text.replace("N/mm", "Hz")),
            (("d.csv", good_csv()),), expect=("--fmin",)))
        cases.append(Case("units", f"bounds-{name}", (
            "tune", "--target", "mode1=30 Hz", "--free", "k_x", "--bounds",
            f"k_x={text}..50 N/mm"), expect=("--bounds",)))
    return cases


# --- structure: types, nesting, sizes of a design file and of --set ---------------------------

def _deep(n: int, open_: str = "[", close: str = "]") -> str:
    return open_ * n + close * n


def _structure() -> list[Case]:
    files: list[tuple[str, str | bytes, tuple[str, ...]]] = [
        ("deep array", PROTOTYPE + "\nx = " + _deep(500) + "\n",
         ("line", "nested deeper than 8 levels")),
        ("deep array 50000", PROTOTYPE + "\nx = " + _deep(50_000) + "\n",
         ("nested deeper than 8 levels",)),
        ("deep inline tables", PROTOTYPE + "\nx = " + "{a = " * 300 + "1" + "}" * 300 + "\n",
         ("nested deeper than 8 levels",)),
        ("deep value of a field", _with("theta0", _deep(500)), ("nested deeper",)),
        ("unclosed deep array", PROTOTYPE + "\nx = " + "[" * 5000 + "\n",
         ("nested deeper",)),
        ("long dotted key", PROTOTYPE + "\n" + ".".join(["a"] * 10_000) + " = 1\n",
         ("a dotted key of more than 8 parts",)),
        ("long dotted header", PROTOTYPE + "\n[" + ".".join(["a"] * 10_000) + "]\n",
         ("a dotted key of more than 8 parts",)),
        ("deep tables by headers", PROTOTYPE + "\n[layer2.flexure.a.b.c.d.e.f.g]\n",
         ("a dotted key of more than 8 parts",)),
        ("kind array", _with("kind", '["lumped"]'),
         ("layer1.kind = ['lumped']: expected a string, 'rhombus' or 'lumped'",)),
        ("kind table", _with("kind", "{a = 1}"), ("layer1.kind", "expected a string")),
        ("kind number", _with("kind", "3"), ("layer1.kind = 3", "expected a string")),
        ("kind empty", _with("kind", '""'), ("layer1.kind = ''", "'rhombus' or 'lumped'")),
        ("name table", _with("name", "{a = 1}"), ("name = {'a': 1}: expected a string",)),
        ("name array", _with("name", "[1, 2]"), ("name = [1, 2]: expected a string",)),
        ("name empty", _with("name", '""'), ("name = ''", "not empty")),
        ("name huge", _with("name", _toml_string("x" * 100_000)),
         ("name", "at most 200 characters")),
        ("name datetime", _with("name", "1979-05-27T07:32:00Z"),
         ("name = datetime", "expected a string")),
        ("description huge", _with("description", _toml_string("y" * 20_000)),
         ("description", "at most 10000 characters")),
        ("reference array", _with("reference", '["paper-prototype"]'),
         ("reference = ['paper-prototype']: expected a string",)),
        ("quantity table", _with("theta0", '{value = "8 deg"}'),
         ("layer2.theta0", "as a string with its unit")),
        ("quantity array", _with("theta0", '["8 deg"]'), ("layer2.theta0", "as a string")),
        ("quantity boolean", _with("theta0", "true"), ("layer2.theta0 = True", "as a string")),
        ("quantity number", _with("theta0", "8"), ("layer2.theta0 = 8", "as a string")),
        ("quantity empty", _with("theta0", '""'), ("layer2.theta0", "it is empty")),
        ("quantity huge", _with("theta0", _toml_string("8" + " " * 5000 + "deg")),
         ("layer2.theta0", "longer than 200 characters")),
        ("table as string", PROTOTYPE.replace("[layer2.flexure]", "[layer2.flexure.x]", 1)
         .replace("[layer2]", 'layer9 = "x"\n[layer2]', 1), ("layer9",)),
        ("stack as string", PROTOTYPE.replace("[stack]", 'stack = "pzt"\n[stack0]', 1),
         ("stack = 'pzt': expected a table [stack]",)),
        ("layer as number", _top("layer3 = 3"), ("layer3 = 3: expected a table [layer3]",)),
        ("count boolean", _with("units", "true"),
         ("chain.units = True: expected a positive whole number",)),
        ("count float", _with("units", "1.0"),
         ("chain.units = 1.0: expected a positive whole number",)),
        ("count string", _with("units", '"1"'),
         ("chain.units = '1': expected a positive whole number",)),
        ("count 1e11", _with("units", "100000000000"),
         ("chain.units = 100000000000: expected a positive whole number of at most 1000000",)),
        ("count 5000 digits", _with("units", "9" * 5000),
         ("not valid TOML", "more than 4300 digits")),
        ("count 400 digits", _with("units", "9" * 400),
         ("chain.units = <an integer of about", "at most 1000000")),
        ("count negative", _with("units", "-3"),
         ("chain.units = -3: expected a positive whole number",)),
        ("number boolean", _with("ratio", "true"),
         ("damping.ratio = True: expected a number without a unit",)),
        ("number nan", _with("ratio", "nan"),
         ("damping.ratio = nan: expected a finite number without a unit",)),
        ("number inf", _with("ratio", "inf"), ("damping.ratio = inf", "finite number")),
        ("number minus inf", _with("ratio", "-inf"), ("damping.ratio = -inf", "finite")),
        ("number 400 digits", _with("ratio", "9" * 400),
         ("damping.ratio", "expected a finite number without a unit")),
        ("number string", _with("ratio", '"0.01"'),
         ("damping.ratio = '0.01': expected a number without a unit",)),
        ("number table", _with("ratio", "{a = 1}"), ("damping.ratio", "number")),
        ("choice array", _with("model", '["modal"]'),
         ("damping.model = ['modal']: expected a string",)),
        ("part as string", PROTOTYPE.replace("[layer2.flexure]", "[layer2.flexureX]")
         .replace('k_y = "4.3 N/mm"', 'k_y = "4.3 N/mm"\nflexure = "thin"'),
         ("layer2.flexure = 'thin': expected a table [layer2.flexure]",)),
        ("layer number huge", PROTOTYPE + "\n[layer" + "9" * 5000 + "]\n",
         ("unknown key",)),
        ("layer zero", PROTOTYPE + "\n[layer0]\n", ("layer0: unknown key",)),
        ("layer leading zero", PROTOTYPE + "\n[layer01]\n", ("layer01: unknown key",)),
        ("layer gap", PROTOTYPE + "\n[layer999999]\n", ("layer3: missing",)),
        ("not toml", "this is not toml\n", ("not valid TOML",)),
        ("empty file", "", ("layer1: missing",)),
        ("only comments", "# nothing\n" * 1000, ("layer1: missing",)),
        ("unterminated string", PROTOTYPE + '\nx = "abc\n', ("not valid TOML",)),
        ("duplicate key", PROTOTYPE + '\n[stack]\nmass = "1 g"\n', ("not valid TOML",)),
        ("huge file", PROTOTYPE + ("#" + "x" * 99 + "\n") * 11_000,
         ("bytes; a design file is at most 1000000 bytes",)),
        ("non-UTF-8", PROTOTYPE.encode() + b"\nx = '\xff\xfe'\n",
         ("not a text file (expected UTF-8 TOML",)),
        ("UTF-16", PROTOTYPE.encode("utf-16"), ("not a text file",)),
        ("NUL bytes", PROTOTYPE.encode() + b"\x00\x00\n", ("not valid TOML",)),
        ("PNG bytes", b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4, ("not a text file",)),
        ("load without kind", PROTOTYPE + '\n[load]\nmass = "1 g"\n',
         ("load.kind: missing; expected one of",)),
        ("load kind array", PROTOTYPE + '\n[load]\nkind = ["mass"]\n',
         ("load.kind = ['mass']: expected a string, one of",)),
        ("load list not list", PROTOTYPE + '\n[load]\nkind = "chain"\nmasses = "1 g"\n'
         'stiffnesses = ["1 N/m"]\n', ("load.masses = '1 g': expected a list of quantities",)),
        ("load list of numbers", PROTOTYPE + '\n[load]\nkind = "chain"\nmasses = [1]\n'
         'stiffnesses = ["1 N/m"]\n', ("load.masses[0] = 1", "as a string")),
        ("load list empty", PROTOTYPE + '\n[load]\nkind = "chain"\nmasses = []\n'
         'stiffnesses = []\n', ("load.masses = []: expected a list of quantities",)),
        ("servo table", _top("servo = 3"), ("servo = 3: expected a table [servo]",)),
        ("compensator table", PROTOTYPE + "\n[servo]\ncompensator = {s = 1}\n",
         ("servo.compensator = {'s': 1}: expected a string",)),
    ]
    cases = [Case("structure", f"file-{name}", ("validate", "d.toml"),
                  (("d.toml", text if isinstance(text, bytes) else text.encode()),), expect)
             for name, text, expect in files]
    cases += [Case("structure", f"statics-{name}", ("statics", "d.toml"),
                   (("d.toml", text if isinstance(text, bytes) else text.encode()),), expect)
              for name, text, expect in files[:6]]
    sets: list[tuple[str, tuple[str, ...], tuple[str, ...]]] = [
        ("deep array", ("layer2.theta0=" + _deep(500),), ("nested deeper than 8 levels",)),
        ("deep inline table", ("layer2={a=" * 200 + "1" + "}" * 200,), ("nested deeper",)),
        ("deep unclosed", ("layer2.theta0=" + "[" * 3000,), ("nested deeper",)),
        ("long key", (".".join(["a"] * 5000) + "=1",), ("a key of 5000 parts",)),
        ("long dotted key in a value", ("layer2={" + ".".join(["a"] * 3000) + "=1}",),
         ("a dotted key of more than 8 parts",)),
        ("empty key part", ("layer2..theta0=8 deg",), ("an empty part in the key",)),
        ("empty key", ("=3",), ("expected KEY=VALUE",)),
        ("no equals", ("chain.units",), ("expected KEY=VALUE",)),
        ("long value", ("description=" + "z" * 30_000,), ("longer than 20000 characters",)),
        ("kind array", ("layer2.kind=['a']",),
         ("layer2.kind = ['a']: expected a string, 'rhombus' or 'lumped'",)),
        ("kind table", ("layer2.kind={a=1}",), ("layer2.kind = {'a': 1}: expected a string",)),
        ("load kind list", ("load.kind=[1]",), ("load.kind = [1]: expected a string, one of",)),
        ("count 1e11", ("chain.units=100000000000",),
         ("chain.units = 100000000000: expected a positive whole number of at most",)),
        ("count 1e30", ("layer2.units_in_series=" + "1" + "0" * 30,),
         ("layer2.units_in_series", "at most 1000000")),
        ("count 5000 digits", ("chain.units=" + "9" * 5000,),
         ("chain.units = '999", "expected a positive whole number")),
        ("count boolean", ("stack.film_count=true",),
         ("stack.film_count = True: expected a positive whole number",)),
        ("number boolean", ("damping.ratio=false",),
         ("damping.ratio = False: expected a number without a unit",)),
        ("number nan", ("damping.ratio=nan",), ("damping.ratio = nan: expected a finite",)),
        ("number inf", ("damping.ratio=-inf",), ("damping.ratio = -inf: expected a finite",)),
        ("number huge", ("damping.ratio=1e400",), ("damping.ratio = inf: expected a finite",)),
        ("lever huge int", ("load.kind=mass", "load.mass=1 g", "load.lever=" + "9" * 400),
         ("load.lever", "expected a finite number")),
        ("name empty", ("name=''",), ("name = ''", "not empty")),
        ("name table", ("name={a=1}",), ("name = {'a': 1}: expected a string",)),
        ("layer as string", ("layer2=rhombus",), ("layer2 = 'rhombus': expected a table",)),
        ("stack as number", ("stack=3",), ("stack = 3: expected a table [stack]",)),
        ("table where a value is", ("layer2.theta0.x=1",),
         ("layer2.theta0 is a value, not a table",)),
        ("quantity table", ("layer2.theta0={v='8 deg'}",), ("layer2.theta0", "as a string")),
        ("quantity datetime", ("layer2.theta0=1979-05-27",), ("layer2.theta0", "as a string")),
        ("part as array", ("layer2.flexure=[1]",), ("layer2.flexure = [1]: expected a table",)),
        ("part inline bad type", ("layer2.flexure={thickness=3}",),
         ("layer2.flexure.thickness = 3", "as a string")),
        ("layer key huge", ("layer" + "9" * 5000 + ".theta0=8 deg",), ("unknown key",)),
        ("unknown key huge", ("x" * 15_000 + "=1",), ("unknown key",)),
        ("value with a new line", ("layer2.theta0=8 deg\nname = 3",), ("layer2.theta0",)),
        ("choice number", ("layer1.output_motion=3",),
         ("layer1.output_motion = 3: expected a string, one of 'contracts', 'extends'",)),
        ("list of tables", ("load.kind=chain", "load.masses=[{a=1}]",
                            'load.stiffnesses=["1 N/m"]'), ("load.masses[0]", "as a string")),
        ("list huge", ("load.kind=chain", "load.masses=[" + ",".join(['"1 g"'] * 5000) + "]",
                       'load.stiffnesses=["1 N/m"]'), ("longer than 20000 characters",)),
    ]
    cases += [Case("structure", f"set-{name}", ("validate", *(a for s in sets_ for a in
                                                             ("--set", s))), expect=expect)
              for name, sets_, expect in sets]
    cases += [
        Case("structure", "directory", ("validate", "d.toml"), (("d.toml", None),),
             ("d.toml: is a directory, expected a design file",)),
        Case("structure", "missing file", ("validate", "missing.toml"), (),
             ("missing.toml: no such design file",)),
        Case("structure", "named pipe", ("validate", "p.toml"), (), ("not a regular file",),
             setup=("fifo:p.toml",)),
        Case("structure", "device", ("validate", "/dev/zero"), (), ("not a regular file",)),
        Case("structure", "file name too long", ("validate", "d" * 5000 + ".toml"), (),
             ("d" * 20,)),
        Case("structure", "file in a missing folder", ("validate", "no/such/d.toml"), (),
             ("no such design file",)),
        Case("structure", "file under a file", ("validate", "f.txt/d.toml"),
             (("f.txt", b"x"),), ("d.toml",)),
    ]
    return cases


# --- compensator strings ----------------------------------------------------------------------

BAD_COMPENSATORS: tuple[tuple[str, str], ...] = (
    ("huge exponent", "1/(s+1)^1000000"),
    ("exponent 13", "1/(s+1)^13"),
    ("negative exponent", "s^-1000"),
    ("fractional exponent", "s^1.5"),
    ("exponent of s", "2^s"),
    ("1000 parentheses", "(" * 1000 + "s" + ")" * 1000),
    ("40 parentheses", "(" * 40 + "1/s" + ")" * 40),
    ("zero", "0"),
    ("zero times s", "0*s/(s+1)"),
    ("subnormal gain", "1e-320"),
    ("subnormal term", "1e-320*s/(s+1)^2"),
    ("inf", "inf"),
    ("nan", "nan/s"),
    ("overflow", "1e999/s"),
    ("empty", ""),
    ("blank", "   "),
    ("improper s", "s"),
    ("improper s^2", "s^2/(s+1)"),
    ("division by zero", "1/0"),
    ("division by zero polynomial", "1/(s-s)"),
    ("cancels to zero", "(s+1)/(s+1) - 1"),
    ("open parenthesis", "(s+1"),
    ("close parenthesis", "s+1)"),
    ("double slash", "1//s"),
    ("dangling power", "s**"),
    ("unknown name", "x/(s+1)"),
    ("python call", "__import__('os').system('true')"),
    ("eval", "eval('1')"),
    ("degree 30", "*".join(["1/(s+1)"] * 30)),
    ("long text", "1/(s+1) + " * 120 + "1/s"),
    ("5000 digits", "9" * 5000 + "/s"),
    ("60 digits", "9" * 60 + "/s"),
    ("fullwidth digit", "\uff11/s"),
    ("two numbers", "1 2/s"),
    ("trailing junk", "(30*s + 1)/s^4 * 1e9/(0.006*s + 1)^3 junk"),
    ("unicode minus", "1/(s\u22121)"),
    ("many tokens", "+".join(["1/(s+1)"] * 100)),
)


def _compensator() -> list[Case]:
    cases = []
    for name, text in BAD_COMPENSATORS:
        cases.append(Case("compensator", f"set-{name}", (
            "validate", "--set", f"servo.compensator={_toml_string(text)}"),
            expect=("servo.compensator",)))
        cases.append(Case("compensator", f"option-{name}", ("servo", "--compensator", text),
                          expect=("compensator",)))
    for name, text in BAD_COMPENSATORS[:10]:
        cases.append(Case("compensator", f"file-{name}", ("validate", "d.toml"), (
            ("d.toml", (PROTOTYPE + f"\n[servo]\ncompensator = {_toml_string(text)}\n")
             .encode()),), ("servo.compensator",)))
    return cases


# --- data files -------------------------------------------------------------------------------

N = 4000
FS = 1000.0


def _rows(n: int = N, time=None, inp=None, out=None) -> list[tuple[float, float, float]]:  # noqa: ANN001
    rows = []
    for i in range(n):
        t = i / FS
        rows.append((t if time is None else time(i),
                     math.sin(2 * math.pi * 3 * t) * 20 + 25 if inp is None else inp(i),
                     math.sin(2 * math.pi * 3 * t + 0.3) * 1e-4 if out is None else out(i)))
    return rows


def _csv(rows, header="time [s],voltage [V],displacement [m]") -> bytes:  # noqa: ANN001
    lines = [header] + [",".join(f"{x:.9g}" for x in row) for row in rows]
    return ("\n".join(lines) + "\n").encode()


@functools.cache
def good_csv() -> bytes:
    """A CSV record that reads (a 3 Hz sine through a delay)."""
    return _csv(_rows())


def _tdms(channels: list[tuple[str, list[float], dict]]) -> bytes:
    from nptdms import ChannelObject, TdmsWriter

    buf = io.BytesIO()
    with TdmsWriter(buf) as w:
        w.write_segment([ChannelObject("rig", name, data, properties=props)
                         for name, data, props in channels])
    return buf.getvalue()


def _uff(records: list[dict]) -> bytes:
    import numpy as np
    import pyuff

    common = {"rsp_node": 1, "rsp_dir": 1, "ref_node": 1, "ref_dir": 1,
              "abscissa_spec_data_type": 17, "ordinate_spec_data_type": 0,
              "orddenom_spec_data_type": 0, "z_axis_spec_data_type": 0}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "d.uff"
        uff = pyuff.UFF(str(path))
        for r in records:
            r = dict(r)
            x = np.asarray(r.pop("x"))
            data = np.asarray(r.pop("data"))
            kw = {**common, "func_type": 1, "abscissa_spacing": 1, "abscissa_min": 0.0,
                  "abscissa_inc": float(x[1] - x[0]) if len(x) > 1 else 0.0, **r}
            uff.write_sets(pyuff.prepare_58(data=data, x=x, **kw), mode="add")
        return path.read_bytes()


def _lvm(body: str, header: str = "X_Dimension\tTime\tTime\nY_Unit_Label\tV\tm\n") -> bytes:
    return ("LabVIEW Measurement\nWriter_Version\t2\nSeparator\tTab\nDecimal_Separator\t.\n"
            "***End_of_Header***\n\nChannels\t2\n" + header + "***End_of_Header***\n"
            + body).encode()


def _lvm_rows(n: int = N) -> str:
    return "X_Value\tVoltage\tDisplacement\n" + "".join(
        f"{t:.6f}\t{v:.6f}\t{y:.9g}\n" for t, v, y in _rows(n))


def _data_files() -> list[tuple[str, str, bytes, tuple[str, ...], tuple[str, ...]]]:
    """(name, file name, bytes, extra arguments, fragments of the message)."""
    import numpy as np

    sine = [math.sin(i / 10) * 10 for i in range(400)]
    one = {"wf_increment": 1e-3, "unit_string": "V"}
    out = {"wf_increment": 1e-3, "unit_string": "um"}
    t = np.arange(400) / FS
    s = np.sin(np.arange(400) / 10)
    const = lambda i: 1e-3  # noqa: E731
    return [
        ("csv no output unit", "d.csv", _csv(_rows(), "time [s],voltage [V],displacement"), (),
         ("the output column 'displacement' has no unit", "--output-unit")),
        ("csv no time unit", "d.csv", _csv(_rows(), "time,voltage [V],displacement [m]"), (),
         ("the time column 'time' has no unit", "--time-unit")),
        ("csv no units", "d.csv", _csv(_rows(), "time,voltage,displacement"), (),
         ("has no unit",)),
        ("csv empty unit", "d.csv", _csv(_rows(), "time [],voltage [V],displacement [m]"), (),
         ("the time column 'time []' has no unit",)),
        ("csv unit wrong dimension", "d.csv", _csv(_rows(), "time [s],voltage [V],"
                                                           "displacement [N]"), (),
         ("the output unit = 'N': expected a unit of a length",)),
        ("csv unit unknown", "d.csv", _csv(_rows(), "time [s],voltage [V],"
                                                    "displacement [furlongz]"), (),
         ("the output unit", "cannot read it as a unit")),
        ("csv unit expression", "d.csv", _csv(_rows(), "time [10**10 s],voltage [V],"
                                                       "displacement [m]"), (),
         ("the time unit", "cannot read it as a unit")),
        ("csv bad unit option", "d.csv", good_csv(), ("--output-unit", "1/0 m"),
         ("the output unit", "cannot read it as a unit")),
        ("csv wrong unit option", "d.csv", good_csv(), ("--time-unit", "V"),
         ("the time unit = 'V': expected a unit of a time",)),
        ("csv header only", "d.csv", b"time [s],voltage [V],displacement [m]\n", (),
         ("expected a header row and data rows",)),
        ("csv empty", "d.csv", b"", (), ("expected a header row and data rows",)),
        ("csv one sample", "d.csv", _csv(_rows(1)), (), ("1 samples; expected at least 16",)),
        ("csv ten samples", "d.csv", _csv(_rows(10)), (), ("10 samples; expected at least 16",)),
        ("csv NaN rows", "d.csv", _csv(_rows(inp=lambda i: math.nan if i % 7 == 0 else 1.0 + i)),
         (), ("NaN or infinite sample",)),
        ("csv all NaN", "d.csv", _csv(_rows(100, inp=lambda i: math.nan,
                                            out=lambda i: math.nan)), (), ("NaN",)),
        ("csv inf", "d.csv", _csv(_rows(out=lambda i: math.inf if i == 50 else 1e-4 * i)),
         (), ("NaN or infinite sample",)),
        ("csv time decreasing", "d.csv", _csv(_rows(time=lambda i: (N - i) / FS)), (),
         ("time is not increasing",)),
        ("csv time repeated", "d.csv", _csv(_rows(time=lambda i: (i // 2) / FS)), (),
         ("time is not increasing",)),
        ("csv time constant", "d.csv", _csv(_rows(time=lambda i: 0.0)), (),
         ("time is not increasing",)),
        ("csv time uneven", "d.csv", _csv(_rows(time=lambda i: (i + (i % 3) * 0.3) / FS)), (),
         ("uneven time steps",)),
        ("csv ragged", "d.csv", good_csv() + b"1.0,2.0\n", (),
         ("has 2 values; the header has 3 columns",)),
        ("csv text value", "d.csv", good_csv().replace(b"\n0.5,", b"\nhalf,", 1), (),
         ("a value is not a number",)),
        ("csv 140 kB field", "d.csv", good_csv() + b"1," + b"9" * 140_000 + b",3\n", (),
         ("a field longer than 131072 characters",)),
        ("csv 140 kB header", "d.csv", b"t" * 140_000 + b",v,d\n" + good_csv(), (),
         ("a field longer than 131072 characters",)),
        ("csv NUL byte", "d.csv", good_csv().replace(b"\n1,", b"\n1\x00,", 1), (),
         ("d.csv",)),
        ("csv non-UTF-8", "d.csv", b"time [s],voltage [\xb5V],displacement [m]\n"
         + good_csv().split(b"\n", 1)[1], (), ("not a text file",)),
        ("csv UTF-16", "d.csv", good_csv().decode().encode("utf-16"), (), ("d.csv",)),
        ("csv binary", "d.csv", bytes(range(256)) * 40, (), ("d.csv",)),
        ("csv constant output", "d.csv", _csv(_rows(out=const)), (),
         ("the output is constant",)),
        ("csv constant input", "d.csv", _csv(_rows(inp=lambda i: 5.0)), (),
         ("the input is constant",)),
        ("csv zeros", "d.csv", _csv(_rows(inp=lambda i: 0.0, out=lambda i: 0.0)), (),
         ("is constant",)),
        ("csv clipped", "d.csv", _csv(_rows(out=lambda i: min(math.sin(i / 50), 0.8) * 1e-3)),
         (), ("is clipped",)),
        ("csv too short for the band", "d.csv", _csv(_rows(100)), ("--fmin", "0.1 Hz"),
         ("too short for 0.1 Hz",)),
        ("csv unknown columns", "d.csv", _csv(_rows(), "a [s],b [V],c [m]"), (),
         ("cannot tell which column is the time",)),
        ("csv missing column", "d.csv", good_csv(), ("--output", "position"),
         ("no column 'position' for the output",)),
        ("csv column twice", "d.csv", good_csv(), ("--input", "time"),
         ("is chosen for both the time and the input",)),
        ("csv one column", "d.csv", b"time [s]\n" + b"\n".join(str(i).encode()
                                                               for i in range(100)) + b"\n",
         (), ("cannot tell which column is the input",)),
        ("csv 300 columns", "d.csv", (",".join(f"c{i} [m]" for i in range(300)) + "\n"
                                      + ",".join("1" for _ in range(300)) + "\n").encode(), (),
         ("cannot tell which column",)),
        ("lvm header only", "d.lvm", _lvm(""), (),
         ("a LabVIEW header and no column names or data after it",)),
        ("lvm names only", "d.lvm", _lvm("X_Value\tVoltage\tDisplacement\n"), (),
         ("no data rows after the header",)),
        ("lvm no end of header", "d.lvm", b"LabVIEW Measurement\n1\t2\t3\n", (),
         ("not a LabVIEW measurement file",)),
        ("lvm no units", "d.lvm", _lvm(_lvm_rows(), header="X_Dimension\tTime\tTime\n"), (),
         ("the input column 'Voltage' has no unit",)),
        ("lvm no time dimension", "d.lvm", _lvm(_lvm_rows(), header="Y_Unit_Label\tV\tm\n"), (),
         ("the time column 'X_Value' has no unit",)),
        ("lvm ragged", "d.lvm", _lvm(_lvm_rows() + "1.0\t2.0\n"), (),
         ("has 2 values; the header has 3 columns",)),
        ("lvm text", "d.lvm", _lvm(_lvm_rows(40) + "x\ty\tz\n"), (), ("not a number",)),
        ("lvm empty decimal separator", "d.lvm", _lvm(_lvm_rows(10)).replace(
            b"Decimal_Separator\t.", b"Decimal_Separator"), (), ("10 samples",)),
        ("tdms zero increment", "d.tdms", _tdms([
            ("Voltage", sine, {**one, "wf_increment": 0.0}), ("Displacement", sine, out)]), (),
         ("channel 'Voltage' (wf_increment) = 0.0: expected a sample interval greater than "
          "zero",)),
        ("tdms negative increment", "d.tdms", _tdms([
            ("Voltage", sine, {**one, "wf_increment": -1e-3}), ("Displacement", sine, out)]), (),
         ("expected a sample interval greater than zero",)),
        ("tdms nan increment", "d.tdms", _tdms([
            ("Voltage", sine, {**one, "wf_increment": math.nan}), ("Displacement", sine, out)]),
         (), ("expected a sample interval greater than zero",)),
        ("tdms text increment", "d.tdms", _tdms([
            ("Voltage", sine, {**one, "wf_increment": "fast"}), ("Displacement", sine, out)]), (),
         ("expected a sample interval greater than zero",)),
        ("tdms subnormal increment", "d.tdms", _tdms([
            ("Voltage", sine, {**one, "wf_increment": 5e-324}), ("Displacement", sine, out)]),
         (), ("expected a sample interval greater than zero",)),
        ("tdms no unit", "d.tdms", _tdms([
            ("Voltage", sine, {"wf_increment": 1e-3}), ("Displacement", sine, out)]), (),
         ("the input channel 'Voltage' has no unit",)),
        ("tdms one sample", "d.tdms", _tdms([("Voltage", [1.0], one),
                                             ("Displacement", [1.0], out)]), (),
         ("1 samples; expected at least 16",)),
        ("tdms rates far apart", "d.tdms", _tdms([
            ("Voltage", sine, one), ("Displacement", sine, {**out, "wf_increment": 1e-9})]), (),
         ("expected rates at most 1000 times apart",)),
        ("tdms lengths differ", "d.tdms", _tdms([
            ("Voltage", sine, one), ("Displacement", sine[:100], out)]), (),
         ("channels of different lengths",)),
        ("tdms one channel", "d.tdms", _tdms([("Voltage", sine, one)]), (),
         ("cannot tell which column is the output",)),
        ("tdms garbage", "d.tdms", b"TDSm" + bytes(range(256)) * 8, (), ("d.tdms",)),
        ("tdms empty", "d.tdms", b"", (), ("d.tdms",)),
        ("uff zero increment", "d.uff", _uff([
            {"id1": "voltage", "data": s, "x": np.zeros(400), "ordinate_axis_units_lab": "V"},
            {"id1": "displacement", "data": s, "x": np.zeros(400),
             "ordinate_axis_units_lab": "m"}]), (),
         ("abscissa_inc = 0.0: expected a sample interval greater than zero",)),
        ("uff no unit", "d.uff", _uff([
            {"id1": "voltage", "data": s, "x": t},
            {"id1": "displacement", "data": s, "x": t, "ordinate_axis_units_lab": "m"}]), (),
         ("the input record 'voltage' has no unit",)),
        ("uff lengths differ", "d.uff", _uff([
            {"id1": "voltage", "data": s, "x": t, "ordinate_axis_units_lab": "V"},
            {"id1": "displacement", "data": s[:50], "x": t[:50],
             "ordinate_axis_units_lab": "m"}]), (), ("channels of different lengths",)),
        ("uff one record", "d.uff", _uff([
            {"id1": "voltage", "data": s, "x": t, "ordinate_axis_units_lab": "V"}]), (),
         ("cannot tell which column is the output",)),
        ("uff frf without units", "d.uff", _uff([
            {"id1": "H", "data": s + 0j, "x": t + 1, "func_type": 4, "abscissa_spacing": 0}]),
         (), ("has no units", "--output-unit and --input-unit")),
        ("uff frf decreasing", "d.uff", _uff([
            {"id1": "H", "data": s + 0j, "x": 500 - t, "func_type": 4, "abscissa_spacing": 0,
             "ordinate_axis_units_lab": "m", "orddenom_axis_units_lab": "V"}]), (),
         ("frequencies are not positive and increasing",)),
        ("uff garbage", "d.uff", b"    -1\n    58\n" + b"x" * 500, (), ("d.uff",)),
        ("uff empty", "d.uff", b"", (), ("d.uff",)),
        ("unknown format", "d.xlsx", good_csv(), (), ("unknown data format",)),
        ("no extension", "data", good_csv(), (), ("unknown data format",)),
    ]


FRF_HEADER = "frequency_hz,real,imag,magnitude,phase_deg,coherence\n"


def _data() -> list[Case]:
    cases = []
    table = _data_files()
    for name, fname, data, extra, expect in table:
        cases.append(Case("data", f"frf-{name}", ("frf", fname, *extra), ((fname, data),),
                          expect))
    for name, fname, data, extra, expect in table[::6]:
        cases.append(Case("data", f"fit-{name}", ("fit", "paper_prototype", fname, *extra),
                          ((fname, data),), expect))
    cases += [
        Case("data", "fit-constant output", ("fit", "paper_prototype", "d.csv"),
             (("d.csv", _csv(_rows(out=lambda i: 1e-3))),), ("the output is constant",)),
        Case("data", "missing file", ("frf", "none.csv"), (), ("none.csv: no such data file",)),
        Case("data", "directory", ("frf", "d.csv"), (("d.csv", None),),
             ("d.csv: not a regular file",)),
        Case("data", "named pipe", ("frf", "p.csv"), (), ("p.csv: not a regular file",),
             setup=("fifo:p.csv",)),
        Case("data", "file name too long", ("frf", "d" * 5000 + ".csv"), (), ("d" * 20,)),
        *(Case("data", f"fit-frf csv {name}", ("fit", "paper_prototype", "h.csv"),
               (("h.csv", (FRF_HEADER + body).encode()),), ("h.csv",))
          for name, body in (
              ("nan", "".join(f"{f},nan,0,0,0,1\n" for f in range(1, 100))),
              ("decreasing", "".join(f"{100 - f},1,0,1,0,1\n" for f in range(100))),
              ("one row", "1,1,0,1,0,1\n"),
              ("text", "".join(f"{f},x,0,0,0,1\n" for f in range(1, 100))),
              ("zeros", "".join(f"{f},0,0,0,0,1\n" for f in range(1, 100))),
              ("huge field", "1," + "9" * 140_000 + ",0,0,0,1\n"))),
        Case("data", "report data without units", ("report", "--data", "d.csv", "-o", "out"),
             (("d.csv", _csv(_rows(), "time,voltage,displacement")),), ("has no unit",)),
    ]
    return cases


# --- options ----------------------------------------------------------------------------------

def _options() -> list[Case]:
    raw: list[tuple[str, tuple[str, ...], tuple[str, ...]]] = [
        ("simulate duration zero", ("simulate", "--duration", "0 s"), ("--duration",)),
        ("simulate duration negative", ("simulate", "--duration", "-5 s"), ("--duration",)),
        ("simulate duration nan", ("simulate", "--duration", "nan s"), ("--duration",)),
        ("simulate duration bare nan", ("simulate", "--duration", "nan"), ("--duration",)),
        ("simulate sample rate zero", ("simulate", "--sample-rate", "0 Hz"), ("--sample-rate",)),
        ("simulate sample rate negative", ("simulate", "--sample-rate", "-1 kHz"),
         ("--sample-rate",)),
        ("simulate amplitude 300 V", ("simulate", "--input", "step", "--amplitude", "300 V"),
         ("reaches 300 V; expected a drive from",)),
        ("simulate amplitude negative", ("simulate", "--input", "step", "--amplitude",
                                         "-300 V"), ("reaches -300 V",)),
        ("simulate vmax 1000 V", ("simulate", "--vmax", "1000 V"), ("reaches 1000 V",)),
        ("simulate vmin above vmax", ("simulate", "--vmin", "40 V", "--vmax", "10 V"),
         ("--vmin",)),
        ("simulate frequency zero", ("simulate", "--input", "sine", "--frequency", "0 Hz"),
         ("--frequency",)),
        ("simulate frequency above nyquist", ("simulate", "--input", "sine", "--frequency",
                                              "1e9 Hz"), ("--frequency",)),
        ("simulate offset 1000 V", ("simulate", "--input", "sine", "--offset", "1000 V"),
         ("1000 V of offset",)),
        ("simulate chirp start negative", ("simulate", "--chirp-start", "-1 Hz"),
         ("range -1 Hz to 500 Hz: expected 0 < fmin < fmax",)),
        ("simulate chirp inverted", ("simulate", "--chirp-start", "400 Hz", "--chirp-end",
                                     "1 Hz"), ("chirp",)),
        ("simulate input unknown", ("simulate", "--input", "square"), ("--input",)),
        ("simulate sweep unknown", ("simulate", "--sweep", "cubic"), ("chirp method 'cubic'",)),
        ("simulate outputs unknown", ("simulate", "--outputs", "nosuch"),
         ("output 'nosuch': expected",)),
        ("simulate bias wrong unit", ("simulate", "--input", "step", "--amplitude", "3 N"),
         ("--amplitude",)),
        ("modes lowest negative", ("modes", "--lowest", "-1"), ("--lowest",)),
        ("modes lowest zero", ("modes", "--lowest", "0"), ("--lowest",)),
        ("modes lowest huge", ("modes", "--lowest", "99999999999999999999999"), ("--lowest",)),
        ("modes bias 1000 V", ("modes", "--bias", "1000 V"), ("--bias",)),
        ("modes bias -1000 V", ("modes", "--bias", "-1000 V"), ("--bias",)),
        ("modes bias bare nan", ("modes", "--bias", "nan"), ("--bias",)),
        ("modes formulation unknown", ("modes", "--formulation", "printed"),
         ("formulation",)),
        ("bode points zero", ("bode", "--points", "0"), ("--points",)),
        ("bode points negative", ("bode", "--points", "-1"), ("--points",)),
        ("bode points one", ("bode", "--points", "1"), ("--points",)),
        ("bode fmin zero", ("bode", "--fmin", "0 Hz"), ("range 0 Hz to 500 Hz",)),
        ("bode fmin negative", ("bode", "--fmin", "-1 Hz"), ("range -1 Hz to 500 Hz",)),
        ("bode fmin above fmax", ("bode", "--fmin", "100 Hz", "--fmax", "10 Hz"), ("fmin",)),
        ("bode fmax 1e300", ("bode", "--fmax", "1e300 Hz"), ("--fmax",)),
        ("bode fmax inf", ("bode", "--fmax", "inf"), ("--fmax",)),
        ("bode input unknown", ("bode", "--input", "current"),
         ("input 'current': expected one of",)),
        ("bode output unknown", ("bode", "--output", "nosuch"), ("output 'nosuch': expected",)),
        ("bode bias 1000 V", ("bode", "--bias", "1000 V"), ("--bias",)),
        ("bode max memory text", ("bode", "--max-memory", "lots"), ("--max-memory",)),
        ("bode max memory negative", ("bode", "--max-memory", "-1 GiB"), ("--max-memory",)),
        ("sweep modes negative", ("sweep", "--vary", "layer2.k_x=1 N/mm..20 N/mm:3", "--modes",
                                  "-1"), ("--modes",)),
        ("sweep no vary", ("sweep",), ("--vary",)),
        ("sweep vary no range", ("sweep", "--vary", "layer2.k_x"), ("--vary",)),
        ("sweep vary no count", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm"), ("--vary",)),
        ("sweep vary one point", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:1"),
         ("--vary",)),
        ("sweep vary zero points", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:0"),
         ("--vary",)),
        ("sweep vary negative points", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:-3"),
         ("--vary",)),
        ("sweep vary text points", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:abc"),
         ("--vary",)),
        ("sweep vary huge points text", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:"
                                         + "9" * 5000), ("--vary",)),
        ("sweep vary unknown key", ("sweep", "--vary", "layer2.nosuch=1 N/mm..2 N/mm:3"),
         ("nosuch",)),
        ("sweep vary unknown scale", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3:cubic"),
         ("--vary",)),
        ("sweep vary log of negative", ("sweep", "--vary",
                                        "layer2.k_x=-1 N/mm..2 N/mm:3:log"), ("--vary",)),
        ("sweep vary fractional count", ("sweep", "--vary", "chain.units=1.5..3:3"),
         ("--vary",)),
        ("sweep vary text field", ("sweep", "--vary", "servo.compensator=1..2:3"),
         ("--vary",)),
        ("sweep vary same key twice", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3",
                                       "--vary", "layer2.k_x=1 N/mm..2 N/mm:3"),
         ("--vary: each key may be varied once",)),
        ("sweep workers zero", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3",
                                "--workers", "0"), ("--workers",)),
        ("sweep chunk size zero", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3",
                                   "--chunk-size", "0"), ("--chunk-size",)),
        ("sweep scheduler nonsense", ("sweep", "--vary", "layer2.k_x=1 N/mm..2 N/mm:3",
                                      "--scheduler", "not an address"), ("--scheduler",)),
        ("sample samples zero", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                                 "--samples", "0"), ("--samples",)),
        ("sample samples negative", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                                     "--samples", "-8"), ("--samples",)),
        ("sample seed negative", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                                  "--seed", "-1"), ("--seed",)),
        ("sample distribution unknown", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                                         "--distribution", "cauchy"), ("--distribution",)),
        ("sample tolerance negative", ("sample", "--vary", "layer2.k_x=12 N/mm ± -1 N/mm"),
         ("--vary",)),
        ("sample tolerance nan", ("sample", "--vary", "layer2.k_x=12 N/mm ± nan%"),
         ("--vary",)),
        ("sample tolerance text", ("sample", "--vary", "layer2.k_x=12 N/mm ± abc%"),
         ("--vary",)),
        ("sample no tolerance", ("sample", "--vary", "layer2.k_x=12 N/mm"), ("--vary",)),
        ("sample band inverted", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                                  "--band", "mode1=40..20 Hz"), ("--band",)),
        ("sample band mode zero", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                                   "--band", "mode0=20..40 Hz"), ("--band",)),
        ("sample band nan", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                             "--band", "mode1=nan..40 Hz"), ("--band",)),
        ("tune target nan", ("tune", "--target", "mode1=nan", "--free", "k_x"), ("--target",)),
        ("tune target negative", ("tune", "--target", "mode1=-5 Hz", "--free", "k_x"),
         ("--target",)),
        ("tune target zero", ("tune", "--target", "mode1=0 Hz", "--free", "k_x"),
         ("--target",)),
        ("tune target mode zero", ("tune", "--target", "mode0=30 Hz", "--free", "k_x"),
         ("--target",)),
        ("tune target mode 99", ("tune", "--target", "mode99=30 Hz", "--free", "k_x"),
         ("mode99",)),
        ("tune target no frequency", ("tune", "--target", "mode1", "--free", "k_x"),
         ("--target",)),
        ("tune target underscored digits", ("tune", "--target", "mode1=3_0", "--free", "k_x"),
         ("--target",)),
        ("tune target arabic digits", ("tune", "--target", "mode1=\u0663\u0660", "--free",
                                       "k_x"), ("--target",)),
        ("tune target overflow", ("tune", "--target", "mode1=1e999", "--free", "k_x"),
         ("--target",)),
        ("sample band arabic digits", ("sample", "--vary", "layer2.k_x=12 N/mm ± 1 N/mm",
                                       "--band", "mode1=\u0662\u0660..40 Hz"), ("--band",)),
        ("tune free unknown", ("tune", "--target", "mode1=30 Hz", "--free", "nosuch"),
         ("nosuch",)),
        ("tune bounds inverted", ("tune", "--target", "mode1=30 Hz", "--free", "k_x",
                                  "--bounds", "k_x=50 N/mm..1 N/mm"), ("--bounds",)),
        ("tune bounds no unit", ("tune", "--target", "mode1=30 Hz", "--free", "k_x",
                                 "--bounds", "k_x=1..50"), ("--bounds",)),
        ("tune bounds nan", ("tune", "--target", "mode1=30 Hz", "--free", "k_x",
                             "--bounds", "k_x=nan N/mm..50 N/mm"), ("--bounds",)),
        ("servo bandwidth zero", ("servo", "--design", "--bandwidth", "0 Hz"),
         ("--bandwidth",)),
        ("servo bandwidth negative", ("servo", "--design", "--bandwidth", "-1 Hz"),
         ("--bandwidth",)),
        ("servo bandwidth nan", ("servo", "--design", "--bandwidth", "nan Hz"),
         ("--bandwidth",)),
        ("servo pm 200 deg", ("servo", "--design", "--pm", "200 deg"),
         ("200 deg of phase margin",)),
        ("servo pm negative", ("servo", "--design", "--pm", "-5 deg"), ("--pm",)),
        ("servo gm nan", ("servo", "--design", "--gm", "nan"), ("--gm",)),
        ("servo input unknown", ("servo", "--input", "current"),
         ("input 'current': expected one of",)),
        ("servo step huge", ("servo", "--step", "1000 mm"), ("--step",)),
        ("servo step wrong unit", ("servo", "--step", "3 V"), ("--step",)),
        ("resonate duration zero", ("resonate", "--duration", "0 s"), ("--duration",)),
        ("resonate duration negative", ("resonate", "--duration", "-5 s"), ("--duration",)),
        ("resonate amplitude 1000 V", ("resonate", "--amplitude", "1000 V"),
         ("--amplitude",)),
        ("resonate wing mass negative", ("resonate", "--wing-mass", "-1 g"),
         ("wing_mass = -1 g: expected a mass greater than zero",)),
    ]
    frf_raw: list[tuple[str, tuple[str, ...], tuple[str, ...]]] = [
        ("frf segment zero", ("--segment", "0 s"), ("segment 0 s: expected a length greater",)),
        ("frf segment bare zero", ("--segment", "0"), ("--segment",)),
        ("frf segment negative", ("--segment", "-1 s"), ("segment -1 s",)),
        ("frf segment nan", ("--segment", "nan s"), ("--segment",)),
        ("frf segment too long", ("--segment", "1000 s"), ("longer than the record",)),
        ("frf segment one sample", ("--segment", "1 ms"), ("expected at least 16",)),
        ("frf overlap nan", ("--overlap", "nan"), ("overlap",)),
        ("frf overlap one", ("--overlap", "1.5"), ("overlap",)),
        ("frf overlap negative", ("--overlap", "-0.1"), ("overlap",)),
        ("frf estimator unknown", ("--estimator", "H3"), ("estimator 'H3'",)),
        ("frf window unknown", ("--window", "nosuch"), ("nosuch",)),
        ("frf fmin zero", ("--fmin", "0 Hz"), ("fmin",)),
        ("frf fmin above fmax", ("--fmin", "100 Hz", "--fmax", "10 Hz"), ("fmin",)),
        ("frf fmax 1e300", ("--fmax", "1e300 Hz"), ("fmax",)),
        ("frf fmax above nyquist", ("--fmax", "900 Hz"), ("Nyquist",)),
    ]
    cases = [Case("options", name, args, expect=expect) for name, args, expect in raw]
    cases += [Case("options", name, ("frf", "d.csv", *args), (("d.csv", good_csv()),), expect)
              for name, args, expect in frf_raw]
    cases += [
        Case("options", "fit unknown parameter", ("fit", "paper_prototype", "d.csv", "--fit",
                                                  "nosuch"), (("d.csv", good_csv()),),
             ("nosuch",)),
        Case("options", "fit empty parameters", ("fit", "paper_prototype", "d.csv", "--fit",
                                                 ","), (("d.csv", good_csv()),), ("--fit",)),
        Case("options", "fit objective unknown", ("fit", "paper_prototype", "d.csv",
                                                  "--objective", "nosuch"),
             (("d.csv", good_csv()),), ("objective",)),
        Case("options", "fit band inverted", ("fit", "paper_prototype", "d.csv", "--band",
                                              "80..20 Hz"), (("d.csv", good_csv()),),
             ("--band",)),
        Case("options", "fit band text", ("fit", "paper_prototype", "d.csv", "--band", "x"),
             (("d.csv", good_csv()),), ("--band",)),
        Case("options", "fit bounds inverted", ("fit", "paper_prototype", "d.csv", "--bounds",
                                                "k_x=50 N/mm..1 N/mm"),
             (("d.csv", good_csv()),), ("--bounds",)),
    ]
    return cases


# --- outputs ----------------------------------------------------------------------------------

def _outputs() -> list[Case]:
    design = PROTOTYPE.encode()
    csv_ = good_csv()
    old = b"an earlier file of the user's\n"
    return [
        Case("outputs", "simulate to a missing folder", ("simulate", "-o", "no/such/x.csv"),
             expect=("no/such",)),
        Case("outputs", "bode figure in a missing folder", ("bode", "--figure", "no/such/f.png"),
             expect=("no/such",)),
        Case("outputs", "frf to a missing folder", ("frf", "d.csv", "-o", "no/such/x.csv"),
             (("d.csv", csv_),), ("no/such",)),
        Case("outputs", "tune to a missing folder", ("tune", "--target", "mode1=30 Hz", "--free",
                                                     "k_x", "-o", "no/such/x.toml"),
             expect=("no/such",)),
        Case("outputs", "parent is a file", ("simulate", "-o", "f.txt/x.csv"),
             (("f.txt", old),), ("f.txt",)),
        Case("outputs", "figure parent is a file", ("bode", "--figure", "f.txt/f.png"),
             (("f.txt", old),), ("f.txt",)),
        Case("outputs", "read-only folder", ("simulate", "-o", "ro/x.csv"), (("ro", None),),
             ("ro",), setup=("readonly:ro",)),
        Case("outputs", "read-only figure folder", ("bode", "--figure", "ro/f.png"),
             (("ro", None),), ("ro",), setup=("readonly:ro",)),
        Case("outputs", "csv then a bad figure", ("frf", "d.csv", "-o", "out.csv", "--figure",
                                                  "no/such/f.png"), (("d.csv", csv_),),
             ("no/such",)),
        Case("outputs", "simulate csv then a bad figure", ("simulate", "-o", "out.csv",
                                                           "--figure", "no/such/f.png"),
             expect=("no/such",)),
        Case("outputs", "report over a folder with a summary", ("report", "-o", "mine"),
             (("mine", None), ("mine/summary.json", b"{}\n"), ("mine/notes.txt", old)),
             ("mine",)),
        Case("outputs", "report over a folder of the user's", ("report", "-o", "mine"),
             (("mine", None), ("mine/index.html", old), ("mine/thesis.tex", old)), ("mine",)),
        Case("outputs", "report over a file", ("report", "-o", "mine.txt"),
             (("mine.txt", old),), ("mine.txt",)),
        Case("outputs", "bode figure over its input", ("bode", "d.svg", "--figure", "d.svg"),
             (("d.svg", design),), ("d.svg",)),
        Case("outputs", "sweep over its input", ("sweep", "d.nc", "--vary",
                                                 "layer2.k_x=1 N/mm..20 N/mm:3", "-o", "d.nc"),
             (("d.nc", design),), ("d.nc",)),
        Case("outputs", "frf over its data", ("frf", "d.csv", "-o", "d.csv"),
             (("d.csv", csv_),), ("d.csv",)),
        Case("outputs", "simulate over a file", ("simulate", "-o", "old.csv"),
             (("old.csv", old),), ("old.csv",)),
        Case("outputs", "bode figure over a file", ("bode", "--figure", "old.png"),
             (("old.png", old),), ("old.png",)),
        Case("outputs", "frf over a file", ("frf", "d.csv", "-o", "old.csv"),
             (("d.csv", csv_), ("old.csv", old)), ("old.csv",)),
        Case("outputs", "fit over a file", ("fit", "paper_prototype", "d.csv", "-o", "old.toml"),
             (("d.csv", csv_), ("old.toml", old)), ("old.toml",)),
        Case("outputs", "tune over a file", ("tune", "--target", "mode1=30 Hz", "--free", "k_x",
                                             "-o", "old.toml"), (("old.toml", old),),
             ("old.toml",)),
        Case("outputs", "servo over a file", ("servo", "-o", "old.toml"), (("old.toml", old),),
             ("old.toml",)),
        Case("outputs", "simulate to a folder", ("simulate", "-o", "dir"), (("dir", None),),
             ("dir",)),
        Case("outputs", "simulate bad suffix", ("simulate", "-o", "x.txt"), (), ("x.txt",)),
        Case("outputs", "bode figure bad suffix", ("bode", "--figure", "f.jpg2"), (),
             ("f.jpg2",)),
        Case("outputs", "tune bad suffix", ("tune", "--target", "mode1=30 Hz", "--free", "k_x",
                                            "-o", "x.json"), (), ("x.json",)),
        Case("outputs", "servo two figures one file", ("servo", "--figure", "f.png",
                                                       "--loop-figure", "f.png"), (),
             ("f.png",)),
        Case("outputs", "frf csv and figure one file", ("frf", "d.csv", "-o", "x.csv",
                                                        "--figure", "x.csv"),
             (("d.csv", csv_),), ("x.csv",)),
        Case("outputs", "output name empty", ("simulate", "-o", ""), (), ("-o",)),
    ]


# --- resources --------------------------------------------------------------------------------

def _resources() -> list[Case]:
    return [
        Case("resources", "sweep 1e8 points", ("sweep", "--vary",
                                               "layer2.k_x=1 N/mm..50 N/mm:10000", "--vary",
                                               "layer2.k_y=1 N/mm..50 N/mm:10000"),
             expect=("100,000,000 designs", "--max-memory")),
        Case("resources", "sweep 1e12 points", ("sweep", *(a for k in ("k_x", "k_y",
                                                                       "theta0", "body_width")
                                                           for a in ("--vary", f"layer2.{k}="
                                                                     + ("1 deg..10 deg"
                                                                        if k == "theta0" else
                                                                        "10 mm..50 mm"
                                                                        if k == "body_width"
                                                                        else "1 N/mm..50 N/mm")
                                                                     + ":1000"))),
             expect=("points",)),
        Case("resources", "bode 1e8 points", ("bode", "--points", "100000000"),
             expect=("would need", "1e+08 frequencies", "--max-memory")),
        Case("resources", "simulate 1e5 s", ("simulate", "--duration", "100000 s"),
             expect=("would need", "100000 s", "--max-memory")),
        Case("resources", "simulate 1e12 Hz", ("simulate", "--sample-rate", "1e12 Hz"),
             expect=("sample",)),
        Case("resources", "resonate 1e6 s", ("resonate", "--duration", "1e6 s"),
             expect=("would need", "1e+06 s", "--max-memory")),
        Case("resources", "sample 1e9 designs", ("sample", "--vary",
                                                 "layer2.k_x=12 N/mm ± 1 N/mm", "--samples",
                                                 "1000000000"), expect=("sample",)),
        Case("resources", "modes of 1e5 units dense", ("modes", "--set", "chain.units=100000"),
             expect=("chain",)),
        Case("resources", "bode of 1e6 units", ("bode", "--set", "chain.units=1000000",
                                                "--points", "100000"),
             expect=("would take", "--max-time")),
        Case("resources", "simulate 1e5 units", ("simulate", "--set", "chain.units=100000"),
             expect=("would need", "--max-memory")),
        Case("resources", "max memory one byte", ("bode", "--max-memory", "1 B"),
             expect=("memory",)),
        Case("resources", "report of 1e6 units", ("report", "--set", "chain.units=1000000",
                                                  "-o", "out"), expect=("report",)),
    ]


# --- the electrical port and hysteresis commands (impedance, power, fit-hysteresis,
# --- servo --compensate, fit --bootstrap, mode ratios) ----------------------------------------

#: The prototype's [stack.hysteresis] of docs/hysteresis.md (a loop of 12 % of the stroke).
HYSTERESIS = ('\n[stack.hysteresis]\nthresholds = ["0 V", "9.375 V", "18.75 V", "28.125 V", '
              '"37.5 V", "46.875 V", "56.25 V", "65.625 V"]\nweights = ["57.19 nm/V", '
              + ", ".join(['"4.344 nm/V"'] * 7) + "]\ncreep = 0.01\ncreep_time = \"0.1 s\"\n")


def _hysteresis(thresholds: str | None = None, weights: str | None = None,
                extra: str = "", text: str = PROTOTYPE) -> str:
    """A design with a [stack.hysteresis] table: the documented one with ``thresholds`` or
    ``weights`` (TOML text) replaced and ``extra`` lines added."""
    table = HYSTERESIS
    if thresholds is not None:
        table = re.sub(r"^thresholds = .*$", lambda _: f"thresholds = {thresholds}", table,
                       count=1, flags=re.MULTILINE)
    if weights is not None:
        table = re.sub(r"^weights = .*$", lambda _: f"weights = {weights}", table, count=1,
                       flags=re.MULTILINE)
    return text + table + extra


def _without(key: str, text: str = PROTOTYPE) -> str:
    """The prototype without its ``key = ...`` line."""
    pattern = re.compile(rf"^{re.escape(key)} = .*\n", re.MULTILINE)
    assert pattern.search(text), key
    return pattern.sub("", text, count=1)


def _loop_rows(n: int = 201, volts=None, disp=None) -> list[tuple[float, float]]:  # noqa: ANN001
    """A quasi-static loop 0 -> 150 V -> 0 of ``n`` samples (a line plus a lag)."""
    rows = []
    for i in range(n):
        x = 1 - abs(2 * i / (n - 1) - 1)
        v = 150.0 * x if volts is None else volts(i)
        d = 12.0 * x + (0.8 if i > n // 2 else 0.0) * math.sin(math.pi * x) \
            if disp is None else disp(i)
        rows.append((v, d))
    return rows


def _loop(rows=None, header: str = "voltage [V],displacement [um]") -> bytes:  # noqa: ANN001
    rows = _loop_rows() if rows is None else rows
    return ("\n".join([header] + [",".join(f"{x:.9g}" for x in r) for r in rows])
            + "\n").encode()


@functools.cache
def good_loop() -> bytes:
    """A loop CSV that ``fit-hysteresis`` fits."""
    return _loop()


def _transducer() -> list[Case]:
    loop = good_loop()
    old = b"an earlier file of the user's\n"
    no_c = _without("capacitance").encode()
    hyst = _hysteresis().encode()
    cases: list[Case] = []
    # impedance and power: options
    band = [
        ("fmin zero", ("--fmin", "0 Hz"), ("--fmin", "expected 0 < --fmin < --fmax")),
        ("fmin negative", ("--fmin", "-1 Hz"), ("--fmin",)),
        ("fmin nan", ("--fmin", "nan Hz"), ("--fmin",)),
        ("fmin bare number", ("--fmin", "3"), ("--fmin",)),
        ("fmin wrong unit", ("--fmin", "3 V"), ("--fmin",)),
        ("fmin text", ("--fmin", "low"), ("--fmin",)),
        ("fmin above fmax", ("--fmin", "100 Hz", "--fmax", "10 Hz"), ("--fmin",)),
        ("fmax 1e300", ("--fmax", "1e300 Hz"), ("--fmax",)),
        ("fmax inf", ("--fmax", "inf Hz"), ("--fmax",)),
        ("points zero", ("--points", "0"), ("--points 0",)),
        ("points one", ("--points", "1"), ("--points 1",)),
        ("points negative", ("--points", "-5"), ("--points -5",)),
        ("points 1e9", ("--points", "1000000000"), ("--points 1000000000",)),
        ("points 400 digits", ("--points", "9" * 400), ("--points",)),
        ("points text", ("--points", "many"), ("--points",)),
        ("points float", ("--points", "2.5"), ("--points",)),
        ("set unknown key", ("--set", "stack.capacitence=0.6 uF"), ("capacitence",)),
    ]
    for command in ("impedance", "power"):
        for name, args, expect in band:
            cases.append(Case("options", f"{command} {name}", (command, *args), expect=expect))
    cases += [Case("options", f"impedance {name}", ("impedance", *args), expect=expect)
              for name, args, expect in (
        ("bias 1000 V", ("--bias", "1000 V"), ("--bias",)),
        ("bias negative", ("--bias", "-5 V"), ("--bias",)),
        ("bias nan", ("--bias", "nan V"), ("--bias",)),
        ("bias wrong unit", ("--bias", "5 A"), ("--bias",)),
        ("csv and json", ("--csv", "--json"), ("--csv and --json",)),
    )]
    cases += [Case("options", f"power {name}", ("power", *args), expect=expect)
              for name, args, expect in (
        ("voltage over the range", ("--voltage", "1000 V"), ("--voltage 1000 V",)),
        ("voltage 151 Vpp", ("--voltage", "151 Vpp"), ("--voltage 151 Vpp", "expected within")),
        ("voltage over the range of a bias", ("--bias", "140 V", "--voltage", "40 V"),
         ("--voltage 40 V",)),
        ("voltage zero", ("--voltage", "0 V"), ("--voltage 0 V", "positive")),
        ("voltage negative", ("--voltage", "-10 V"), ("--voltage",)),
        ("voltage nan", ("--voltage", "nan V"), ("--voltage",)),
        ("voltage inf", ("--voltage", "inf V"), ("--voltage",)),
        ("voltage bare number", ("--voltage", "100"), ("--voltage",)),
        ("voltage wrong unit", ("--voltage", "100 A"), ("--voltage",)),
        ("voltage empty", ("--voltage", ""), ("--voltage",)),
        ("voltage only Vpp", ("--voltage", "Vpp"), ("--voltage",)),
        ("voltage second bad", ("--voltage", "50 V", "--voltage", "500 V"), ("--voltage 500 V",)),
        ("bias at the maximum", ("--bias", "150 V"), ("--bias",)),
        ("bias at zero", ("--bias", "0 V"), ("--bias",)),
        ("bias over the maximum", ("--bias", "200 V"), ("--bias",)),
        ("bias nan", ("--bias", "nan V"), ("--bias",)),
        ("frequency zero", ("--frequency", "0 Hz"), ("--frequency",)),
        ("frequency bare zero", ("--frequency", "0"), ("--frequency",)),
        ("frequency negative", ("--frequency", "-5 Hz"), ("--frequency",)),
        ("frequency nan", ("--frequency", "nan Hz"), ("--frequency",)),
        ("frequency 1e12 Hz", ("--frequency", "1e12 Hz"), ("--frequency",)),
        ("frequency wrong unit", ("--frequency", "5 V"), ("--frequency",)),
        ("wing drag negative", ("--set", "load.wing_drag=-6e-4 N*s^2/m^2"),
         ("load.wing_drag",)),
        ("wing drag wrong unit", ("--set", "load.wing_drag=6e-4 N*s/m"), ("load.wing_drag",)),
        ("wing drag nan", ("--set", "load.wing_drag=nan N*s^2/m^2"), ("load.wing_drag",)),
        ("wing drag bare number", ("--set", "load.wing_drag=6e-4"), ("load.wing_drag",)),
    )]
    # the stack's electrical values
    stack_values = [
        ("capacitance below k beta^2", '"0.2 uF"', ("stack.capacitance", "k_pzt β²")),
        ("capacitance at k beta^2", '"0.2453 uF"', ("stack.capacitance",)),
        ("capacitance zero", '"0 uF"', ("stack.capacitance",)),
        ("capacitance negative", '"-0.6 uF"', ("stack.capacitance",)),
        ("capacitance nan", '"nan uF"', ("stack.capacitance",)),
        ("capacitance wrong unit", '"0.6 uV"', ("stack.capacitance",)),
        ("capacitance bare number", "0.6", ("stack.capacitance",)),
    ]
    for name, value, expect in stack_values:
        text = _with("capacitance", value).encode()
        for command in ("impedance", "power"):
            cases.append(Case("structure", f"{command}-{name}", (command, "d.toml"),
                              (("d.toml", text),), expect))
    for key in ("dielectric_loss_tangent", "mechanical_loss_tangent"):
        for name, value in (("negative", "-0.02"), ("nan", "nan"), ("inf", "inf"),
                            ("string", '"0.02"'), ("boolean", "true"),
                            ("with a unit", '"0.02 V"')):
            cases.append(Case("structure", f"impedance-{key} {name}", ("impedance", "d.toml"),
                              (("d.toml", _with(key, value).encode()),), (f"stack.{key}",)))
    cases += [
        Case("structure", "impedance-no capacitance", ("impedance", "d.toml"),
             (("d.toml", no_c),), ("stack.capacitance: missing",)),
        Case("structure", "power-no capacitance", ("power", "d.toml"), (("d.toml", no_c),),
             ("stack.capacitance: missing",)),
        Case("structure", "power-no capacitance by set", ("power", "--set",
                                                          "stack.capacitance=0.1 uF"),
             expect=("stack.capacitance",)),
        Case("resources", "impedance of 1e5 units", ("impedance", "--set",
                                                     "chain.units=100000"),
             expect=("a chain of 100,000 units", "up to 600 coordinates")),
        Case("resources", "power of 1e5 units", ("power", "--set", "chain.units=100000"),
             expect=("a chain of 100,000 units",)),
        Case("resources", "impedance of 1000 units", ("impedance", "--set", "chain.units=1000"),
             expect=("coordinate",)),
        Case("resources", "impedance of 1e6 units", ("impedance", "--set",
                                                     "chain.units=1000000"), expect=("units",)),
        Case("resources", "power of 1000 units", ("power", "--set", "chain.units=1000"),
             expect=("coordinate",)),
        Case("resources", "power of 300 units at 1e5 points", (
            "power", "--set", "chain.units=300", "--points", "100000"),
             expect=("would need", "602-coordinate model", "--max-memory")),
        Case("resources", "impedance of 300 units past the time limit", (
            "impedance", "--set", "chain.units=300", "--points", "2000", "--max-time", "10 s"),
             expect=("would take about", "--max-time")),
        Case("resources", "impedance max memory one byte", ("impedance", "--max-memory", "1 B"),
             expect=("would need", "--max-memory")),
        Case("resources", "power max memory one byte", ("power", "--max-memory", "1 B"),
             expect=("would need", "--max-memory")),
        Case("resources", "power max time zero", ("power", "--max-time", "0 s"),
             expect=("--max-time",)),
        Case("resources", "impedance max time text", ("impedance", "--max-time", "lots"),
             expect=("--max-time",)),
    ]
    # impedance and power: outputs
    for command in ("impedance", "power"):
        cases += [
            Case("outputs", f"{command} figure bad suffix", (command, "--figure", "f.txt"), (),
                 ("f.txt",)),
            Case("outputs", f"{command} figure in a missing folder",
                 (command, "--figure", "no/such/f.png"), (), ("no/such",)),
            Case("outputs", f"{command} figure over a file", (command, "--figure", "old.png"),
                 (("old.png", old),), ("old.png",)),
            Case("outputs", f"{command} figure over its design", (command, "d.svg", "--figure",
                                                                  "d.svg", "--force"),
                 (("d.svg", PROTOTYPE.encode()),), ("d.svg",)),
            Case("outputs", f"{command} figure to a folder", (command, "--figure", "dir"),
                 (("dir", None),), ("dir",)),
            Case("outputs", f"{command} figure then a bad option", (command, "--figure", "f.png",
                                                                    "--fmin", "0 Hz"), (),
                 ("--fmin",)),
        ]
    # fit-hysteresis: data
    loops: list[tuple[str, bytes, tuple[str, ...]]] = [
        ("empty", b"", ("expected a header row and data rows",)),
        ("header only", b"voltage [V],displacement [um]\n", ("expected a header row",)),
        ("one column", b"voltage [V]\n" + b"".join(b"%d\n" % i for i in range(100)),
         ("cannot tell which column is the displacement",)),
        ("no header", _loop(_loop_rows()[1:], "0,0"), ("cannot tell which column",)),
        ("no units", _loop(header="voltage,displacement"), ("has no unit",)),
        ("empty unit", _loop(header="voltage [],displacement [um]"), ("has no unit",)),
        ("voltage unit a length", _loop(header="voltage [m],displacement [um]"),
         ("the voltage unit", "expected a unit of a voltage")),
        ("displacement unit a voltage", _loop(header="voltage [V],displacement [V]"),
         ("the displacement unit",)),
        ("unknown unit", _loop(header="voltage [V],displacement [furlongz]"),
         ("the displacement unit",)),
        ("unit expression", _loop(header="voltage [10**10 V],displacement [um]"),
         ("the voltage unit",)),
        ("two rows", _loop(_loop_rows(2)), ("2 samples; expected at least 16",)),
        ("ten rows", _loop(_loop_rows(10)), ("10 samples; expected at least 16",)),
        ("text in numbers", good_loop().replace(b"\n1.5,", b"\nabc,", 1), ("not a number",)),
        ("text in the last row", good_loop() + b"150,twelve\n", ("not a number",)),
        ("nan value", good_loop() + b"nan,3\n", ("not a finite number",)),
        ("inf value", good_loop() + b"3,inf\n", ("not a finite number",)),
        ("1e999 value", good_loop() + b"3,1e999\n", ("not a finite number",)),
        ("ragged", good_loop() + b"3\n", ("has 1 values; the header has 2 columns",)),
        ("extra column", good_loop() + b"3,4,5\n", ("has 3 values",)),
        ("constant voltage", _loop(_loop_rows(volts=lambda i: 75.0)),
         ("the voltage does not change",)),
        ("constant displacement", _loop(_loop_rows(disp=lambda i: 3.0)),
         ("the displacement does not change (it stays at 3 um)",)),
        ("zero displacement", _loop(_loop_rows(disp=lambda i: 0.0)),
         ("the displacement does not change",)),
        ("displacement falls with voltage", _loop(_loop_rows(
            disp=lambda i: -12.0 * (1 - abs(2 * i / 200 - 1)))), ("w_0 is zero",)),
        ("non-UTF-8", b"voltage [\xb5V],displacement [um]\n" + good_loop().split(b"\n", 1)[1],
         ("not a UTF-8 text file",)),
        ("UTF-16", good_loop().decode().encode("utf-16"), ("loop.csv",)),
        ("binary", bytes(range(256)) * 40, ("loop.csv",)),
        ("NUL byte", good_loop().replace(b"\n1.5,", b"\n1.5\x00,", 1), ("loop.csv",)),
        ("140 kB field", good_loop() + b"1," + b"9" * 140_000 + b"\n", ("loop.csv",)),
        ("same column twice", good_loop().replace(b"displacement [um]", b"voltage [um]"),
         ("loop.csv",)),
        ("semicolons", good_loop().replace(b",", b";"), ("loop.csv",)),
        ("1e400 digits", good_loop() + b"1," + b"9" * 400 + b"\n", ("not a finite number",)),
        ("subnormal displacement", _loop(_loop_rows(disp=lambda i: 1e-320 * i)),
         ("loop.csv",)),
        ("200001 rows", b"voltage [V],displacement [um]\n" + b"1,2\n" * 200_001,
         ("more than 200,000 data rows",)),
    ]
    for name, data, expect in loops:
        cases.append(Case("data", f"fit-hysteresis-{name}", ("fit-hysteresis", "loop.csv"),
                          (("loop.csv", data),), expect))
    cases += [
        Case("data", "fit-hysteresis-missing file", ("fit-hysteresis", "none.csv"), (),
             ("none.csv",)),
        Case("data", "fit-hysteresis-directory", ("fit-hysteresis", "loop.csv"),
             (("loop.csv", None),), ("loop.csv",)),
        Case("data", "fit-hysteresis-named pipe", ("fit-hysteresis", "p.csv"), (), ("p.csv",),
             setup=("fifo:p.csv",)),
        Case("data", "fit-hysteresis-device", ("fit-hysteresis", "/dev/zero"), (),
             ("/dev/zero",)),
        Case("data", "fit-hysteresis-file name too long", ("fit-hysteresis", "d" * 5000 + ".csv"),
             (), ("d" * 20,)),
        Case("data", "fit-hysteresis-design missing", ("fit-hysteresis", "loop.csv", "no.toml"),
             (("loop.csv", loop),), ("no.toml",)),
        Case("data", "fit-hysteresis-design is the loop", ("fit-hysteresis", "loop.csv",
                                                           "loop.csv"),
             (("loop.csv", loop),), ("loop.csv",)),
    ]
    # fit-hysteresis: options
    cases += [Case("options", f"fit-hysteresis {name}", ("fit-hysteresis", "loop.csv", *args),
                   (("loop.csv", loop),), expect) for name, args, expect in (
        ("thresholds zero", ("--thresholds", "0"), ("--thresholds 0",)),
        ("thresholds negative", ("--thresholds", "-3"), ("--thresholds -3",)),
        ("thresholds 65", ("--thresholds", "65"), ("--thresholds 65",)),
        ("thresholds 1e9", ("--thresholds", "1000000000"), ("--thresholds 1000000000",)),
        ("thresholds 400 digits", ("--thresholds", "9" * 400), ("--thresholds",)),
        ("thresholds text", ("--thresholds", "eight"), ("--thresholds",)),
        ("voltage column unknown", ("--voltage-column", "nosuch"), ("no column 'nosuch'",)),
        ("displacement column unknown", ("--displacement-column", "x" * 500),
         ("no column",)),
        ("same column for both", ("--voltage-column", "voltage", "--displacement-column",
                                  "voltage"), ("chosen for both",)),
        ("set unknown key", ("--set", "stack.nosuch=1"), ("nosuch",)),
        ("set bad hysteresis", ("--set", 'stack.hysteresis={thresholds=["0 V"], weights='
                                         '["-1 nm/V"]}'), ("stack.hysteresis.weights[0]",)),
    )]
    # fit-hysteresis: outputs
    cases += [Case("outputs", f"fit-hysteresis {name}", ("fit-hysteresis", *args), files,
                   expect) for name, args, files, expect in (
        ("over a file", ("loop.csv", "-o", "old.toml"), (("loop.csv", loop), ("old.toml", old)),
         ("old.toml",)),
        ("bad suffix", ("loop.csv", "-o", "out.txt"), (("loop.csv", loop),), ("out.txt",)),
        ("to a missing folder", ("loop.csv", "-o", "no/such/out.toml"), (("loop.csv", loop),),
         ("no/such",)),
        ("onto its input", ("loop.csv", "-o", "loop.csv", "--force"), (("loop.csv", loop),),
         ("loop.csv",)),
        ("onto its input named toml", ("loop.toml", "-o", "loop.toml", "--force"),
         (("loop.toml", loop),), ("loop.toml",)),
        ("onto its design", ("loop.csv", "d.toml", "-o", "d.toml", "--force"),
         (("loop.csv", loop), ("d.toml", PROTOTYPE.encode())), ("d.toml",)),
        ("figure onto its input", ("loop.csv", "--figure", "loop.csv", "--force"),
         (("loop.csv", loop),), ("loop.csv",)),
        ("figure bad suffix", ("loop.csv", "--figure", "f.toml"), (("loop.csv", loop),),
         ("f.toml",)),
        ("figure over a file", ("loop.csv", "--figure", "old.png"),
         (("loop.csv", loop), ("old.png", old)), ("old.png",)),
        ("design and figure one file", ("loop.csv", "-o", "x.toml", "--figure", "x.toml"),
         (("loop.csv", loop),), ("x.toml",)),
        ("to a folder", ("loop.csv", "-o", "dir"), (("loop.csv", loop), ("dir", None)),
         ("dir",)),
        ("output then bad data", ("loop.csv", "-o", "out.toml", "--figure", "f.png"),
         (("loop.csv", b"voltage [V],displacement [um]\n1,2\n"),), ("1 sample;",)),
        ("output then bad thresholds", ("loop.csv", "-o", "out.toml", "--thresholds", "0"),
         (("loop.csv", loop),), ("--thresholds",)),
    )]
    # [stack.hysteresis] in a design file; and servo --compensate
    tables = [
        ("weights not invertible", _hysteresis(weights='["57 nm/V", "-60 nm/V", "1 nm/V", '
                                               '"1 nm/V", "1 nm/V", "1 nm/V", "1 nm/V", '
                                               '"1 nm/V"]'),
         ("weights[1]", "no inverse")),
        ("first weight zero", _hysteresis(weights='["0 nm/V"' + ', "4 nm/V"' * 7 + "]"),
         ("weights[0]",)),
        ("first weight negative", _hysteresis(weights='["-5 nm/V"' + ', "4 nm/V"' * 7 + "]"),
         ("weights[0]",)),
        ("first weight tiny", _hysteresis(weights='["1e-30 nm/V"' + ', "4 nm/V"' * 7 + "]"),
         ("stack.hysteresis.weights[0]", "below 1e-09 of the sum")),
        ("thresholds not increasing", _hysteresis(
            thresholds='["0 V", "20 V", "10 V", "30 V", "40 V", "50 V", "60 V", "70 V"]'),
         ("thresholds[2]", "expected more than thresholds[1]")),
        ("thresholds repeated", _hysteresis(
            thresholds='["0 V", "10 V", "10 V", "30 V", "40 V", "50 V", "60 V", "70 V"]'),
         ("thresholds[2]",)),
        ("first threshold not zero", _hysteresis(
            thresholds='["1 V", "10 V", "20 V", "30 V", "40 V", "50 V", "60 V", "70 V"]'),
         ("thresholds[0]", "expected 0 V")),
        ("threshold negative", _hysteresis(
            thresholds='["0 V", "-10 V", "20 V", "30 V", "40 V", "50 V", "60 V", "70 V"]'),
         ("thresholds[1]",)),
        ("threshold nan", _hysteresis(
            thresholds='["0 V", "nan V", "20 V", "30 V", "40 V", "50 V", "60 V", "70 V"]'),
         ("thresholds[1]",)),
        ("threshold wrong unit", _hysteresis(
            thresholds='["0 V", "10 A", "20 V", "30 V", "40 V", "50 V", "60 V", "70 V"]'),
         ("thresholds[1]",)),
        ("threshold bare numbers", _hysteresis(thresholds="[0, 10, 20, 30, 40, 50, 60, 70]"),
         ("thresholds[0]",)),
        ("thresholds empty", _hysteresis(thresholds="[]", weights="[]"), ("thresholds",)),
        ("thresholds a string", _hysteresis(thresholds='"0 V"'), ("thresholds",)),
        ("weights fewer", _hysteresis(weights='["57 nm/V"]'), ("weights", "8 thresholds")),
        ("weights wrong unit", _hysteresis(weights='["57 nm"' + ', "4 nm/V"' * 7 + "]"),
         ("weights[0]",)),
        ("weights inf", _hysteresis(weights='["inf nm/V"' + ', "4 nm/V"' * 7 + "]"),
         ("weights[0]",)),
        ("weights missing", _hysteresis().replace("\nweights = ", "\nweightz = "),
         ("weight",)),
        ("creep nan", _hysteresis().replace("creep = 0.01", "creep = nan"),
         ("stack.hysteresis.creep",)),
        ("creep negative", _hysteresis().replace("creep = 0.01", "creep = -5.0"),
         ("stack.hysteresis.creep",)),
        ("creep huge", _hysteresis().replace("creep = 0.01", "creep = 1e300"),
         ("stack.hysteresis.creep = 1e+300", "below 1")),
        ("creep one", _hysteresis().replace("creep = 0.01", "creep = 1.0"),
         ("stack.hysteresis.creep = 1.0", "below 1")),
        ("creep string", _hysteresis().replace("creep = 0.01", 'creep = "0.01"'),
         ("stack.hysteresis.creep",)),
        ("creep time zero", _hysteresis().replace('creep_time = "0.1 s"', 'creep_time = "0 s"'),
         ("stack.hysteresis.creep_time",)),
        ("creep time negative", _hysteresis().replace('creep_time = "0.1 s"',
                                                      'creep_time = "-1 s"'),
         ("stack.hysteresis.creep_time",)),
        ("creep time wrong unit", _hysteresis().replace('creep_time = "0.1 s"',
                                                        'creep_time = "0.1 V"'),
         ("stack.hysteresis.creep_time",)),
        ("unknown key", _hysteresis(extra="hysteresis_fraction = 0.1\n"),
         ("hysteresis_fraction",)),
        ("table as a string", PROTOTYPE.replace("[stack]", '[stack]\nhysteresis = "PI"', 1),
         ("stack.hysteresis",)),
        ("5000 thresholds", _hysteresis(
            thresholds="[" + ", ".join(f'"{i * 0.01:.2f} V"' for i in range(5000)) + "]",
            weights="[" + ", ".join(['"1 nm/V"'] * 5000) + "]"),
         ("stack.hysteresis.thresholds: 5000 values", "at most 256")),
        ("257 thresholds", _hysteresis(
            thresholds="[" + ", ".join(f'"{i * 0.5:g} V"' for i in range(257)) + "]",
            weights="[" + ", ".join(['"1 nm/V"'] * 257) + "]"), ("at most 256",)),
    ]
    for name, text, expect in tables:
        cases.append(Case("structure", f"hysteresis-{name}", ("validate", "d.toml"),
                          (("d.toml", text.encode()),), expect))
    for name, text, expect in tables[::3]:
        cases.append(Case("structure", f"servo-compensate-{name}", (
            "servo", "d.toml", "--compensate"), (("d.toml", text.encode()),), expect))
    cases += [Case("options", f"servo compensate {name}", ("servo", "d.toml", "--compensate",
                                                            *args), (("d.toml", hyst),), expect)
              for name, args, expect in (
        ("approach unknown", ("--approach", "sideways"),
         ("--approach", "expected reversal, loading, or a voltage")),
        ("approach empty", ("--approach", ""), ("--approach",)),
        ("approach 1000 V", ("--approach", "1000 V"), ("--approach",)),
        ("approach negative", ("--approach", "-5 V"), ("--approach",)),
        ("approach nan", ("--approach", "nan V"), ("--approach",)),
        ("approach bare number", ("--approach", "100"), ("--approach",)),
        ("approach wrong unit", ("--approach", "100 A"), ("--approach",)),
        ("step huge", ("--step", "1000 mm"), ("--step",)),
        ("set weights bad", ("--set", 'stack.hysteresis.weights=["1 nm/V"]'), ("weights",)),
        ("set thresholds decreasing", (
            "--set", 'stack.hysteresis.thresholds=["0 V", "70 V", "60 V", "50 V", "40 V", '
                     '"30 V", "20 V", "10 V"]'), ("thresholds[2]",)),
    )]
    cases.append(Case("options", "servo compensate without hysteresis",
                      ("servo", "--compensate"), (), ("--compensate", "stack.hysteresis")))
    # damping.mode_ratios and zeta_K
    ratios = [
        ("mode ratio one", ("damping.mode_ratios=[0.01, 1.0]",), ("mode_ratios[1]", "below 1")),
        ("mode ratio above one", ("damping.mode_ratios=[0.01, 1.5]",), ("mode_ratios[1]",)),
        ("mode ratio negative", ("damping.mode_ratios=[-0.01]",), ("mode_ratios[0]",)),
        ("mode ratio nan", ("damping.mode_ratios=[nan]",), ("mode_ratios[0]",)),
        ("mode ratio inf", ("damping.mode_ratios=[inf]",), ("mode_ratios[0]",)),
        ("mode ratio string", ('damping.mode_ratios=["0.01"]',), ("mode_ratios[0]",)),
        ("mode ratio boolean", ("damping.mode_ratios=[true]",), ("mode_ratios[0]",)),
        ("mode ratio with a unit", ('damping.mode_ratios=["0.01 Hz"]',), ("mode_ratios[0]",)),
        ("mode ratios not a list", ("damping.mode_ratios=0.01",), ("mode_ratios",)),
        ("mode ratios empty", ("damping.mode_ratios=[]",), ("mode_ratios",)),
        ("mode ratios unclosed", ("damping.mode_ratios=[0.01, 0.02",), ("mode_ratios",)),
        ("mode ratios nested", ("damping.mode_ratios=[[0.01]]",), ("mode_ratios[0]",)),
        ("mode ratios table", ("damping.mode_ratios={a=1}",), ("mode_ratios",)),
        ("mode ratios 100000", ("damping.mode_ratios=[" + ",".join(["0.01"] * 6000) + "]",),
         ("mode_ratios",)),
        ("index past the list above one", ("damping.mode_ratios=[0.01, 0.02]",
                                           "damping.mode_ratios[99]=1.5"),
         ("mode_ratios[99]",)),
        ("index without a list nan", ("damping.mode_ratios[1]=nan",), ("mode_ratios[1]",)),
        ("index after a bad list", ("damping.mode_ratios=[0.01, 1.5]",
                                    "damping.mode_ratios[2]=0.03"), ("mode_ratios[1]",)),
        ("index value one", ("damping.mode_ratios=[0.01, 0.02]", "damping.mode_ratios[1]=1"),
         ("mode_ratios[1]",)),
        ("index value text", ("damping.mode_ratios=[0.01, 0.02]",
                              "damping.mode_ratios[1]=abc"), ("mode_ratios[1]",)),
        ("index negative", ("damping.mode_ratios=[0.01, 0.02]",
                            "damping.mode_ratios[-1]=0.03"), ("mode_ratios",)),
        ("index text", ("damping.mode_ratios=[0.01, 0.02]", "damping.mode_ratios[x]=0.03"),
         ("mode_ratios",)),
        ("index huge", ("damping.mode_ratios=[0.01, 0.02]",
                        "damping.mode_ratios[" + "9" * 400 + "]=0.03"), ("mode_ratios",)),
        ("index twice", ("damping.mode_ratios=[0.01, 0.02]", "damping.mode_ratios[1][0]=0.03"),
         ("mode_ratios",)),
        ("index of a number", ("damping.ratio[0]=0.03",), ("damping.ratio",)),
        ("index of a quantity list", ("stack.hysteresis.thresholds[0]=1 V",),
         ("stack.hysteresis",)),
        ("zeta_0", ("zeta_0=0.02",), ("zeta_0",)),
        ("zeta_99999", ("zeta_99999=0.02",), ("zeta_99999",)),
        ("zeta_1 one", ("zeta_1=1",), ("mode_ratios[0]",)),
        ("zeta_2 nan", ("zeta_2=nan",), ("mode_ratios[1]",)),
        ("zeta_1 with a unit", ("zeta_1=0.02 Hz",), ("mode_ratios[0]",)),
        ("zeta_-1", ("zeta_-1=0.02",), ("zeta_-1",)),
        ("zeta_ empty", ("zeta_=0.02",), ("zeta_",)),
        ("zeta_01", ("zeta_01=0.02",), ("zeta_01",)),
    ]
    for name, sets, expect in ratios:
        args = tuple(a for s in sets for a in ("--set", s))
        cases.append(Case("structure", f"set-{name}", ("validate", *args), expect=expect))
    for name, sets, expect in ratios[::4]:
        args = tuple(a for s in sets for a in ("--set", s))
        cases.append(Case("structure", f"modes-set-{name}", ("modes", *args), expect=expect))
    cases += [Case("structure", f"file-mode ratios {name}", ("validate", "d.toml"),
                   (("d.toml", _with("ratio", "0.01\nmode_ratios = " + value).encode()),),
                   expect) for name, value, expect in (
        ("one", "[0.01, 1.0]", ("damping.mode_ratios[1]", "below 1")),
        ("nan", "[nan]", ("damping.mode_ratios[0]",)),
        ("strings", '["0.01"]', ("damping.mode_ratios[0]",)),
        ("empty", "[]", ("damping.mode_ratios",)),
    )]
    # fit --bootstrap, --insist, --fit with zeta_K
    csv_ = good_csv()
    cases += [Case("options", f"fit {name}", ("fit", "paper_prototype", "d.csv", *args),
                   (("d.csv", csv_),), expect) for name, args, expect in (
        ("bootstrap 1e9", ("--bootstrap", "1000000000"), ("--bootstrap 1000000000",)),
        ("bootstrap negative", ("--bootstrap", "-1"), ("--bootstrap -1",)),
        ("bootstrap 400 digits", ("--bootstrap", "9" * 400), ("--bootstrap",)),
        ("bootstrap text", ("--bootstrap", "lots"), ("--bootstrap",)),
        ("fit zeta_0", ("--fit", "zeta_0"), ("zeta_0",)),
        ("fit zeta_99999", ("--fit", "zeta_99999"), ("zeta_99999",)),
        ("fit zeta_1 twice", ("--fit", "zeta_1,zeta_1"), ("damping.mode_ratios[0]", "twice")),
        ("fit zeta and mode ratio", ("--fit", "zeta_1,damping.mode_ratios[0]"),
         ("damping.mode_ratios[0]", "twice")),
        ("fit zeta_1 and junk", ("--fit", "zeta_1,zeta_2,force_per_volt,nosuch"),
         ("nosuch",)),
        ("fit mode ratio index past", ("--fit", "damping.mode_ratios[99]"),
         ("damping.mode_ratios[99]", "2 modes")),
        ("fit zeta_50", ("--fit", "zeta_50"), ("damping.mode_ratios[49]", "2 modes")),
        ("fit zeta bounds above one", ("--fit", "zeta_1", "--bounds", "zeta_1=0.5..2"),
         ("--bounds", "below 1")),
        ("fit zeta bounds negative", ("--fit", "zeta_1", "--bounds", "zeta_1=-1..0.5"),
         ("--bounds",)),
        ("fit insist bootstrap 1e9", ("--insist", "--fit", "zeta_1,zeta_2,force_per_volt",
                                      "--bootstrap", "1000000000"), ("--bootstrap",)),
        ("fit mode ratios set one", ("--set", "damping.mode_ratios=[0.01, 1.0]", "--fit",
                                     "zeta_1"), ("mode_ratios[1]",)),
    )]
    return cases


#: Cases that still fail, with whose work they wait for: marked ``xfail(strict=True)``, so
#: that each one that starts to pass says so (and is then taken out of this table).
WAITING: dict[str, str] = {}


@functools.cache
def cases() -> tuple[Case, ...]:
    """Every case, in family order; ids are unique."""
    out = [*_units(), *_structure(), *_compensator(), *_data(), *_options(), *_outputs(),
           *_resources(), *_transducer()]
    ids = Counter(c.id for c in out)
    dup = [i for i, n in ids.items() if n > 1]
    assert not dup, dup
    assert not WAITING.keys() - ids.keys(), WAITING.keys() - ids.keys()
    return tuple(out)


def counts() -> dict[str, int]:
    """The number of cases of each family."""
    found = Counter(c.family for c in cases())
    return {family: found[family] for family in FAMILIES}


CASES = cases()

if __name__ == "__main__":
    for family, n in counts().items():
        print(f"{family:12} {n:4}")
    print(f"{'total':12} {sum(counts().values()):4}")
