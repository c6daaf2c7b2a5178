"""Where the tests find their corpora: `tests/corpus/`, copied into the repository.

Every spec and reference file a test reads is in the repository (`corpus/README.md`
says where each comes from and under which licence), so a fresh clone runs every
test; nothing is read from outside the checkout.
"""
import pathlib

CORPUS = pathlib.Path(__file__).resolve().parent / "corpus"
SLUGS = CORPUS / "slugs"
GR1EXPERIMENTS = CORPUS / "gr1experiments"
SEA = CORPUS / "sea"
SPECTRA = CORPUS / "spectra"
