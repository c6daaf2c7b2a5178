"""specc.planners: low-level planners.

* `specc.planners.sea` - the series-elastic-actuator sequential-linear-programming
  trajectory planner of Schlossman (2019), chapter 2.
"""
from . import sea

__all__ = ["sea"]
