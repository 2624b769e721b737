"""The virtual LD19's configuration: one frozen, validated value (:class:`SensorConfig`), passed whole."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import ClassVar, Final

from ..errors import LD19TypeError, LD19ValueError
from ..protocol import DeviceInfo, Model, get_model
from ..validation import Bound, Checked, bounded, choice, flag, real
from .raycast import CASTERS, Caster

__all__ = ["SENSOR_BOUNDS", "SensorConfig", "check_scan_hz"]

_PROBABILITY: Final = Bound(0, 1, "a probability")
#: The limits of :class:`SensorConfig`'s numeric fields (but ``scan_hz``, whose range is the model's
#: ``Model.scan_hz``): the one statement the check reads and tests/project/test_bounds.py tests at each end.
SENSOR_BOUNDS: Final[Mapping[str, Bound]] = MappingProxyType(
    {
        "seed": Bound(0, 2**63 - 1, "a random seed", integral=True),
        "speed_jitter": Bound(0, 0.5, "relative, 1 sigma"),
        "motor_tau_s": Bound(0, 60, "seconds"),
        "noise_sigma_m": Bound(0, 10, "metres"),
        "near_noise_sigma_m": Bound(0, 10, "metres"),
        "dropout": _PROBABILITY,
        "bit_error_rate": _PROBABILITY,
        "packet_loss": _PROBABILITY,
        "health_hz": Bound(0, 1000, "Hz; 0 = no health frames"),
        "health_code": Bound(0, 255, "the health frame's code", integral=True),
        "start_angle_deg": Bound(what="degrees, native (clockwise)"),
        "start_timestamp_ms": Bound(0, 2**63 - 1, "milliseconds", integral=True),
    }
)


def check_scan_hz(model: Model, hz: object) -> float:
    """``hz`` as a rotation rate of ``model`` in Hz (within ``model.scan_hz``), else an error naming the range."""
    value = real("scan_hz", hz, what="Hz")
    lo, hi = model.scan_hz
    if not lo <= value <= hi:
        raise LD19ValueError(f"scan_hz={hz} is outside the {model.name}'s range {lo:g}-{hi:g} Hz")
    return value


@dataclass(frozen=True, slots=True, kw_only=True)
class SensorConfig(Checked):
    """How the virtual sensor behaves (see :mod:`ld19.sim.sensor` for what each does). Keyword construction;
    every field is checked when the config is made (``TypeError``/``ValueError`` naming it).

    - ``model``: a name from ``ld19.MODELS`` or an :class:`ld19.Model` (its rate, range and wire format).
    - ``seed``: the seed of every random draw (noise, dropout, jitter, link faults), ``seed`` in [0, 2**63-1].
    - ``scan_hz``: Hz, the motor's rotation rate, within ``Model.scan_hz`` (5-13 Hz for the LD19); ``None``: the
      rate the model turns at by itself (``Model.default_hz``, 10 Hz).
    - ``speed_jitter``: relative per-packet jitter of the motor speed (1 sigma, 0.002 = 0.2 %), ``speed_jitter``
      in [0, 0.5].
    - ``motor_tau_s``: s, the first-order lag with which the motor follows a new rate (0: at once), ``motor_tau_s``
      in [0, 60].
    - ``noise_sigma_m`` / ``near_noise_sigma_m``: m, Gaussian range noise from 0.3 m / below it, ``noise_sigma_m``
      in [0, 10] and ``near_noise_sigma_m`` in [0, 10].
    - ``dropout``: probability that a point returns nothing; ``bit_error_rate``: per bit on the link;
      ``packet_loss``: probability that a whole packet is lost: ``dropout`` in [0, 1], ``bit_error_rate`` in
      [0, 1], ``packet_loss`` in [0, 1].
    - ``health_hz``: Hz of health frames (0: none), ``health_hz`` in [0, 1000]; ``health_code``: their first code,
      ``health_code`` in [0, 255];
      ``device_info``: an :class:`ld19.DeviceInfo` frame sent once at power-on (``None``: none).
    - ``start_angle_deg``: deg, native angle of the first point (clockwise, taken modulo 360), ``start_angle_deg``
      in (-inf, inf) (any finite number); ``start_timestamp_ms``: ms, the device clock at power-on (taken modulo
      30000), ``start_timestamp_ms`` in [0, 2**63-1].
    - ``keep_truth``: keep each call's ground truth (:attr:`VirtualLD19.last_truth`); off saves memory.
    - ``caster``: the ray caster, ``"numba"`` (compiled) or ``"numpy"`` (the reference); see :mod:`ld19.sim.raycast`.
    """

    model: str | Model = "LD19"
    seed: int = 0
    scan_hz: float | None = None
    speed_jitter: float = 0.002
    motor_tau_s: float = 0.25
    noise_sigma_m: float = 0.010
    near_noise_sigma_m: float = 0.015
    dropout: float = 0.002
    bit_error_rate: float = 0.0
    packet_loss: float = 0.0
    health_hz: float = 0.0
    health_code: int = 0
    device_info: DeviceInfo | None = None
    start_angle_deg: float = 0.0
    start_timestamp_ms: int = 0
    keep_truth: bool = True
    caster: Caster = "numba"

    #: The limits of the numeric fields (:data:`SENSOR_BOUNDS`).
    BOUNDS: ClassVar[Mapping[str, Bound]]

    def __post_init__(self) -> None:
        model = get_model(self.model)
        if self.scan_hz is not None:
            check_scan_hz(model, self.scan_hz)
        bounded(SENSOR_BOUNDS, self)
        if self.device_info is not None and not isinstance(self.device_info, DeviceInfo):
            raise LD19TypeError(
                f"device_info must be an ld19.DeviceInfo or None, got {type(self.device_info).__name__}"
            )
        flag("keep_truth", self.keep_truth)
        choice("caster", self.caster, CASTERS)


SensorConfig.BOUNDS = SENSOR_BOUNDS
