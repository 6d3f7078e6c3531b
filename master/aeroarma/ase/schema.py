"""The case sections of a controlled typical section, owned by the aeroservoelastic design: the
trailing-edge [flap], its [actuator] and the [control] design (`aeroarma ase`), with their checks.

They are registered as case sections (case.register_case_section): a case may have them when its
structural model takes a flap (its registry entry's `takes_flap`), [actuator] and [control] only
with a [flap], and with a [flap] both are filled with their defaults.
"""

from __future__ import annotations

import math

from ..case import CaseSection, register_case_section
from ..defaults import ENVELOPE_WINDOW
from ..enums import MEASUREMENTS
from ..errors import CaseError
from ..schema import Number, each, finite_number, in_range, non_negative, one_of, positive, validate_section

__all__ = ["FLAP_SECTIONS", "check_windows"]

FLAP_SECTIONS = {
    "flap": {
        "hinge": (Number, 0.8, in_range(0.05, 0.95)),  # fraction of the chord from the leading edge
    },
    "actuator": {
        "frequency_hz": (Number, 50.0, positive),
        "damping_ratio": (Number, 0.7, positive),
        "stroke": (Number, 0.2618, positive),       # rad (15 deg)
        "rate_limit": (Number, 3.491, positive),    # rad/s (200 deg/s)
    },
    "control": {
        "design_density_factor": (Number, 1.3, in_range(1.0, 100.0)),
        "measurements": (str, "q_qdot", one_of(*MEASUREMENTS)),
        "control_weight": (Number, 1e5, positive),
        "force_noise": (Number, 1.0, positive),
        "input_noise": (Number, 100.0, non_negative),
        "measurement_noise": (Number, 1e-6, positive),
        "switch_on_time": (Number, 1.0, non_negative),
        "response_density_factor": (Number, 1.1, positive),
        "response_duration": (Number, 3.0, positive),  # its steps are in the memory estimate
        "disturbance": (list, None, each(finite_number())),
        "max_density_factor": (Number, 3.0, lambda x: (math.isfinite(x) and x > 1, "must be finite and > 1")),
        "density_points": (int, 300, in_range(10, 100_000)),
    },
}


def check_windows(config: dict, window: float = ENVELOPE_WINDOW, source: str = "") -> None:
    """The [control] envelope windows must fit: two before the switch-on, one after it.

    Parameters
    ----------
    config : dict
        The [control] section.
    window : float
        The envelope's window [s].
    source : str
        The case file, for messages.

    Raises
    ------
    CaseError
        If the windows do not fit.
    """
    t_on, duration = config["switch_on_time"], config["response_duration"]
    if not 2 * window <= t_on <= duration - window:
        raise CaseError(f"{source}{': ' if source else ''}[control] switch_on_time = {t_on:g} s must lie in [{2 * window:g}, {duration - window:g}] s "
                         f"(response_duration = {duration:g} s): the envelope is compared over {window:g} s windows "
                         "before and after it")


def _validator(name: str, check=None):
    """The validation of section `name` of FLAP_SECTIONS, then its check."""
    def validate(given, source: str) -> dict:
        section = validate_section(name, FLAP_SECTIONS[name], given, source)
        if check is not None:
            check(section, source=source)
        return section
    return validate


FLAP = register_case_section(CaseSection("flap", _validator("flap"), model_takes="takes_flap", absent_is_none=False))
ACTUATOR = register_case_section(CaseSection("actuator", _validator("actuator"), model_takes="takes_flap",
                                             needs="flap", needed_for="the control surface",
                                             absent_is_none=False))
CONTROL = register_case_section(CaseSection("control", _validator("control", check_windows), model_takes="takes_flap",
                                            needs="flap", needed_for="the control surface",
                                            absent_is_none=False))
