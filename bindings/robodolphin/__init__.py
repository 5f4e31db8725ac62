"""robodolphin: Kane-method robotic dolphin (Shen et al. 2012; the model is docs/model.md).

Public API::

    import robodolphin as rd
    cfg = rd.load_config()                      # paper preset (+ TOML file, overrides)
    res = rd.simulate(cfg, periods=60)          # from rest, prescribed body-wave gait
    res.summary["mean_speed"], res.tau, res.point("J4")
    rd.model(4).mass_matrix(q, p)               # the generated equations
"""

import importlib
import sys
import types

from ._version import __version__

# The public names and the module each comes from, imported on first use (PEP 562): `import robodolphin`
# loads neither the C++ core nor NumPy, so the command line starts fast (`robodolphin --version`).
_LAZY = {
    "apply_overrides": "config", "default_config": "config", "load_config": "config",
    "config_cpg": ("config", "cpg"), "config_gait": ("config", "gait"), "config_robot": ("config", "robot"),
    "FourierGait": "gait", "WaveParams": "gait", "fit_gait": "gait",
    "ModelBuildError": "models", "ConfigError": "schema",
    "SimulationError": "sim", "SimulationResult": "sim", "simulate": "sim",
}


def __getattr__(name: str):
    """A public name (``rd.simulate``) or a submodule (``rd.schema``, ``rd.vary``), imported on first use."""
    where = _LAZY.get(name)
    if where is None:
        if name.startswith("__"):
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
        try:
            return importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as e:
            if e.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    module, attr = where if isinstance(where, tuple) else (where, name)
    value = getattr(importlib.import_module(f"{__name__}.{module}"), attr)
    globals()[name] = value
    return value


# The functions named as their modules: ``rd.turn`` is ``robodolphin.turn.turn``, never the submodule.
_SAME_NAME = ("turn", "maneuver")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_SAME_NAME))


def _same_name(name: str) -> property:
    """The function ``name`` of the module ``name``; binding the attribute (the import system binds the
    submodule here when it is first imported) leaves it the function."""

    def get(self):
        return getattr(importlib.import_module(f"{__name__}.{name}"), name)

    return property(get, lambda self, value: None)


class _Package(types.ModuleType):
    turn = _same_name("turn")
    maneuver = _same_name("maneuver")


sys.modules[__name__].__class__ = _Package


def model(links: int = 4):
    """The generated equations of motion of a chain of ``links`` links.

    A link count with no compiled-in model (the package has 2, 3 and 4) is derived, compiled and
    cached on first use, then loaded from the cache (see ``robodolphin.models``).

    Args:
        links: The number of links, 2 to 12.

    Returns:
        The model (``_core.GeneratedModel``): ``mass_matrix(q, p)``, ``forcing(q, u, p, loads)``,
        ``velocities(q, u, p)``, ``positions(q, p)`` and its ``point_names``, ``load_names``,
        ``param_names``.

    Raises:
        ConfigError: ``links`` is out of range.
        ModelBuildError: The model could not be built (no C++ compiler, a failed compile).
    """
    from . import models

    return models.model(links)


def available_models() -> list[int]:
    """The link counts whose models are loaded now (the compiled-in ones and those loaded from the cache).

    Returns:
        The link counts, ascending.
    """
    from . import _core

    return list(_core.available_models())


__all__ = [
    "ConfigError", "FourierGait", "ModelBuildError", "SimulationError", "SimulationResult", "WaveParams",
    "apply_overrides", "available_models", "config_cpg", "config_gait", "config_robot", "default_config",
    "fit_gait", "load_config", "maneuver", "model", "simulate", "turn", "__version__",
]
