"""The [boundary] section of a case: the Mach numbers of a flutter boundary, each one's tested
free stream, the reference quantities of the flutter speed index, and the experiment's points."""

from __future__ import annotations

from ..case import CaseSection, register_case_section
from ..errors import CaseError
from ..schema import REQUIRED, Number, each, finite_number, in_range, increasing, positive, validate_section

__all__ = ["BOUNDARY_KEYS", "validate_boundary"]

_positive_each = each(finite_number(lambda x: (x > 0, "must be > 0")))

BOUNDARY_KEYS = {
    "mach": (list, REQUIRED, increasing(finite_number(lambda x: (0 < x <= 30, "must be in (0, 30]")))),
    # the tested free stream at each Mach number: speed of sound [m/s] and density [kg/m^3]
    "speed_of_sound": (list, REQUIRED, each(finite_number(lambda x: (1 <= x <= 5000, "must be in [1, 5000] m/s")))),
    "density": (list, REQUIRED, each(finite_number(lambda x: (0 < x <= 100, "must be in (0, 100] kg/m^3")))),
    # the flutter velocity's search: this range of the tested velocity M a, in as many points
    "velocity_range": (list, [0.5, 2.0], increasing(finite_number(lambda x: (0 < x <= 100, "must be in (0, 100]")))),
    "velocity_points": (int, 61, in_range(3, 100_000)),
    # the flutter speed index V_f = U_f / (b_s w_alpha sqrt(mu)), mu = mass / (rho volume)
    "semichord": (Number, REQUIRED, positive),               # b_s [m]: the reference semichord
    "torsion_frequency_hz": (Number, REQUIRED, positive),    # w_alpha / (2 pi) [Hz]
    "mass": (Number, REQUIRED, positive),                    # [kg] (per unit span for a typical section)
    "volume": (Number, REQUIRED, positive),                  # [m^3] (per unit span: pi b^2 for a typical section)
    # the test article's natural frequencies of the kept modes (a ground vibration test) [Hz]: they
    # replace the model's in the flutter searches, the mode shapes kept (docs/decisions.md)
    "measured_frequencies_hz": (list, None, _positive_each),
    # the experiment (or a reference), plotted beside the results: its Mach numbers and values
    "experiment_mach": (list, None, _positive_each),
    "experiment_flutter_speed_index": (list, None, _positive_each),
    "experiment_frequency_ratio": (list, None, _positive_each),
    "experiment_source": (str, "", None),
}


def validate_boundary(given, source: str) -> dict:
    """The [boundary] section with defaults, its per-Mach lists of one length, the experiment's too.

    Parameters
    ----------
    given : object
        The [boundary] table as read.
    source : str
        The case file, for messages.

    Returns
    -------
    dict

    Raises
    ------
    CaseError
        As `validate_section` raises; or speed_of_sound or density not one per Mach number, a
        velocity_range not of two values, experiment lists without experiment_mach or of different
        lengths.
    """
    boundary = validate_section("boundary", BOUNDARY_KEYS, given, source)
    count = len(boundary["mach"])
    for key in ("speed_of_sound", "density"):
        if len(boundary[key]) != count:
            raise CaseError(f"{source}: [boundary] {key} has {len(boundary[key])} values for {count} Mach numbers "
                            f"(one per entry of mach)")
    if len(boundary["velocity_range"]) != 2:
        raise CaseError(f"{source}: [boundary] velocity_range = {boundary['velocity_range']!r} must be [low, high]")
    experiment = [k for k in ("experiment_mach", "experiment_flutter_speed_index", "experiment_frequency_ratio")
                  if boundary[k] is not None]
    if experiment:
        if "experiment_mach" not in experiment:
            raise CaseError(f"{source}: [boundary] {experiment[0]} needs experiment_mach")
        sizes = {k: len(boundary[k]) for k in experiment}
        if len(set(sizes.values())) != 1:
            raise CaseError(f"{source}: [boundary] the experiment's lists differ in length: {sizes}")
    return boundary


BOUNDARY = register_case_section(CaseSection("boundary", validate_boundary))
