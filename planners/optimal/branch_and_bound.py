"""Best-first disjunctive branch-and-bound: a convex program plus "at least one face of each disjunction holds".

The problem (the OPT* MIQP without its binaries, thesis ch. 7):

    min ½ xᵀPx + qᵀx  s.t.  A x + s = b, s ∈ {0}^z × R₊^l × SOC × ... (Clarabel's form)
                            for every disjunction d: G_f x <= h_f for at least one face f of d

A node fixes one face of some disjunctions; its relaxation is the convex
program with those faces as extra rows and every other disjunction dropped,
so its optimum is a lower bound on every point the node covers. A node whose
solution meets every disjunction (within ``tolerance``) is feasible: an
incumbent. Otherwise the most violated disjunction (largest min_f of
G_f x - h_f) is branched on, one child per face, nearest to holding first;
child k requires face k and the closed complements G_g x >= h_g of the faces
g before it, so that the children overlap only on boundaries (symmetry
breaking: a point meeting several faces is searched once). Every feasible
point lies in some child, so the search is exhaustive and the result is exact
to ``gap``. Until the first incumbent the search dives depth first from the
open node of lowest bound (a dive that meets an infeasible node ends there and
the next starts from the then lowest bound); after it, it takes the open node
of lowest bound, and it stops when no open node can beat the incumbent by more
than the relative ``gap``. The relaxations are solved by
Clarabel (interior point, tolerances 1e-8), one solver per node; a node's
bound is the smaller of Clarabel's primal and dual objectives.

No big-M and no binaries: every node is a small convex program solved to
1e-8, where an LP-based MINLP solver (SCIP) works on linear outer
approximations of the cones and the quadratic objective.
"""

from __future__ import annotations

import dataclasses
import enum
import heapq
import itertools
import math
import time

import numpy as np
import scipy.sparse as sp

#: Violation (in the units of G x - h; m for unit normals) below which a face counts as met.
FACE_TOLERANCE = 1e-6


class SearchStatus(enum.Enum):
    """How a search ended."""

    OPTIMAL = "optimal"  # incumbent within the gap of the best open bound
    INFEASIBLE = "infeasible"  # every node's relaxation infeasible
    TIME_LIMIT = "time_limit"  # deadline passed (an incumbent may exist)
    NUMERICAL = "numerical"  # a relaxation could not be solved, so a node could be neither pruned nor branched


@dataclasses.dataclass(frozen=True)
class ConicProgram:
    """min ½ xᵀPx + qᵀx s.t. A x + s = b, s in ``zero`` equalities, ``nonneg`` inequalities, then ``soc`` cones.

    P is upper triangular (Clarabel's convention); ``offset`` is the objective's constant term.
    """

    P: sp.csc_matrix
    q: np.ndarray
    A: sp.csr_matrix
    b: np.ndarray
    zero: int
    nonneg: int
    soc: tuple[int, ...]
    offset: float = 0.0

    @property
    def size(self) -> int:
        return int(self.q.shape[0])

    @classmethod
    def from_cvxpy(cls, problem: object) -> tuple[ConicProgram, dict[int, int]]:
        """Clarabel's data of the convex cvxpy ``problem`` (no Parameters) and each variable's first column, by id.

        cvxpy stacks a variable column-major (Fortran order) from its first column.

        Raises:
            ValueError: the problem needs a cone other than zero, nonnegative and second-order, or bounds.
        """
        import cvxpy as cp

        data, _, _ = problem.get_problem_data(cp.CLARABEL)
        dims = data["dims"]
        if dims.exp or dims.psd or dims.p3d or getattr(dims, "pnd", None) or data.get("lower_bounds") is not None:
            raise ValueError("branch_and_bound handles zero, nonnegative and second-order cones only")
        parametrised = data[cp.settings.PARAM_PROB]
        offset = float(parametrised.apply_parameters()[1])
        size = data["c"].shape[0]
        P = sp.triu(data["P"]).tocsc() if "P" in data else sp.csc_matrix((size, size))
        program = cls(
            P, np.asarray(data["c"], dtype=float), sp.csr_matrix(data["A"]), np.asarray(data["b"], dtype=float),
            int(dims.zero), int(dims.nonneg), tuple(int(s) for s in dims.soc), offset,
        )
        return program, dict(parametrised.var_id_to_col)


@dataclasses.dataclass(frozen=True)
class Disjunctions:
    """Faces G x <= h; disjunction d has the rows ``start[d]:start[d+1]``, of which one at least must hold."""

    G: sp.csr_matrix
    h: np.ndarray
    start: np.ndarray

    @property
    def count(self) -> int:
        return int(self.start.shape[0] - 1)

    def violations(self, x: np.ndarray, h: np.ndarray | None = None) -> np.ndarray:
        """Per disjunction, min over its faces of G_f x - h_f (<= 0: met); ``h`` overrides the right sides."""
        if self.count == 0:
            return np.zeros(0)
        return np.minimum.reduceat(self.G @ x - (self.h if h is None else h), self.start[:-1])


@dataclasses.dataclass(frozen=True)
class SearchOutcome:
    """What :func:`branch_and_bound` found: status, best x and its objective (or None), proven bound, gap, nodes."""

    status: SearchStatus
    x: np.ndarray | None
    objective: float | None
    bound: float
    gap: float | None
    nodes: int
    reason: str = ""


@dataclasses.dataclass(order=True)
class _Node:
    bound: float
    depth: int  # negated depth: deeper nodes first among equal bounds
    order: int
    faces: tuple[int, ...] = dataclasses.field(compare=False)  # row f: face f holds; ~f: it does not


def relative_gap(objective: float, bound: float) -> float:
    """(objective - bound) / |objective| (0 when they meet, inf when no bound)."""
    if not math.isfinite(bound):
        return math.inf
    return max(0.0, objective - bound) / max(abs(objective), 1e-12)


def _stack_rows(blocks: list[sp.csr_matrix]) -> sp.csr_matrix:
    """The CSR blocks one above the other (scipy's vstack goes through COO and costs milliseconds)."""
    indptr = [np.zeros(1, dtype=np.int64)]
    total = 0
    for block in blocks:
        indptr.append(block.indptr[1:].astype(np.int64) + total)
        total += block.nnz
    data = np.concatenate([block.data for block in blocks])
    indices = np.concatenate([block.indices for block in blocks])
    shape = (sum(block.shape[0] for block in blocks), blocks[0].shape[1])
    return sp.csr_matrix((data, indices, np.concatenate(indptr)), shape=shape)


class _Relaxations:
    """Solves the program with a chosen set of face rows added to its inequalities."""

    def __init__(self, program: ConicProgram, disjunctions: Disjunctions) -> None:
        import clarabel

        self.clarabel = clarabel
        self.program = program
        self.disjunctions = disjunctions
        split = program.zero + program.nonneg
        self.head, self.tail = program.A[:split], program.A[split:]
        self.b_head, self.b_tail = program.b[:split], program.b[split:]
        self.settings = clarabel.DefaultSettings()
        self.settings.verbose = False

    def solve(self, faces: tuple[int, ...], h: np.ndarray) -> tuple[str, float, float, np.ndarray | None]:
        """('solved' | 'infeasible' | 'failed', lower bound, objective, x) of the relaxation with ``faces``."""
        program, clarabel = self.program, self.clarabel
        holds = [f for f in faces if f >= 0]
        fails = [~f for f in faces if f < 0]
        G = self.disjunctions.G
        A = _stack_rows([self.head, G[holds], -G[fails], self.tail]).tocsc()
        b = np.concatenate([self.b_head, h[holds], -h[fails], self.b_tail])
        cones = [clarabel.ZeroConeT(program.zero), clarabel.NonnegativeConeT(program.nonneg + len(faces))]
        cones += [clarabel.SecondOrderConeT(size) for size in program.soc]
        solution = clarabel.DefaultSolver(program.P, program.q, A, b, cones, self.settings).solve()
        status = solution.status
        if status in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
            bound = min(solution.obj_val, solution.obj_val_dual) + program.offset
            return "solved", bound, solution.obj_val + program.offset, np.asarray(solution.x)
        if status in (clarabel.SolverStatus.PrimalInfeasible, clarabel.SolverStatus.AlmostPrimalInfeasible):
            return "infeasible", math.inf, math.inf, None
        return "failed", -math.inf, -math.inf, None


def _end_dive(queue: list[_Node], dive: list[_Node]) -> tuple[list[_Node], list[_Node]]:
    """The open nodes of an abandoned dive moved to the best-first queue."""
    if not dive:
        return queue, dive
    merged = queue + dive
    heapq.heapify(merged)
    return merged, []


def branch_and_bound(
    program: ConicProgram,
    disjunctions: Disjunctions,
    *,
    h: np.ndarray | None = None,
    gap: float = 1e-4,
    deadline: float | None = None,
    tolerance: float = FACE_TOLERANCE,
) -> SearchOutcome:
    """Minimise ``program`` subject to ``disjunctions`` (module docstring); ``h`` overrides the faces' right sides.

    ``gap`` is the relative optimality gap at which the search stops, ``deadline`` a
    ``time.perf_counter()`` instant. Disjunctions with a single face hold at every node.
    """
    h = disjunctions.h if h is None else np.asarray(h, dtype=float)
    relaxations = _Relaxations(program, disjunctions)
    sizes = np.diff(disjunctions.start)
    order = itertools.count()
    single = tuple(int(disjunctions.start[d]) for d in np.flatnonzero(sizes == 1))
    dive = [_Node(-math.inf, 0, next(order), single)]  # depth first until the first incumbent
    queue: list[_Node] = []
    best_x: np.ndarray | None = None
    best = math.inf
    nodes = failed = 0

    def lowest() -> float:
        return min([n.bound for n in dive] + ([queue[0].bound] if queue else []) + [best])

    while dive or queue:
        if best_x is not None and (not queue or relative_gap(best, queue[0].bound) <= gap):
            break
        if deadline is not None and time.perf_counter() >= deadline:
            bound = lowest()
            return SearchOutcome(
                SearchStatus.TIME_LIMIT, best_x, best if best_x is not None else None, bound,
                relative_gap(best, bound) if best_x is not None else None, nodes, "time limit",
            )
        node = dive.pop() if dive else heapq.heappop(queue)
        state, bound, value, x = relaxations.solve(node.faces, h)
        nodes += 1
        if state != "solved" or (best_x is not None and relative_gap(best, bound) <= gap):
            failed += state == "failed"
            queue, dive = _end_dive(queue, dive)  # a dead end: the next dive starts from the best open node
            continue
        violation = disjunctions.violations(x, h)  # the node's own faces hold (to Clarabel's 1e-8)
        worst = int(np.argmax(violation)) if violation.size else -1
        if worst < 0 or violation[worst] <= tolerance:
            if value < best:
                best, best_x = value, x
            queue, dive = _end_dive(queue, dive)  # from now on best bound first
            continue
        faces = np.arange(disjunctions.start[worst], disjunctions.start[worst + 1])
        faces = faces[np.argsort(disjunctions.G[faces] @ x - h[faces], kind="stable")]  # nearest to holding first
        children = [
            _Node(bound, node.depth - 1, next(order), node.faces + tuple(~int(g) for g in faces[:k]) + (int(f),))
            for k, f in enumerate(faces)
        ]
        if best_x is None:  # the nearest face on top of the stack
            dive += children[::-1]
        else:
            for child in children:
                heapq.heappush(queue, child)
    if failed:
        reason = f"{failed} node relaxation(s) failed numerically; the incumbent is not proven optimal"
        objective = best if best_x is not None else None
        return SearchOutcome(SearchStatus.NUMERICAL, best_x, objective, -math.inf, None, nodes, reason)
    if best_x is None:
        return SearchOutcome(SearchStatus.INFEASIBLE, None, None, math.inf, None, nodes, "every branch is infeasible")
    bound = lowest()
    return SearchOutcome(SearchStatus.OPTIMAL, best_x, best, bound, relative_gap(best, bound), nodes)
