"""The symbol table: declared variables, their types and their bit encodings.

This is the single source of variable encodings (the habit of omega's
`symbolic/fol.py`): an integer `lo..hi` takes `(hi - lo).bit_length()` bits
holding `value - lo` in binary (least significant bit first), an enumeration
of k names takes `(k - 1).bit_length()` bits holding the index of the name, a
Boolean one bit.  Codes that encode no value (e.g. 3 for a `0..2` variable) are
excluded by domain constraints added to the initial and safety conditions of
the variable's owner.  Bit `i` of `x` is the BDD variable `x@i`, its next value
`x@i'`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from specc.lang.errors import Location

__all__ = ["Variable", "bit_name", "next_name"]


def bit_name(var: str, i: int) -> str:
    return f"{var}@{i}"


def next_name(bit: str) -> str:
    return bit + "'"


@dataclass(frozen=True)
class Variable:
    """One scalar variable (array elements are flattened: `O[1]`)."""

    name: str
    owner: str  # "env" or "sys"
    kind: str  # "bool", "int" or "enum"
    lo: int = 0
    hi: int = 1
    values: tuple[str, ...] = ()
    loc: Location = field(default=Location(), compare=False)
    monitor: bool = False  # introduced by the compiler for an LTL pattern

    @property
    def nbits(self) -> int:
        if self.kind == "bool":
            return 1
        return (self.hi - self.lo).bit_length()

    @cached_property
    def bits(self) -> list[str]:
        return [bit_name(self.name, i) for i in range(self.nbits)]

    @cached_property
    def next_bits(self) -> list[str]:
        return [next_name(b) for b in self.bits]

    @property
    def size(self) -> int:
        """The number of values."""
        return 2 if self.kind == "bool" else self.hi - self.lo + 1

    def domain(self) -> list:
        """The values in spec terms: bools, ints, or enum names."""
        if self.kind == "bool":
            return [False, True]
        if self.kind == "enum":
            return list(self.values)
        return list(range(self.lo, self.hi + 1))

    def encode(self, value) -> dict[str, bool]:
        """Bit assignment (current-state bit names) for a spec value."""
        if self.kind == "bool":
            return {self.bits[0]: bool(value)}
        code = self.values.index(value) if self.kind == "enum" else int(value) - self.lo
        return {b: bool((code >> i) & 1) for i, b in enumerate(self.bits)}

    def decode(self, bits: dict[str, bool], *, primed: bool = False):
        """Spec value from a bit assignment; None for a code outside the domain."""
        names = self.next_bits if primed else self.bits
        if self.kind == "bool":
            return bool(bits[names[0]])
        code = sum(1 << i for i, b in enumerate(names) if bits.get(b, False))
        if self.kind == "enum":
            return self.values[code] if code < len(self.values) else None
        v = self.lo + code
        return v if v <= self.hi else None

    def type_text(self) -> str:
        if self.kind == "bool":
            return "bool"
        if self.kind == "enum":
            return "{" + ", ".join(self.values) + "}"
        return f"{self.lo}..{self.hi}"
