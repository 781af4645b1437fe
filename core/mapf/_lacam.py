"""LaCAM and LaCAM*: search over configurations with lazily added constraints.

LaCAM (Okumura, AAAI 2023) runs a depth-first search whose nodes are configurations (one
cell per agent). A node's successors are generated one at a time: each carries a
constraint tree over "agent ``order[d]`` moves to cell ``v``" for depth ``d``, popped
breadth first; PIBT (``_pibt.pibt_step``) fills in the unconstrained agents. Because the
trees eventually enumerate every joint move, the search is complete: it finds a plan
whenever one exists and proves there is none otherwise. LaCAM* (Okumura, IJCAI 2023) keeps
searching after the first plan, pruning nodes whose cost-plus-heuristic cannot beat it
and propagating cheaper costs through the graph of configurations found (Dijkstra), so
the plan's sum of loss (moves not spent waiting on one's goal) converges to the optimum.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

from ._pibt import make_rng, make_work, pibt_step

#: Chance of jumping back to the start node instead of a configuration seen before
#: (LaCAM*'s random restarts, which keep it from circling in one region).
RESTART_RATE = 0.001
_EMPTY = np.empty(0, dtype=np.int32)


class _Constraint:
    """A low-level node: agents ``who`` (in the node's order) must move to ``where``."""

    __slots__ = ("where", "who")

    def __init__(self, who: np.ndarray, where: np.ndarray):
        self.who = who
        self.where = where


class _Node:
    """A high-level node: a configuration, how it was reached, and its constraint tree."""

    __slots__ = ("config", "f", "g", "h", "neighbours", "order", "parent", "priority", "tree")

    def __init__(self, config, parent, g, h, priority):
        self.config = config
        self.parent = parent
        self.g = g
        self.h = h
        self.f = g + h
        self.priority = priority
        # agents in decreasing priority, ties by index (stable)
        self.order = np.argsort(-priority, kind="stable").astype(np.int32)
        self.tree = deque([_Constraint(_EMPTY, _EMPTY)])
        self.neighbours: set[_Node] = set()
        if parent is not None:
            parent.neighbours.add(self)


class LaCAM:
    """One search; :meth:`run` returns the configurations start to goal, or None."""

    def __init__(self, nbr, deg, dist, starts, goals, *, seed: int = 0, swap: bool = True):
        self.nbr, self.deg, self.dist = nbr, deg, dist
        self.starts, self.goals = starts, goals
        self.n_agents = len(starts)
        self.work = make_work(len(nbr), self.n_agents)
        self.rng = make_rng(seed)
        self.py_rng = np.random.default_rng(seed)
        self.swap = swap
        self.agent_rows = np.arange(self.n_agents)
        self.goal_key = goals.tobytes()
        self.nodes = 0
        self.exhausted = False  # True once every configuration worth a look was expanded

    def h(self, config) -> int:
        return int(self.dist[self.agent_rows, config].sum(dtype=np.int64))

    def edge_cost(self, a, b) -> int:
        """Agents not resting on their goal during the move ``a -> b`` (sum of loss)."""
        return int(np.count_nonzero((a != self.goals) | (b != self.goals)))

    def child_priority(self, parent: _Node, config) -> np.ndarray:
        """PIBT's priorities: +1 a tick away from the goal, back to the fraction on it."""
        p = parent.priority
        return np.where(config != self.goals, p + 1.0, p - np.floor(p))

    def expand(self, node: _Node, c: _Constraint) -> None:
        """Add ``c``'s children: the next agent of ``node.order`` at each cell it may take."""
        depth = len(c.who)
        if depth >= self.n_agents:
            return
        i = node.order[depth]
        here = node.config[i]
        cells = [int(u) for u in self.nbr[here] if u >= 0]
        cells.append(int(here))
        self.py_rng.shuffle(cells)
        who = np.append(c.who, np.int32(i))
        for u in cells:
            node.tree.append(_Constraint(who, np.append(c.where, np.int32(u))))

    def rewrite(self, source: _Node, target: _Node, goal: _Node | None, stack: list) -> None:
        """Record ``source -> target`` and propagate any cheaper cost (Dijkstra)."""
        source.neighbours.add(target)
        queue = deque([source])
        while queue:
            a = queue.popleft()
            for b in a.neighbours:
                g = a.g + self.edge_cost(a.config, b.config)
                if g < b.g:
                    b.g = g
                    b.f = g + b.h
                    b.parent = a
                    queue.append(b)
                    if goal is not None and b.f < goal.f:
                        stack.append(b)

    def run(self, deadline: float, *, anytime: bool) -> list[np.ndarray] | None:
        init = self.starts.copy()
        first = self.dist[self.agent_rows, init] / max(self.n_agents, 1)
        start = _Node(init, None, 0, self.h(init), first.astype(np.float64))
        explored = {init.tobytes(): start}
        stack = [start]
        goal: _Node | None = None
        q_to = np.empty(self.n_agents, dtype=np.int32)
        while stack:
            if time.perf_counter() > deadline:
                break
            node = stack[-1]
            if not node.tree:
                stack.pop()
                continue
            if goal is not None and node.f >= goal.f:
                stack.pop()
                continue
            if goal is None and node.config.tobytes() == self.goal_key:
                goal = node
                if not anytime:
                    break
                continue
            c = node.tree.popleft()
            self.expand(node, c)
            ok = pibt_step(
                node.config,
                node.order,
                c.who,
                c.where,
                self.nbr,
                self.deg,
                self.dist,
                self.goals,
                self.work,
                self.rng,
                self.swap,
                q_to,
            )
            if not ok:
                continue
            key = q_to.tobytes()
            known = explored.get(key)
            if known is not None:
                self.rewrite(node, known, goal, stack)
                jump = start if self.py_rng.random() < RESTART_RATE else known
                if goal is None or jump.f < goal.f:
                    stack.append(jump)
            else:
                config = q_to.copy()
                g = node.g + self.edge_cost(node.config, config)
                new = _Node(config, node, g, self.h(config), self.child_priority(node, config))
                explored[key] = new
                self.nodes += 1
                if goal is None or new.f < goal.f:
                    stack.append(new)
        else:
            # ran dry: without a plan none exists; with one (anytime), none is cheaper
            self.exhausted = True
        if goal is None:
            return None
        out = []
        node = goal
        while node is not None:
            out.append(node.config)
            node = node.parent
        return out[::-1]
