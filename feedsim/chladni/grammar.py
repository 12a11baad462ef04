"""Manipulation grammars (source paper section 6): finite field operators and optimal posing plans.

- **Operators** (Definition 10, Claim 11): every ordered pair (f, g) of vocabulary squeeze
  fields whose lines are orthogonal gives the finite field operator ``f * g`` ("fg").
- **Equilibria of an operator**, two ways that must agree:

  1. *Claim 11, analytically*: after f the part rests in one of f's stable equilibria
     (orientation theta_i, centre-of-area offset o_i from f's line; :func:`find_equilibria`
     with the relaxed-2PHASE offsets of section 5.4), at an unknown position along f's line.
     g pushes only along its normal, which is f's line direction, so the coordinate across f's
     line is kept and the part ends in a stable equilibrium (theta_j, o_j) of g:
     ``c = p + o_i n_f + o_j n_g`` (p the lines' intersection).  The candidates are all (i, j).
  2. *By simulation* (the first-order simulator, :mod:`feedsim.chladni.firstorder`): the
     part starts in each of f's stable equilibria at ``samples`` positions along f's line
     (its distance to g's line spanning ``[-1.5 R, 1.5 R]`` around the line, R the part's
     radius, plus both sides far away: a part wholly on one side only translates until it
     meets the line) and settles under g.  The distinct final poses are the operator's
     equilibria; each must be one of the Claim 11 candidates (checked).

- **Transition table** (Proposition 13, Table 3): from every equilibrium of every operator,
  each operator is simulated (vectorised: one batch per operator); the final pose is matched
  to that operator's equilibria.  A final pose that matches none is added as a new equilibrium
  (the sampling of step 2 missed its basin) and the table is rebuilt.
- **Search**: breadth-first over states = sets of possible equilibria, starting from "any
  pose", whose successor under operator F is F's whole equilibrium set, then following the
  table.  The first state with one equilibrium gives an optimal-length plan; exhausting the
  reachable states without one proves (for this table) that no plan exists.

Poses are ``(x, y, theta)``: centre of area (m, plate frame) and orientation (rad, CCW from
the part's own frame), compared *up to part symmetry* (theta modulo 2 pi / k, k the part's
rotational symmetry order; the paper's "unique up to symmetries").
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from feedsim.chladni.equilibria import find_equilibria
from feedsim.chladni.fields import SqueezeBatch, SqueezeField
from feedsim.chladni.firstorder import FirstOrderModel, FirstOrderSimulator
from feedsim.errors import InputError
from feedsim.planar import PlanarPart

POS_TOL_M = 2e-4  # poses closer than this (and THETA_TOL) are one equilibrium
THETA_TOL = 2e-3  # rad
PERTURB_RAD = 1e-3  # rad: starts are turned by +- this (both outcomes of a start on an unstable equilibrium)


@dataclass(frozen=True)
class Operator:
    """A finite field operator ``f * g`` of two orthogonal squeeze fields."""

    first: SqueezeField
    second: SqueezeField

    @property
    def name(self) -> str:
        return f"{self.first.name}{self.second.name}"

    @property
    def fields(self) -> tuple[SqueezeField, SqueezeField]:
        return (self.first, self.second)


def orthogonal(f: SqueezeField, g: SqueezeField, tol: float = 1e-9) -> bool:
    """Whether the squeeze lines of f and g are orthogonal (to ``tol`` in |cos|)."""
    return abs(math.cos(f.angle - g.angle)) <= tol


def operators_from(vocabulary: Mapping[str, SqueezeField] | Sequence[SqueezeField]) -> list[Operator]:
    """All ordered orthogonal pairs of the vocabulary, in vocabulary order (A, B, C, D -> AB, BA, CD, DC)."""
    fields = list(vocabulary.values()) if isinstance(vocabulary, Mapping) else list(vocabulary)
    ops = []
    for i, f in enumerate(fields):
        for g in fields[i + 1 :]:
            if orthogonal(f, g):
                ops.append(Operator(f, g))
                ops.append(Operator(g, f))
    return ops


@dataclass(frozen=True)
class Equilibrium:
    """One equilibrium of an operator.

    Attributes:
        index: 1-based number over all operators (Table 2's numbering scheme).
        operator: the operator's name.
        pose: ``(3,)`` x m, y m, theta rad in ``[0, 2 pi / k)``.
        predicted: ``(3,)`` the Claim 11 candidate it matched (same conventions).
    """

    index: int
    operator: str
    pose: np.ndarray
    predicted: np.ndarray


@dataclass
class GrammarResult:
    """Everything the planner found for one part.

    Attributes:
        part: part name.
        period: orientation period 2 pi / k, rad.
        operators: operator names in order.
        equilibria: all equilibria, numbered 1..mE.
        table: ``mE`` rows of ``m`` frozensets: ``table[e - 1][l]`` the equilibrium numbers
            reached from equilibrium e by operator l (one, unless e is an unstable equilibrium of
            a field of l).
        plan: optimal operator sequence (names) or None when no plan exists.
        final: number of the unique final equilibrium, or None.
        states: reachable states (frozensets of equilibrium numbers) in BFS order.
        parents: state -> (parent state or None for the start, operator name).
        max_claim11_error: largest distance between a simulated equilibrium and its candidate
            (m for position, rad for orientation), as ``(pos, theta)``.
        operator_fields: operator name -> (first field, second field).
    """

    part: str
    period: float
    operators: list[str]
    equilibria: list[Equilibrium]
    table: list[list[frozenset]]
    plan: list[str] | None
    final: int | None
    states: list[frozenset]
    parents: dict
    max_claim11_error: tuple[float, float] = (0.0, 0.0)
    operator_fields: dict[str, tuple[str, str]] = field(default_factory=dict)

    @property
    def plan_fields(self) -> list[str] | None:
        """The plan as field names with repeated consecutive fields merged (AB BA -> A B A)."""
        if self.plan is None:
            return None
        return self.fields_of(self.plan)

    def fields_of(self, operators: Sequence[str]) -> list[str]:
        """Field names of an operator sequence, consecutive repeats merged (a field applied twice
        in a row leaves the part where the first left it)."""
        out: list[str] = []
        for op in operators:
            for name in self.operator_fields[op]:
                if not out or out[-1] != name:
                    out.append(name)
        return out

    def operator_equilibria(self, name: str) -> frozenset:
        """Numbers of the equilibria of operator ``name`` (the state after it from any pose)."""
        return frozenset(e.index for e in self.equilibria if e.operator == name)

    def successor(self, state: frozenset | None, name: str) -> frozenset:
        """The state after operator ``name`` from ``state`` (None or the start: any pose)."""
        if state is None or is_start(state):
            return self.operator_equilibria(name)
        li = self.operators.index(name)
        return frozenset().union(*(self.table[e - 1][li] for e in state))

    def state_bits(self, state: frozenset) -> str:
        """State as the paper's binary string ("11000000": equilibria 1 and 2)."""
        return "".join("1" if e.index in state else "0" for e in self.equilibria)


def _wrap(theta: np.ndarray, period: float) -> np.ndarray:
    out = np.mod(theta, period)
    return np.where(out >= period - 1e-12, out - period, out)


def _theta_dist(a: np.ndarray, b: np.ndarray, period: float) -> np.ndarray:
    d = np.mod(a - b, period)
    return np.minimum(d, period - d)


def claim11_candidates(part: PlanarPart, op: Operator) -> np.ndarray:
    """``(K, 3)`` Claim 11 equilibrium candidates of ``op`` for ``part`` (see module docs)."""
    eq = find_equilibria(part)
    f, g = op.first, op.second
    p = f.line_intersection(g)
    out = []
    # base frame: line x = 0 (direction pi/2); a line at angle phi is it rotated by phi - pi/2, which
    # maps the base +x axis to -n; the offset reported along base x is therefore -offset along n
    for o_i in eq.stable_offset:  # f's orientation does not enter the final pose (g sets it)
        for th_j, o_j in zip(eq.stable, eq.stable_offset, strict=True):
            c = p - o_i * f.normal - o_j * g.normal
            out.append([c[0], c[1], th_j + g.angle - math.pi / 2])
    return np.array(out)


def _stable_after(part: PlanarPart, fld: SqueezeField) -> np.ndarray:
    """``(S, 2)``: (orientation, offset along n) of the stable equilibria in ``fld``."""
    eq = find_equilibria(part)
    return np.column_stack([eq.stable + fld.angle - math.pi / 2, -eq.stable_offset])


class GrammarPlanner:
    """Builds equilibria, the transition table and optimal plans for one part.

    Args:
        part: the planar part.
        vocabulary: squeeze fields by name (e.g. :func:`feedsim.chladni.fields.paper_vocabulary`).
        model: first-order model (its speed scales time only; equilibria and transitions do
            not depend on it).
        samples: start positions per stable equilibrium of the first field (module docs).
    """

    def __init__(
        self,
        part: PlanarPart,
        vocabulary: Mapping[str, SqueezeField],
        *,
        model: FirstOrderModel | None = None,
        samples: int = 41,
    ) -> None:
        self.part = part
        self.vocabulary = dict(vocabulary)
        self.operators = operators_from(self.vocabulary)
        if not self.operators:
            raise ValueError("the vocabulary has no orthogonal pair of squeeze lines (no finite field operator)")
        self.model = model or FirstOrderModel()
        self.samples = int(samples)
        self.period = 2.0 * math.pi / part.symmetry_order
        self.radius = float(part.radius_m)

    # -- simulation helpers -------------------------------------------------------------------
    def simulate(
        self, fields: Sequence[SqueezeField] | Sequence[Sequence[SqueezeField]], poses: np.ndarray
    ) -> np.ndarray:
        """Final poses ``(n, 3)`` after settling in each field of a sequence in turn, vectorised.

        ``fields`` is one sequence for all poses, or one sequence per pose (all the same length):
        then every pose runs in its own fields within the same batch.
        """
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        per_pose = len(fields) > 0 and not isinstance(fields[0], SqueezeField)
        sim = FirstOrderSimulator.for_part(self.part, len(poses), self.model)
        q = poses
        n_steps = len(fields[0]) if per_pose else len(fields)
        for k in range(n_steps):
            fld = SqueezeBatch([row[k] for row in fields]) if per_pose else fields[k]
            res = sim.settle(fld, q)
            if not res.settled.all():
                raise RuntimeError(f"first-order simulation did not settle in step {k + 1} ({fld.name})")
            q = res.poses
        return q

    def _starts(self, op: Operator) -> np.ndarray:
        """Start poses for the reachable-set simulation of ``op`` under its second field."""
        f, g = op.first, op.second
        p = f.line_intersection(g)
        r = self.radius
        d = np.concatenate([np.linspace(-1.5 * r, 1.5 * r, self.samples), [-4 * r, 4 * r]])
        out = []
        for th, o in _stable_after(self.part, f):
            for dd in d:
                c = p + o * f.normal + dd * g.normal
                out.append([c[0], c[1], th])
        return np.array(out)

    # -- the planner ----------------------------------------------------------------------------
    def equilibria(self) -> tuple[list[list[np.ndarray]], list[np.ndarray], float, float]:
        """Per operator: the simulated equilibria (poses) and their Claim 11 candidates.

        Returns ``(eqs, candidates, max_pos_err_m, max_theta_err_rad)``; raises RuntimeError if a
        simulated equilibrium is no Claim 11 candidate.
        """
        eqs, cands = [], []
        pe = te = 0.0
        starts = [self._perturbed(self._starts(op)) for op in self.operators]
        rows = [[op.second] for op, st in zip(self.operators, starts, strict=True) for _ in st]
        finals = self.simulate(rows, np.concatenate(starts))
        split = np.cumsum([len(st) for st in starts])[:-1]
        for op, final in zip(self.operators, np.split(finals, split), strict=True):
            cand = claim11_candidates(self.part, op)
            poses = self._distinct(final)
            for q in poses:
                k, dp, dt = self._nearest(cand, q)
                if dp > POS_TOL_M or dt > THETA_TOL:
                    raise RuntimeError(
                        f"operator {op.name}: simulated equilibrium {q.tolist()} is no Claim 11 candidate "
                        f"(nearest off by {dp:.3g} m, {dt:.3g} rad)"
                    )
                pe, te = max(pe, dp), max(te, dt)
            eqs.append(poses)
            cands.append(cand)
        return eqs, cands, pe, te

    def _distinct(self, poses: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for q in poses:
            q = np.array([q[0], q[1], float(_wrap(q[2], self.period))])
            if not any(self._same(q, o) for o in out):
                out.append(q)
        out.sort(key=lambda q: (round(q[2], 6), round(q[0], 6), round(q[1], 6)))
        return out

    def _same(self, a: np.ndarray, b: np.ndarray) -> bool:
        return (
            math.hypot(a[0] - b[0], a[1] - b[1]) <= POS_TOL_M
            and float(_theta_dist(a[2], b[2], self.period)) <= THETA_TOL
        )

    def _nearest(self, cand: np.ndarray, q: np.ndarray) -> tuple[int, float, float]:
        dp = np.hypot(cand[:, 0] - q[0], cand[:, 1] - q[1])
        dt = _theta_dist(cand[:, 2], q[2], self.period)
        k = int(np.argmin(dp / POS_TOL_M + dt / THETA_TOL))
        return k, float(dp[k]), float(dt[k])

    def _perturbed(self, poses: np.ndarray) -> np.ndarray:
        """Each start twice, turned by -PERTURB_RAD and +PERTURB_RAD: a start exactly on an
        unstable equilibrium of the next field has both outcomes (measure zero otherwise)."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        out = np.repeat(poses, 2, axis=0)
        out[0::2, 2] -= PERTURB_RAD
        out[1::2, 2] += PERTURB_RAD
        return out

    def transition_table(self, eqs: list[list[np.ndarray]]) -> tuple[list[list[frozenset]], list[list[np.ndarray]]]:
        """``(table, eqs)``: ``table[e - 1][l]`` the set of equilibrium numbers reached from
        equilibrium e by operator l (one element unless e sits on an unstable equilibrium of a
        field of l).  One vectorised batch per operator; ``eqs`` grows if a final pose is new."""
        eqs = [list(e) for e in eqs]
        for _ in range(10):
            starts = self._perturbed(np.array([q for e in eqs for q in e]))
            offsets = np.cumsum([0] + [len(e) for e in eqs])
            cols = []
            grown = False
            rows = [op.fields for op in self.operators for _ in starts]
            finals = np.split(self.simulate(rows, np.tile(starts, (len(self.operators), 1))), len(self.operators))
            for li, final in enumerate(finals):
                col = []
                for q in final:
                    q = np.array([q[0], q[1], float(_wrap(q[2], self.period))])
                    hit = [k for k, o in enumerate(eqs[li]) if self._same(q, o)]
                    if not hit:
                        eqs[li].append(q)
                        grown = True
                        break
                    col.append(int(offsets[li] + hit[0] + 1))
                if grown:
                    break
                cols.append(col)
            if not grown:
                n = len(starts) // 2
                table = [
                    [frozenset({cols[li][2 * e], cols[li][2 * e + 1]}) for li in range(len(cols))] for e in range(n)
                ]
                return table, eqs
        raise RuntimeError("transition table did not close after 10 rounds")

    def plan(self, *, max_equilibria: int | None = None) -> GrammarResult:
        """Equilibria, transition table and the breadth-first search (Proposition 13).

        ``max_equilibria``: refuse (InputError) vocabularies whose operators have more
        equilibria in total than this (the search visits up to m 2^E states).
        """
        eqs, cands, pe, te = self.equilibria()
        total = sum(len(e) for e in eqs)
        if max_equilibria is not None and total > max_equilibria:
            raise InputError(
                f"part {self.part.name}: {total} equilibria over {len(eqs)} operators; the exhaustive search "
                f"accepts at most {max_equilibria}"
            )
        table, eqs = self.transition_table(eqs)
        numbered: list[Equilibrium] = []
        first_of: dict[str, frozenset] = {}
        idx = 1
        for op, poses, cand in zip(self.operators, eqs, cands, strict=True):
            members = []
            for q in poses:
                k, _, _ = self._nearest(cand, q)
                pred = np.array([cand[k, 0], cand[k, 1], float(_wrap(cand[k, 2], self.period))])
                numbered.append(Equilibrium(idx, op.name, q, pred))
                members.append(idx)
                idx += 1
            first_of[op.name] = frozenset(members)
        names = [op.name for op in self.operators]
        start = frozenset({0})  # sentinel: "any pose"
        parents: dict = {start: (None, "")}
        order = [start]
        queue = deque([start])
        while queue:  # the whole reachable graph (the proof when no plan exists)
            s = queue.popleft()
            for li, name in enumerate(names):
                nxt = first_of[name] if s == start else frozenset().union(*(table[e - 1][li] for e in s))
                if nxt not in parents:
                    parents[nxt] = (s, name)
                    order.append(nxt)
                    queue.append(nxt)
        # BFS order is by depth, so the first single-equilibrium state has an optimal plan
        goal = next((st for st in order if st != start and len(st) == 1), None)
        plan = None
        final = None
        if goal is not None:
            plan = []
            s = goal
            while parents[s][0] is not None:
                plan.append(parents[s][1])
                s = parents[s][0]
            plan.reverse()
            final = next(iter(goal))
        res = GrammarResult(
            part=self.part.name,
            period=self.period,
            operators=names,
            equilibria=numbered,
            table=table,
            plan=plan,
            final=final,
            states=order,
            parents=parents,
            max_claim11_error=(pe, te),
            operator_fields={op.name: (op.first.name, op.second.name) for op in self.operators},
        )
        return res


START_LABEL = "any pose"


def is_start(state: frozenset) -> bool:
    """Whether ``state`` is the search's start ("any pose")."""
    return state == frozenset({0})
