"""Drive LIGGGHTS with the liggghts-hybrid styles from Python, through ctypes.

Debian's python3-lammps cannot drive libliggghts, so this module talks to our own
libliggghts_hybrid.so: its C entry points open an instance and register the plugin's styles, and the
library.h functions of libliggghts (lammps_command, lammps_extract_*) do the rest.

    from liggghts_hybrid import Liggghts
    with Liggghts(["-log", "none", "-screen", "/dev/null"]) as lmp:
        lmp.file("in.silo")
        print(lmp.natoms, lmp.variable("t"))

Works under `mpirun -np N /usr/bin/python3 script.py`: every rank runs the same script.
"""
from __future__ import annotations

import atexit
import ctypes
import os
from pathlib import Path
from typing import Iterable, Optional

__all__ = ["Liggghts", "load_library", "version", "styles", "rank", "nprocs"]

_LIB_NAME = "libliggghts_hybrid.so"
_lib: Optional[ctypes.CDLL] = None
_open_instances: "list[Liggghts]" = []


def _candidate_paths() -> "list[Path]":
    env = os.environ.get("LIGGGHTS_HYBRID_LIBRARY")
    if env:
        return [Path(env)]
    repo = Path(__file__).resolve().parents[2]
    return [repo / "build" / "lib" / _LIB_NAME]


def load_library() -> ctypes.CDLL:
    """Load libliggghts_hybrid.so once (LIGGGHTS_HYBRID_LIBRARY, else <repo>/build/lib)."""
    global _lib
    if _lib is not None:
        return _lib
    tried = _candidate_paths()
    for path in tried:
        if path.exists():
            # RTLD_GLOBAL: Open MPI loads its components with dlopen and needs libmpi's symbols global.
            lib = ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
            break
    else:
        raise OSError(f"{_LIB_NAME} not found (tried {', '.join(map(str, tried))}); build the project "
                      "(tools/build) or set LIGGGHTS_HYBRID_LIBRARY")
    lib.liggghts_hybrid_open.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_char_p)]
    lib.liggghts_hybrid_open.restype = ctypes.c_void_p
    lib.liggghts_hybrid_close.argtypes = [ctypes.c_void_p]
    lib.liggghts_hybrid_finalize.argtypes = []
    lib.liggghts_hybrid_version.restype = ctypes.c_char_p
    lib.liggghts_hybrid_styles.restype = ctypes.c_char_p
    lib.liggghts_hybrid_register.argtypes = [ctypes.c_void_p]
    lib.liggghts_hybrid_register.restype = ctypes.c_int
    lib.liggghts_hybrid_rank.restype = ctypes.c_int
    lib.liggghts_hybrid_nprocs.restype = ctypes.c_int
    # libliggghts's library.h, reached through our library's link dependency.
    lib.lammps_command.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    lib.lammps_command.restype = ctypes.c_char_p
    lib.lammps_file.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    lib.lammps_get_natoms.argtypes = [ctypes.c_void_p]
    lib.lammps_get_natoms.restype = ctypes.c_int
    lib.lammps_extract_global.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    lib.lammps_extract_global.restype = ctypes.c_void_p
    lib.lammps_extract_compute.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int]
    lib.lammps_extract_compute.restype = ctypes.c_void_p
    lib.lammps_extract_fix.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int,
                                       ctypes.c_int, ctypes.c_int]
    lib.lammps_extract_fix.restype = ctypes.c_void_p
    lib.lammps_extract_variable.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p]
    lib.lammps_extract_variable.restype = ctypes.c_void_p
    lib.lammps_free.argtypes = [ctypes.c_void_p]
    atexit.register(_shutdown)
    _lib = lib
    return lib


def _shutdown() -> None:
    for inst in list(_open_instances):
        inst.close()
    if _lib is not None:
        _lib.liggghts_hybrid_finalize()


def version() -> str:
    return load_library().liggghts_hybrid_version().decode()


def styles() -> str:
    """Registered style names, as printed at start-up."""
    return load_library().liggghts_hybrid_styles().decode()


def rank() -> int:
    return load_library().liggghts_hybrid_rank()


def nprocs() -> int:
    return load_library().liggghts_hybrid_nprocs()


class Liggghts:
    """One LIGGGHTS instance on MPI_COMM_WORLD with the plugin's styles registered."""

    def __init__(self, args: Iterable[str] = ("-log", "none", "-screen", "/dev/null")):
        lib = load_library()
        argv = [b"liggghts-hybrid"] + [a.encode() for a in args]
        c_argv = (ctypes.c_char_p * len(argv))(*argv)
        self._lib = lib
        self._ptr = lib.liggghts_hybrid_open(len(argv), c_argv)
        _open_instances.append(self)

    def __enter__(self) -> "Liggghts":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._ptr:
            self._lib.liggghts_hybrid_close(self._ptr)
            self._ptr = None
            _open_instances.remove(self)

    def command(self, line: str) -> None:
        """Run one input-script line. A LIGGGHTS error ends the process, as in the executable."""
        self._lib.lammps_command(self._ptr, line.encode())

    def commands(self, lines: Iterable[str]) -> None:
        for line in lines:
            self.command(line)

    def file(self, path: str) -> None:
        self._lib.lammps_file(self._ptr, str(path).encode())

    @property
    def natoms(self) -> int:
        return self._lib.lammps_get_natoms(self._ptr)

    @property
    def step(self) -> int:
        # LIGGGHTS 3.8's extract_global("ntimestep") points at a bigint (int64).
        ptr = self._lib.lammps_extract_global(self._ptr, b"ntimestep")
        return ctypes.cast(ptr, ctypes.POINTER(ctypes.c_int64)).contents.value

    def compute_scalar(self, compute_id: str) -> float:
        """Global scalar of a compute (computed on demand, like thermo output)."""
        ptr = self._lib.lammps_extract_compute(self._ptr, compute_id.encode(), 0, 0)
        if not ptr:
            raise KeyError(f"compute {compute_id} has no global scalar")
        return ctypes.cast(ptr, ctypes.POINTER(ctypes.c_double)).contents.value

    def fix_scalar(self, fix_id: str) -> float:
        return self._fix_value(fix_id, 0, 0)

    def fix_vector(self, fix_id: str, index: int) -> float:
        """Element `index` (0-based) of a fix's global vector."""
        return self._fix_value(fix_id, 1, index)

    def _fix_value(self, fix_id: str, kind: int, index: int) -> float:
        ptr = self._lib.lammps_extract_fix(self._ptr, fix_id.encode(), 0, kind, index, 0)
        if not ptr:
            raise KeyError(f"fix {fix_id} has no such global value")
        value = ctypes.cast(ptr, ctypes.POINTER(ctypes.c_double)).contents.value
        self._lib.lammps_free(ptr)  # library.cpp mallocs global fix values
        return value

    def variable(self, name: str) -> float:
        """Value of an equal-style variable."""
        ptr = self._lib.lammps_extract_variable(self._ptr, name.encode(), None)
        if not ptr:
            raise KeyError(f"variable {name} is not an equal-style variable")
        value = ctypes.cast(ptr, ctypes.POINTER(ctypes.c_double)).contents.value
        self._lib.lammps_free(ptr)
        return value
