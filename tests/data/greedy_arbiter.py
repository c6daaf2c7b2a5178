"""A safe but unfair arbiter for examples/arbiter.gr1 (N = 3): the reproducer of issue 15.

It keeps mutex and grants no client that does not ask, but it always grants the
lowest-numbered requesting client, so while client 1 keeps asking (which the
assumptions allow) client 2 is never served: `resp[2]` breaks on a fair cycle.
No safety check and no trace of the default `specc test` run catches it;
`specc test examples/arbiter.gr1 --controller tests/data/greedy_arbiter.py:Greedy
--explore 10000` does, with a lasso of one loop step.
"""


class Greedy:
    def reset(self, inputs):
        return {f"g[{i}]": False for i in (1, 2, 3)}

    def step(self, inputs):
        asking = [i for i in (1, 2, 3) if inputs[f"r[{i}]"]]
        return {f"g[{i}]": bool(asking) and i == asking[0] for i in (1, 2, 3)}
