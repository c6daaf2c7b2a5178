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

A next output that the target does not read, nor any cluster before the one that
quantifies it, is quantified from that cluster alone before the product (`unread`):
exists u. (T & C) = T & exists u. C.  The set of such bits settles after the first
calls, so the last narrowed cluster is kept and reused.

The two halves are also offered apart (`image`, `finish`): the system's half
distributes over disjunction, which lets the fixpoint compute it once for the part
of a target that many cpre calls share (synth/gr1.py, `shared_image`).
"""
from __future__ import annotations

from specc.compiler import Game

__all__ = ["ControllablePre", "Schedule", "early_schedule"]


def early_schedule(b, conjuncts, quantified, cluster_limit: int = 5000,
                   join_sparse: bool = True):
    """exists `quantified`. /\\ conjuncts as a schedule (Burch, Clarke and Long): the
    conjuncts greedily merged into clusters of at most `cluster_limit` nodes (a cluster
    that would grow past it is closed), each variable of `quantified` placed right after
    the last cluster that mentions it.  (early, [(cluster, variables), ...]): `early` are
    the variables no cluster mentions, to quantify before the first.

    With `join_sparse` a cluster that quantifies fewer than half the variables of
    `quantified` it mentions is joined to the next one, whatever the size: it would leave the
    others in the intermediate product, which then holds the target and the cluster
    side by side.  (SYNTECH's robotic arm, `roboticarm_Robot_230`: its first cluster
    quantified 1 of the 6 next bits it read, and the second image call had not
    ended after five minutes; with the two joined, the whole check takes about
    four minutes, and `Robot_235` a minute and a half.  The GenBuf instances,
    whose first cluster quantifies 4 of about 50, are about as fast either way;
    the jcss12 family's clusters quantify what they read and stay apart.)"""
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
    while join_sparse and (i := _sparse(b, clusters, quantified)) is not None:
        clusters[i:i + 2] = [clusters[i] & clusters[i + 1]]
    last = _last_mentions(b, clusters, quantified)
    schedule = [(c, {v for v, k in last.items() if k == i}) for i, c in enumerate(clusters)]
    return quantified - set(last), schedule


def _last_mentions(b, clusters, quantified) -> dict[str, int]:
    """Each variable of `quantified` that a cluster mentions: the last such cluster."""
    last: dict[str, int] = {}
    for k, c in enumerate(clusters):
        for v in b.support(c) & quantified:
            last[v] = k
    return last


def _sparse(b, clusters, quantified) -> int | None:
    """The first cluster but the last that quantifies fewer than half the variables of
    `quantified` it mentions (`early_schedule`, join_sparse), or None."""
    last = _last_mentions(b, clusters, quantified)
    for i, c in enumerate(clusters[:-1]):
        placed = sum(1 for k in last.values() if k == i)
        if 2 * placed < len(b.support(c) & quantified):
            return i
    return None


# env_in_image: the first calls that compute both images (`ControllablePre.image`)
PROBE_CALLS = 6
# ... and how much larger the image with rho_e may be on one of them before the probe
# ends at once in favour of the image without it, once it has this many nodes: the
# first images are small, and their ratio tells little
PROBE_GIVE_UP = 2
PROBE_LARGE = 5000
# ... and after the probe, this many calls later both are computed again, and again
# after twice as many calls each time the choice stands (back to this many when it
# changes): the first calls' targets (the first Y-steps' small sets) need not be like
# the later ones (AirportShuttleWithTechnicalJob_275 under the fixpoint's sifting:
# the image with rho_e is the larger on the first calls and the smaller over the
# run, and the fixpoint is faster with it), while where rho_e & image is the choice
# a probe's plain image costs a call's time
REPROBE_EVERY = 64


class Schedule:
    """A quantification schedule (`early_schedule`) of exists Q. /\\ conjuncts & T, and
    what `unread` needs: the bits each cluster's predecessors read, and the last
    cluster narrowed by unread bits (by cluster).  Made once per relation; `product`
    computes it for one target T."""

    def __init__(self, b, early, schedule):
        self.bdd = b
        self.early, self.schedule = early, schedule
        self.before: list[set[str]] = []
        seen: set[str] = set()
        for cluster, _q in schedule:
            self.before.append(set(seen))
            seen |= b.support(cluster)
        self.narrowed: list[tuple[frozenset, object] | None] = [None] * len(schedule)

    @classmethod
    def of(cls, b, conjuncts, quantified, cluster_limit: int = 5000,
           join_sparse: bool = True) -> "Schedule":
        """The schedule of exists `quantified`. /\\ `conjuncts` (`early_schedule`)."""
        return cls(b, *early_schedule(b, conjuncts, quantified, cluster_limit, join_sparse))

    def product(self, target, unread: bool = True):
        """exists Q. (/\\ conjuncts & target), cluster by cluster.

        With `unread`, the bits of a cluster's Q that neither `target` nor an earlier
        cluster reads are quantified from the cluster alone, before the product:
        exists u. (r & C) = r & exists u. C (GenBuf has next outputs that no Z, Y or
        X reads), instead of again inside every and-exists."""
        b = self.bdd
        r = b.exist(self.early, target)
        read = b.support(target) if unread else None
        for k, (cluster, qvars) in enumerate(self.schedule):
            if read is not None:
                if left := qvars - read - self.before[k]:
                    cluster = self._narrow(k, cluster, frozenset(left))
                    qvars = qvars - left
                else:
                    self.narrowed[k] = None  # nothing is left alive for it
            r = b.and_exists(r, cluster, qvars)
        return r

    def _narrow(self, k: int, cluster, unread: frozenset):
        """The cluster `k` with `unread` quantified: the last such one is kept, since
        the set settles after the first calls, and only that one, since each is about
        as large as the cluster itself."""
        kept = self.narrowed[k]
        if kept is None or kept[0] != unread:
            kept = self.narrowed[k] = (unread, self.bdd.exist(unread, cluster))
        return kept[1]


class ControllablePre:
    """cpre for one game: the system's clusters (and, with `env_in_image`, the
    environment's among them), called on a transition-level target (`__call__`)."""

    def __init__(self, game: Game, *, partitioned: bool = True, cluster_limit: int = 5000,
                 fused: bool = True, env_in_image: bool = False, join_sparse: bool = True,
                 unread: bool = True):
        b = self.bdd = game.bdd
        self.rho_e = game.rho_env
        self.not_rho_e = ~self.rho_e
        self.fused = fused
        self.xp = game.xp
        yp = set(game.yp)
        conjuncts = list(game.sys_safety) if partitioned else [game.rho_sys]
        self.unread = unread
        self._plain = Schedule.of(b, conjuncts, yp, cluster_limit, join_sparse)
        self._active = self._plain
        # with env_in_image the image may be rho_e & exists y'. (rho_s & T), the target
        # conjoined with rho_e first: `finish` reads an image only where rho_e holds,
        # so either gives the same cpre; `image` picks one
        self._probe: list[float] | None = None
        self.env_in_image: bool | None = False
        self._calls = 0
        self._gap = REPROBE_EVERY  # calls from one re-probe to the next
        self._next_probe = PROBE_CALLS + REPROBE_EVERY
        self._with_env: Schedule | None = None  # rho_e's conjuncts among the clusters
        self._env_apart = False  # rho_e reads no next output (`image`)
        # not where the environment has more bits than the system: there (SYNTECH's
        # robotic arm, whose inputs are a whole array of stations) the probe's image
        # with rho_e alone grew to a million nodes and its reorderings cost minutes
        if env_in_image and game.env_safety and len(game.x) <= len(game.y):
            self._probe = [0, 0, 0]  # calls, summed image sizes without and with rho_e
            self._env_apart = not b.support(self.rho_e) & yp
            self.env_in_image = None  # not decided yet
            envs = list(game.env_safety) if partitioned else [self.rho_e]
            self._merged = (envs + conjuncts, yp, cluster_limit, join_sparse)

    @property
    def clusters(self) -> int:
        return len(self._active.schedule)

    def _run(self, sched: Schedule, target):
        return sched.product(target, self.unread)

    def image(self, target):
        """exists y'. rho_s & T: the system's half of cpre.  It distributes over
        disjunction, so callers may compute it for parts of a target once and join
        them (`finish(image(A) | image(B))` is `cpre(A | B)`).

        With `env_in_image` the image may instead be rho_e & exists y'. (rho_s & T),
        with rho_e's conjuncts among the clusters: where the environment's moves are few it
        is much the smaller (SYNTECH's elevators and shuttles: the fixpoint about 4x
        faster), where they are many it is the larger.  Which it is cannot be told
        from the relations, so the first `PROBE_CALLS` calls compute both and compare
        their sizes (node counts, so the choice is the same on every run; where rho_e
        reads no next output, the one with rho_e as plain & rho_e): the smaller
        sum wins, and an image with rho_e over `PROBE_GIVE_UP` times the other (and
        over `PROBE_LARGE` nodes) ends the probe at once, without it.  Later calls
        compute both again (`REPROBE_EVERY` calls on, then twice as far each time
        the choice stands), and the choice follows the sizes of those calls, the
        latest weighing most."""
        self._calls += 1
        p = self._probe
        if p is None:
            return self._run(self._active, target)
        if p[0] >= PROBE_CALLS and self._calls < self._next_probe:
            return self._run(self._active, target)
        plain = self._run(self._plain, target)
        if self._env_apart and not self.env_in_image:
            # rho_e reads no next output: rho_e & exists y'. (rho_s & T) is the image
            # with rho_e in the clusters, the same BDD, at the cost of one conjunction
            # (jcss12_10, where the plain image stays: a whole second image per probe)
            with_env = plain & self.rho_e
        elif self._with_env:
            with_env = self._run(self._with_env, target)
        else:  # as the image of T & rho_e (nothing stays alive)
            with_env = self._run(self._plain, target & self.rho_e)
        if p[0] < PROBE_CALLS:
            p[0] += 1
            p[1] += plain.dag_size
            p[2] += with_env.dag_size
            if with_env.dag_size > max(PROBE_GIVE_UP * plain.dag_size, PROBE_LARGE):
                self._probe = None  # decided for good
                self._choose(False)
            elif p[0] == PROBE_CALLS:
                self._choose(p[2] < p[1])
        else:  # a later call: the sums decay, so that the recent calls decide
            p[1] = p[1] / 2 + plain.dag_size
            p[2] = p[2] / 2 + with_env.dag_size
            before = self.env_in_image
            self._choose(p[2] < p[1])
            self._gap = REPROBE_EVERY if self.env_in_image != before else 2 * self._gap
            self._next_probe = self._calls + self._gap
        return with_env if self.env_in_image else plain

    def _choose(self, with_env: bool) -> None:
        self.env_in_image = with_env
        if with_env and self._with_env is None:
            # rho_e's conjuncts clustered with the system's
            self._with_env = Schedule.of(self.bdd, *self._merged)
        self._active = self._with_env if with_env and self._with_env else self._plain

    def finish(self, image):
        """forall x'. (rho_e -> image): the environment's half."""
        if self.fused:
            return self.bdd.or_forall(image, self.not_rho_e, self.xp)
        return self.bdd.forall(self.xp, image | self.not_rho_e)

    def __call__(self, target):
        return self.finish(self.image(target))
