"""The map a base domain object carries (docs/DESIGN.md, "Blender side").

Build Base Domain writes the whole Parameterization onto the base object's
mesh as one ID property group, mesh["ecmaps_map"]: every array of
api._ARRAYS zlib-compressed as bytes, the stats, the settings it was built
with and a fingerprint of the source mesh it was built from. It is saved
with the .blend, copied with the mesh, and gone with it. Remesh and Show
Patches rebuild the Parameterization from it, so they use exactly the base
that is shown.

The rebuilt maps (and the inverse maps they grow) are kept in a small cache
keyed by the map's id, bounded by the add-on preference "Maps in memory";
entries whose mesh is gone are dropped on every look-up and all of them on
file load. Nothing here keeps a bpy reference.
"""
import collections
import hashlib
import json
import uuid
import zlib

import numpy as np

from .. import api

KEY = "ecmaps_map"
FORMAT = 1

_cache = collections.OrderedDict()  # map id -> Parameterization


def fingerprint(V, F, E, angle):
    """A digest of what a base is built from: geometry, triangles, feature edges."""
    h = hashlib.sha1(np.ascontiguousarray(V, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(F, dtype=np.int32).tobytes())
    h.update(b"features" if E is None else np.ascontiguousarray(E, dtype=np.int32).tobytes())
    h.update(repr(angle).encode())
    return h.hexdigest()


def corners(F, L):
    """A digest of which vertex and which loop each triangle corner is: what
    values carried by index (UVs, attributes, weights) rely on, which a
    reordering or an edge rotation changes while the counts stay."""
    h = hashlib.sha1(np.ascontiguousarray(F, dtype=np.int32).tobytes())
    h.update(np.ascontiguousarray(L, dtype=np.int32).tobytes())
    return h.hexdigest()


def store(me, p, meta):
    """Writes p (and meta: source name, fingerprint, settings, ...) onto mesh me."""
    arrays = {}
    for name in api._ARRAYS:
        a = np.ascontiguousarray(getattr(p, name))
        arrays[name] = zlib.compress(a.tobytes(), 1)
    shapes = {name: [str(getattr(p, name).dtype), list(getattr(p, name).shape)] for name in api._ARRAYS}
    map_id = uuid.uuid4().hex
    me[KEY] = {"format": FORMAT, "id": map_id, "stats": json.dumps(p.stats), "meta": json.dumps(meta),
               "shapes": json.dumps(shapes), "arrays": arrays}
    _remember(map_id, p)
    return map_id


def has_map(me):
    return me is not None and KEY in me.keys()


def meta(me):
    return json.loads(me[KEY]["meta"])


def map_id(me):
    return me[KEY]["id"]


def load(me):
    """The Parameterization stored on mesh me (from the cache when it is there)."""
    group = me[KEY]
    mid = group["id"]
    prune()
    if mid in _cache:
        _cache.move_to_end(mid)
        _cache[mid].threads = _threads()  # for its inverse map, if not built yet
        return _cache[mid]
    shapes = json.loads(group["shapes"])
    arrays = {}
    for name, (dtype, shape) in shapes.items():
        raw = zlib.decompress(bytes(group["arrays"][name]))
        arrays[name] = np.frombuffer(raw, dtype=np.dtype(dtype)).reshape(shape).copy()
    p = api.Parameterization(arrays, json.loads(group["stats"]), _threads())
    _remember(mid, p)
    return p


def _threads():
    from . import prefs

    return prefs.threads()


def _limit():
    from . import prefs

    return prefs.get("maps_kept", None)


def _remember(mid, p):
    _cache[mid] = p
    _cache.move_to_end(mid)
    limit = _limit()
    limit = 2 if limit is None else limit
    while len(_cache) > limit:
        _cache.popitem(last=False)


def prune():
    """Drops the cached maps whose mesh is gone (deleted, undone, another file)."""
    import bpy

    if not _cache:
        return
    alive = set()
    for me in bpy.data.meshes:
        if KEY in me.keys():
            try:
                alive.add(me[KEY]["id"])
            except (KeyError, TypeError):
                pass
    for mid in [m for m in _cache if m not in alive]:
        del _cache[mid]


def clear(*_args):
    _cache.clear()


def cached_count():
    return len(_cache)
