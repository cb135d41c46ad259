"""The model cache (crane_sim.model_cache): a model read back from disk is the derived one, bit for bit, and a
process that simulates a known model imports no sympy; a damaged file is derived again."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from crane_sim import model_cache
from crane_sim.derivation import compile_spec
from crane_sim.model_specs import double_pendulum


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("CRANE_SIM_CACHE", str(tmp_path))
    monkeypatch.delenv("CRANE_SIM_MODEL_CACHE", raising=False)
    model_cache.compiled.cache_clear()
    yield tmp_path
    model_cache.compiled.cache_clear()


def _evaluate(cm, rng: np.random.Generator) -> list[np.ndarray]:
    """Every function of the model on a batch of random states and parameters."""
    q, qd = rng.normal(size=(7, cm.n)), rng.normal(size=(7, cm.n))
    p = [rng.uniform(0.5, 2.0, size=7) for _ in cm.parameter_names]
    out = [cm.mass_matrix(q, p), cm.bias(q, qd, p), cm.kinetic(q, qd, p), cm.potential(q, p)]
    for body in cm._points:
        out += list(cm.point(body, q, qd, p))
    for body in cm._frames:
        out += list(cm.frame(body, q, qd, p))
    for rope in cm._ropes:
        out += list(cm.rope(rope, q, p))
    return out


def test_a_stored_model_is_the_derived_one_bit_for_bit(cache):
    builder, options = double_pendulum, ()  # points, the hook's frame and two ropes
    key = model_cache.model_key(builder.__name__, options)
    derived = compile_spec(builder(*options), key)
    model_cache._write(model_cache._path(key, "json"), json.dumps(model_cache._entry(derived)))
    loaded = model_cache._load(key, lambda: builder(*options))
    assert loaded is not None and loaded.info == derived.info
    assert loaded._M is not derived._M  # rebuilt from the stored source, not the same objects
    a, b = _evaluate(derived, np.random.default_rng(3)), _evaluate(loaded, np.random.default_rng(3))
    assert len(a) == len(b) > 8
    for x, y in zip(a, b):
        assert x.shape == y.shape and np.array_equal(x, y)
    assert loaded._frames and len(loaded._ropes) == 2
    assert loaded.spec.name == derived.spec.name  # the declaration is still there when asked for


def test_the_key_follows_the_builder_and_its_options():
    keys = {model_cache.model_key(b, o) for b, o in [("gantry_3d", (True,)), ("gantry_3d", (False,)),
                                                      ("planar", ()), ("planar_hoist", ())]}
    assert len(keys) == 4
    assert model_cache.model_key("planar", ()) == model_cache.model_key("planar", ())


def test_a_damaged_file_is_derived_again_and_rewritten(cache):
    key = model_cache.model_key("planar", ())
    path = model_cache._path(key, "json")
    path.write_text('{"info": {"name": "planar"}, "M": ')  # a process killed mid-write (pre-atomic) or a bad disk
    cm = model_cache.compiled("planar")
    assert cm.n == 2 and cm.info.key == key
    entry = json.loads(path.read_text())  # rewritten whole
    assert entry["info"]["coordinate_names"] == ["trolley", "sway_x"]


def test_a_sim_start_with_the_model_stored_imports_no_sympy(cache):
    """Two fresh processes build and step hoang_lab's simulator (numpy path: no C compile in the test): the first
    derives and stores, the second reads back — no sympy — and ends in the identical state."""
    code = ("import sys\nfrom crane_sim.simulator import CraneSimulator, SimConfig\n"
            "s = CraneSimulator(SimConfig(crane='hoang_lab', control_period=0.02))\n"
            "for k in range(25):\n    s.command('force', {'trolley': 3.0}); s.step()\n"
            "print('sympy' in sys.modules, s.plant.q.tobytes().hex())")
    env = dict(os.environ, CRANE_SIM_CACHE=str(cache), CRANE_SIM_BACKEND="numpy")
    runs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
            for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    first, second = (r.stdout.split() for r in runs)
    assert first[0] == "True" and second[0] == "False"
    assert first[1] == second[1] and set(first[1]) != {"0"}


def test_the_compiled_backends_c_text_is_stored_and_read_back(cache, monkeypatch):
    from crane_sim import csource
    cm = model_cache.compiled("planar")
    text = model_cache.c_functions(cm)
    assert "eval_M" in text and model_cache._path(cm.info.key, "c").read_text() == text

    def no_printing(_cm):
        raise AssertionError("printed again")
    monkeypatch.setattr(csource, "model_functions", no_printing)
    assert model_cache.c_functions(cm) == text
