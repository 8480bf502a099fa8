"""A Graphviz view of a program's behavior networks: one cluster per network template.

Link kinds are drawn as ordering (solid), enabling (dashed) and permanent (bold); a step
that runs a network points at that network's cluster with a dotted edge.
"""

from __future__ import annotations

from bnet import ir

_LINK_STYLE = {"ordering": "solid", "enabling": "dashed", "permanent": "bold"}


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def emit_dot(program: ir.Program) -> str:
    titles = {task.network: f"{task.id} ({task.priority}): {task.title}" for task in program.tasks}
    lines = [
        "digraph bnet {",
        "  compound=true;",
        "  rankdir=LR;",
        '  node [shape=box, style="rounded,filled", fillcolor="#eef3fb", fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize=10];',
    ]
    first_node: dict[str, str] = {}
    for index, network in enumerate(program.networks):
        first_node[network.id] = f"n{index}_0"
    for index, network in enumerate(program.networks):
        lines.append(f"  subgraph cluster_{index} {{")
        lines.append(f"    label={_quote(titles.get(network.id, network.id))};")
        for node in network.nodes:
            shape = ", shape=folder" if node.metabehavior.kind == "network" else ""
            lines.append(f"    n{index}_{node.index} [label={_quote(node.label)}{shape}];")
        for link in network.links:
            style = _LINK_STYLE[link.kind]
            lines.append(
                f"    n{index}_{link.source} -> n{index}_{link.target} "
                f"[style={style}, label={_quote(link.kind)}];"
            )
        lines.append("  }")
    for index, network in enumerate(program.networks):
        for node in network.nodes:
            if node.metabehavior.kind == "network":
                target_index = next(
                    i
                    for i, other in enumerate(program.networks)
                    if other.id == node.metabehavior.id
                )
                lines.append(
                    f"  n{index}_{node.index} -> {first_node[node.metabehavior.id]} "
                    f"[style=dotted, lhead=cluster_{target_index}];"
                )
    lines.append("}")
    return "\n".join(lines) + "\n"
