"""Diagnostic codes: every warning and error a user can meet has a code, a title
and a long explanation, shown by `specc explain CODE` (and `specc check --explain`).

The headline of a message stays short (one line under 120 characters, with the
code: `file:line:col: warning[W012]: ...`); the story behind it, what the
message means, why specc says it and what to change, lives here, as rustc's
`--explain` does (the Rust compiler's error index).

Codes are stable once published: a code is never reused for another meaning.
Ranges: E001-E099 errors of the parser, names, types, ranges and GR(1) form;
W001-W019 warnings of the compiler and the verdict (vacuity, deadlock, ranges);
W020-W039 lints (constraints that are constant, assumptions or guarantees that
cannot hold, unused names).  Reference: docs/diagnostics.md.
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Code", "CODES", "explanation"]


@dataclass(frozen=True)
class Code:
    """One diagnostic code: its one-line title and its long explanation."""

    code: str
    title: str
    text: str


def _table(*entries: tuple[str, str, str]) -> dict[str, Code]:
    return {c: Code(c, title, text.strip()) for c, title, text in entries}


# ---- errors and compiler/verdict warnings (E001-E099, W001-W019) -----------------
_MESSAGES = _table(
    # -- syntax (lang/parser.py, the Slugs and Spectra readers) ------------------------
    ("E001", "syntax error: unexpected token", """
The parser met a token where the grammar allows none of that kind; the headline
lists what it expected there, in a few words: `an expression` (a name, a number,
`(`, `!`, `true`, `always`, ...), `an operator` (`&`, `|`, `->`, `=`, `+`, a
prime, ...), `a declaration, a property` (`env`, `sys`, `const`, `define`,
`assume`, `guarantee`, `forall`), and single tokens; a long list ends in `...`.
Look at the caret and just before it: a missing operator, an unbalanced
parenthesis, a property on one line continued without an operator on the next.
Example: `guarantee always a b` (two names in a row): write `always a & b` or
`always a -> b`.  The grammar: docs/language.md."""),
    ("E002", "syntax error: a misspelt keyword", """
A word that is not a keyword stands where a keyword is expected, and it is close
to one (`gaurantee` for `guarantee`, `alway` for `always`).  The headline names
the nearest keyword; write that.  Keywords cannot be used as names; a name may
contain one (`env2`, `always_on` are names)."""),
    ("E003", "syntax error: an operator of another language", """
`.gr1` writes equality `=` (not `==`), conjunction `&` (not `&&`) and disjunction
`|` (not `||`); `!=`, `!`, `->` and `<->` are as in C.  Example:
`guarantee always button == moving` becomes `guarantee always button = moving`;
`a && b || c` becomes `a & b | c`."""),
    ("E004", "syntax error: unexpected character", """
A character that starts no token of the language (`@`, `$`, `;`, a non-ASCII
letter).  Names are ASCII letters, digits and `_`, starting with a letter or `_`;
comments start with `#` or `//`.  Items need no separator: where Spectra or C
write `;`, `.gr1` writes nothing (an item ends where the next keyword begins)."""),
    ("E005", "syntax error: unexpected end of input", """
The file ends inside an item: an expression lacks its last operand, a `{` or
`(` is not closed, a declaration lacks its type.  The caret is after the last
token; the headline lists what could follow."""),
    ("E006", "nesting too deep", """
An expression nests more levels than specc processes (200: the passes over the
tree would exhaust Python's stack), or defines expand into such an expression.
Real specs nest about 10 levels; split the property into several, or write
`forall i in 1..N: ...` instead of a long nested expansion.  A chain of one
operator (`a & b & c & ...`) counts as one level whatever its length."""),
    ("E007", "number too large", """
An integer literal, a `-D` value or the result of compile-time arithmetic has
more digits than specc accepts (integers are bounded so that encodings stay
finite and fast).  Use a smaller constant; a variable's range needs only
`lo..hi` with small bounds."""),
    ("E008", "Slugs format error", """
A `.structuredslugs` or `.slugsin` file does not follow Slugs' layout: a line
before the first section (`[INPUT]`, `[OUTPUT]`, `[ENV_INIT]`, `[SYS_TRANS]`, ...),
an unknown section, an integer declared other than `name:lo...hi`, a primed
name inside a next operator.  docs/formats.md describes what specc reads."""),
    ("E009", "Spectra format error", """
A `.spectra` file does not follow the part of Spectra's grammar specc reads.
docs/formats.md lists the constructs specc imports; others are E070."""),
    # -- names --------------------------------------------------------------------------
    ("E010", "undeclared name", """
A name that no declaration introduces: not a variable, constant, define,
array, transition system, enumeration value or bound variable in scope.  The
headline suggests declared names that are close.  Declare it (`env x : bool`,
`sys y : 0..3`, `const N = 4`, `define d := ...`) or fix the spelling."""),
    ("E011", "name declared twice", """
Two declarations (variables, constants, defines, transition systems, named
properties, enumeration values) use one name, or an enumeration lists a value
twice.  Names share one namespace, enumeration values included: rename one."""),
    ("E012", "a bound variable hides a declared name", """
The variable of `forall i in ...` or `exists i in ...`, or a define's
parameter, has the name of a declaration; inside the body the name would mean
two things.  Rename the bound variable."""),
    ("E013", "a declaration inside `forall`", """
`forall` blocks repeat properties and variable declarations; constants, defines
and transition systems are declared once, outside any block.  Move the
declaration before the block."""),
    ("E014", "a define refers to itself", """
A define's body uses the define (directly or through others): it would expand
forever.  Defines are macros, not recursive functions; unfold the recursion by
hand or use a variable that holds the value."""),
    ("E015", "no such edge label", """
`ts.label` names an edge label of a transition system; this system declares no
edge with that label.  The headline lists the labels it has; label an edge with
`edge label: a -> b ...`."""),
    # -- types --------------------------------------------------------------------------
    ("E020", "an expression of the wrong type", """
An operator or a place needs a Boolean, an integer or an enumeration, and gets
another: `&`, `|`, `->`, `always` need Booleans, `+`, `<` need integers.
Example: `always x & 1` with x : 0..3: write `always x = 1` (or `x > 0`)."""),
    ("E021", "not a value of the enumeration", """
A name compared with an enumeration variable is not one of its values (or is
not declared at all).  The headline lists the values; use one of them, or add
the value to the declaration: `env room : {A, B, C}` allows `room = A`,
`room != C`, `room in {A, B}`."""),
    ("E022", "a name used as the wrong kind of thing", """
A declared name is used in a way its kind does not allow: an array without an
index, a constant or variable indexed or used with `.`, a transition system's
step read without `next`, a define called with arguments it does not take.  The
headline says what the name is and how it is used."""),
    ("E023", "next inside next, or a temporal operator inside next", """
A formula looks at most one step ahead: `x'` and `next(x)` may not nest
(`next(x')`, `x''`), and `G`, `F`, `X`, `U`, `W`, `always`, `eventually` may not
appear inside `next(...)` or under a prime.  Write the step relation with one
prime per variable."""),
    ("E024", "a constant is needed", """
Constant values, bounds of ranges and dimensions, array indices outside
quantifiers, `-D` values and transition-system states must be known at compile
time: numbers, constants, bound variables of `forall`/`exists` and arithmetic
on them.  A variable cannot stand there."""),
    ("E025", "wrong number of indices or arguments", """
An array is indexed with more or fewer indices than it has dimensions, or a
parameterised define is called with the wrong number of arguments.  The
headline says how many are expected."""),
    ("E026", "incomparable operands", """
`<`, `<=`, `>`, `>=` compare integers; `=` and `!=` also compare Booleans with
Booleans and an enumeration with its own values.  An enumeration compared with
an integer, with another enumeration, or ordered with `<`, is refused; an
enumeration value alone (`A = B`) needs a variable of its enumeration."""),
    ("E027", "non-linear arithmetic", """
`*` needs a constant on at least one side, and `/` and `%` need constants on
both (compile-time arithmetic): the bit-blaster encodes linear terms only.
Example: `x * y` with two variables: introduce the products you need as a
define over cases (`define xy := (x = 1 & y = 1) ...`)."""),
    ("E028", "transition-system state or edge error", """
An edge of a transition system names a state that is not one of its type's
values, or its action (`do ...`) contains a temporal operator.  States are the
values of the type in `ts name : TYPE { ... }`; actions are step formulas."""),
    ("E029", "a part reads what it may not read", """
Each part of a GR(1) spec may read only some variables: the environment's
initial condition reads inputs only, its safety may not read next outputs (the
environment moves first and cannot see the system's next move: `always x' = y'`
in an assumption is not allowed), a justice formula reads current values only.
Move the property to the other side (a condition on the system's initial values
is `guarantee init ...`, one on its next move a guarantee) or drop the prime.
docs/language.md, 10.3."""),
    # -- ranges -------------------------------------------------------------------------
    ("E040", "empty range", """
A range `lo..hi` (a variable's type, an array dimension, a quantifier, a Slugs
`name:lo...hi`) has lo greater than hi, so it contains no value.  Swap the
bounds, or check the constants (and -D overrides) they are computed from."""),
    ("E041", "a value outside its range", """
A constant index or state lies outside the declared range of the array or
transition system.  Arrays are indexed by their declared dimensions
(`sys a[1..3] : bool` has a[1], a[2], a[3])."""),
    ("E042", "division by zero", """
Compile-time arithmetic divides (`/`) or takes a remainder (`%`) by zero.
Check the constants and -D overrides involved."""),
    # -- GR(1) form ---------------------------------------------------------------------
    ("E050", "not GR(1)", """
The temporal formula is neither a GR(1) part (an initial condition, `always`
of a step formula, `always eventually` of a state formula) nor one of the
patterns specc translates with a monitor (`G (p -> F q)`, `p U q`, `p W q`,
`F p`, ...).  The headline names the part that is not GR(1) and what to
write; the note says why.  A property is a conjunction (`&`) of such parts:
`G p | G q`, `!G p` or `p -> G q` are not.  `F G p` (persistence) has no GR(1)
translation: `G F p` is weaker, `G p` stronger.  `G (F p | F q)` means
`G F (p | q)`.  Inside `always` only step formulas and `always eventually` are
allowed; `F p`, `p U q`, `G (p -> F q)` need state formulas (current values, no
temporal operator).  Rewrite the property as an assumption plus a guarantee, or
as one of the patterns: docs/language.md, 10.2 and 11."""),
    # -- usage --------------------------------------------------------------------------
    ("E060", "cannot read or write a file", """
A spec, an imported file or an output path cannot be opened: it does not
exist, is not readable or writable, is a directory, is too large, or is not
UTF-8 text.  The headline gives the operating system's reason."""),
    ("E061", "an unknown option value", """
A command-line value names nothing specc knows: an initial-condition reading
(`--init`), an engine, a BDD backend, an input or output format.  The headline
lists the choices; `specc COMMAND --help` describes them."""),
    ("E062", "a bad -D override", """
`-D NAME=VALUE` overrides a `const` of the spec.  The value must be an integer,
`true` or `false`, of the constant's kind, and the spec must declare `NAME`.
Example: `specc check examples/arbiter.gr1 -D N=5`."""),
    ("E063", "the explicit machine is too large", """
The explicit form lists every state and transition, and this strategy has more
than specc enumerates.  The symbolic form (`--form symbolic`, Python and C)
computes each answer from BDDs and has no such limit; json, dot and picture
outputs are explicit only."""),
    ("E064", "bad command-line usage", """
Options that do not go together, or a value a command cannot use (an output
path for two files, a missing argument).  The headline says what to change;
`specc COMMAND --help` lists the options."""),
    ("E065", "Graphviz is not installed", """
svg and png pictures are drawn by Graphviz's `dot` program.  Install it
(`apt install graphviz`, `brew install graphviz`) or emit `dot` and render
it elsewhere."""),
    ("E066", "the controller's names are not the spec's", """
A controller tested or run against a spec must read the spec's inputs and
return its outputs by the same names.  The headline lists what is missing
and what is extra."""),
    ("E067", "out of memory", """
The BDDs of the spec need more memory than this process may use (a limit such
as `ulimit -v`, or the machine's).  Try smaller constants (-D), fewer bits per
variable, or allow more memory."""),
    ("E068", "a --timeout or --memory-limit was reached", """
`specc check` and `specc synth` stopped at the limit given on the command line,
before a verdict (exit status 4).  The note says what was reached: the phase,
the round of the Z fixpoint, the live and peak BDD nodes, the time and the peak
memory.  Raise the limit, or try smaller constants (-D); docs/cli.md, "Limits"."""),
    # -- foreign formats ----------------------------------------------------------------
    ("E070", "unsupported construct", """
A construct of a foreign format (Slugs, Spectra) that specc does not import or
export, or a spec feature the target format cannot express.  The headline
names the construct and why; docs/formats.md lists what is supported."""),
    # -- controllers, tests, runs -------------------------------------------------------
    ("E080", "a controller was given malformed inputs", """
A controller's `reset` or `step` received inputs that are not a mapping of
every input name to a value of its type.  The schema of the inputs is the
controller's `SCHEMA` (docs/codegen.md)."""),
    ("E081", "inputs the assumptions do not allow", """
The environment gave inputs that break an assumption (a value outside its
range, a move `rho_e` does not allow); a synthesized controller is only
defined on legal inputs.  Check the plant or the assumptions."""),
    ("E082", "a controller stepped before reset", """
`step` was called before a successful `reset(inputs)`; reset first."""),
    ("E083", "a controller broke the spec", """
`specc test` or `check_controller` found a trace on which the controller breaks
a guarantee (or refuses legal inputs, or raises).  The table shows the trace in
spec names; `check_controller(spec, controller, error.trace)` replays it."""),
    ("E084", "no controller exists", """
The spec is unrealizable: the environment can win against every controller.
`specc check SPEC --why` shows how, `--core` which guarantees conflict."""),
    ("E085", "a trace file cannot be read", """
A JSON Lines trace of `specc run` is malformed or of another spec; the
headline gives the line."""),
    ("E086", "runtime configuration error", """
Options of `specc run` that do not fit the controller or plant (a policy, a
plant name, a duration)."""),
    ("E087", "simulated HSR cell option error", """
An option of the simulated HSR work cell (a break, a rate, a timing) that it
cannot run with.  docs/hsr-sim.md lists them."""),
    ("E088", "SEA planner model error", """
A robot, actuator, task or option of the SEA planner is inconsistent (a shape,
a discretisation name, a configuration outside a transmission's range)."""),
    ("E089", "SEA planner infeasible", """
The first LP of the sequential scheme failed, so there is no trajectory to
fall back to (thesis 2.3.1).  Relax the task or the limits."""),
    ("E090", "error", """
An error without a more specific code.  The headline says what went wrong."""),
    # -- compiler and verdict warnings --------------------------------------------------
    ("W001", "initial states where the environment cannot move", """
Some initial states allowed by both initial conditions leave the environment
no move its safety assumptions allow.  An unprimed formula under `always` in an
assumption (Slugs: a formula in [ENV_TRANS] without primes) constrains the
current state too, so an initial state that violates it has broken the
assumption before the first step, and the system wins there for free.  The
verdict does not depend on these states (the note says why: other initial
states win, or the environment's own initial condition admits inputs its
assumptions rule out at once).  To silence it, add the constraint to the
environment's initial condition (`assume init ...`), or prime it if it was
meant about the next state.  Example: `assume always RS != 0 -> tries = 0`
with `assume init tries = 2` admits RS=1, tries=2, which has no legal move."""),
    ("W002", "realizable only because the environment cannot move", """
As W001, but the verdict depends on it: counting the initial states without a
legal environment move as lost for the system makes the spec unrealizable
under the chosen --init reading.  The spec is realizable vacuously, and a
controller synthesized from it does nothing useful from those states.  Add the
blocking constraint to the environment's initial condition, or fix it (often
a missing prime: `always p -> q'`)."""),
    ("W003", "the system wins only by deadlocking the environment", """
In a GR(1) game a play in which the environment breaks a safety assumption is
won by the system.  When the environment's safety reads the system's outputs
(`always arriving -> tries' = 1` next to `always S -> tries' = 0`), the system
can answer so that no next input satisfies the assumptions, and win without
meeting its goals.  This spec is realizable, but not if the system must keep
the assumptions satisfiable (Maoz and Ringert's well-separation, FSE 2016): a
synthesized controller may take such a move, and on a robot the world does not
stop.  Look at the assumptions that read the system's (next) outputs; the
location points at the first.  docs/semantics.md, 'The game'.
`--no-deadlock-check` skips this check."""),
    ("W004", "a transition system without `init`", """
A transition system declares no `init` state, so it may start in any state of
its type.  Add `init S` if it has a starting state."""),
    ("W005", "a state without outgoing edges", """
A state of a transition system has no edge leaving it: once there, its owner
cannot move, which breaks its safety (for the environment: the system wins
there; for the system: it loses).  Add an edge (a self-loop `edge s -> s`
keeps it there)."""),
    ("W006", "a comparison the ranges decide", """
A comparison is true (or false) for every value the variables' ranges allow,
e.g. `x = 3` with x : 0..2: usually a typo or a range that is too small.
Inside a quantifier or a define such comparisons are the normal edge case of
an expansion, and are not reported."""),
    ("W007", "arithmetic that leaves a variable's range", """
A comparison of a variable with arithmetic (`x' = x + 1`) where the arithmetic
can take values outside the variable's range: there the comparison is false
(values never wrap around), so the constraint forbids the step.  If that is not
meant, bound it (`x < 3 -> x' = x + 1`) or widen the range."""),
)

# ---- lints (W020-W039) ---------------------------------------------------------
_LINTS = _table(
    # -- constraints that are constant (compiler/lint.py) -------------------------------
    ("W020", "a constraint that holds in every state", """
The constraint is true for every value of the variables within their declared
domains, so it constrains nothing: the spec means the same without it.  That is
rarely what was meant.  Most often a prime is missing: `always (button & room != B
-> button)` is a tautology, `always (button & room != B -> button')` ("the button
stays pressed") is not.  When priming one current value (`x` becomes `x'`, also
written `next(x)`) makes a safety constraint non-constant, the headline names
the last such occurrence in source order (a missing prime is most often in the
consequent, the value the step is to reach), and the caret points at it; check
whether that, or another occurrence, should read the next value.  Otherwise
look for a comparison that the ranges decide (`pos <= 7` for `pos : 0..7`) or
a define that already implies the consequent.  In Slugs and Spectra files a
tautology such as `x' | !x'` is a common way to say "free choice": there the
warning is given once per file, at the first, with a count."""),
    ("W021", "a constraint that holds in no state", """
The constraint is false for every value of the variables within their domains.
An initial condition that holds nowhere leaves no initial state; a safety
condition that holds nowhere leaves no legal step (for an assumption: the
environment breaks it at once, and every controller wins vacuously; for a
guarantee: the system cannot move, and the spec is unrealizable unless the
environment breaks first); a goal that holds nowhere is never reached.  A
property `always (a & b)` is split into `always a` and `always b`, and is
reported when the conjunction holds nowhere.  As for W020, the headline names
a current value whose prime would make a safety constraint satisfiable, if one
does: `always (moving & !moving')` ("it stops") rather than
`always (moving & !moving)`."""),
    # -- sides that cannot hold (synth/lints.py) -----------------------------------------
    ("W022", "the assumptions cannot all hold together", """
No infinite play satisfies every assumption: whatever the system does (its
outputs are left free, not constrained by the guarantees), no sequence of inputs
starts in a state the initial assumptions allow, keeps every safety assumption
at every step and meets every liveness assumption infinitely often.  Every
controller then "wins" by default, and a REALIZABLE verdict says nothing: specc
prints `REALIZABLE (vacuously: the assumptions cannot all hold: ...)`.  This is
the strongest failure of well-separation in Maoz and Ringert, "On
well-separation of GR(1) specifications" (FSE 2016).  The headline names a
minimal set of assumptions that already cannot hold together (dropping any one
of them leaves a play); one of them is wrong, or too strong.  Example: `assume
always (door -> door')` (once open, the door stays open) with `assume always
eventually !door` and `assume init door`.  The check is the fair-states fixpoint
of Emerson and Lei over the environment's transition relation, once per check."""),
    ("W023", "the guarantees cannot all hold together", """
No infinite play satisfies every guarantee, even if the environment cooperates
(its inputs are left free, not constrained by the assumptions): no play starts
in a state the initial guarantees allow, keeps every safety guarantee and meets
every liveness guarantee infinitely often.  No controller can exist; when the
verdict is UNREALIZABLE this is the reason, and the assumptions are not to blame.
The headline names a minimal set of guarantees that cannot hold together
(dropping any one of them leaves a play).  Example: `guarantee stay: always (g ->
g')` with `guarantee init g` and `guarantee always eventually !g`: once true, g
stays true, so `!g` is never reached again.  `specc check --core` names the
guarantees that make a spec unrealizable in general (this lint only the ones
that contradict each other outright)."""),
    ("W026", "the guarantees leave the environment no way to keep its assumptions", """
The assumptions can hold together (no W022), but not on any play on which the
system keeps its initial and safety guarantees: every such play breaks an
assumption.  Since a controller keeps those guarantees as long as the
environment keeps its safety assumptions, every controller wins because the
environment must break its promise, and a REALIZABLE verdict is vacuous.  This
is a failure of well-separation (Maoz and Ringert, FSE 2016) that holds for
every controller, not only for some; it is usually an assumption that reads an
output (`assume always (light -> !button')`) together with a guarantee that
keeps that output so (`guarantee always light`).  The headline names a minimal
set of guarantees that, with all assumptions, leave no such play: weaken one of
them, or the assumption that reads the output."""),
    ("W027", "a Spectra monitor without a value in some state", """
A Spectra `monitor` is meant to compute its variable from the play, so its
constraints should leave it a value in every state the play may reach
(SpectraSynthesizer has the same completeness check).  specc reads a monitor as
Spectra's synthesizer does, a system variable whose constraints are guarantees,
so where the monitor has no value the system is blamed: it must keep the play
out of there, and the spec may be unrealizable for that reason alone.  Reported:
an initial state the rest of the spec allows without an initial value of the
monitor, and a state the rest of the spec allows in which the monitor's
constraints contradict each other; the headline shows such a state over the
fewest variables.  Typical causes: `<->` where `->` was meant (`G floor1 <->
current = 1` leaves `current` no value between floors), or two cases that can
hold at once (`G req -> next(w)` and `G ack -> next(!w)` when `req & ack`).
Give the monitor a value in every case, or make it an `aux` variable if it is
meant to be chosen."""),
    # -- names never used (compiler/lint.py) ------------------------------------------
    ("W024", "a variable declared but never read", """
No property reads the variable (a define or a transition system counts where a
property uses it; a transition system's own `init` and edges do not count as
reading its state).  An unread input is information the controller ignores; an
unread output is one the controller sets arbitrarily, and a generated controller
still reports it.  Either a property that should mention it is missing, or the
declaration can go.  An array is reported once, when none of its elements is
read.  Given for `.gr1` files only: Slugs and Spectra files declare what they
import (Spectra's pattern libraries in particular), and would get many."""),
    ("W025", "a define never used", """
No property, and no define that a property uses, expands the define.  Either a
property that should use it is missing (or uses a misspelt copy of its body), or
the define can go.  Given for `.gr1` files only, as W024."""),
)

CODES: dict[str, Code] = {**_MESSAGES, **_LINTS}


def explanation(code: str) -> Code | None:
    """The entry of `code` (case-insensitive), or None when there is none."""
    return CODES.get(code.strip().upper())
