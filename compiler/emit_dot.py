"""A Graphviz view of a program, read from the top: the users and the postures with which they
request tasks; the tasks in order (T0 … Tn), one cluster per network with its steps from left
to right; then each fusion primitive as an HTML-like table of its behaviors, their
preconditions, its BAC table (eq. 1) and its goal.

Link kinds are drawn as ordering (solid), enabling (dashed) and permanent (bold); a step that
runs a network points at that network's cluster with a dotted edge; a step that runs a fusion
primitive bears its name, which heads the primitive's table.  One font throughout.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from itertools import pairwise

from bnet import ir

from .expr_text import expression_text

FONT = "Helvetica"
TABLES_PER_ROW = 4
_LINK_STYLE = {"ordering": "solid", "enabling": "dashed", "permanent": "bold"}


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _ordered_networks(program: ir.Program) -> list[ir.Network]:
    """The tasks' networks in the tasks' order, then the networks they use."""
    by_id = {network.id: network for network in program.networks}
    first = [by_id[task.network] for task in program.tasks if task.network in by_id]
    return first + [network for network in program.networks if network not in first]


def fusion_table(fusion: ir.Fusion, behaviors: dict[str, ir.Behavior]) -> str:
    """The fusion primitive as a Graphviz HTML-like label: a header, one column per behavior
    (its precondition under its name), one row per BAC index (with its bits, the first
    behavior the most significant), and the goal."""
    width = len(fusion.behaviors) + 1
    rows = [
        '<table border="0" cellborder="1" cellspacing="0" cellpadding="3">',
        f'<tr><td colspan="{width}" bgcolor="#dde6f3"><b>fusion {escape(fusion.id)}</b></td></tr>',
    ]
    heads = ["<td><b>BAC</b></td>"]
    for name in fusion.behaviors:
        behavior = behaviors.get(name)
        when = expression_text(behavior.precondition) if behavior else ""
        heads.append(
            f'<td><b>{escape(name)}</b><br/><font point-size="9">when {escape(when)}</font></td>'
        )
    rows.append("<tr>" + "".join(heads) + "</tr>")
    for index, weights in enumerate(fusion.weights):
        bits = format(index, f"0{len(fusion.behaviors)}b")
        cells = "".join(f"<td>{weight:g}</td>" for weight in weights)
        rows.append(f'<tr><td align="left">{index} ({bits})</td>{cells}</tr>')
    goal = escape(expression_text(fusion.goal))
    rows.append(f'<tr><td colspan="{width}" align="left">goal: {goal}</td></tr>')
    rows.append("</table>")
    return "<" + "".join(rows) + ">"


def _user_table(user: ir.User) -> str:
    rows = [
        '<table border="0" cellborder="1" cellspacing="0" cellpadding="3" bgcolor="#fdf1dc">',
        f'<tr><td colspan="2"><b>{escape(user.title)} ({escape(user.name)})</b></td></tr>',
    ]
    rows += [
        f'<tr><td align="left">{escape(b.posture)}</td><td>{escape(b.task)}</td></tr>'
        for b in user.requests
    ]
    rows.append("</table>")
    return "<" + "".join(rows) + ">"


def _cluster(index: int, network: ir.Network, title: str) -> list[str]:
    label = title if network.goal is None else f"{title}\\ngoal: {expression_text(network.goal)}"
    lines = [f"  subgraph cluster_{index} {{", f"    label={_quote(label)};"]
    for node in network.nodes:
        shape = ", shape=folder" if node.metabehavior.kind == "network" else ""
        lines.append(f"    n{index}_{node.index} [label={_quote(node.label)}{shape}];")
    if network.nodes:
        lines.append(
            "    { rank=same; " + " ".join(f"n{index}_{n.index};" for n in network.nodes) + " }"
        )
    for link in network.links:
        lines.append(
            f"    n{index}_{link.source} -> n{index}_{link.target} "
            f"[style={_LINK_STYLE[link.kind]}, label={_quote(link.kind)}];"
        )
    lines.append("  }")
    return lines


def _stacked(names: Sequence[str]) -> list[str]:
    """Invisible edges that put each of `names` one rank below the one before."""
    return [f"  {a} -> {b} [style=invis, weight=10];" for a, b in pairwise(names)]


def emit_dot(program: ir.Program) -> str:
    networks = _ordered_networks(program)
    cluster_of = {network.id: index for index, network in enumerate(networks)}
    titles = {task.network: f"{task.id} ({task.priority}): {task.title}" for task in program.tasks}
    lines = [
        "digraph bnet {",
        "  compound=true;",
        "  newrank=true;",
        f"  graph [fontname={_quote(FONT)}, labeljust=l, nodesep=0.3, ranksep=0.35];",
        '  node [shape=box, style="rounded,filled", fillcolor="#eef3fb", '
        f"fontname={_quote(FONT)}];",
        f"  edge [fontname={_quote(FONT)}, fontsize=10];",
    ]
    users = [f"user_{number}" for number in range(len(program.users))]
    for name, user in zip(users, program.users, strict=True):
        lines.append(f"  {name} [shape=plain, style=solid, label={_user_table(user)}];")
    if users:
        lines.append("  { rank=same; " + " ".join(f"{name};" for name in users) + " }")
    for index, network in enumerate(networks):
        lines += _cluster(index, network, titles.get(network.id, network.id))
    firsts = [f"n{index}_{n.nodes[0].index}" for index, n in enumerate(networks) if n.nodes]
    lines += _stacked(users[:1] + firsts)
    lines += _subnetwork_edges(networks, cluster_of)
    lines += _fusion_tables(program, firsts[-1:])
    lines.append("}")
    return "\n".join(lines) + "\n"


def _subnetwork_edges(networks: list[ir.Network], cluster_of: dict[str, int]) -> list[str]:
    lines = []
    for index, network in enumerate(networks):
        for node in network.nodes:
            used = node.metabehavior
            if used.kind == "network" and used.id in cluster_of and networks[cluster_of[used.id]]:
                target = cluster_of[used.id]
                lines.append(
                    f"  n{index}_{node.index} -> n{target}_{networks[target].nodes[0].index} "
                    f"[style=dotted, lhead=cluster_{target}, constraint=false];"
                )
    return lines


def _fusion_tables(program: ir.Program, above: list[str]) -> list[str]:
    """The fusion primitives' tables below the tasks, `TABLES_PER_ROW` to a row."""
    behaviors = {behavior.id: behavior for behavior in program.behaviors}
    lines = []
    names = [f"fusion_{number}" for number in range(len(program.fusions))]
    for name, fusion in zip(names, program.fusions, strict=True):
        lines.append(
            f"  {name} [shape=plain, style=solid, label={fusion_table(fusion, behaviors)}];"
        )
    rows = [names[i : i + TABLES_PER_ROW] for i in range(0, len(names), TABLES_PER_ROW)]
    for row in rows:
        lines.append("  { rank=same; " + " ".join(f"{name};" for name in row) + " }")
    lines += _stacked(above + [row[0] for row in rows])
    return lines
