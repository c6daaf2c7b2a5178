"""specc.lang.spectra: Spectra (SpectraSynthesizer) specs read into the `.gr1` AST.

    parser.py     the tokenizer and the recursive-descent parser of Spectra's grammar
                  into a module tree (declarations in file order)
    translate.py  the module tree, with its imports, to a `.gr1` `Spec`: patterns,
                  monitors, predicates and past-time operators become variables,
                  defines and properties of the `.gr1` AST

docs/formats.md says what each construct becomes and which are not supported.  The
format dispatch (`parse_as`, `format_for`) is `specc.lang.formats`.
"""
from .translate import parse_spectra

__all__ = ["parse_spectra"]
