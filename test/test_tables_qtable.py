"""Q table format: round trip, content hash, and clear errors for every kind of bad file."""
import json
import pickle
import zipfile

import numpy as np
import pytest

from solver_core.tables import FORMAT_VERSION, QTable, TableError, load_table, save_table


def make_table(n=3, n_m=2, n_k=4, **overrides):
    rng = np.random.default_rng(1)
    fields = dict(
        mach=np.linspace(1.5, 2.5, n_m), reduced_frequency=np.linspace(0.0, 1.0, n_k),
        Q=rng.normal(size=(n_m, n_k, n, n)) + 1j * rng.normal(size=(n_m, n_k, n, n)),
        modal_mass=np.eye(n), modal_stiffness=np.diag(np.arange(1.0, n + 1)),
        modal_damping=np.zeros((n, n)), semichord_ref=0.4,
        natural_frequencies_hz=np.sqrt(np.arange(1.0, n + 1)) / (2 * np.pi),
        method="piston", thickness=False, wing_hash="abc123", code_version="0.1.0",
        description="test table", metadata={"regime": "supersonic"})
    fields.update(overrides)
    return QTable(**fields)


def test_round_trip_keeps_every_field_and_the_hash(tmp_path):
    table = make_table()
    path = save_table(table, tmp_path / "t.npz")
    loaded = load_table(path, expected_wing_hash="abc123")
    assert loaded.content_hash == table.content_hash
    np.testing.assert_array_equal(loaded.Q, table.Q)
    for name in ("mach", "reduced_frequency", "modal_mass", "modal_stiffness", "modal_damping",
                 "natural_frequencies_hz"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(table, name))
    assert (loaded.semichord_ref, loaded.method, loaded.thickness, loaded.metadata) == \
        (0.4, "piston", False, {"regime": "supersonic"})
    assert not list(tmp_path.glob(".*tmp"))  # atomic write left no temp file


def test_hash_changes_with_any_content():
    a = make_table()
    assert make_table(description="other").content_hash != a.content_hash
    Q = a.Q.copy()
    Q[0, 0, 0, 0] += 1e-12
    assert make_table(Q=Q).content_hash != a.content_hash


@pytest.mark.parametrize("overrides, match", [
    (dict(Q=np.full((2, 4, 3, 3), np.nan)), r"Q\[0, 0, 0, 0\] = .*nan.*not finite"),
    (dict(Q=np.zeros((2, 4, 3, 2))), r"Q: shape \(2, 4, 3, 2\)"),
    (dict(modal_mass=np.eye(2)), r"modal_mass: shape \(2, 2\): expected \(3, 3\)"),
    (dict(modal_stiffness=np.diag([1.0, np.inf, 1.0])), r"modal_stiffness\[1, 1\] = inf"),
    (dict(mach=np.array([2.0, 1.5])), r"mach\[1\] = 1.5 after 2.0: must be strictly increasing"),
    (dict(reduced_frequency=np.array([-0.1, 0.2, 0.3, 0.4])), r"reduced_frequency\[0\] = -0.1"),
    (dict(semichord_ref=0.0), r"semichord_ref = 0.0"),
    (dict(method="vortex"), r"method = 'vortex'"),
    (dict(units="in"), r"units = 'in'"),
    (dict(modal_mass=-np.eye(3)), r"modal_mass: not positive definite"),
])
def test_bad_tables_are_refused_with_the_field_named(overrides, match):
    with pytest.raises(TableError, match=match):
        make_table(**overrides)


def _rewrite(path, **changes):
    """Rewrite one member of a saved table (simulating a damaged or foreign file)."""
    with np.load(path, allow_pickle=False) as data:
        members = {name: data[name] for name in data.files}
    members.update(changes)
    np.savez(path, **members)


def test_version_mismatch_is_named(tmp_path):
    path = save_table(make_table(), tmp_path / "t.npz")
    with np.load(path) as data:
        header = json.loads(str(data["header"][()]))
    header["format_version"] = FORMAT_VERSION + 1
    _rewrite(path, header=np.array(json.dumps(header)))
    with pytest.raises(TableError, match=rf"format_version = {FORMAT_VERSION + 1}: this code reads "
                                         rf"version {FORMAT_VERSION}"):
        load_table(path)


def test_altered_array_fails_the_hash(tmp_path):
    path = save_table(make_table(), tmp_path / "t.npz")
    with np.load(path) as data:
        q = data["Q_real"].copy()
    q[1, 2, 0, 1] *= 1.001
    _rewrite(path, Q_real=q)
    with pytest.raises(TableError, match="content_hash mismatch"):
        load_table(path)


def test_nan_in_a_file_is_named_even_with_a_matching_hash(tmp_path):
    from solver_core.tables.qtable import content_hash_of
    path = save_table(make_table(), tmp_path / "t.npz")
    with np.load(path) as data:
        members = {name: data[name] for name in data.files}
    members["Q_imag"] = members["Q_imag"].copy()
    members["Q_imag"][0, 1, 2, 2] = np.nan
    arrays = {k: v for k, v in members.items() if k not in ("header", "content_hash")}
    members["content_hash"] = np.array(content_hash_of(arrays, json.loads(str(members["header"][()]))))
    np.savez(path, **members)
    with pytest.raises(TableError, match=r"Q\[0, 1, 2, 2\] = .*not finite"):
        load_table(path)


def test_wrong_wing_hash(tmp_path):
    path = save_table(make_table(), tmp_path / "t.npz")
    with pytest.raises(TableError, match="wing_hash = 'abc123': expected 'zzz'"):
        load_table(path, expected_wing_hash="zzz")


def test_file_that_is_not_a_table(tmp_path):
    text = tmp_path / "notes.npz"
    text.write_text("hello")
    with pytest.raises(TableError, match="not a Q table"):
        load_table(text)
    other = tmp_path / "other.npz"
    np.savez(other, x=np.ones(3))
    with pytest.raises(TableError, match="missing mach, reduced_frequency"):
        load_table(other)
    # the words of every other input (solver_core/input_paths.py, since ed92786)
    with pytest.raises(TableError, match="absent.npz: not found"):
        load_table(tmp_path / "absent.npz")


def test_file_that_would_need_pickle_is_refused_not_executed(tmp_path):
    path = save_table(make_table(), tmp_path / "t.npz")
    with np.load(path) as data:
        members = {name: data[name] for name in data.files}
    members["header"] = np.array([{"format_version": 1}], dtype=object)  # needs pickle
    np.savez(path, **members)
    with pytest.raises(TableError, match="would need pickle"):
        load_table(path)
    raw = tmp_path / "raw.npz"
    with zipfile.ZipFile(raw, "w") as zf:
        zf.writestr("data.pkl", pickle.dumps({"Q": 1}))
    with pytest.raises(TableError, match="missing"):
        load_table(raw)
