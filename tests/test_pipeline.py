"""One pipeline (`specc.synth.pipeline`, `specc.lang.formats.read_source`,
`specc.compiler.parse_defines`): a spec file is read, parsed, compiled, solved,
extracted and verified by the same code for the CLI, `SpecBundle` and
`specc.testing`, with the same errors."""
import pytest

from specc.cli import EXIT_INVALID, main
from specc.compiler import parse_defines
from specc.controllers import SpecBundle
from specc.lang import SpeccUsageError
from specc.lang.formats import read_source
from specc.synth import InitSemantics, pipeline
from specc import testing as spec_testing

SPEC = """
env x : bool
sys y : bool
guarantee always y' <-> x'
"""


@pytest.fixture
def not_utf8(tmp_path):
    path = tmp_path / "latin1.gr1"
    path.write_bytes(("-- caf\u00e9\n" + SPEC).encode("latin-1"))
    return str(path)


def test_spec_bundle_reports_a_non_utf8_file_as_the_cli_does(not_utf8, capsys):
    assert main(["check", not_utf8]) == EXIT_INVALID
    err = capsys.readouterr().err
    with pytest.raises(SpeccUsageError) as info:
        SpecBundle.from_file(not_utf8)
    e = info.value
    assert e.message.startswith(f"cannot read {not_utf8}: not UTF-8 text (")
    assert err == e.render() + "\n"
    with pytest.raises(SpeccUsageError) as again:
        spec_testing.load(not_utf8)
    assert again.value.message == e.message


def test_a_missing_file_is_the_same_error_everywhere(tmp_path, capsys):
    missing = str(tmp_path / "missing.gr1")
    assert main(["check", missing]) == EXIT_INVALID
    err = capsys.readouterr().err
    for read in (SpecBundle.from_file, spec_testing.load, pipeline.load, read_source):
        with pytest.raises(SpeccUsageError) as info:
            read(missing)
        assert err == info.value.render() + "\n"
        assert info.value.message.startswith(f"cannot read {missing}: ")


def test_read_source_picks_the_format_by_extension(tmp_path):
    path = tmp_path / "s.slugsin"
    path.write_text("[INPUT]\nx\n", encoding="utf-8")
    assert read_source(path) == ("[INPUT]\nx\n", str(path), "slugsin")
    assert read_source(str(path), "gr1")[2] == "gr1"


def test_pipeline_steps_and_their_timings(tmp_path):
    path = tmp_path / "copy.gr1"
    path.write_text(SPEC, encoding="utf-8")
    p = pipeline.load(path, init="slugs")
    assert (p.text, p.name, p.fmt, p.init) == (SPEC, str(path), "gr1", InitSemantics.FORALL_EXISTS)
    assert p.solve().realizable and p.solution.init_semantics is InitSemantics.FORALL_EXISTS
    p.extract(seed=1)
    assert p.verify().passed
    assert list(p.timings) == ["parse", "compile", "fixpoint", "extract", "verify"]
    assert p.strategy.seed == 1 and p.verification is not None


def test_the_reading_is_parsed_before_the_file_is_read(tmp_path):
    with pytest.raises(SpeccUsageError, match="unknown initial-condition semantics 'sometimes'"):
        pipeline.load(tmp_path / "missing.gr1", init="sometimes")


def test_spec_bundle_and_cli_take_a_reading_as_an_enum_or_a_name(tmp_path):
    path = tmp_path / "copy.gr1"
    path.write_text(SPEC, encoding="utf-8")
    assert SpecBundle.from_file(str(path), init="robotics").init is InitSemantics.FORALL_FORALL
    assert SpecBundle(SPEC, init=InitSemantics.EXISTS_EXISTS).init is InitSemantics.EXISTS_EXISTS


def test_parse_defines():
    assert parse_defines(["N=4", " FAST = true", "SLOW=false", "M=-2"]) == \
        {"N": 4, "FAST": True, "SLOW": False, "M": -2}
    with pytest.raises(SpeccUsageError, match=r"-D 'N': expected NAME=VALUE"):
        parse_defines(["N"])
    with pytest.raises(SpeccUsageError, match=r"-D 'N=four': the value must be an integer"):
        parse_defines(["N=four"])
