"""What every room of bnet shares and nothing else: the error base and a few small helpers.

It imports nothing of bnet, so the language, the runtime, the robots and perception can all
lean on it without leaning on each other.
"""
