"""The application: what wires the language's programs to the simulated robot and detector.

- `wiring`: the IR's worlds, scenarios and clothing as the simulator's specs; the robot's
  camera as the detector's ground camera.
- `loop`: the closed loop of `bnet run` (simulator, detector, runtime, trace).
- `training`: the users' posture models, trained in the simulator and cached.
- `evaluation`: the posture detector's evaluation (`bnet eval-perception`).
- `report`: a run's tables, recognition rates and timeline from its folder.
- `program`: a `.bnet` file or a compiled IR, loaded as one program.

It sits above the language (`bnet.ir`, `bnet.compiler`), the runtime, the robots and
perception, and below the command line (`bnet.cli`).
"""
