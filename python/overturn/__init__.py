"""overturn: free rotation of a body with slowly moving parts, against the Bao–Neishtadt theory.

Every command of the ``overturn`` command line is a function of the same name (dashes as
underscores: ``predict``, ``capture``, ``overturn_times``, ``export_mjcf``, …) taking a
:class:`Body` (or the path of a body file) and the command's flags as keyword arguments of
the same names, with the same defaults and checks::

    import overturn
    body = overturn.load("bodies/rotor_case1.toml")
    p = overturn.predict(body)
    p.tau_star, p.case, p.p_into_d2
    c = overturn.capture(body, samples=4096, engine="batch", seed=3)
    c.tables["capture"]["frac_d2"]

A function returns a :class:`Result`, whose ``tables`` map each table's name (its file name
less ``<body>_`` and ``.csv``) to a :class:`Table` of numpy columns. Nothing is written unless
``out=`` names a folder; then exactly the command line's files are written there. The run
goes with the interpreter's lock released; Ctrl-C stops it; ``progress=True`` shows a bar.
Errors raise :class:`Error` (:class:`BodyError`, :class:`SettingsError`,
:class:`EngineError`) with the command line's message, naming keywords instead of flags.
See docs/python.md.
"""

from __future__ import annotations

import inspect
import os
import shutil
import sys
import tempfile
import weakref
from collections.abc import Mapping
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import BodyError, EngineError, Error, SettingsError

__version__ = _native.__version__

__all__ = [
    "Body",
    "BodyError",
    "EngineError",
    "Error",
    "Prediction",
    "Result",
    "SettingsError",
    "Table",
    "commands",
    "load",
]

PathLike = Union[str, "os.PathLike[str]"]


def _refuse(message: str) -> SettingsError:
    """A keyword refused before the command runs (kind `python.keyword`)."""
    e = SettingsError(message)
    e.kind = "python.keyword"
    return e


class Table(Mapping):
    """A table of a run: a mapping from each column name (the CSV's) to a numpy array
    (float64, int64, bool, or str for text columns). ``len(table)`` is its number of rows;
    ``columns`` its column names in order; ``provenance`` its sidecar's fields. The columns
    are made when first asked for (a run's tables cost nothing until then)."""

    def __init__(self, name: str, data: bytes, provenance: Dict[str, Any],
                 path: Optional[str] = None) -> None:
        self.name = name
        self.provenance = provenance
        self.path = path
        self._bytes: Optional[bytes] = data
        self._columns: Optional[List[str]] = None
        self._data: Optional[Dict[str, np.ndarray]] = None
        self._rows: Optional[int] = None

    def _load(self) -> Dict[str, np.ndarray]:
        if self._data is None:
            columns, data = _native.parse_table(self.path or self.name, self._bytes or b"")
            for c, v in data.items():
                if isinstance(v, list):
                    data[c] = np.array(v, dtype=str)
            self._columns, self._data, self._bytes = columns, data, None
            first = next(iter(data.values()), None)
            self._rows = 0 if first is None else len(first)
        return self._data

    @property
    def columns(self) -> List[str]:
        """The column names, in the CSV's order."""
        if self._columns is None:
            self._load()
        return list(self._columns or [])

    def __getitem__(self, column: str) -> np.ndarray:
        data = self._load()
        try:
            return data[column]
        except KeyError:
            raise KeyError(f"table {self.name!r} has no column {column!r}; its columns: "
                           f"{', '.join(self.columns)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        if self._rows is None:
            self._load()
        return self._rows or 0

    def __contains__(self, column: object) -> bool:
        return column in self._load()

    def row(self, i: int) -> Dict[str, Any]:
        """Row ``i`` as a dict of Python values."""
        data = self._load()
        return {c: data[c][i].item() if hasattr(data[c][i], "item") else data[c][i]
                for c in self.columns}

    def to_pandas(self):
        """The table as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Table.to_pandas() needs pandas: pip install pandas") from e
        data = self._load()
        return pd.DataFrame({c: data[c] for c in self.columns}, columns=self.columns)

    def __repr__(self) -> str:
        rows = f"{len(self)} row" + ("" if len(self) == 1 else "s")
        return f"<Table {self.name!r}: {rows} × {len(self.columns)} columns>"


class Result:
    """What a command made: ``tables`` (name → :class:`Table`), ``documents`` (the other
    files it made, by their path in the output folder: an MJCF model, a README, a figure, as
    bytes), ``text`` (what the command line prints), ``notes`` (what it says on stderr),
    ``files`` (the files written with ``out=``, else empty) and ``command_line`` (the
    equivalent command line)."""

    def __init__(self, tables: Dict[str, Table], text: str, notes: List[str],
                 files: List[str], command_line: List[str],
                 documents: Optional[Dict[str, bytes]] = None) -> None:
        self.tables = tables
        self.documents = documents or {}
        self.text = text
        self.notes = notes
        self.files = files
        self.command_line = command_line

    def __getitem__(self, name: str) -> Table:
        try:
            return self.tables[name]
        except KeyError:
            raise KeyError(f"no table {name!r}; the tables: {', '.join(self.tables)}") from None

    def __str__(self) -> str:
        return self.text

    def __repr__(self) -> str:
        names = ", ".join(self.tables) or "no tables"
        return f"<{type(self).__name__} of `{' '.join(self.command_line)}`: {names}>"


class Prediction(Result):
    """The result of :func:`predict`, with the prediction's numbers as attributes (from its
    ``predict`` table): ``tau_star``, ``theta_star``, ``rho_star``, ``case`` ('I' or 'II'),
    ``k``, ``p_into_d2``, ``p_into_d3`` (None where the start does not cross)."""

    def _get(self, column: str):
        t = self.tables.get("predict")
        if t is None or len(t) == 0 or column not in t:
            return None
        v = t[column][0]
        if isinstance(v, (float, np.floating)) and np.isnan(v):
            return None
        return v.item() if hasattr(v, "item") else v

    tau_star = property(lambda self: self._get("tau_star"), doc="Overturn time τ*.")
    theta_star = property(lambda self: self._get("theta_star"), doc="Θ* at τ*.")
    rho_star = property(lambda self: self._get("rho_star"), doc="ρ* at τ*.")
    case = property(lambda self: self._get("case"), doc="Case 'I' or 'II'.")
    k = property(lambda self: self._get("k"), doc="Case II's k (0 in Case I).")
    p_into_d2 = property(lambda self: self._get("p_into_d2"), doc="P₁,₂.")
    p_into_d3 = property(lambda self: self._get("p_into_d3"), doc="P₁,₃.")


class Body:
    """A body file read and checked: ``name``, ``eps`` (ε), ``g_norm`` (|G|), ``horizon``
    (K), ``l0`` and ``L0`` (the initial point in Andoyer–Deprit variables), ``g0`` (G₀ in
    principal axes) and ``path``. Give it to any command in place of a path."""

    def __init__(self, path: PathLike, _keep: Any = None) -> None:
        self.path = os.fspath(path)
        info = _native.body_info(self.path)
        self.name: str = info["name"]
        self.eps: float = info["eps"]
        self.g_norm: float = info["g_norm"]
        self.horizon: float = info["horizon"]
        self.l0: float = info["l0"]
        self.L0: float = info["L0"]
        self.g0: Tuple[float, float, float] = tuple(info["g0"])
        self.fnv1a64: str = info["fnv1a64"]
        self.skipped: List[str] = list(info["skipped"])
        self._keep = _keep

    @property
    def initial(self) -> Tuple[float, float]:
        """The initial point (l, L)."""
        return (self.l0, self.L0)

    @classmethod
    def from_toml(cls, text: str, base_dir: PathLike = ".", name: str = "body") -> "Body":
        """A body from the text of a body file (written in a cell, say). The model file and
        inertia table it names are found from ``base_dir``; ``name`` is its file's stem
        (the body's name unless the text gives one). The text lives in a private temporary
        file for as long as the Body does."""
        folder = tempfile.mkdtemp(prefix="overturn-body-")
        path = os.path.join(folder, f"{name}.toml")
        try:
            _native.write_body(text, os.fspath(base_dir), path)
            body = cls(path)
        except Error as e:
            shutil.rmtree(folder, ignore_errors=True)
            shown = type(e)(str(e).replace(path, f"<Body.from_toml text {name}.toml>"))
            shown.kind = getattr(e, "kind", "body")
            raise shown from None
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        # The folder goes with the Body.
        body._keep = weakref.finalize(body, shutil.rmtree, folder, True)
        return body

    def __repr__(self) -> str:
        return (f"<Body {self.name!r}: ε = {self.eps:g}, |G| = {self.g_norm:g}, "
                f"K = {self.horizon:g}, (l, L) = ({self.l0:.6g}, {self.L0:.6g})>")


def load(path: PathLike) -> Body:
    """The body file ``path`` read and checked (raises :class:`BodyError`)."""
    return Body(path)


# ---- the commands -------------------------------------------------------------------------

_SPECS: List[Dict[str, Any]] = _native.commands()
for _spec in _SPECS:
    for _arg in _spec["args"]:
        # The keyword is the flag's name (dashes as underscores), the positional its id.
        _arg["key"] = _arg["id"] if _arg["positional"] else _arg["flag"].replace("-", "_")
_PROGRAM = "overturn"


def commands() -> List[str]:
    """The names of the command functions."""
    return [s["name"] for s in _SPECS]


def _value_text(arg: Dict[str, Any], value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, Body):
        return value.path
    return str(value)


def _words(spec: Dict[str, Any], bound: Dict[str, Any], out: Optional[str]) -> List[str]:
    """The command line of a call: positionals, then one `--flag=value` per keyword given."""
    argv = [_PROGRAM, *spec["words"]]
    name = spec["name"]
    flags: List[str] = []
    for arg in spec["args"]:
        key = arg["key"]
        if key not in bound:
            continue
        value = bound[key]
        if arg["positional"]:
            many = arg["many"]
            values = list(value) if many and isinstance(value, (list, tuple)) else [value]
            for v in values:
                if not isinstance(v, (str, os.PathLike, Body)):
                    what = "a Body or a path" if key == "body" else "a path"
                    raise _refuse(f"{name}(): {key} takes {what}, not {v!r}")
            argv.extend(_value_text(arg, v) for v in values)
            continue
        if value is None:
            continue
        flag = "--" + arg["flag"]
        if arg["switch"]:
            if not isinstance(value, (bool, np.bool_)):
                raise _refuse(f"{name}(): {key} takes True or False, not {value!r}")
            if value:
                flags.append(flag)
            continue
        if isinstance(value, (list, tuple, np.ndarray)) and not isinstance(value, str):
            items = [_value_text(arg, v) for v in value]
            if arg["delimiter"]:
                flags.append(f"{flag}={arg['delimiter'].join(items)}")
            else:
                flags.extend(f"{flag}={v}" for v in items)
        else:
            flags.append(f"{flag}={_value_text(arg, value)}")
    if out is not None:
        flags.append(f"--out={out}")
    return argv + flags


def _folder(name: str, out: Any) -> Optional[str]:
    if out is None:
        return None
    if not isinstance(out, (str, os.PathLike)):
        raise _refuse(f"{name}(): out takes a folder's path, not {out!r}")
    return os.fspath(out)


def _has_out(spec: Dict[str, Any]) -> bool:
    return any(a["id"] == "out" for a in spec["args"])


def _snapshot(folder: str) -> Dict[str, Tuple[int, int]]:
    seen = {}
    for root, _dirs, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            try:
                st = os.stat(p)
            except OSError:
                continue
            seen[p] = (st.st_mtime_ns, st.st_size)
    return seen


def _table_name(folder: str, path: str, provenance: Dict[str, Any]) -> str:
    rel = os.path.relpath(path, folder)
    stem = rel[:-4] if rel.endswith(".csv") else rel
    head, base = os.path.split(stem)
    bodies = provenance.get("body") or []
    if len(bodies) == 1:
        prefix = bodies[0].get("name", "") + "_"
        if base.startswith(prefix) and len(base) > len(prefix):
            base = base[len(prefix):]
    return os.path.join(head, base) if head else base


def _tables(folder: str, paths: Sequence[str], body: Any = None) -> Dict[str, Table]:
    tables: Dict[str, Table] = {}
    for path in sorted(paths):
        if not path.endswith(".csv"):
            continue
        sidecar = path + ".provenance.toml"
        prov = _native.read_sidecar(sidecar) if os.path.exists(sidecar) else {}
        named = prov
        if not prov.get("body") and body is not None:
            # A table without a sidecar (a shard): the body's name from the body itself.
            try:
                body_name = body.name if isinstance(body, Body) else _native.body_info(
                    os.fspath(body))["name"]
                named = {"body": [{"name": body_name}]}
            except Error:
                pass
        with open(path, "rb") as f:
            data = f.read()
        name = _table_name(folder, path, named)
        if name in tables:
            name = os.path.relpath(path, folder)[:-4]
        tables[name] = Table(name, data, prov, path)
    return tables


# What a run writes beside its tables that is its own bookkeeping, not a result.
_BOOKKEEPING = (".csv", ".provenance.toml", ".partial", ".digests", ".run", ".lock")


def _documents(folder: str, paths: Sequence[str]) -> Dict[str, bytes]:
    """The files a run made beside its tables and their sidecars, by their path in `folder`."""
    docs = {}
    for path in sorted(paths):
        if path.endswith(_BOOKKEEPING) or ".tmp" in os.path.basename(path):
            continue
        with open(path, "rb") as f:
            docs[os.path.relpath(path, folder)] = f.read()
    return docs


class _PlainLine:
    """A progress line on stderr, for where tqdm is not installed."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.last = -1
        self.done = 0

    def __call__(self, done: int, total: int) -> None:
        if total == 0:
            return
        pct = int(100 * done / total)
        if done < self.done and self.last >= 0:
            # A sweep's next point: a line of its own.
            sys.stderr.write("\n")
        self.done = done
        if pct != self.last:
            self.last = pct
            sys.stderr.write(f"\r{self.label}: {done}/{total} {pct:3d}%")
            sys.stderr.flush()

    def close(self) -> None:
        if self.last >= 0:
            sys.stderr.write("\n")


class _Tqdm:
    """A tqdm bar fed (done, total); a new bar when the total changes (a sweep's next point)."""

    def __init__(self, label: str, tqdm: Any) -> None:
        self.label, self.tqdm, self.bar, self.total = label, tqdm, None, None

    def __call__(self, done: int, total: int) -> None:
        if total == 0:
            return
        if self.bar is None or total != self.total or done < self.bar.n:
            if self.bar is not None:
                # The point before ended (a new one starts): its bar full, not at its last look.
                self.bar.update(self.bar.total - self.bar.n)
                self.bar.close()
            self.bar = self.tqdm(total=total or None, desc=self.label)
            self.total = total
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _progress(progress: Any, label: str):
    if progress is None or progress is False:
        return None
    if progress is True:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            return _PlainLine(label)
        return _Tqdm(label, tqdm)
    if callable(progress):
        def told(done: int, total: int) -> None:
            # Not before the run knows its total (an engine announcing its steps).
            if total > 0:
                progress(done, total)
        return told
    raise _refuse(f"progress takes True, False or a callable (done, total), not {progress!r}")


def _call(spec: Dict[str, Any], bound: Dict[str, Any], out: Optional[PathLike],
          progress: Any) -> Result:
    name = spec["name"]
    keep_out = out is not None
    folder = _folder(name, out)
    temp = None
    if not keep_out and _has_out(spec):
        temp = tempfile.mkdtemp(prefix=f"overturn-{name}-")
        folder = temp
    try:
        argv = _words(spec, bound, folder if _has_out(spec) else None)
        before = _snapshot(folder) if folder and keep_out else {}
        bar = _progress(progress, name)
        try:
            done = _native.run(argv, bar)
        except Error as e:
            if temp is not None and temp in str(e):
                # The private folder is gone when this returns: the message does not name it.
                shown_e = type(e)(str(e).replace(temp, "<the run's private folder: give out= "
                                  "to keep its files>"))
                shown_e.kind = getattr(e, "kind", "python")
                raise shown_e from None
            raise
        finally:
            if bar is not None and hasattr(bar, "close"):
                bar.close()
        if folder is None:
            tables: Dict[str, Table] = {}
            files: List[str] = []
            documents: Dict[str, bytes] = {}
        else:
            after = _snapshot(folder)
            written = [p for p, s in after.items() if before.get(p) != s]
            tables = _tables(folder, written, bound.get("body"))
            files = sorted(written) if keep_out else []
            documents = _documents(folder, written)
        if temp is not None:
            for t in tables.values():
                t.path = None
        text = done["text"]
        if temp is not None:
            # The private folder is gone when this returns: no line names it.
            text = "".join(l for l in text.splitlines(True) if temp not in l)
        shown = argv if keep_out or temp is None else [w for w in argv if not w.startswith("--out=")]
        cls = Prediction if name == "predict" else Result
        return cls(tables, text, list(done["notes"]), files, shown, documents)
    finally:
        if temp is not None:
            shutil.rmtree(temp, ignore_errors=True)


def _keywords(text: str) -> str:
    """`text` with the command line's flags (`--full-dt`) written as keywords (`full_dt=`)."""
    import re
    known = {a["flag"] for s in _SPECS for a in s["args"] if a["flag"]}
    return re.sub(r"--([a-z0-9][a-z0-9-]*)",
                  lambda m: m[1].replace("-", "_") + "=" if m[1] in known else m[0], text)


def _doc(spec: Dict[str, Any]) -> str:
    lines = [_keywords(spec.get("long_about") or spec.get("about") or ""), ""]
    lines.append("Keyword arguments (the command line's flags, dashes as underscores):")
    for a in spec["args"]:
        help_text = _keywords(" ".join((a.get("help") or "").split()))
        default = (f" (default {a['default']})"
                   if a.get("default") is not None and not a["switch"] else "")
        values = f" [{', '.join(a['values'])}]" if a.get("values") and not a["switch"] else ""
        lines.append(f"    {a['key']}: {help_text}{values}{default}")
    lines.append("    progress: True (a bar), False, or a callable receiving (done, total).")
    lines.append("Returns a Result (tables, text, notes, files).")
    return "\n".join(lines)


def _make(spec: Dict[str, Any]) -> Callable[..., Result]:
    params = []
    for a in spec["args"]:
        kind = (inspect.Parameter.POSITIONAL_OR_KEYWORD if a["positional"]
                else inspect.Parameter.KEYWORD_ONLY)
        default = inspect.Parameter.empty if (a["positional"] and a["required"]) else None
        if a["switch"]:
            default = False
        params.append(inspect.Parameter(a["key"], kind, default=default))
    params.append(inspect.Parameter("progress", inspect.Parameter.KEYWORD_ONLY, default=False))
    signature = inspect.Signature(params)
    name = spec["name"]
    keys = [p.name for p in params]

    def command(*args: Any, **kwargs: Any) -> Result:
        unknown = [k for k in kwargs if k not in keys]
        if unknown:
            raise _refuse(f"{name}(): no keyword {unknown[0]!r}; its keywords: "
                                f"{', '.join(k for k in keys)}")
        try:
            bound = signature.bind(*args, **kwargs)
        except TypeError as e:
            raise _refuse(f"{name}(): {e}") from None
        given = dict(bound.arguments)
        progress = given.pop("progress", False)
        out = given.pop("out", None)
        return _call(spec, given, out, progress)

    command.__name__ = command.__qualname__ = name
    command.__doc__ = _doc(spec)
    command.__signature__ = signature  # type: ignore[attr-defined]
    command.__module__ = __name__
    return command


for _spec in _SPECS:
    globals()[_spec["name"]] = _make(_spec)
    __all__.append(_spec["name"])
del _spec
