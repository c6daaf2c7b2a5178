"""specc.testing: hypothesis strategies that draw environment traces from a spec,
and checks of any controller (synthesized, generated or hand-written) against
its guarantees.  Built by the trace-testing issue (docs/testing.md)."""

__all__: list[str] = []
