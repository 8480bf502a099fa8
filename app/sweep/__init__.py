"""`bnet sweep`: many runs of one program (scenarios × worlds × seeds) as Ray tasks.

- `plan`: which runs, their folder names, which are already done.
- `worker`: one run inside a Ray worker, in a folder of its own, returned as files.
- `driver`: Ray started or joined, models trained once and shared through the object store,
  runs dispatched, crashed ones retried once, folders written, progress shown.
- `summary`: summary.json, summary.md and the plots over the finished runs.
"""
