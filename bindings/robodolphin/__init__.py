"""robodolphin: Kane-method robotic dolphin (Shen et al. 2012; the model is docs/model.md).

Public API::

    import robodolphin as rd
    cfg = rd.load_config()                      # paper preset (+ TOML file, overrides)
    res = rd.simulate(cfg, periods=60)          # from rest, prescribed body-wave gait
    res.summary["mean_speed"], res.tau, res.point("J4")
    rd.model(4).mass_matrix(q, p)               # the generated equations
"""

from . import _core
from . import models
from ._version import __version__
from . import schema  # noqa: F401  (rd.schema: every configuration key)
from .config import apply_overrides, default_config, load_config
from .config import gait as config_gait
from .config import robot as config_robot
from .gait import FourierGait, WaveParams, fit_gait
from .models import ModelBuildError
from .schema import ConfigError
from .sim import SimulationError, SimulationResult, simulate
from .turn import turn
from .maneuver import maneuver
from . import vary  # noqa: E402  (rd.vary.parse_vary for sweeps over any key)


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
    return models.model(links)


def available_models() -> list[int]:
    """The link counts whose models are loaded now (the compiled-in ones and those loaded from the cache).

    Returns:
        The link counts, ascending.
    """
    return list(_core.available_models())


__all__ = [
    "ConfigError", "FourierGait", "ModelBuildError", "SimulationError", "SimulationResult", "WaveParams",
    "apply_overrides", "available_models", "config_gait", "config_robot", "default_config",
    "fit_gait", "load_config", "maneuver", "model", "simulate", "turn", "__version__",
]
