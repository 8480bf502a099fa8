"""Model files round-trip exactly; corrupt, truncated or foreign files are refused cleanly."""

from __future__ import annotations

import dataclasses
import json
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bnet.common.errors import BnetError
from bnet.perception.errors import ModelFileError
from bnet.perception.modelfile import FORMAT_VERSION, load_model, load_models, save_model


def test_round_trip_is_exact(model, tmp_path):
    path = save_model(model, tmp_path / "user1_standing")
    assert path.name == "user1_standing.npz"
    back = load_model(path)
    assert back == model
    assert back.shape_map.dtype == np.float32
    assert back.metadata == model.metadata
    assert load_models([path, path]) == [model, model]


def test_existing_file_is_kept_unless_overwrite(model, tmp_path):
    path = save_model(model, tmp_path / "m.npz")
    before = path.read_bytes()
    with pytest.raises(ModelFileError, match="already exists") as info:
        save_model(model, path)
    assert str(path) in str(info.value)
    assert path.read_bytes() == before
    save_model(model, path, overwrite=True)
    assert load_model(path) == model
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"]  # no temporary left behind


def rewrite(path, **changes):
    """Rewrite an .npz with some entries replaced (None: removed)."""
    with np.load(path) as npz:
        data = {k: npz[k] for k in npz.files}
    for k, v in changes.items():
        if v is None:
            data.pop(k)
        else:
            data[k] = v
    with open(path, "wb") as fh:
        np.savez(fh, **data)


def header(path, **changes):
    with np.load(path) as npz:
        h = json.loads(npz["header"].tobytes())
    h.update(changes)
    return np.frombuffer(json.dumps(h).encode(), np.uint8)


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]), "truncated"),
        (lambda p: p.write_bytes(b"\x00garbage" * 100), "truncated or corrupt"),
        (lambda p: p.write_bytes(b""), "truncated or corrupt"),
        (lambda p: rewrite(p, format=np.frombuffer(b"other-thing", np.uint8)), "not a bnet"),
        (lambda p: rewrite(p, format=None), "not a bnet"),
        (lambda p: rewrite(p, version=np.array(FORMAT_VERSION + 1)), "version 2"),
        (lambda p: rewrite(p, version=np.array("1")), "format version"),
        (lambda p: rewrite(p, shape_map=np.zeros((31, 8), np.float32)), "shape_map"),
        (lambda p: rewrite(p, band_means=np.zeros((32, 3, 3), np.float32)), "band_means"),
        (lambda p: rewrite(p, band_region=None), "band_region"),
        (lambda p: rewrite(p, header=np.frombuffer(b"{not json", np.uint8)), "header"),
        (lambda p: rewrite(p, header=header(p, user=7)), "field types"),
        (lambda p: rewrite(p, band_region=np.full(32, 3, np.int8)), "regions"),
        (lambda p: rewrite(p, band_sigmas=np.full((32, 3, 3), np.nan)), "non-finite"),
    ],
)
def test_damaged_files_are_refused_with_the_file_named(model, tmp_path, damage, message):
    path = save_model(model, tmp_path / "model.npz")
    damage(path)
    with pytest.raises(ModelFileError, match=message) as info:
        load_model(path)
    err = info.value
    assert isinstance(err, BnetError)
    assert err.path == str(path) and str(path) in str(err)


def test_foreign_npz_and_zip_and_missing_file(tmp_path):
    foreign = tmp_path / "weights.npz"
    np.savez(foreign, w=np.ones(3))
    with pytest.raises(ModelFileError, match="not a bnet posture model"):
        load_model(foreign)
    z = tmp_path / "notes.npz"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("readme.txt", "hello")
    with pytest.raises(ModelFileError):
        load_model(z)
    with pytest.raises(ModelFileError, match="no such model file"):
        load_model(tmp_path / "absent.npz")


def test_pickled_object_arrays_are_not_loaded(model, tmp_path):
    path = save_model(model, tmp_path / "model.npz")
    with np.load(path) as npz:
        data = {k: npz[k] for k in npz.files}
    data["header"] = np.array([{"evil": 1}], dtype=object)
    with open(path, "wb") as fh:
        np.savez(fh, **data)
    with pytest.raises(ModelFileError):
        load_model(path)


@settings(
    max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    user=st.text(min_size=1, max_size=20),
    posture=st.text(min_size=1, max_size=20),
    note=st.dictionaries(
        st.text(max_size=8),
        st.one_of(st.integers(), st.text(max_size=8), st.booleans(), st.none()),
        max_size=4,
    ),
)
def test_round_trip_of_any_names_and_metadata(model, tmp_path_factory, user, posture, note):
    m = dataclasses.replace(
        model, user=user, posture=posture, metadata={**model.metadata, "note": note}
    )
    path = save_model(m, tmp_path_factory.mktemp("m") / "x.npz")
    assert load_model(path) == m


def test_metadata_that_is_not_json_is_refused(model, tmp_path):
    m = dataclasses.replace(model, metadata={"when": object()})
    with pytest.raises(ModelFileError, match="JSON"):
        save_model(m, tmp_path / "x.npz")
    assert not (tmp_path / "x.npz").exists()


def test_the_figure_height_round_trips_and_is_checked(model, tmp_path):
    tall = dataclasses.replace(model, figure_height=1.72)
    assert load_model(save_model(tall, tmp_path / "tall")).figure_height == 1.72
    assert load_model(save_model(model, tmp_path / "unmeasured")).figure_height is None
    with pytest.raises(ModelFileError, match="figure height"):
        load_model(save_model(dataclasses.replace(model, figure_height=-1.0), tmp_path / "bad"))


@pytest.mark.parametrize(
    "content",
    [bytes(range(256)) * 4, b"\x93NUMPY\x01\x00" + b"\x00" * 64, b"PK\x03\x04" + b"\xff" * 64],
    ids=["random-bytes", "npy-header", "zip-header"],
)
def test_unreadable_files_say_how_to_fix_them_not_what_numpy_thought(tmp_path, content):
    path = tmp_path / "model.npz"
    path.write_bytes(content)
    with pytest.raises(ModelFileError) as info:
        load_model(path)
    text = str(info.value)
    assert "truncated or corrupt" in text and str(path) in text
    assert "pickle" not in text.lower()
    assert "bnet train" in text and "--retrain" in text
