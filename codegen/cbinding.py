"""A generated C controller behind the Python controller API, through ctypes.

`specc synth --emit c` writes a header and a source file (`c.py`,
docs/codegen.md); a user links them into firmware.  To run the same controller
from Python (the runtime's executor, trace tests, benchmarks) this module
compiles them into a shared object with the system's C compiler and wraps the
two entry points:

    lib = compile_shared(generated, workdir)          # gcc -std=c99 -O2 -shared -fPIC
    ctl = CController(lib, prefix="ctrl", schema=generated_schema)
    ctl.reset(inputs); ctl.step(inputs)               # dicts in spec names and values

The inputs are checked as every form checks them (`synth.contract.check_inputs`)
before a byte reaches the C: a missing or unknown name or a value of the wrong
type is an `InputError`, a value outside its range an `AssumptionViolation`
(ctypes would store 258 in an `int8_t` as 2, and take `"false"` as a true
Boolean).  Status codes become the exceptions of the interpreted controller
(`CTRL_ERR_ASSUMPTION` -> `AssumptionViolation`, `CTRL_ERR_NOT_RESET` ->
`NotResetError`), so every form is interchangeable.  No state lives in Python
but the `ctrl_state_t` buffer.
"""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
from typing import Mapping

from specc.lang.errors import SpeccUsageError
from specc.synth.contract import (AssumptionViolation, ControllerError, NotResetError,
                                  check_inputs)

from .c import c_fields

__all__ = ["compile_shared", "CController", "CFLAGS", "find_compiler"]

CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-O2"]
_CTYPES = {"bool": ctypes.c_bool, "uint8_t": ctypes.c_uint8, "int8_t": ctypes.c_int8,
           "int16_t": ctypes.c_int16, "int32_t": ctypes.c_int32}  # an enumeration: int


def find_compiler() -> str | None:
    """The C compiler to use: `$CC`, else gcc, else cc (None if there is none)."""
    for name in (os.environ.get("CC"), "gcc", "cc"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def compile_shared(files: Mapping[str, str], workdir: str | os.PathLike, *,
                   base: str = "controller") -> str:
    """Write `files` ({".h": text, ".c": text}) as `base.h`/`base.c` in `workdir` and
    compile them into `base.so`; return its path.

    The header must have been generated with `base=` equal to `base` (the source
    includes it by that name)."""
    cc = find_compiler()
    if cc is None:
        raise SpeccUsageError("no C compiler found (set CC, or install gcc) to run a C controller")
    os.makedirs(workdir, exist_ok=True)
    h, c, so = (os.path.join(workdir, base + s) for s in (".h", ".c", ".so"))
    with open(h, "w", encoding="utf-8") as f:
        f.write(files[".h"])
    with open(c, "w", encoding="utf-8") as f:
        f.write(files[".c"])
    r = subprocess.run([cc, *CFLAGS, "-shared", "-fPIC", c, "-o", so],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise ControllerError(f"the C compiler failed on the generated controller:\n{r.stderr}")
    return so


def _struct(fields) -> type:
    layout = [(f.field, _CTYPES.get(f.ctype, ctypes.c_int)) for f in fields] or \
        [("unused", ctypes.c_char)]
    return type("S", (ctypes.Structure,), {"_fields_": layout})


class CController:
    """The controller API over a compiled C controller (see the module docstring)."""

    def __init__(self, lib: str | os.PathLike[str] | ctypes.CDLL, prefix: str, schema: dict):
        self.lib = lib if isinstance(lib, ctypes.CDLL) else ctypes.CDLL(os.fspath(lib))
        self.schema = schema
        self.prefix = prefix
        self.ins, self.outs = c_fields(schema, prefix)
        self.In, self.Out = _struct(self.ins), _struct(self.outs)
        self._reset = getattr(self.lib, f"{prefix}_reset")
        self._step = getattr(self.lib, f"{prefix}_step")
        for fn in (self._reset, self._step):
            fn.restype = ctypes.c_int
            fn.argtypes = [ctypes.c_void_p] * 3
        # larger than any ctrl_state_t (explicit: 8 bytes; symbolic: one byte per
        # state bit plus one); zeroed means "not reset"
        self.state_buf = ctypes.create_string_buffer(4096)

    def raw(self, fn, inputs: Mapping) -> tuple[int, dict | None]:
        """Call `fn` (reset or step) on `inputs` as they are: (status, outputs or None).

        Nothing is checked here: each value is stored as its field's C type stores it
        (an enumeration name that is not declared becomes an index out of range), which
        is how the tests reach the C's own checks.  `reset` and `step` check first."""
        x = self.In()
        for f in self.ins:
            v = inputs[f.name]
            if f.kind == "enum":  # a name not declared: an index out of range
                vals = f.entry["values"]
                v = vals.index(v) if v in vals else len(vals)
            setattr(x, f.field, v)
        y = self.Out()
        rc = fn(self.state_buf, ctypes.byref(x), ctypes.byref(y))
        if rc != 0:
            return rc, None
        out = {}
        for f in self.outs:
            v = getattr(y, f.field)
            out[f.name] = f.entry["values"][v] if f.kind == "enum" else v
        return rc, out

    def _call(self, fn, inputs: Mapping) -> dict:
        rc, out = self.raw(fn, check_inputs(self.schema["inputs"], inputs))
        if rc == 1:
            raise AssumptionViolation("C: CTRL_ERR_ASSUMPTION", dict(inputs))
        if rc == 2:
            raise NotResetError("C: CTRL_ERR_NOT_RESET")
        if rc != 0 or out is None:  # (status 0 comes with the outputs)
            raise ControllerError(f"C: status {rc}")
        return out

    def reset(self, inputs: Mapping) -> dict:
        return self._call(self._reset, inputs)

    def step(self, inputs: Mapping) -> dict:
        return self._call(self._step, inputs)
