"""specc.lang.slugs: Slugs' two input formats, read into the `.gr1` AST and printed back as `.gr1`.

    slugsin.py          `.slugsin`, Slugs' prefix format (the bits of every integer kept
                        as Booleans); the shared section reader, names and emitter
    structuredslugs.py  `.structuredslugs` (infix, integers), on the same section reader
    to_gr1.py           an imported spec printed as readable `.gr1` (`specc convert --to gr1`)
    recover.py          integers recovered from `.slugsin` bit families, for to_gr1.py

The readers follow Slugs' own compiler (VerifiableRobotics/slugs, `tools/StructuredSlugsParser/
compiler.py`) and its examples; docs/formats.md says what each construct becomes.  The
format dispatch (`parse_as`, `format_for`) is `specc.lang.formats`.
"""
from .slugsin import parse_slugsin, read_slugsin
from .structuredslugs import parse_structuredslugs, read_structuredslugs

# to_gr1.py (printing as `.gr1`) is imported where it is used: reading a spec does not need it
__all__ = ["parse_slugsin", "read_slugsin", "parse_structuredslugs", "read_structuredslugs"]
