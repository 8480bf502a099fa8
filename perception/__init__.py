"""Vision: background model, shape and color posture models, detection and tracking.

Images everywhere are numpy arrays of shape (H, W, 3), dtype uint8, RGB.  This package knows
nothing of the .bnet language, the simulator or the runtime.  The main entry points:

- training: `PostureTrainer` / `train_posture` -> `PostureModel`; `save_model`, `load_model`;
- recognition: `PostureRecognizer` (detector + ground-plane camera + tracker), whose
  `process(frame)` returns a list of `Detection`s;
- evaluation: `evaluate(stream, recognizer.process)` -> `Evaluation`, `render_evaluation`.

See docs/perception.md.
"""

from .background import GaussianBackground, largest_blob
from .detector import Detection, PostureDetector
from .errors import ModelFileError, PerceptionError
from .evaluation import Evaluation, LabelledFrame, TruthPerson, evaluate, render_evaluation
from .geometry import GroundCamera
from .lut import ColorLUT, compile_lut
from .model import PostureModel
from .modelfile import load_model, load_models, save_model
from .recognizer import PostureRecognizer
from .tracking import Tracker
from .training import PostureTrainer, train_posture

__all__ = [
    "ColorLUT",
    "Detection",
    "Evaluation",
    "GaussianBackground",
    "GroundCamera",
    "LabelledFrame",
    "ModelFileError",
    "PerceptionError",
    "PostureDetector",
    "PostureModel",
    "PostureRecognizer",
    "PostureTrainer",
    "Tracker",
    "TruthPerson",
    "compile_lut",
    "evaluate",
    "largest_blob",
    "load_model",
    "load_models",
    "render_evaluation",
    "save_model",
    "train_posture",
]
