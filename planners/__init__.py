"""specc.planners: low-level planners, starting with the series-elastic-actuator
sequential-linear-programming planner of Schlossman (2019), chapter 2.  Built by
the SEA planner issue; the package exists so that the import root is complete."""

__all__: list[str] = []
