"""The error every world reader raises and the limits they all enforce (a leaf: it imports no
other module of the package, so the YAML parser, the PEDSIM scenario reader and importer and the
loader in front of them can all share it without importing each other).

The limits bound what the rest of the benchmark can handle, so a file that loads also builds an
env: files of at most `MAX_FILE_BYTES`, numbers of magnitude at most `MAX_MAGNITUDE` (larger ones
overflow the geometry's squared distances into inf/NaN) and extents of at most
`MAX_EXTENT_SIDE` a side (the env rasterises the world at 0.05 m).
"""

from __future__ import annotations

import reprlib
from typing import Any

MAX_FILE_BYTES = 4 << 20  # built-in worlds are ~4 KB; PyYAML's pure-Python parser is ~1 MB/s
MAX_MAGNITUDE = 1e4  # m (and rad, weights): squared distances stay far from float overflow
MAX_EXTENT_SIDE = 200.0  # m; the env's 0.05 m grids of a 200 m world are ~16 M cells

# Bad values are quoted in errors, but never in full: a list of a million points, or a YAML
# alias bomb (a few lines that expand to a billion references), would make the message itself
# the crash.
SHORT = reprlib.Repr()  # keyword arguments only from Python 3.12
SHORT.maxlevel, SHORT.maxlist, SHORT.maxdict = 3, 6, 6
SHORT.maxstring = SHORT.maxother = 80


class WorldFileError(ValueError):
    """A world file (or an imported scenario) is malformed; the message says where and why."""

    def __init__(self, source: str, path: str, problem: str, value: Any = None) -> None:
        shown = "" if value is None else f" (got {SHORT.repr(value)})"
        where = f"{source}: {path}: " if path else f"{source}: "
        super().__init__(f"{where}{problem}{shown}")
        self.source, self.field, self.problem, self.value = source, path, problem, value
