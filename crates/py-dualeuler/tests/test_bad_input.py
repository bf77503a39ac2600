"""The bad-input catalogue: every public function, constructor and method of ``dualeuler`` and
``dualeuler.fob`` against wrong shapes, dtypes (int, complex, object, str, bool), NaN/inf,
1e300, empty and 0-d arrays, ragged lists, None, and strided, Fortran-ordered and big-endian
arrays.

Each case must give the right answer (a strided, Fortran-ordered, big-endian or list input: the
same answer as the C-contiguous native float64 array; an integer array: the same as its float64
values) or a typed exception (``ValueError`` and its subclasses in the package's hierarchy,
``TypeError``; ``OSError`` and ``MemoryError`` where the call does I/O or allocates) whose message
names the argument — never ``PanicException``, ``RuntimeError`` "internal error", an abort, a hang
or a NaN that was not in the input. Each callable's cases run in a child interpreter (this file
run as a script), so an abort or a hang fails its test instead of killing pytest.
"""

from __future__ import annotations

import inspect
import json
import math
import subprocess
import sys
import tempfile
import traceback
import warnings
from collections.abc import Callable, Iterator, Mapping
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

import dualeuler
from dualeuler import _core, fob

ROOT = Path(__file__).resolve().parents[3]
MARKERS = ROOT / "tests" / "data" / "markers"
CAPTURE = ROOT / "crates" / "fob-driver" / "tests" / "data" / "group3.bin"

Args = dict[str, Any]


@dataclass(frozen=True)
class Spec:
    """A callable with good arguments and the kinds of the ones to spoil.

    ``good`` makes the arguments (an emulator or a temporary file may need the stack);
    ``arrays`` are array arguments (``("proximal", 0)``: item 0 of a tuple argument), every other
    argument is spoiled as a scalar of its good value's type, except those in ``fixed``.
    """

    name: str
    call: Callable[[Args], object]
    good: Callable[[ExitStack], Args]
    arrays: tuple[str | tuple[str, int], ...] = ()
    fixed: tuple[str, ...] = ()
    optional: tuple[str, ...] = ()
    paths: tuple[str, ...] = ()
    # cases (by label) that are not bad input for this callable, e.g. 2**31 records to stream
    skip: tuple[str, ...] = ()
    # cases (by label) that fail for a known, reported reason: the test is an expected failure
    # while they fail, and fails once one of them passes (then take it off the list)
    known: tuple[str, ...] = ()
    # the words a message may use for an argument instead of its name
    aliases: Mapping[str, tuple[str, ...]] = field(default_factory=dict)


def const(args: Args) -> Callable[[ExitStack], Args]:
    return lambda _stack: dict(args)


def rotations(n: int) -> np.ndarray:
    R, _ = dualeuler.compose("ZYX", np.linspace([0.1, 0.2, 0.3], [0.7, -0.4, 1.1], n), np.zeros(3))
    return np.asarray(R)


R5 = rotations(5)
T5 = np.linspace([1.0, 2.0, 3.0], [4.0, -5.0, 6.0], 5)
REFERENCE = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [0, 0, 30]])
MARKERS5 = np.einsum("nij,mj->nmi", R5, REFERENCE) + T5[:, None, :]
SEGMENT = (R5, T5)
DISTAL = (rotations(5)[::-1].copy(), T5 + 1.0)


def emulator(stack: ExitStack, birds: int = 0) -> str:
    return str(stack.enter_context(fob.Emulator(birds, noise="none")).path)


def flock(stack: ExitStack) -> fob.Flock:
    return stack.enter_context(fob.Flock(emulator(stack)))


def trial(stack: ExitStack) -> dualeuler.Trial:
    del stack
    return dualeuler.read_trial(MARKERS / "tiny.c3d")


def vicon_trial(stack: ExitStack) -> dualeuler.Trial:
    """A shared Plug-in Gait trial, which stores segment frames as O/A/L/P points."""
    del stack
    return dualeuler.read_trial(ROOT.parent / "shared" / "data" / "pyCGM" / "Movement_trial.c3d")


def extraction_args(_stack: ExitStack) -> Args:
    e = dualeuler.extract("ZYX", R5, T5)
    return {"sequence": "ZYX", "angles": e.angles, "translations": e.translations,
            "conditioning": e.conditioning, "locked": e.locked,
            "unrepresented": e.unrepresented, "valid": e.valid}


def report_args(_stack: ExitStack) -> Args:
    f = dualeuler.fit(REFERENCE, MARKERS5)
    real, dual = f.dual_matrix
    return {"rotation": f.rotation, "translation": f.translation, "dual": dual, "rms": f.rms,
            "residuals": f.residuals, "valid": f.valid, "status": f.status}


def signal(_stack: ExitStack) -> Args:
    t = np.arange(200) / 100.0
    return {"x": np.stack([np.sin(3 * t), np.cos(2 * t)], axis=1), "rate": 100.0,
            "method": "butterworth", "cutoff": 6.0, "order": 4}


def cycles(_stack: ExitStack) -> Args:
    t = np.arange(300) / 100.0
    return {"values": np.stack([np.sin(t), t], axis=1), "time": t,
            "starts": np.array([0.2, 1.3, 2.5]), "points": 11}


def pivot(_stack: ExitStack) -> Args:
    tip, landmark = np.array([1.0, 2.0, 30.0]), np.array([100.0, 50.0, 20.0])
    turns = 0.6 * np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    R, _ = dualeuler.compose("ZYX", turns, np.zeros(3))
    return {"R": R, "t": landmark - np.einsum("nij,j->ni", R, tip)}


def whole_records() -> bytes:
    """The capture's longest prefix under 2000 bytes that ends with a whole record."""
    data = CAPTURE.read_bytes()
    for n in range(2000, 1000, -1):
        try:
            fob.decode(data[:n], "position-quaternion", group=True, birds=[1, 2, 3])
        except ValueError:
            continue
        return data[:n]
    raise AssertionError("no whole record in the capture's first 2000 bytes")


WHOLE_RECORDS = whole_records()


def segment_call(a: Args) -> object:
    return dualeuler.segment_frame(a["origin"], x=a["x"], xy=a["xy"])


# what the library's messages call an argument: the markers' overflow, the i-th weight, the
# collinearity test, a sample of a column, the cut-off; Python's message for an operand
FIT_WORDS = {"reference": ("markers",), "weights": ("weight",),
             "collinearity_tolerance": ("collinear",)}
# a rate of 5e-324 Hz: the Butterworth's Nyquist frequency or the spline's sample times
SMOOTH_WORDS = {"x": ("column", "sample"), "cutoff": ("cut-off",), "rate": ("Nyquist", "abscissa")}
# a wrong frame axis of the field that sets it: said as the other fields' expected shapes
RESULT_WORDS = {"conditioning": ("must have shape",), "rms": ("must have shape",)}
TRACK_WORDS = {"static_cluster": ("cluster",)}
OPERAND = {"other": ("unsupported operand", "division")}

SPECS: list[Spec] = [
    Spec("compose", lambda a: dualeuler.compose(**a),
         const({"seq": "ZYX", "angles": T5 / 10, "translations": T5, "degrees": False}),
         arrays=("angles", "translations")),
    Spec("extract", lambda a: dualeuler.extract(**a),
         const({"seq": "ZYX", "R": R5, "t": T5, "degrees": False, "continuous": True,
                "lock_threshold": 1e-6, "tolerance": 1e-6}),
         arrays=("R", "t")),
    Spec("dual_matrix", lambda a: dualeuler.dual_matrix(**a),
         const({"R": R5, "t": T5, "tolerance": 1e-6}), arrays=("R", "t")),
    Spec("rigid_motion", lambda a: dualeuler.rigid_motion(**a),
         const({"R": R5, "S": np.einsum("ij,njk->nik", np.ones((3, 3)), R5)}),
         arrays=("R", "S")),
    Spec("screw_axis", lambda a: dualeuler.screw_axis(**a),
         const({"R": R5, "t": T5, "degrees": True, "tolerance": 1e-6}), arrays=("R", "t")),
    Spec("fit", lambda a: dualeuler.fit(**a),
         const({"reference": REFERENCE, "markers": MARKERS5, "method": "closed-form",
                "weights": np.array([1.0, 2.0, 1.0, 0.5]), "collinearity_tolerance": 1e-3}),
         arrays=("reference", "markers", "weights"), optional=("weights",), aliases=FIT_WORDS),
    Spec("fit(paper)", lambda a: dualeuler.fit(**a),
         const({"reference": REFERENCE, "markers": MARKERS5[:2], "method": "paper",
                "global_search": True}),
         arrays=("reference", "markers"), fixed=("method",), optional=("global_search",),
         aliases=FIT_WORDS),
    Spec("dual_euler_angles", lambda a: dualeuler.dual_euler_angles(**a),
         const({"reference": REFERENCE, "markers": MARKERS5, "seq": "zxy",
                "method": "closed-form", "degrees": True, "continuous": True,
                "weights": np.array([1.0, 2.0, 1.0, 0.5]), "collinearity_tolerance": 1e-3,
                "lock_threshold": 1e-6}),
         arrays=("reference", "markers", "weights"), optional=("weights",), aliases=FIT_WORDS),
    Spec("Extraction", lambda a: dualeuler.Extraction(**a), extraction_args,
         arrays=("angles", "translations", "conditioning", "locked", "unrepresented", "valid"),
         optional=("valid",), aliases=RESULT_WORDS),
    Spec("FitReport", lambda a: dualeuler.FitReport(**a), report_args,
         arrays=("rotation", "translation", "dual", "rms", "residuals", "valid", "status"),
         aliases=RESULT_WORDS),
    Spec("Dual", lambda a: dualeuler.Dual(**a), const({"real": 0.5, "dual": 2.0})),
    Spec("Dual.atan2", lambda a: dualeuler.Dual(0.5, 1.0).atan2(a["x"]), const({"x": 2.0})),
    Spec("Dual.hypot", lambda a: dualeuler.Dual(0.5, 1.0).hypot(a["other"]), const({"other": 2.0})),
    Spec("Dual.powi", lambda a: dualeuler.Dual(0.5, 1.0).powi(a["n"]), const({"n": 3})),
    Spec("Dual.__add__", lambda a: dualeuler.Dual(0.5, 1.0) + a["other"], const({"other": 2.0}), aliases=OPERAND),
    Spec("Dual.__truediv__", lambda a: dualeuler.Dual(0.5, 1.0) / a["other"],
         const({"other": 2.0}), aliases=OPERAND),
    Spec("Dual.__rtruediv__", lambda a: a["other"] / dualeuler.Dual(0.5, 1.0),
         const({"other": 2.0}), aliases=OPERAND),
    Spec("smooth", lambda a: dualeuler.smooth(**a), signal, arrays=("x",), fixed=("method",),
         aliases=SMOOTH_WORDS),
    Spec("smooth(gcv)", lambda a: dualeuler.smooth(**a),
         lambda s: {"x": signal(s)["x"], "rate": 100.0}, arrays=("x",), aliases=SMOOTH_WORDS),
    Spec("normalize_cycles", lambda a: dualeuler.normalize_cycles(**a), cycles,
         arrays=("values", "time", "starts")),
    Spec("pivot_calibration", lambda a: dualeuler.pivot_calibration(**a), pivot,
         arrays=("R", "t")),
    Spec("read_trial", lambda a: dualeuler.read_trial(**a),
         const({"path": MARKERS / "tiny.trc", "rate": 100.0}), optional=("rate",),
         paths=("path",)),
    Spec("read_trial(csv)", lambda a: dualeuler.read_trial(**a),
         const({"path": MARKERS / "tiny.csv", "rate": 100.0}), optional=("rate",),
         paths=("path",)),
    Spec("Trial.__getitem__", lambda a: a["trial"][a["label"]],
         lambda s: {"trial": trial(s), "label": trial(s).labels[0]}, fixed=("trial",)),
    Spec("Trial.__contains__", lambda a: a["label"] in a["trial"],
         lambda s: {"trial": trial(s), "label": trial(s).labels[0]}, fixed=("trial",)),
    Spec("Trial.segment", lambda a: a["trial"].segment(a["name"]),
         lambda s: {"trial": vicon_trial(s), "name": "RFE"}, fixed=("trial",)),
    Spec("Frames.__getitem__", lambda a: a["frames"][a["k"]],
         lambda s: {"frames": dualeuler.segment_frame(T5, x=T5 - T5[::-1] + [1, 0, 0],
                                                      xy=np.tile([0.0, 1, 0], (5, 1))),
                    "k": 1}, fixed=("frames",)),
    Spec("segment_frame", segment_call,
         const({"origin": T5, "x": T5 - T5[::-1] + [1, 0, 0], "xy": np.tile([0.0, 1, 0], (5, 1))}),
         arrays=("origin", "x", "xy")),
    Spec("track", lambda a: dualeuler.track(**a),
         const({"static_cluster": REFERENCE, "markers": MARKERS5, "anatomical": (np.eye(3),
                np.ones(3)), "method": "closed-form"}),
         arrays=("static_cluster", "markers", ("anatomical", 0), ("anatomical", 1)),
         optional=("anatomical",), aliases=TRACK_WORDS),
    Spec("joint_angles", lambda a: dualeuler.joint_angles(**a),
         const({"proximal": SEGMENT, "distal": DISTAL, "convention": "plug-in-gait-knee",
                "side": "left", "degrees": True, "continuous": True, "lock_threshold": 1e-6}),
         arrays=(("proximal", 0), ("proximal", 1), ("distal", 0), ("distal", 1))),
    Spec("jcs", lambda a: dualeuler.jcs(**a),
         const({"proximal": SEGMENT, "distal": DISTAL, "e1": np.array([0.0, 0, 1]),
                "e3": np.array([0.0, 1, 0]), "side": "right", "degrees": False}),
         arrays=(("proximal", 0), ("proximal", 1), ("distal", 0), ("distal", 1), "e1", "e3")),
    Spec("main", lambda a: _core.main(a["argv"]),
         const({"argv": ["dualeuler", "labels", str(MARKERS / "tiny.trc")]})),
    Spec("fob.decode", lambda a: fob.decode(**a),
         const({"data": WHOLE_RECORDS, "format": "position-quaternion",
                "scale_inches": 36.0, "group": True, "button": False, "birds": [1, 2, 3]}),
         optional=("birds",)),
    Spec("fob.read_capture", lambda a: fob.read_capture(**a), const({"path": CAPTURE}),
         paths=("path",)),
    Spec("fob.Emulator", lambda a: fob.Emulator(**a).close(),
         const({"birds": 2, "noise": "none", "seed": 7, "motion": "counter",
                "baudrate": 115200, "rate": 50.0}),
         optional=("motion", "rate"), paths=("motion",)),
    Spec("fob.Flock", lambda a: fob.Flock(**a).close(),
         lambda s: {"port": emulator(s), "baudrate": 115200, "birds": 0,
                    "format": "position-angles", "timeout": 0.5},
         paths=("port",)),
    Spec("fob.Flock.stream", lambda a: a["flock"].stream(a["n"]),
         lambda s: {"flock": flock(s), "n": 3}, fixed=("flock",),
         skip=("n 2147483648",)),  # valid: as many records as asked for, i.e. for ever
]

# The exceptions a bad argument may raise: ValueError (the package's hierarchy), TypeError and
# OverflowError (Python's for an int beyond its C type);
# a path, a port or an allocation also OSError and MemoryError.
ALLOWED_EXCEPTIONS: tuple[type[BaseException], ...] = (ValueError, TypeError, OverflowError)
IO_EXCEPTIONS: tuple[type[BaseException], ...] = (OSError, MemoryError)


def public_callables() -> set[str]:
    """Every public function, constructor and method taking arguments, as the specs name them
    (constants, exception and warning classes, classes without a constructor and methods
    without arguments have nothing to spoil)."""
    names: set[str] = set()
    modules = [(dualeuler, ""), (_core, ""), (fob, "fob.")]
    for module, prefix in modules:
        for name in module.__all__:
            obj = getattr(module, name)
            if module is _core and (name.startswith("fob_") or name in fob.__all__):
                continue  # re-exported by dualeuler.fob under its own names
            if isinstance(obj, type):
                if issubclass(obj, (BaseException, tuple)):
                    continue  # exceptions, and named tuples: records with nothing to check
                if constructible(obj):
                    names.add(prefix + name)
                for method in ["__getitem__", "__contains__", *dir(obj)]:
                    if method.startswith("_") and method not in ("__getitem__", "__contains__"):
                        continue
                    attr = getattr(obj, method, None)
                    if callable(attr) and takes_arguments(attr):
                        names.add(f"{prefix}{name}.{method}")
            elif callable(obj):
                names.add(prefix + name)
    return names


def constructible(cls: type) -> bool:
    try:
        cls()
    except TypeError as e:
        return "cannot create" not in str(e)
    except Exception:  # noqa: BLE001 - a constructor that ran and refused its defaults
        return True
    return True


def takes_arguments(method: Callable[..., object]) -> bool:
    try:
        parameters = list(inspect.signature(method).parameters.values())
    except (TypeError, ValueError):
        return True
    return any(p.name not in ("self", "_exc") for p in parameters)


def test_every_public_callable_is_in_the_catalogue() -> None:
    covered = {s.name.split("(")[0] for s in SPECS}
    missing = public_callables() - covered
    assert not missing, f"add a Spec for each of {sorted(missing)}"


# ---- spoiling arguments -------------------------------------------------------------------


@dataclass(frozen=True)
class Variant:
    """A spoiled argument: `value` in place of the good one; when `same_as` is given, the call
    must answer exactly as with `same_as` (an equivalent contiguous native float64 array)."""

    label: str
    value: Any
    same_as: Any = None
    equivalent: bool = False


def array_variants(good: Any) -> Iterator[Variant]:
    a = np.asarray(good)
    native = np.ascontiguousarray(a)
    yield Variant("list", a.tolist(), native, True)
    yield Variant("strided", np.stack([a, a], axis=-1)[..., 0], native, True)
    yield Variant("fortran", np.asfortranarray(a), native, True)
    if a.dtype.kind in "fiub" and a.dtype.itemsize > 1:
        yield Variant("big-endian", a.astype(a.dtype.newbyteorder(">")), native, True)
    if a.dtype.kind == "f":
        rounded = np.round(a)
        yield Variant("int64", rounded.astype(np.int64), rounded, True)
        yield Variant("float32", a.astype(np.float32), a.astype(np.float32).astype(np.float64), True)
        for label, value in [("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf),
                             ("1e300", 1e300), ("-1e300", -1e300)]:
            bad = a.copy()
            bad.flat[bad.size // 2] = value
            yield Variant(label, bad)
        yield Variant("all 1e300", np.full(a.shape, 1e300))
    dtypes: list[tuple[str, npt.DTypeLike]] = [
        ("complex", np.complex128), ("object", object), ("bool", bool), ("str", np.str_),
        ("datetime", "datetime64[s]"),
    ]
    for label, dtype in dtypes:
        try:
            yield Variant(label, a.astype(dtype))
        except (TypeError, ValueError):
            yield Variant(label, np.zeros(a.shape, dtype=dtype))
    yield Variant("None", None)
    yield Variant("str scalar", "abc")
    yield Variant("0-d", np.array(1.0))
    yield Variant("float scalar", 1.0)
    yield Variant("empty", np.zeros((0, *a.shape[1:]), dtype=a.dtype))
    yield Variant("empty list", [])
    yield Variant("extra axis", a[..., None])
    if a.ndim >= 2:
        yield Variant("empty inner axis", a[..., :0])
    yield Variant("one more column", np.concatenate([a, a[..., :1]], axis=-1) if a.ndim else a)
    if a.ndim >= 1 and len(a) >= 2:
        rows = a.tolist()
        yield Variant("ragged", [rows[0], rows[1][:-1] if isinstance(rows[1], list) else [rows[1]]])
        yield Variant("huge frame count", np.broadcast_to(a[:1], (10**12, *a.shape[1:])))


def scalar_variants(good: Any) -> Iterator[Variant]:
    common = [Variant("None", None), Variant("object", object()), Variant("list", [good])]
    if isinstance(good, bool):
        yield from [Variant("int", 2), Variant("str", "yes"), *common]
    elif isinstance(good, int):
        yield from [Variant(repr(v), v) for v in (0, -1, 2**31, 2**63, 2**64, -(2**64), 10**30)]
        yield from [Variant("float", 1.5), Variant("nan", math.nan), Variant("str", "3"), *common]
    elif isinstance(good, float):
        yield from [Variant(repr(v), v) for v in (0.0, -1.0, -0.0, 5e-324, math.nan, math.inf,
                                                  -math.inf, 1e300, -1e300)]
        yield from [Variant("complex", 1j), Variant("str", "1.0"), *common]
        yield Variant("int", int(good), float(int(good)), True)
        yield Variant("np.float32", np.float32(good), float(np.float32(good)), True)
    elif isinstance(good, str):
        yield from [Variant(repr(v), v) for v in ("", "nonsense", "\x00", "ZYX" * 1000, "ΖΥΧ")]
        yield from [Variant("bytes", good.encode()), Variant("int", 1), *common]
    elif isinstance(good, bytes):
        yield from [Variant("empty", b""), Variant("garbage", bytes(range(256)) * 40),
                    Variant("bytearray", bytearray(good)), Variant("str", "abc"), *common]
    elif isinstance(good, list):
        yield from [Variant("empty", []), Variant("ints", [1, 2]), Variant("nested", [good]),
                    Variant("str", "abc"), Variant("None item", [None]),
                    Variant("huge", list(range(300))), Variant("negative", [-1]),
                    Variant("nul", ["dualeuler", "\x00"]), Variant("dict", {"a": 1})]


def path_variants(stack: ExitStack) -> Iterator[Variant]:
    folder = Path(stack.enter_context(tempfile.TemporaryDirectory()))
    (folder / "empty.c3d").write_bytes(b"")
    (folder / "garbage.trc").write_bytes(bytes(range(256)) * 8)
    (folder / "half.c3d").write_bytes((MARKERS / "tiny.c3d").read_bytes()[:700])
    (folder / "half.bin").write_bytes(CAPTURE.read_bytes()[:500])
    for label, value in [("missing", folder / "missing.c3d"), ("directory", folder),
                         ("dev null", "/dev/null"), ("empty file", folder / "empty.c3d"),
                         ("garbage", folder / "garbage.trc"), ("cut c3d", folder / "half.c3d"),
                         ("cut capture", folder / "half.bin"), ("empty", ""),
                         ("nul", "a\x00b"), ("bad utf-8", b"/tmp/\xff\xfe.c3d"),
                         ("int", 3), ("None", None), ("long", "x" * 5000)]:
        yield Variant(label, value)


# ---- judging one call ---------------------------------------------------------------------


def outputs(result: object) -> list[np.ndarray]:
    """The values a result holds, as arrays (tuples, dicts and the result classes' fields)."""
    if result is None or isinstance(result, (bool, str)):
        return []
    if isinstance(result, (int, float, np.ndarray, np.generic)):
        return [np.asarray(result)]
    if isinstance(result, dict):
        return [a for v in result.values() for a in outputs(v)]
    if isinstance(result, (tuple, list)):
        return [a for v in result for a in outputs(v)]
    if isinstance(result, dualeuler.Dual):
        return [np.array([result.real, result.dual])]
    found = []
    for name in dir(result):
        if name.startswith("_"):
            continue
        value = getattr(result, name)
        if not callable(value) and isinstance(value, (np.ndarray, float, int, tuple, dict)):
            found += outputs(value)
    return found


def has_nan(values: Any) -> bool:
    try:
        return any(a.dtype.kind in "fc" and bool(np.isnan(a).any()) for a in outputs(values))
    except TypeError:
        return False


def same(a: object, b: object) -> bool:
    xs, ys = outputs(a), outputs(b)
    return len(xs) == len(ys) and all(
        x.shape == y.shape and (x.dtype.kind == y.dtype.kind or x.dtype.kind in "fiu")
        and bool(np.array_equal(x, y, equal_nan=x.dtype.kind in "fc")) for x, y in zip(xs, ys)
    )


def attempt(spec: Spec, args: Args) -> tuple[object, BaseException | None]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return spec.call(args), None
        except BaseException as e:  # noqa: BLE001 - judged by the caller
            if isinstance(e, (KeyboardInterrupt, SystemExit)):
                raise
            return None, e


def flagged(result: object) -> bool:
    """Whether the result marks frames without a result (``valid`` False): their NaN is said."""
    valid = getattr(result, "valid", None)
    return isinstance(valid, np.ndarray) and not bool(valid.all())


def judge(spec: Spec, arg: str, variant: Variant, args: Args, reference: Args,
          nan_in_good: bool) -> str | None:
    """None when the call did what the catalogue demands, else what went wrong (a NaN in the
    result is silent unless the input or the good call's result had one, or it is flagged)."""
    result, error = attempt(spec, args)
    if variant.equivalent:
        want, want_error = attempt(spec, reference)
        if want_error is not None:
            if error is None or type(error) is not type(want_error):
                return f"expected {type(want_error).__name__} as with the contiguous array, got {error!r}"
            return None
        if error is not None:
            return f"raised {error!r} where the contiguous array gives an answer"
        return None if same(result, want) else "answer differs from the contiguous array's"
    if error is None:
        if has_nan(result) and not (nan_in_good or flagged(result)
                                    or has_nan(list(args.values()))):
            return "silent NaN in the result"
        return None
    # pyo3 names the argument of a failed conversion in a note (PEP 678), shown with the error
    message = " ".join([str(error), *getattr(error, "__notes__", [])])
    if isinstance(error, MemoryError) and "nable to allocate" in message:
        return None  # numpy refused the copy of a 10**12-frame view: nothing to name
    allowed = ALLOWED_EXCEPTIONS + (IO_EXCEPTIONS if arg in spec.paths or "fob" in spec.name else ())
    if spec.name.endswith(("__getitem__", ".segment")):
        allowed += (KeyError, IndexError)  # a missing label, an index out of range
    if spec.name.startswith("Dual."):
        allowed += (ZeroDivisionError,)  # Python's for a division by zero
    if type(error).__name__ == "PanicException" or not isinstance(error, allowed):
        return f"{type(error).__name__}: {message}"
    if "internal error" in message:
        return f"internal error: {message}"
    words = (arg, *spec.aliases.get(arg, ()))
    if isinstance(variant.value, (str, int, float, Path)):
        # the value itself, as Python or Rust quote it (a NUL is "\0" in Rust)
        text = str(variant.value)[:50]
        words += (text, text.replace("\x00", "\\0"))
    if not any(w in message for w in words):
        return f"{type(error).__name__} does not name {arg}: {message!r}"
    return None


def cases(spec: Spec, stack: ExitStack) -> Iterator[tuple[str, str, Variant, Args, Args]]:
    good = spec.good(stack)
    for target in spec.arrays:
        name, item = target if isinstance(target, tuple) else (target, None)
        base = good[name] if item is None else good[name][item]
        for v in array_variants(base):
            args, reference = dict(good), dict(good)
            if item is None:
                args[name], reference[name] = v.value, v.same_as
            else:
                args[name] = tuple(v.value if i == item else x for i, x in enumerate(good[name]))
                reference[name] = tuple(v.same_as if i == item else x
                                        for i, x in enumerate(good[name]))
            label = f"{name}{'' if item is None else f'[{item}]'} {v.label}"
            if label not in spec.skip:
                yield label, name, v, args, reference
    for name, value in good.items():
        if name in spec.fixed or name in spec.arrays or any(
            isinstance(t, tuple) and t[0] == name for t in spec.arrays
        ):
            continue
        variants = path_variants(stack) if name in spec.paths else scalar_variants(value)
        for v in variants:
            if (v.value is None and name in spec.optional) or f"{name} {v.label}" in spec.skip:
                continue
            yield f"{name} {v.label}", name, v, {**good, name: v.value}, {**good, name: v.same_as}


def run_spec(name: str) -> int:
    """The child: runs one spec's cases, one JSON line per case (started, then judged)."""
    spec = next(s for s in SPECS if s.name == name)
    with ExitStack() as stack:
        result, error = attempt(spec, spec.good(stack))
        if error is not None:
            print(json.dumps({"case": "good arguments", "problem": repr(error)}), flush=True)
            return 0
        for label, arg, variant, args, reference in cases(spec, stack):
            print(json.dumps({"start": label}), flush=True)
            try:
                problem = judge(spec, arg, variant, args, reference, has_nan(result))
            except Exception:  # noqa: BLE001 - the judge itself failed: report it
                problem = traceback.format_exc(limit=3)
            print(json.dumps({"case": label, "problem": problem, "known": label in spec.known}),
                  flush=True)
    return 0


@pytest.mark.parametrize("spec", [s.name for s in SPECS])
def test_bad_input(spec: str) -> None:
    try:
        child = subprocess.run(
            [sys.executable, __file__, spec], capture_output=True, text=True, timeout=300,
            check=False,
        )
        stdout, code, stderr = child.stdout, child.returncode, child.stderr
    except subprocess.TimeoutExpired as e:
        stdout = e.stdout.decode() if isinstance(e.stdout, bytes) else e.stdout or ""
        code, stderr = None, "timed out (a hang)"
    lines = [json.loads(line) for line in stdout.splitlines() if line.startswith("{")]
    problems = [f"{line['case']}: {line['problem']}" for line in lines
                if line.get("problem") and not line.get("known")]
    known = [f"{line['case']}: {line['problem']}" for line in lines if line.get("known")]
    fixed = [line["case"] for line in lines if line.get("known") and not line.get("problem")]
    problems += [f"{case}: passes now, take it off the known list" for case in fixed]
    judged = {line["case"] for line in lines if "case" in line}
    unfinished = [line["start"] for line in lines if "start" in line and line["start"] not in judged]
    if code != 0 or unfinished:
        problems.append(f"the child died (exit {code}) in {unfinished}: {stderr[-2000:]}")
    assert len(judged) > 5 or problems, f"only {len(judged)} cases ran"
    assert not problems, "\n".join(problems)
    if known:
        pytest.xfail("known: " + "; ".join(known))


if __name__ == "__main__":
    sys.exit(run_spec(sys.argv[1]))
