"""specc.lang.spectra: Spectra (SpectraSynthesizer) specs read into the `.gr1` AST.

    parser.py     the tokenizer and the recursive-descent parser of Spectra's grammar
                  into a module tree (declarations in file order)
    translate.py  the module tree, with its imports, to a `.gr1` `Spec`: patterns,
                  monitors, predicates and past-time operators become variables,
                  defines and properties of the `.gr1` AST
    to_gr1.py     the translation with `.gr1` spellings, and the file's comments as its
                  notes (`specc convert X.spectra --to gr1`)

docs/formats.md says what each construct becomes and which are not supported.  The
format dispatch (`parse_as`, `format_for`) is `specc.lang.formats`.
"""
from .to_gr1 import comment_notes, gr1_spec
from .translate import parse_spectra

__all__ = ["parse_spectra", "comment_notes", "gr1_spec"]
