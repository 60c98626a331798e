"""omniplan: time-optimal, no-overturn trajectory planning for three-wheeled omnivehicles.

The bindings of the C++ library (docs/python.md): load_vehicle, load_map, load_trajectory,
load_path, plan, verify, verify_closed_loop, simulate, reactions, circle, profile, and the
tracking classes TrajectorySampler and TrackingController. Invalid input raises InputError (a
ValueError) with the library's one-line message.
"""
import inspect as _inspect
import pathlib as _pathlib

from . import _omniplan
from ._omniplan import *  # noqa: F401,F403  (the names are listed in __all__)
from ._omniplan import InputError, __version__  # noqa: F401


def _shipped_maps():
    """share/omniplan/maps beside the package: build/python/omniplan -> build/share/...,
    <prefix>/lib/python3.X/dist-packages/omniplan -> <prefix>/share/... (the first that exists)."""
    here = _pathlib.Path(__file__).resolve().parent
    for parent in here.parents:
        candidate = parent / "share" / "omniplan" / "maps"
        if candidate.is_dir():
            return str(candidate)
    return ""


_omniplan._set_map_dir(_shipped_maps())


def plan(map, **options):
    """Plans on `map` (a Map): `omniplan plan`'s whole job (docs/planning.md §1) -> PlanResult.

    The keywords are PlanOptions' fields with its defaults (see the signature): planner,
    time_limit, seed, max_iterations, ..., routes, jobs. uncertainty (a dict like the map's
    block), verification (a dict of tolerances) and feedback_weights (a dict like the file's
    feedback.weights) default to None: the map's block, the default tolerances and weights.
    `intervals` fixes K only with nodes_from_route=False (the program's --nodes sets both).
    A bad value raises InputError naming the keyword ("intervals: ..."), a bad type TypeError.
    The GIL is released while it plans; no Python code runs on its worker threads.
    """
    return _omniplan._plan(map, options)


plan.__signature__ = _inspect.Signature(
    [_inspect.Parameter("map", _inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    + [_inspect.Parameter(name, _inspect.Parameter.KEYWORD_ONLY, default=value)
       for name, value in _omniplan._plan_defaults().items()])

__all__ = sorted(name for name in dir(_omniplan) if not name.startswith("_")) + ["plan"]

# The classes and the error under the package's name (omniplan.Map, not omniplan._omniplan.Map).
for _name in __all__:
    _value = globals()[_name]
    if isinstance(_value, type):
        _value.__module__ = __name__
