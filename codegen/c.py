"""The `c` back end: a C99 header and source file.

No heap allocation, no globals except `const` tables, an explicit state struct
passed by pointer, typed input and output structs, and

    ctrl_status_t ctrl_reset(ctrl_state_t *state, const ctrl_inputs_t *in, ctrl_outputs_t *out);
    ctrl_status_t ctrl_step(ctrl_state_t *state, const ctrl_inputs_t *in, ctrl_outputs_t *out);

returning `CTRL_OK`, `CTRL_ERR_ASSUMPTION` (inputs outside the assumptions;
state and outputs untouched), `CTRL_ERR_NOT_RESET` or `CTRL_ERR_NULL`.  The
`ctrl` prefix is a parameter.  Field names are the spec names made C
identifiers (`O[2]` -> `O_2`); Boolean inputs are `uint8_t` (0 false, any other
value true: the caller fills them), Boolean outputs `bool`, integers the smallest of
`int8_t`/`int16_t`/`int32_t` that holds their range, enumerations a C enum
`ctrl_<name>_t` with constants `CTRL_<name>_<value>`.  Clean under
`gcc -std=c99 -Wall -Wextra -Werror -pedantic` (checked by tests/test_codegen.py),
whatever the names hold: comments, string literals and the header name are quoted
by `_comment`, `_cstr` and `_include_name`, names longer than a C99 string literal
may be are char arrays, and derived names are kept apart from the API's
(tests/test_codegen_escaping.py).
"""
from __future__ import annotations

import re

from specc.lang.errors import SpeccUsageError
from specc.lang.quoting import printable

from .model import ExplicitTables, Meta, SymbolicProgram

__all__ = ["c_explicit", "c_symbolic", "c_fields", "CField"]

_KEYWORDS = frozenset("""auto break case char const continue default do double else enum extern
float for goto if inline int long register restrict return short signed sizeof static struct
switch typedef union unsigned void volatile while _Bool _Complex _Imaginary bool true false
NULL main""".split())

_INT_TYPES = (("int8_t", -2 ** 7, 2 ** 7 - 1), ("int16_t", -2 ** 15, 2 ** 15 - 1),
              ("int32_t", -2 ** 31, 2 ** 31 - 1))


def _ident(name: str) -> str:
    s = re.sub(r"[^0-9A-Za-z_]", "_", name)
    s = re.sub(r"_+", "_", s).strip("_") or "v"
    if s[0].isdigit():
        s = "v" + s
    if s in _KEYWORDS:
        s += "_v"
    return s


def _unsigned(bits: int) -> str:
    for t, w in (("uint8_t", 8), ("uint16_t", 16), ("uint32_t", 32), ("uint64_t", 64)):
        if bits <= w:
            return t
    raise ValueError(bits)  # pragma: no cover


# C99 5.2.4.1: the longest string literal (after concatenation) every compiler takes;
# `-pedantic` warns beyond it.  Longer strings become char arrays (`_Ctx.string`).
MAX_LITERAL = 4095


def _bytes(s: str) -> bytes:
    # a surrogate stands for an undecodable byte of a file name: write that byte back
    return s.encode("utf-8", "surrogateescape")


def _cstr(s: str) -> str:
    """`s` as a C string literal: printable ASCII as itself but for `"`, `\\` and `?`
    (escaped: `??=` would be a trigraph), every other byte in octal (`\\303\\251`: an
    octal escape takes at most three digits, where `\\x` would swallow a following
    hex digit)."""
    out = []
    for b in _bytes(s):
        ch = chr(b)
        if ch in '"\\?':
            out.append("\\" + ch)
        elif 32 <= b < 127:
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def _cchar(b: int) -> str:
    """One byte as a C character constant."""
    ch = chr(b)
    if 32 <= b < 127 and ch not in "'\\?":
        return f"'{ch}'"
    return f"'\\{b:03o}'"


def _comment(text: str) -> str:
    """`text` for the inside of a `/* ... */` comment: one line (`printable`), with no
    `*/` to end it, no `/*` to nest (`-Wcomment`) and no `??` to begin a trigraph (`??/`
    at the end of a line splices it)."""
    s = printable(text).replace("*/", "* /").replace("/*", "/ *")
    return re.sub(r"\?(?=\?)", "? ", s)


def _include_name(base: str) -> str:
    """`base` checked for `#include "base.h"`: a header name has no escapes (C99 6.4.7),
    so a name that a quote, a backslash, a newline or a comment would break is refused."""
    bad = any(ch in "\"\\'" or not ch.isprintable() for ch in base)
    if bad or "??" in base or "/*" in base or "//" in base or not base:
        raise SpeccUsageError(f"the C files cannot be named {printable(base)!r}: the source "
                              "includes the header by that name, and a header name may not "
                              "hold quotes, backslashes, control characters, `??`, `/*` or "
                              "`//`; choose another -o")
    return base


class CField:
    """One spec variable in the C structs."""

    def __init__(self, entry: dict, field: str, ctype: str, consts: tuple[str, ...]):
        self.entry = entry
        self.name = entry["name"]
        self.kind = entry["type"]
        self.field = field
        self.ctype = ctype
        self.consts = consts  # enumeration constants, in code order
        self.lo = entry.get("lo", 0)
        self.hi = entry.get("hi", 1) if self.kind != "enum" else len(entry["values"]) - 1
        self.nbits = (self.hi - self.lo).bit_length() if self.kind != "bool" else 1

    def literal(self, value) -> str:
        if self.kind == "bool":
            return "true" if value else "false"
        if self.kind == "enum":
            return self.consts[self.entry["values"].index(value)]
        return str(int(value))


# what the C API declares itself (docs/codegen.md), without the prefix: a variable's
# enumeration constants, macros and types are renamed around these
_API_CONSTANTS = ("OK", "ERR_ASSUMPTION", "ERR_NOT_RESET", "ERR_NULL", "KIND_BOOL", "KIND_INT",
                  "KIND_ENUM", "NUM_INPUTS", "NUM_OUTPUTS", "NUM_STATES", "NUM_TRANSITIONS",
                  "NUM_BP_NODES", "STATE_BITS", "SPEC_SHA256", "SPECC_VERSION", "FORM")
_API_NAMES = ("status_t", "kind_t", "var_info_t", "state_t", "inputs_t", "outputs_t", "reset",
              "step", "input_info", "output_info")
_STATE_FIELDS = ("unused", "ready", "node", "bits")


def c_fields(schema: dict, prefix: str = "ctrl") -> tuple[list[CField], list[CField]]:
    """The C fields of the inputs and the outputs (unique names across both).

    Every name derived from a spec name is distinct from the others and from the
    API's own (`CTRL_ERR_ASSUMPTION`, `ctrl_status_t`, ...): a clash gets a `_2`.
    Names the generator keeps for itself end in `_` (`ctrl_out_`, the header guard
    `CTRL_CONTROLLER_H_`), which no derived name does."""
    P = prefix.upper()
    taken: set[str] = set()

    def unique(s: str, kind: str) -> str:
        base, k = s, 2
        while s in taken or s.lower() in _STATE_FIELDS or \
                (kind == "enum" and f"{s}_t" in _API_NAMES):
            s = f"{base}_{k}"
            k += 1
        taken.add(s)
        return s

    names = [(part, e, unique(_ident(e["name"]), e["type"]))
             for part in ("inputs", "outputs") for e in schema[part]]
    # the constants of enumerations are chosen last, around every other name
    consts_taken = {f"{P}_{c}" for c in _API_CONSTANTS} | {f"{prefix}_{n}" for n in _API_NAMES}
    for _part, e, f in names:
        consts_taken |= {f"{prefix}_{f}_t"} if e["type"] == "enum" else \
            {f"{P}_{f}_MIN", f"{P}_{f}_MAX"} if e["type"] == "int" else set()

    def const(s: str) -> str:
        base, k = s, 2
        while s in consts_taken:
            s = f"{base}_{k}"
            k += 1
        consts_taken.add(s)
        return s

    out: dict[str, list[CField]] = {"inputs": [], "outputs": []}
    for part, e, f in names:
        if e["type"] == "bool":
            # an input is a byte the caller fills: any value but 0 is true (a `bool` the
            # caller set to 2 is undefined behaviour to read); outputs the C writes
            out[part].append(CField(e, f, "uint8_t" if part == "inputs" else "bool", ()))
        elif e["type"] == "enum":
            cs = tuple(const(f"{P}_{f}_{_ident(v)}") for v in e["values"])
            out[part].append(CField(e, f, f"{prefix}_{f}_t", cs))
        else:
            for t, lo, hi in _INT_TYPES:
                if lo <= e["lo"] and e["hi"] <= hi:
                    break
            else:
                raise SpeccUsageError(f"variable {e['name']!r}: the C back end supports "
                                      f"integer ranges within int32_t, not "
                                      f"{e['lo']}..{e['hi']}")
            out[part].append(CField(e, f, t, ()))
    return out["inputs"], out["outputs"]


def _rows(items: list[str], indent: str = "    ", width: int = 99) -> str:
    lines, line = [], indent[:-1]
    for it in items:
        piece = f" {it},"
        if len(line) + len(piece) > width and line.strip():
            lines.append(line)
            line = indent[:-1]
        line += piece
    lines.append(line)
    return "\n".join(lines)


def _array(ctype: str, name: str, items: list[str]) -> str:
    if not items:
        raise ValueError(f"empty C array {name}")  # callers emit only used, nonempty arrays
    return f"static const {ctype} {name}[{len(items)}] = {{\n{_rows(items)}\n}};\n"


def _stamp(m: Meta, what: str) -> str:
    body = "\n".join(" * " + _comment(line) for line in m.lines())
    return (f"/* {what} for {_comment(m.spec)}, generated by specc; do not edit.\n *\n"
            f"{body}\n */\n")


class _Ctx:
    def __init__(self, schema: dict, meta: Meta, prefix: str, base: str):
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", prefix):
            raise SpeccUsageError(f"C prefix {prefix!r} is not an identifier")
        self.p = prefix
        self.P = prefix.upper()
        self.meta = meta
        self.base = _include_name(base)
        self.pool: list[str] = []  # char arrays of the strings too long for a literal
        self.schema = schema
        self.ins, self.outs = c_fields(schema, prefix)

    # ---- the header -----------------------------------------------------------
    def header(self, state_struct: str, extra_macros: list[str]) -> str:
        p, P = self.p, self.P
        guard = f"{P}_{_ident(self.base).upper()}_H_"  # ends in `_`: no derived name does
        o = [_stamp(self.meta, "C header"), f"#ifndef {guard}", f"#define {guard}", "",
             "#include <stdbool.h>", "#include <stdint.h>", "",
             "#ifdef __cplusplus", 'extern "C" {', "#endif", "",
             f'#define {P}_SPEC_SHA256 "{self.meta.sha256}"',
             f"#define {P}_SPECC_VERSION {_cstr(self.meta.version)}",
             f'#define {P}_FORM "{self.meta.form}"',
             f"#define {P}_NUM_INPUTS {len(self.ins)}",
             f"#define {P}_NUM_OUTPUTS {len(self.outs)}"] + extra_macros + [""]
        o.append("/* the status of ctrl_reset / ctrl_step */".replace("ctrl", p))
        o += ["typedef enum {",
              f"    {P}_OK = 0,             /* done: *out holds the outputs */",
              f"    {P}_ERR_ASSUMPTION = 1, /* inputs outside the environment's assumptions "
              "(or a value outside its range); nothing changed */",
              f"    {P}_ERR_NOT_RESET = 2,  /* step on a state that was never reset */",
              f"    {P}_ERR_NULL = 3        /* a NULL argument */",
              f"}} {p}_status_t;", ""]
        for f in self.ins + self.outs:
            if f.kind == "enum":
                o.append(f"/* {_comment(f.name)} */")
                o.append("typedef enum {")
                o += [f"    {c} = {i}{',' if i + 1 < len(f.consts) else ''}"
                      for i, c in enumerate(f.consts)]
                o.append(f"}} {f.ctype};")
            elif f.kind == "int":
                o.append(f"#define {P}_{f.field}_MIN {f.lo}  /* {_comment(f.name)} */")
                o.append(f"#define {P}_{f.field}_MAX {f.hi}")
        o.append("")
        for what, fields in (("inputs", self.ins), ("outputs", self.outs)):
            o.append(f"/* the {what} (one step's values) */")
            o.append("typedef struct {")
            if not fields:
                o.append(f"    char unused; /* the spec has no {what} */")
            for f in fields:
                o.append(f"    {f.ctype} {f.field}; /* "
                         f"{_comment(f.name + ': ' + self._type_text(f))} */")
            o.append(f"}} {p}_{what}_t;")
            o.append("")
        o.append(state_struct)
        o += ["", "/* the variable schema as data */",
              f"typedef enum {{ {P}_KIND_BOOL = 0, {P}_KIND_INT = 1, {P}_KIND_ENUM = 2 }} "
              f"{p}_kind_t;",
              "typedef struct {",
              "    const char *name;           /* the spec name */",
              f"    {p}_kind_t kind;",
              "    int32_t lo, hi;             /* the range (enumerations: 0..count-1) */",
              "    const char *const *values;  /* enumeration names, else NULL */",
              f"}} {p}_var_info_t;",
              f"extern const {p}_var_info_t {p}_input_info[];   /* {P}_NUM_INPUTS entries */",
              f"extern const {p}_var_info_t {p}_output_info[];  /* {P}_NUM_OUTPUTS entries */",
              "",
              "/* Start in the initial state for *in; *out receives its outputs. */",
              f"{p}_status_t {p}_reset({p}_state_t *state, const {p}_inputs_t *in, "
              f"{p}_outputs_t *out);",
              "/* One step: the next inputs *in -> the next outputs *out. */",
              f"{p}_status_t {p}_step({p}_state_t *state, const {p}_inputs_t *in, "
              f"{p}_outputs_t *out);",
              "", "#ifdef __cplusplus", "}", "#endif", "", f"#endif /* {guard} */", ""]
        return "\n".join(o)

    @staticmethod
    def _type_text(f: CField) -> str:
        if f.kind == "bool":
            return "bool" if f.ctype == "bool" else "bool, 0 false and any other value true"
        if f.kind == "enum":
            return "{" + ", ".join(f.entry["values"]) + "}"
        return f"{f.lo}..{f.hi}"

    # ---- source pieces --------------------------------------------------------
    def string(self, s: str) -> str:
        """A C expression of the string `s`: a literal, or for one longer than
        `MAX_LITERAL` bytes the name of a char array added to `self.pool`."""
        data = _bytes(s)
        if len(data) <= MAX_LITERAL:
            return _cstr(s)
        name = f"{self.p}_string{len(self.pool)}_"
        chars = [_cchar(b) for b in data] + ["'\\0'"]
        self.pool.append(f"static const char {name}[{len(chars)}] = {{\n{_rows(chars)}\n}};")
        return name

    def source_head(self) -> str:
        p = self.p
        self.pool = []
        o = []
        for f in self.ins + self.outs:
            if f.kind == "enum":
                names = ", ".join(self.string(v) for v in f.entry["values"])
                o.append(f"static const char *const {p}_names_{f.field}_[] = {{{names}}};")
        for what, fields in (("input", self.ins), ("output", self.outs)):
            rows = []
            for f in fields:
                kind = {"bool": "BOOL", "int": "INT", "enum": "ENUM"}[f.kind]
                vals = f"{p}_names_{f.field}_" if f.kind == "enum" else "NULL"
                rows.append(f"    {{{self.string(f.name)}, {self.P}_KIND_{kind}, {f.lo}, {f.hi}, "
                            f"{vals}}}")
            if not rows:
                rows = [f"    {{NULL, {self.P}_KIND_BOOL, 0, 0, NULL}} /* none */"]
            o.append(f"const {p}_var_info_t {p}_{what}_info[] = {{")
            o.append(",\n".join(rows))
            o.append("};")
        o.append("")
        head = [_stamp(self.meta, "C source"), f'#include "{self.base}.h"', "",
                "#include <stddef.h>", ""]
        if self.pool:
            head += ["/* the names longer than a C99 string literal may be */", *self.pool, ""]
        return "\n".join(head + o) + "\n"

    def checks(self) -> list[str]:
        """Statements returning 1 when an input value is outside its declared range."""
        o = []
        for f in self.ins:
            conds = []
            if f.kind == "int":
                lo, hi = {t: (a, b) for t, a, b in _INT_TYPES}[f.ctype]
                if f.lo > lo:
                    conds.append(f"in->{f.field} < {f.lo}")
                if f.hi < hi:
                    conds.append(f"in->{f.field} > {f.hi}")
            elif f.kind == "enum":
                conds = [f"(int)in->{f.field} < 0", f"(int)in->{f.field} > {f.hi}"]
            if conds:
                o.append(f"    if ({' || '.join(conds)}) {{\n        return 1;\n    }}")
        return o

    def code_of(self, f: CField) -> str:
        """The expression of the field's code (value - lo, index or 0/1) as uint32_t."""
        if f.kind == "bool":  # a uint8_t: every value but 0 is true
            return f"(in->{f.field} != 0 ? 1u : 0u)"
        if f.kind == "enum":
            return f"(uint32_t)in->{f.field}"
        return f"(uint32_t)((int64_t)in->{f.field} - (int64_t)({f.lo}))"

    def decode(self, f: CField, code: str) -> str:
        if f.kind == "bool":
            return f"{code} != 0u"
        if f.kind == "enum":
            return f"({f.ctype}){code}"
        return f"({f.ctype})((int64_t){code} + (int64_t)({f.lo}))"


def c_explicit(t: ExplicitTables, m: Meta, *, prefix: str = "ctrl",
               base: str = "controller") -> tuple[str, str]:
    """(header, source) of the explicit form: per-state tables, binary search by input code."""
    if t.in_bits > 64:
        raise SpeccUsageError(f"the explicit C form packs the inputs into 64 bits; this spec "
                              f"has {t.in_bits} input bits: use --form symbolic")
    x = _Ctx(t.schema, m, prefix, base)
    p, P = x.p, x.P
    n = t.n_nodes
    node_t = _unsigned(max(n - 1, 1).bit_length())
    key_t = _unsigned(max(t.in_bits, 1))
    state = "\n".join([
        "/* the controller's state: pass the same struct to every call; ctrl_reset sets it",
        " * (a zeroed struct is \"not reset\") */",
        "typedef struct {",
        "    uint32_t node;  /* the state of the Mealy machine */",
        "    uint8_t ready;  /* set by a successful ctrl_reset */",
        f"}} {p}_state_t;"]).replace("ctrl_reset", f"{p}_reset")
    header = x.header(state, [f"#define {P}_NUM_STATES {n}",
                              f"#define {P}_NUM_TRANSITIONS {t.n_trans}"])
    o = [x.source_head()]
    if n == 0:  # no initial state at all (the environment's initial condition is false)
        o.append(_EMPTY.format(p=p, P=P))
        return header, "\n".join(o)
    o.append("/* per state: the outputs */")
    if x.outs:
        rows = ["{" + ", ".join(f.literal(v) for f, v in zip(x.outs, r)) + "}" for r in t.node_out]
    else:
        rows = ["{0}"] * n
    o.append(f"static const {p}_outputs_t {p}_out_[{n}] = {{\n{_rows(rows)}\n}};\n")
    o.append(f"/* state n's moves: input codes {p}_key_[{p}_start_[n] .. {p}_start_[n + 1]) "
             f"(increasing) -> states {p}_next_[...] */")
    o.append(_array("uint32_t", f"{p}_start_", [str(v) for v in t.trans_start]))
    has_trans = t.n_trans > 0
    if has_trans:
        o.append(_array(key_t, f"{p}_key_", [str(v) for v in t.trans_key]))
        o.append(_array(node_t, f"{p}_next_", [str(v) for v in t.trans_next]))
    has_init = bool(t.init_key)
    if has_init:
        o.append("/* input code -> the initial state for those inputs */")
        o.append(_array(key_t, f"{p}_init_key_", [str(v) for v in t.init_key]))
        o.append(_array(node_t, f"{p}_init_node_", [str(v) for v in t.init_node]))
    # the input code
    o.append("/* 0 and the input code in *code, or 1 for a value outside its range */")
    o.append(f"static int {p}_encode_(const {p}_inputs_t *in, uint64_t *code)\n{{")
    o.append("    uint64_t c = 0u;")
    o += x.checks()
    for f, off in zip(x.ins, t.in_offsets):
        o.append(f"    c |= (uint64_t){x.code_of(f)} << {off};")
    if not x.ins:
        o.append("    (void)in;")
    o.append("    *code = c;\n    return 0;\n}\n")
    if has_trans or has_init:
        o.append("/* the index of code in keys[lo .. hi), or UINT32_MAX */")
        o.append(f"static uint32_t {p}_find_(const {key_t} *keys, uint32_t lo, uint32_t hi, "
                 f"uint64_t code)\n{{")
        o.append("    while (lo < hi) {\n        uint32_t mid = lo + (hi - lo) / 2u;\n"
                 "        uint64_t k = keys[mid];\n        if (k == code) {\n"
                 "            return mid;\n        }\n        if (k < code) {\n"
                 "            lo = mid + 1u;\n        } else {\n            hi = mid;\n"
                 "        }\n    }\n    return UINT32_MAX;\n}\n")
    # reset
    o.append(f"{p}_status_t {p}_reset({p}_state_t *state, const {p}_inputs_t *in, "
             f"{p}_outputs_t *out)\n{{")
    o.append("    uint64_t code;")
    if has_init:
        o.append("    uint32_t i;")
    o.append(f"    if (state == NULL || in == NULL || out == NULL) {{\n        return {P}_ERR_NULL;\n    }}")
    o.append(f"    if ({p}_encode_(in, &code) != 0) {{\n        return {P}_ERR_ASSUMPTION;\n    }}")
    if has_init:
        o.append(f"    i = {p}_find_({p}_init_key_, 0u, {len(t.init_key)}u, code);")
        o.append(f"    if (i == UINT32_MAX) {{\n        return {P}_ERR_ASSUMPTION;\n    }}")
        o.append(f"    state->node = {p}_init_node_[i];\n    state->ready = 1u;")
        o.append(f"    *out = {p}_out_[state->node];\n    return {P}_OK;\n}}\n")
    else:
        o.append(f"    (void)code;\n    return {P}_ERR_ASSUMPTION; /* no initial state */\n}}\n")
    # step
    o.append(f"{p}_status_t {p}_step({p}_state_t *state, const {p}_inputs_t *in, "
             f"{p}_outputs_t *out)\n{{")
    o.append("    uint64_t code;")
    if has_trans:
        o.append("    uint32_t i;")
    o.append(f"    if (state == NULL || in == NULL || out == NULL) {{\n        return {P}_ERR_NULL;\n    }}")
    o.append(f"    if (state->ready != 1u || state->node >= {n}u) {{\n        return {P}_ERR_NOT_RESET;\n    }}")
    o.append(f"    if ({p}_encode_(in, &code) != 0) {{\n        return {P}_ERR_ASSUMPTION;\n    }}")
    if has_trans:
        o.append(f"    i = {p}_find_({p}_key_, {p}_start_[state->node], "
                 f"{p}_start_[state->node + 1u], code);")
        o.append(f"    if (i == UINT32_MAX) {{\n        return {P}_ERR_ASSUMPTION;\n    }}")
        o.append(f"    state->node = {p}_next_[i];")
        o.append(f"    *out = {p}_out_[state->node];\n    return {P}_OK;\n}}\n")
    else:
        o.append(f"    (void)code;\n    (void){p}_start_;\n    (void){p}_out_;\n"
                 f"    return {P}_ERR_ASSUMPTION; /* no state has a move */\n}}\n")
    return header, "\n".join(o)


_EMPTY = """/* the machine has no state: no inputs have an initial state */
{p}_status_t {p}_reset({p}_state_t *state, const {p}_inputs_t *in, {p}_outputs_t *out)
{{
    if (state == NULL || in == NULL || out == NULL) {{
        return {P}_ERR_NULL;
    }}
    return {P}_ERR_ASSUMPTION;
}}

{p}_status_t {p}_step({p}_state_t *state, const {p}_inputs_t *in, {p}_outputs_t *out)
{{
    if (state == NULL || in == NULL || out == NULL) {{
        return {P}_ERR_NULL;
    }}
    return {P}_ERR_NOT_RESET;
}}
"""


def c_symbolic(prog: SymbolicProgram, m: Meta, *, prefix: str = "ctrl",
               base: str = "controller") -> tuple[str, str]:
    """(header, source) of the symbolic form: a branching program over the state bits."""
    x = _Ctx(prog.schema, m, prefix, base)
    p, P = x.p, x.P
    nc, nx = prog.n_cur, prog.n_in
    state = "\n".join([
        f"#define {P}_STATE_BITS {max(nc, 1)}",
        f"/* the controller's state: pass the same struct to every call; {p}_reset sets it",
        " * (a zeroed struct is \"not reset\") */",
        "typedef struct {",
        f"    uint8_t bits[{P}_STATE_BITS]; /* the current bits of every variable and the goal */",
        f"    uint8_t ready;                 /* set by a successful {p}_reset */",
        f"}} {p}_state_t;"])
    header = x.header(state, [f"#define {P}_NUM_BP_NODES {prog.n_nodes}"])
    nv = nc + nx
    var_t = _unsigned(max(nv - 1, 1).bit_length())
    edge_t = _unsigned(max(2 * prog.n_nodes - 1, 1).bit_length())
    pos_t = _unsigned(max(nv - 1, 1).bit_length())
    o = [x.source_head()]
    o.append(f"/* the branching program, {prog.n_nodes} nodes: an edge is 2 * node + negated; "
             f"node 0 is the\n * constant true; node n tests bit {p}_var_[n] of the evaluation "
             f"vector (the {nc} current\n * state bits, then the {nx} next input bits) and "
             f"follows {p}_lo_[n] (0) or {p}_hi_[n] (1) */")
    o.append(f"/* current bits: {_comment(_layout(prog))} */")
    o.append(_array(var_t, f"{p}_var_", [str(v) for v in prog.var]))
    o.append(_array(edge_t, f"{p}_lo_", [str(v) for v in prog.low]))
    o.append(_array(edge_t, f"{p}_hi_", [str(v) for v in prog.high]))
    in_bits = []  # (cur position, evaluation position of the next copy), schema order
    for f in x.ins:
        cpos, nb = prog.cur_layout[f.name]
        npos, _ = prog.in_layout[f.name]
        in_bits += [(cpos + i, nc + npos + i) for i in range(nb)]
    if in_bits:
        o.append("/* per input bit: its position among the current bits, and of its next copy */")
        o.append(_array(pos_t, f"{p}_in_cur_", [str(a) for a, _b in in_bits]))
        o.append(_array(pos_t, f"{p}_in_nxt_", [str(b) for _a, b in in_bits]))
    if prog.update:
        o.append("/* per output and memory bit: its position, the edge of its next value */")
        o.append(_array(pos_t, f"{p}_upd_pos_", [str(a) for a, _b in prog.update]))
        o.append(_array(edge_t, f"{p}_upd_edge_", [str(b) for _a, b in prog.update]))
    if prog.init_update:
        o.append(_array(pos_t, f"{p}_init_pos_", [str(a) for a, _b in prog.init_update]))
        o.append(_array(edge_t, f"{p}_init_edge_", [str(b) for _a, b in prog.init_update]))
    o.append(f"#define {P}_ALLOWED_ {prog.allowed}u /* the next inputs are allowed here */")
    o.append(f"#define {P}_INIT_ALLOWED_ {prog.init_allowed}u /* an initial state exists */\n")
    o.append(f"static int {p}_eval_(uint32_t e, const uint8_t *v)\n{{")
    o.append("    uint32_t n = e >> 1;\n    uint32_t neg = e & 1u;\n    while (n != 0u) {")
    o.append(f"        e = v[{p}_var_[n]] ? {p}_hi_[n] : {p}_lo_[n];")
    o.append("        neg ^= e & 1u;\n        n = e >> 1;\n    }\n    return neg == 0u;\n}\n")
    # inputs -> bits
    o.append("/* write the input bits at v[pos[k]]; 1 for a value outside its range */")
    o.append(f"static int {p}_load_(const {p}_inputs_t *in, uint8_t *v, const {pos_t} *pos)\n{{")
    if in_bits:
        o.append("    uint32_t c;")
    o += x.checks()
    k = 0
    for f in x.ins:
        nb = prog.cur_layout[f.name][1]
        if nb == 0:
            continue
        o.append(f"    c = {x.code_of(f)};")
        for i in range(nb):
            o.append(f"    v[pos[{k}]] = (uint8_t)((c >> {i}) & 1u);")
            k += 1
    if not in_bits:
        o.append("    (void)in;\n    (void)v;\n    (void)pos;")
    o.append("    return 0;\n}\n")
    # bits -> outputs
    o.append(f"static void {p}_outputs_(const uint8_t *b, {p}_outputs_t *out)\n{{")
    if any(prog.cur_layout[f.name][1] for f in x.outs):
        o.append("    uint32_t c;")
    for f in x.outs:
        pos, nb = prog.cur_layout[f.name]
        if nb == 0:
            o.append(f"    out->{f.field} = {x.decode(f, '0u')};")
            continue
        code = " | ".join(f"((uint32_t)b[{pos + i}] << {i})" for i in range(nb))
        o.append(f"    c = {code};")
        o.append(f"    out->{f.field} = {x.decode(f, 'c')};")
    if not x.outs:
        o.append("    (void)b;\n    out->unused = 0;")
    o.append("}\n")
    pos_arg = lambda which: f"{p}_in_{which}_" if in_bits else "NULL"  # noqa: E731
    # reset
    o.append(f"{p}_status_t {p}_reset({p}_state_t *state, const {p}_inputs_t *in, "
             f"{p}_outputs_t *out)\n{{")
    o.append(f"    uint8_t v[{max(nv, 1)}] = {{0}};\n    uint8_t nb[{max(nc, 1)}] = {{0}};")
    o.append("    uint32_t i;")
    o.append(f"    if (state == NULL || in == NULL || out == NULL) {{\n        return {P}_ERR_NULL;\n    }}")
    o.append(f"    if ({p}_load_(in, v, {pos_arg('cur')}) != 0 || !{p}_eval_({P}_INIT_ALLOWED_, v)) "
             f"{{\n        return {P}_ERR_ASSUMPTION;\n    }}")
    o.append(f"    for (i = 0u; i < {nc}u; ++i) {{\n        nb[i] = v[i];\n    }}" if nc else
             "    (void)i;")
    if prog.init_update:
        o.append(f"    for (i = 0u; i < {len(prog.init_update)}u; ++i) {{\n"
                 f"        nb[{p}_init_pos_[i]] = (uint8_t){p}_eval_({p}_init_edge_[i], v);\n    }}")
    o.append(f"    for (i = 0u; i < {max(nc, 1)}u; ++i) {{\n        state->bits[i] = nb[i];\n    }}")
    o.append(f"    state->ready = 1u;\n    {p}_outputs_(state->bits, out);\n    return {P}_OK;\n}}\n")
    # step
    o.append(f"{p}_status_t {p}_step({p}_state_t *state, const {p}_inputs_t *in, "
             f"{p}_outputs_t *out)\n{{")
    o.append(f"    uint8_t v[{max(nv, 1)}] = {{0}};\n    uint8_t nb[{max(nc, 1)}] = {{0}};")
    o.append("    uint32_t i;")
    o.append(f"    if (state == NULL || in == NULL || out == NULL) {{\n        return {P}_ERR_NULL;\n    }}")
    o.append(f"    if (state->ready != 1u) {{\n        return {P}_ERR_NOT_RESET;\n    }}")
    o.append(f"    for (i = 0u; i < {max(nc, 1)}u; ++i) {{\n        v[i] = state->bits[i];\n    }}")
    o.append(f"    if ({p}_load_(in, v, {pos_arg('nxt')}) != 0 || !{p}_eval_({P}_ALLOWED_, v)) "
             f"{{\n        return {P}_ERR_ASSUMPTION;\n    }}")
    o.append(f"    for (i = 0u; i < {max(nc, 1)}u; ++i) {{\n        nb[i] = v[i];\n    }}")
    if prog.update:
        o.append(f"    for (i = 0u; i < {len(prog.update)}u; ++i) {{\n"
                 f"        nb[{p}_upd_pos_[i]] = (uint8_t){p}_eval_({p}_upd_edge_[i], v);\n    }}")
    if in_bits:
        o.append(f"    for (i = 0u; i < {len(in_bits)}u; ++i) {{\n"
                 f"        nb[{p}_in_cur_[i]] = v[{p}_in_nxt_[i]];\n    }}")
    o.append(f"    for (i = 0u; i < {max(nc, 1)}u; ++i) {{\n        state->bits[i] = nb[i];\n    }}")
    o.append(f"    {p}_outputs_(state->bits, out);\n    return {P}_OK;\n}}\n")
    return header, "\n".join(o)


def _layout(prog: SymbolicProgram) -> str:
    return ", ".join(f"{name} {pos}" + (f"..{pos + nb - 1}" if nb > 1 else "")
                     for name, (pos, nb) in prog.cur_layout.items() if nb)
