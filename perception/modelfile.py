"""Posture-model files: one versioned `.npz` per model.

Layout (all entries plain arrays, loaded with `allow_pickle=False`):

- `format`: uint8 bytes of the tag `bnet-posture-model`;
- `version`: int64 scalar, `FORMAT_VERSION`;
- `header`: uint8 bytes of UTF-8 JSON: user, posture, column_extent, color_reference,
  metadata;
- `shape_map` (32, w) float32, `band_weights` (32, K) float64, `band_means` (32, K, 3)
  float64, `band_sigmas` (32, K, 3) float64, `band_region` (32,) int8, `region_reference`
  (6,) float64.

Loading checks every one of these and raises `ModelFileError` naming the file otherwise.
Saving never replaces an existing file unless `overwrite=True`, and writes through a
temporary file so that an interrupted save leaves no half-written model.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .color import MAX_REGIONS, N_BANDS
from .errors import ModelFileError
from .model import PostureModel

FORMAT_TAG = "bnet-posture-model"
# How to get a good file back, for every refused one: models are a cache of training.
REPAIR_HINT = (
    "train the model again with `bnet train PROGRAM --retrain` (and the same --models), "
    "or delete the file and let `bnet run` retrain it"
)
FORMAT_VERSION = 1
SUFFIX = ".npz"

_ARRAYS: dict[str, tuple[np.dtype, tuple[int | None, ...]]] = {
    "shape_map": (np.dtype(np.float32), (N_BANDS, None)),
    "band_weights": (np.dtype(np.float64), (N_BANDS, None)),
    "band_means": (np.dtype(np.float64), (N_BANDS, None, 3)),
    "band_sigmas": (np.dtype(np.float64), (N_BANDS, None, 3)),
    "band_region": (np.dtype(np.int8), (N_BANDS,)),
    "region_reference": (np.dtype(np.float64), (MAX_REGIONS,)),
}


# numpy's stubs type **kwds of savez together with its `allow_pickle: bool`: any dict of
# arrays spread into it is refused, so the call goes through an untyped alias.
savez: Callable[..., None] = np.savez


def _bytes(text: str) -> np.ndarray:
    return np.frombuffer(text.encode("utf-8"), dtype=np.uint8)


def save_model(model: PostureModel, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write `model` to `path` (the `.npz` suffix is added if missing).

    Raises:
        ModelFileError: the file exists and `overwrite` is False, or it cannot be written.
    Returns:
        The path written.
    """
    p = Path(path)
    if p.suffix != SUFFIX:
        p = p.with_name(p.name + SUFFIX)
    if p.exists() and not overwrite:
        raise ModelFileError(
            "a model file already exists here", path=p, hint="pass overwrite=True to replace it"
        )
    header = {
        "user": model.user,
        "posture": model.posture,
        "column_extent": [float(v) for v in model.column_extent],
        "color_reference": float(model.color_reference),
        "metadata": model.metadata,
        "figure_height": model.figure_height,
    }
    try:
        text = json.dumps(header, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError) as err:
        raise ModelFileError(f"model metadata is not plain JSON: {err}", path=p) from None
    arrays = {name: np.asarray(getattr(model, name), dtype=dt) for name, (dt, _) in _ARRAYS.items()}
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                savez(
                    fh,
                    format=_bytes(FORMAT_TAG),
                    version=np.array(FORMAT_VERSION, np.int64),
                    header=_bytes(text),
                    **arrays,
                )
            if not overwrite and p.exists():
                raise ModelFileError("a model file appeared here while saving", path=p)
            os.replace(tmp, p)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError as err:
        reason = err.strerror or str(err)
        raise ModelFileError(f"cannot write the model file: {reason}", path=p) from None
    return p


def load_model(path: str | Path) -> PostureModel:
    """Read a model written by `save_model`.

    Raises:
        ModelFileError: the file is missing, not a bnet posture model, of another format
            version, truncated or corrupt, or holds arrays of the wrong shape or dtype.
    """
    try:
        return _load_model(Path(path))
    except ModelFileError as error:
        error.hint = error.hint or REPAIR_HINT
        raise


def _load_model(p: Path) -> PostureModel:
    if not p.is_file():
        what = "a folder, not a model file" if p.is_dir() else "no such model file"
        raise ModelFileError(what, path=p)
    # Checked first: np.load reads anything that is not a zip archive as a pickle or .npy,
    # and its refusals speak of pickles, which says nothing useful about a damaged file.
    unreadable = "not a readable bnet posture model (truncated or corrupt)"
    try:
        if not zipfile.is_zipfile(p):
            raise ModelFileError(unreadable, path=p)
        with np.load(p, allow_pickle=False) as npz:
            data = {name: npz[name] for name in npz.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError, zlib.error):
        raise ModelFileError(unreadable, path=p) from None
    tag = data.get("format")
    if tag is None or tag.dtype != np.uint8 or tag.tobytes() != FORMAT_TAG.encode():
        raise ModelFileError(
            f"not a bnet posture model (no '{FORMAT_TAG}' tag)",
            path=p,
            hint="posture models are written by `bnet train`",
        )
    version = data.get("version")
    if version is None or version.shape != () or version.dtype.kind not in "iu":
        raise ModelFileError("the model file has no valid format version", path=p)
    if int(version) != FORMAT_VERSION:
        raise ModelFileError(
            f"model format version {int(version)} is not supported (this bnet reads version "
            f"{FORMAT_VERSION})",
            path=p,
            hint=REPAIR_HINT,
        )
    try:
        header = json.loads(data["header"].tobytes().decode("utf-8"))
        user, posture = header["user"], header["posture"]
        extent = tuple(float(v) for v in header["column_extent"])
        reference = float(header["color_reference"])
        metadata = header["metadata"]
        # Absent in files written before it was measured: those models skip the check.
        figure_height = header.get("figure_height")
        figure_height = None if figure_height is None else float(figure_height)
    except (KeyError, TypeError, ValueError, UnicodeDecodeError, AttributeError) as err:
        raise ModelFileError(f"the model header is damaged: {err}", path=p) from None
    if not (isinstance(user, str) and isinstance(posture, str) and isinstance(metadata, dict)):
        raise ModelFileError("the model header has wrong field types", path=p)
    if len(extent) != 2:
        raise ModelFileError("the model's column_extent must have two values", path=p)
    k: int | None = None
    for name, (dtype, shape) in _ARRAYS.items():
        arr = data.get(name)
        if arr is None:
            raise ModelFileError(f"the model file lacks the array '{name}'", path=p)
        want = tuple(k if (s is None and name != "shape_map") else s for s in shape)
        ok = (
            arr.dtype == dtype
            and arr.ndim == len(want)
            and all(w is None or w == a for w, a in zip(want, arr.shape, strict=True))
        )
        if not ok:
            raise ModelFileError(
                f"array '{name}' has shape {arr.shape} and dtype {arr.dtype}; expected "
                f"{tuple('w' if s is None else s for s in want)} {dtype}",
                path=p,
            )
        if name == "band_weights":
            k = int(arr.shape[1])
    model = PostureModel(
        user=user,
        posture=posture,
        shape_map=data["shape_map"],
        column_extent=(extent[0], extent[1]),
        band_weights=data["band_weights"],
        band_means=data["band_means"],
        band_sigmas=data["band_sigmas"],
        band_region=data["band_region"],
        color_reference=reference,
        region_reference=data["region_reference"],
        metadata=metadata,
        figure_height=figure_height,
    )
    _check_values(model, p)
    return model


def load_models(paths: list[str | Path] | tuple[str | Path, ...]) -> list[PostureModel]:
    """Load several model files (see `load_model`), in the given order."""
    return [load_model(p) for p in paths]


def _check_values(model: PostureModel, path: Path) -> None:
    region = model.band_region
    finite = all(
        np.all(np.isfinite(a))
        for a in (
            model.shape_map,
            model.band_weights,
            model.band_means,
            model.band_sigmas,
            model.region_reference,
        )
    )
    if model.figure_height is not None and not (0 < model.figure_height < 10):
        raise ModelFileError("the model's figure height is not a height in metres", path=path)
    if not finite or not np.isfinite(model.color_reference):
        raise ModelFileError("the model holds non-finite numbers", path=path)
    if region.min() != 0 or np.any(np.diff(region) < 0) or np.any(np.diff(region) > 1):
        raise ModelFileError("the band regions are not numbered 0.. from the top", path=path)
    if region.max() >= MAX_REGIONS:
        raise ModelFileError(f"the model has more than {MAX_REGIONS} color regions", path=path)
    if np.any(model.band_sigmas <= 0) or np.any(model.band_weights < 0):
        raise ModelFileError("the model has non-positive sigmas or negative weights", path=path)
    if np.any((model.shape_map < 0) | (model.shape_map > 1)):
        raise ModelFileError("the shape map holds values outside [0, 1]", path=path)
