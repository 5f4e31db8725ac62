"""Configuration keys declared as data, beside ``robodolphin.schema`` (which makes each a ``Key``).

Each entry is ``(section.key, kind, unit, default, doc, range, flags)``, as ``schema._key`` takes them.
The ``[warnings]`` thresholds (``robodolphin.evidence``, docs/model.md §8.3) are reporting only: they change
no number (``drawing``: left out of a result's identity, never varied) and, at their defaults, leave a
configuration's identity what it was before the section existed (``omit_at_default``).
"""

_REPORTING = {"drawing": True, "omit_at_default": True}

KEYS = (
    ("gait.frequency_hz", "number", "Hz", 0.0, "the gait's frequency at fixed joint amplitudes: > 0 replays the "
     "joint profiles fitted at wave.f at this frequency (amplitudes and phases kept, time scaled); 0: wave.f "
     "(wave.f changes the body wave itself: at a fixed wave speed its wavelength, so the joint amplitudes)",
     "[0, 1000]", {"label": "gait frequency $f_g$ (joint amplitudes fixed)", "omit_at_default": True}),
    ("warnings.max_unsettled_gap", "number", "1", 0.05, "a run from rest that never came within 1 % of the steady "
     "speed (settle_time_s NaN) is flagged when its last period's mean speed is further than this fraction from "
     "the steady speed: its from-rest figures are not the cycle's", "[0, 1]", _REPORTING),
    ("warnings.max_body_lengths_per_s", "number", "1/s", 3.0, "a steady speed above this many body lengths (sum "
     "of robot.length) per second is flagged implausible", "> 0", _REPORTING),
    ("warnings.max_power_per_kg", "number", "W/kg", 25.0, "a mean absolute joint power per kg of robot above this "
     "is flagged implausible", "> 0", _REPORTING),
    ("warnings.max_tip_speed", "number", "m/s", 5.0, "a fluke tip lateral speed amplitude (pi f times the tip's "
     "peak-to-peak excursion) above this is flagged implausible", "> 0", _REPORTING),
    ("warnings.min_joint_amplitude_deg", "number", "deg", 1.0, "a commanded joint amplitude (half peak-to-peak) "
     "below this, but above 0, is flagged (a hobby servo's deadband is about 1 deg)", ">= 0", _REPORTING),
    ("warnings.steep_change", "number", "1", 0.25, "neighbouring grid points whose steady speeds differ by more "
     "than this fraction of the grid's largest |steady speed| are flagged", "(0, 1]", _REPORTING),
    ("warnings.max_alpha_jump_deg", "number", "deg", 20.0, "neighbouring grid points whose fluke peak angles of "
     "attack differ by more than this are flagged (a switch of flow regime)", "> 0", _REPORTING),
)
