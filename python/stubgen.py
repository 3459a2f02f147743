"""Writes python/overturn/__init__.pyi, the typed stubs of the module, from the commands as the
command line defines them (`python python/stubgen.py`, with the module installed).
tests/python/test_module.py checks that the committed stubs are what this writes."""

import os
import sys

HEAD = '''"""Typed stubs of overturn (written by python/stubgen.py from the command line's commands)."""

import os
from collections.abc import Mapping
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

__version__: str

PathLike = Union[str, os.PathLike[str]]
Progress = Union[bool, Callable[[int, int], Any]]

class Error(Exception):
    kind: str

class BodyError(Error): ...
class SettingsError(Error): ...
class EngineError(Error): ...

class Table(Mapping[str, np.ndarray]):
    name: str
    columns: List[str]
    provenance: Dict[str, Any]
    path: Optional[str]
    def __getitem__(self, column: str) -> np.ndarray: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...
    def row(self, i: int) -> Dict[str, Any]: ...
    def to_pandas(self) -> Any: ...

class Result:
    tables: Dict[str, Table]
    documents: Dict[str, bytes]
    text: str
    notes: List[str]
    files: List[str]
    command_line: List[str]
    def __getitem__(self, name: str) -> Table: ...

class Prediction(Result):
    @property
    def tau_star(self) -> Optional[float]: ...
    @property
    def theta_star(self) -> Optional[float]: ...
    @property
    def rho_star(self) -> Optional[float]: ...
    @property
    def case(self) -> Optional[str]: ...
    @property
    def k(self) -> Optional[int]: ...
    @property
    def p_into_d2(self) -> Optional[float]: ...
    @property
    def p_into_d3(self) -> Optional[float]: ...

class Body:
    path: str
    name: str
    eps: float
    g_norm: float
    horizon: float
    l0: float
    L0: float
    g0: Tuple[float, float, float]
    fnv1a64: str
    skipped: List[str]
    @property
    def initial(self) -> Tuple[float, float]: ...
    @classmethod
    def from_toml(cls, text: str, base_dir: PathLike = ".", name: str = "body") -> Body: ...

def load(path: PathLike) -> Body: ...
def commands() -> List[str]: ...
'''


def kind(arg):
    if arg["switch"]:
        return "bool"
    if arg["positional"]:
        base = "Union[Body, PathLike]" if arg["id"] == "body" else "PathLike"
        return f"Sequence[{base}]" if arg["many"] else base
    if arg["values"]:
        base = "str"
    elif arg["id"] in PATHS:
        base = "PathLike"
    else:
        base = "Union[float, int, str]"
    many = arg["many"] or arg["delimiter"]
    return f"Union[{base}, Sequence[{base}]]" if many else base


# The keywords that name files or folders.
PATHS = ("out", "results", "bodies", "body_file", "file", "shards")


def stubs(specs):
    lines = [HEAD]
    for spec in specs:
        params = []
        pos = [a for a in spec["args"] if a["positional"]]
        kw = [a for a in spec["args"] if not a["positional"]]
        for a in pos:
            default = "" if a["required"] else " = ..."
            params.append(f"{a['id']}: {kind(a)}{default}")  # a positional: its id
        params.append("*")
        for a in kw:
            t = kind(a)
            key = a["flag"].replace("-", "_")  # a keyword: its flag's name
            params.append(f"{key}: {t if a['switch'] else f'Optional[{t}]'} = ...")
        params.append("progress: Progress = ...")
        ret = "Prediction" if spec["name"] == "predict" else "Result"
        lines.append(f"def {spec['name']}({', '.join(params)}) -> {ret}: ...\n")
    return "".join(lines)


if __name__ == "__main__":
    # The installed module, not the sources beside this script (they have no _native).
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path = [p for p in sys.path if os.path.abspath(p or ".") != here]
    from overturn import _native

    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "overturn", "__init__.pyi")
    text = stubs(_native.commands())
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    sys.stdout.write(f"wrote {path}\n")
