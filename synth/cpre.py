"""The controllable predecessor with a partitioned transition relation.

    cpre(T) = forall x'. ( rho_e -> exists y'. ( rho_s & T ) )

`rho_s` is kept as the list of the system's safety conjuncts, greedily merged
into clusters of bounded BDD size, and the next-output bits are quantified
*early*: each bit right after the last cluster that mentions it (the
"early quantification" of Burch, Clarke and Long, "Symbolic model checking
with partitioned transition relations", VLSI 1991).  With one cluster this is
CUDD's monolithic and-exists, which is what Slugs does.

With `fused` the last step, forall x'. (r | ~rho_e), is one `or_forall`
(CUDD's and-abstract on the complements) instead of a disjunction built
and then quantified: the disjunction is a large BDD nothing else needs.

The two halves are also offered apart (`image`, `finish`): the system's half
distributes over disjunction, which lets the fixpoint compute it once for the part
of a target that many cpre calls share (synth/gr1.py, `shared_image`).
"""
from __future__ import annotations

from specc.compiler import Game

__all__ = ["ControllablePre", "early_schedule"]


def early_schedule(b, conjuncts, quantified, cluster_limit: int = 5000):
    """exists `quantified`. /\\ conjuncts as a schedule (Burch, Clarke and Long): the
    conjuncts greedily merged into clusters of at most `cluster_limit` nodes (a cluster
    that would grow past it is closed), each variable of `quantified` placed right after
    the last cluster that mentions it.  (early, [(cluster, variables), ...]): `early` are
    the variables no cluster mentions, to quantify before the first."""
    quantified = set(quantified)
    clusters = []
    cur = b.true
    for c in conjuncts:
        merged = cur & c
        if cur != b.true and merged.dag_size > cluster_limit:
            clusters.append(cur)
            cur = c
        else:
            cur = merged
    clusters.append(cur)
    last: dict[str, int] = {}
    for k, c in enumerate(clusters):
        for v in b.support(c) & quantified:
            last[v] = k
    schedule = [(c, {v for v, k in last.items() if k == i}) for i, c in enumerate(clusters)]
    return quantified - set(last), schedule


class ControllablePre:
    def __init__(self, game: Game, *, partitioned: bool = True, cluster_limit: int = 5000,
                 fused: bool = True):
        b = self.bdd = game.bdd
        self.rho_e = game.rho_env
        self.not_rho_e = ~self.rho_e
        self.fused = fused
        self.xp = game.xp
        yp = set(game.yp)
        conjuncts = game.sys_safety if partitioned else [game.rho_sys]
        self.early, self.schedule = early_schedule(b, conjuncts, yp, cluster_limit)

    @property
    def clusters(self) -> int:
        return len(self.schedule)

    def image(self, target):
        """exists y'. rho_s & T: the system's half of cpre.  It distributes over
        disjunction, so callers may compute it for parts of a target once and join
        them (`finish(image(A) | image(B))` is `cpre(A | B)`)."""
        b = self.bdd
        r = b.exist(self.early, target)
        for cluster, qvars in self.schedule:
            r = b.and_exists(r, cluster, qvars)
        return r

    def finish(self, image):
        """forall x'. (rho_e -> image): the environment's half."""
        if self.fused:
            return self.bdd.or_forall(image, self.not_rho_e, self.xp)
        return self.bdd.forall(self.xp, image | self.not_rho_e)

    def __call__(self, target):
        return self.finish(self.image(target))
