"""The judge: a run scored from its two records alone, the ground truth and the robot's trace.

People's requests come from the truth (who showed which posture where and when), the robot's
decisions from its trace.  An independent model of the control module's rules (`rules.py`,
written apart from `bnet.runtime`'s scheduler and attention on purpose: a shared bug would
otherwise agree with itself) says what the robot should have decided given the requests it
recognised, and the two are compared decision by decision.

- `spec`: the facts of the program the judge needs (priorities, queue policy, bindings, the
  interaction windows), stored in run.json so a run folder judges on its own.
- `records`: reading a run folder's run.json, trace.jsonl and truth.jsonl.
- `requests`: requests made (truth) matched to requests recognised (trace); latency.
- `rules`: the control module's rules, replayed over the recognised requests.
- `handling`: what the gripper held through each task that takes or hands over an object.
- `score`: the figures, written to score.json and score.md.
"""

from bnet.app.judge.score import Score, judge_folder, write_score

__all__ = ["Score", "judge_folder", "write_score"]
