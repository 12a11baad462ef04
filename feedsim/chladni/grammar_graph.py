"""The state transition graph of a manipulation grammar (Fig. 20): networkx graph, DOT text, PNG.

Nodes are the reachable states (sets of possible equilibria) as the paper's bit strings, the
start ("any pose") drawn as all ones; edges are the breadth-first spanning tree (each state's
shortest way in), labelled with the operator.  States with one equilibrium (a unique pose) are
drawn double-bordered and green.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx

from feedsim.chladni.grammar import GrammarResult, is_start


def _label(res: GrammarResult, state: frozenset) -> str:
    if is_start(state):
        return "1" * len(res.equilibria) + "\n(any pose)"
    return res.state_bits(state)


def state_graph(res: GrammarResult) -> nx.DiGraph:
    """Spanning tree of the reachable states: node attributes ``label``, ``depth``, ``unique``;
    edge attribute ``operator``."""
    g = nx.DiGraph()
    depth: dict[frozenset, int] = {}
    for s in res.states:
        parent, op = res.parents[s]
        depth[s] = 0 if parent is None else depth[parent] + 1
        g.add_node(s, label=_label(res, s), depth=depth[s], unique=(not is_start(s) and len(s) == 1))
        if parent is not None:
            g.add_edge(parent, s, operator=op)
    return g


def to_dot(res: GrammarResult) -> str:
    """Graphviz DOT text of :func:`state_graph` (render with ``dot -Tpng``)."""
    g = state_graph(res)
    ids = {s: f"s{i}" for i, s in enumerate(res.states)}
    lines = [
        f'digraph "grammar {res.part}" {{',
        "  rankdir=TB;",
        '  node [shape=box, fontname="monospace"];',
    ]
    for s, a in g.nodes(data=True):
        extra = ', peripheries=2, color="darkgreen"' if a["unique"] else ""
        lab = a["label"].replace("\n", "\\n")
        lines.append(f'  {ids[s]} [label="{lab}"{extra}];')
    for u, v, a in g.edges(data=True):
        lines.append(f'  {ids[u]} -> {ids[v]} [label="{a["operator"]}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def plot_state_graph(res: GrammarResult, path: str | Path) -> Path:
    """Draw :func:`state_graph` by depth (top: any pose) to ``path`` (PNG or SVG), atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from feedsim.outputs import save_figure

    g = state_graph(res)
    by_depth: dict[int, list] = {}
    for s in res.states:
        by_depth.setdefault(g.nodes[s]["depth"], []).append(s)
    width = max(len(v) for v in by_depth.values())
    pos = {}
    for d, nodes in by_depth.items():
        for i, s in enumerate(nodes):
            pos[s] = ((i + 0.5) / len(nodes) * width, -d)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * width), 1.3 * (len(by_depth) + 1)))
    for u, v, a in g.edges(data=True):
        (x0, y0), (x1, y1) = pos[u], pos[v]
        ax.annotate("", xy=(x1, y1 + 0.18), xytext=(x0, y0 - 0.18), arrowprops={"arrowstyle": "->", "color": "0.4"})
        ax.text(
            0.5 * (x0 + x1),
            0.5 * (y0 + y1),
            a["operator"],
            fontsize=8,
            color="tab:blue",
            ha="center",
            va="center",
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none"},
        )
    for s, a in g.nodes(data=True):
        x, y = pos[s]
        uniq = a["unique"]
        ax.text(
            x,
            y,
            a["label"],
            family="monospace",
            fontsize=8,
            ha="center",
            va="center",
            bbox={
                "boxstyle": "round",
                "fc": "#d9f2d9" if uniq else "white",
                "ec": "darkgreen" if uniq else "0.3",
                "lw": 2.0 if uniq else 1.0,
            },
        )
    ax.set_xlim(-0.2, width + 0.2)
    ax.set_ylim(-len(by_depth) + 0.4, 0.6)
    ax.axis("off")
    plan = " ".join(res.plan) if res.plan else "none exists"
    ax.set_title(f"{res.part}: reachable states ({len(res.states)}), shortest plan: {plan}", fontsize=10)
    return save_figure(fig, path, what="--png")
