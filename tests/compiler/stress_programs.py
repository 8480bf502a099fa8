"""The common head of the large and deep generated programs that the compiler's tests and
`benchmarks/compile.py` feed it: std imports, a visit fusion, the idle task and one user."""

PRELUDE = """\
# bnet: allow-file W101
# bnet: allow-file W102
from std import goal_attraction, space_attraction, visible, near, kneeling
behavior seek(t: target) = goal_attraction(goal: t) when visible(t)
behavior explore = space_attraction()
fusion visit(t: target) {
    uses seek(t)
    weights { default: 1.0 }
    goal near(t, 1.0 m)
}
fusion wander {
    uses explore
    weights { default: 1.0 }
    goal false
}
task T0 { priority low idle wander }
user ann {
    clothing { hair: black, skin: tan, shirt: red, trousers: navy, shoes: black }
    kneeling -> T1
}
"""
