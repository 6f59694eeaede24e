"""One source for every option default: the native options structs, exported
by the bindings. The API, the command line (and, in tests/blender, the panel)
must show exactly those; a front end with its own default fails here."""
import re

import numpy as np

import ecmaps
from ecmaps import _core, api, cli

from conftest import torus


def test_defaults_come_from_the_native_structs():
    D = api.DEFAULTS
    assert D == dict(_core.parameterize_defaults(), **_core.remesh_defaults())
    # Off is None, never a sentinel number.
    assert D["feature_angle"] is None and D["target_faces"] is None
    assert D["corner_angle"] is not None and D["corner_angle"] >= 0
    assert set(D["relax"]) == {"edge_collapse", "vertex_removal"}


def _native_signature_defaults(fn):
    """name -> default text from a pybind11 function's signature line."""
    sig = fn.__doc__.splitlines()[0]
    return dict(re.findall(r"(\w+): [^=,()]+(?:\[[^\]]*\])? = ([^,)]+)", sig))


def test_binding_keyword_defaults_match():
    D, nat = api.DEFAULTS, _native_signature_defaults(_core.parameterize)
    for api_name, native_name in (("ratio", "ratio"), ("shape_weight", "shape_weight"),
                                  ("constraint_weight", "constraint_weight"), ("max_normal_turn", "max_normal_turn"),
                                  ("max_valence", "max_valence"), ("corner_angle", "corner_angle"),
                                  ("boundary_deviation", "boundary_deviation")):
        assert float(nat[native_name]) == float(D[api_name]), (native_name, nat[native_name], D[api_name])
    assert nat["scheme"].strip("'") == D["scheme"]


def test_api_signature_defaults_match():
    import inspect

    D = api.DEFAULTS
    sig = inspect.signature(api.parameterize).parameters
    for name in ("feature_angle", "scheme", "shape_weight", "constraint_weight", "max_normal_turn",
                 "repair_tolerance", "max_valence", "corner_angle", "threads", "boundary_deviation"):
        assert sig[name].default == D[name], (name, sig[name].default, D[name])
    assert inspect.signature(api.repair).parameters["tolerance"].default == D["repair_tolerance"]
    rs = inspect.signature(api.remesh).parameters
    for name in ("levels", "smooth", "smooth_levels"):
        assert rs[name].default == D[name], name


def test_cli_defaults_match():
    D = api.DEFAULTS
    args = cli._parser(D).parse_args(["mesh.off", "--faces", "10"])
    assert args.corner_angle == D["corner_angle"] and args.feature_angle == D["feature_angle"]
    assert args.shape_weight == D["shape_weight"] and args.scheme == D["scheme"]
    assert args.levels == D["levels"] and args.smooth == D["smooth"] and args.smooth_levels == D["smooth_levels"]
    assert args.repair_tolerance == D["repair_tolerance"]
    assert args.threads == D["threads"] == 0  # every core
    assert args.relax is None  # the scheme's own default, D["relax"][scheme], chosen by the core
    off = cli._parser(D).parse_args(["mesh.off", "--faces", "10", "--corner-angle", "off"])
    assert off.corner_angle is None


def test_the_default_target_is_the_cores_ratio():
    V, F = torus(32, 16)
    p = ecmaps.parameterize(V, F)
    assert p.stats["target_faces"] == round(api.DEFAULTS["ratio"] * len(F))


def test_default_relax_follows_the_scheme():
    """relax=None takes DEFAULTS["relax"][scheme] in the core: the baseline keeps
    every base vertex an original vertex, edge collapse relaxes."""
    V, F = torus(32, 16)
    ec = ecmaps.parameterize(V, F, target_faces=100)
    vr = ecmaps.parameterize(V, F, target_faces=100, scheme="vertex_removal")
    assert api.DEFAULTS["relax"]["vertex_removal"] == 0 and vr.stats["relax_moves"] == 0
    assert (vr.base_vertex_origin >= 0).all()
    assert api.DEFAULTS["relax"]["edge_collapse"] > 0 and ec.stats["relax_moves"] > 0
    off = ecmaps.parameterize(V, F, target_faces=100, relax=0)
    assert off.stats["relax_moves"] == 0


def test_negative_angle_is_refused_with_the_off_spelling():
    V, F = torus()
    for name in ("corner_angle", "feature_angle"):
        try:
            ecmaps.parameterize(V, F, target_faces=100, **{name: -1})
        except ValueError as e:
            assert "None for off" in str(e)
        else:
            raise AssertionError("a negative %s was accepted" % name)
    assert np.isfinite(V).all()


def test_weights_and_the_normal_turn_are_refused_by_name_when_meaningless():
    """A NaN or infinite weight made every priority NaN (no order std::sort
    may be given), a negative one inverted its term, and a normal turn of 0 or
    less silently built no base at all: each is refused, naming the option."""
    import pytest
    V, F = torus(16, 8)
    for name, bad in (("shape_weight", float("nan")), ("shape_weight", float("inf")), ("shape_weight", -1.0),
                      ("constraint_weight", float("nan")), ("constraint_weight", -5.0),
                      ("max_normal_turn", 0.0), ("max_normal_turn", -10.0), ("max_normal_turn", 181.0),
                      ("max_normal_turn", float("nan"))):
        with pytest.raises(ValueError, match="^%s must be" % name):
            ecmaps.parameterize(V, F, target_faces=50, **{name: bad})
    for name, good in (("shape_weight", 0.0), ("constraint_weight", 0.0), ("max_normal_turn", 180.0)):
        assert len(ecmaps.parameterize(V, F, target_faces=50, **{name: good}).base_faces) <= 50


def test_threads_must_be_a_whole_non_negative_number():
    """Each bad threads= gets the one message that names it (a string or None
    got int()'s own message before, which does not say which argument)."""
    import pytest
    V, F = torus(16, 8)
    for bad in (-1, 1.5, True, "two", "2", None, float("nan"), float("inf"), 2**31, 10**20):
        with pytest.raises(ValueError, match="^threads must be 0"):
            ecmaps.parameterize(V, F, target_faces=50, threads=bad)
    for good in (0, 2, 2.0, np.int64(1), 2**31 - 1):
        assert ecmaps.parameterize(V, F, target_faces=50, threads=good).threads == int(good)
