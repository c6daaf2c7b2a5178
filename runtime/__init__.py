"""specc.runtime: executing controllers against plant adapters (monitors, traces,
simulated HSR skills).  Built by the runtime issue; the package exists so that
the import root is complete.  It will depend on synth/compiler outputs only
through the generated controller API (`docs/design.md`)."""

__all__: list[str] = []
