"""The LD19-family wire protocol: frame layouts, the models that share it and the encoder (the CRC-8 is ``ld19.crc``).

Everything here is pure data and pure functions: no I/O, no state. Units on the wire are the sensor's raw
units (degrees per second, 0.01 degree, milliseconds, millimetres); conversion to SI happens in ``ld19.scan``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Final, Literal

import numpy as np

from .crc import crc8
from .errors import LD19TypeError, LD19ValueError
from .validation import integer

__all__ = [
    "DEVICE_INFO_LEN",
    "HEADER",
    "HEALTH_LEN",
    "LOG_MAGIC",
    "MODELS",
    "PACKET_DTYPE",
    "PACKET_LEN",
    "POINTS_PER_PACKET",
    "TIMESTAMP_MODULO",
    "VER_LEN",
    "WIRE_DTYPE",
    "DeviceInfo",
    "Health",
    "Model",
    "Plausibility",
    "SpeedControl",
    "encode_device_info",
    "encode_health",
    "encode_packet",
    "get_model",
]

#: The first byte of every frame.
HEADER: Final = 0x54
#: A measurement packet's second byte: top 3 bits reserved (=1), low 5 bits = 12 points per packet.
VER_LEN: Final = 0x2C
HEALTH_TYPE: Final = 0xE0
DEVICE_INFO_TYPE: Final = 0x0F

#: Measurement points in one packet (count).
POINTS_PER_PACKET: Final = 12
#: Bytes in a measurement packet, CRC included.
PACKET_LEN: Final = 47
#: Bytes in a health frame (``0x54 0xE0``, a health code, CRC).
HEALTH_LEN: Final = 4
#: Bytes in a device-information frame (``0x54 0x0F``, firmware, hardware and serial number, CRC).
DEVICE_INFO_LEN: Final = 23

#: The first 8 bytes of an ld19 log file (``ld19.io.logs``): raw-byte functions refuse such data by this.
LOG_MAGIC: Final = b"LD19LOG\x00"

#: Start and end angles are in 0.01 degree, 0..35999: one turn is this many units.
ANGLE_MODULO: Final = 36000
#: The device clock counts milliseconds modulo 30000 (a 30 s wrap).
TIMESTAMP_MODULO: Final = 30000

#: Frame length for each known second byte after the 0x54 header.
FRAME_LENGTHS: Final = MappingProxyType(
    {VER_LEN: PACKET_LEN, HEALTH_TYPE: HEALTH_LEN, DEVICE_INFO_TYPE: DEVICE_INFO_LEN}
)

#: One decoded measurement packet, in raw units (see the module docstring).
PACKET_DTYPE: Final = np.dtype(
    [
        ("speed", "<u2"),
        ("start_angle", "<u2"),
        ("end_angle", "<u2"),
        ("timestamp", "<u2"),
        ("distance", "<u2", (POINTS_PER_PACKET,)),
        ("intensity", "u1", (POINTS_PER_PACKET,)),
    ]
)

#: The 47 bytes of a measurement packet exactly as they travel on the wire.
WIRE_DTYPE: Final = np.dtype(
    [
        ("header", "u1"),
        ("ver_len", "u1"),
        ("speed", "<u2"),
        ("start_angle", "<u2"),
        ("points", [("distance", "<u2"), ("intensity", "u1")], (POINTS_PER_PACKET,)),
        ("end_angle", "<u2"),
        ("timestamp", "<u2"),
        ("crc", "u1"),
    ]
)
assert WIRE_DTYPE.itemsize == PACKET_LEN


#: How a model's rotation rate is set: by a PWM signal on a pin (the sensor takes no UART commands), by command
#: frames on its UART RX line (``ld19.commands``), or not published in any source this project could read.
SpeedControl = Literal["pwm", "command", "unknown"]


@dataclass(frozen=True, slots=True)
class Model:
    """A sensor that speaks the LD19 packet protocol.

    ``samples_per_second`` is the ranging rate (points per second, fixed by the device); ``baud`` is the UART rate
    (8N1), or ``None`` where the vendor does not publish it; ``scan_hz`` is the supported rotation range in Hz and
    ``default_hz`` the rate the sensor turns at when nobody sets it; ``range_m`` the rated distance range in metres;
    ``speed_control`` how the rotation rate is set (see :data:`SpeedControl`). Every model here turns clockwise
    seen from above, 0 degrees at its front: the LD19 datasheet's coordinate system; LDROBOT's ldlidar_stl_ros2
    (LD06, LD19, STL-27L) reverses the bin order to publish counter-clockwise scans, and ldlidar_sdk v3.3.1
    (``sl_transform.cpp``, LD14/LD14P) states "the default direction of radar rotation is clockwise"; for the
    STL-19P, STL-06P and STL-26 it is assumed from their siblings. Where each value comes from is noted at
    :data:`MODELS`.
    """

    name: str
    ranging: str
    baud: int | None
    samples_per_second: int
    scan_hz: tuple[float, float] = (5.0, 13.0)
    range_m: tuple[float, float] = (0.02, 12.0)
    default_hz: float = 10.0
    speed_control: SpeedControl = "pwm"

    @property
    def plausibility(self) -> Plausibility:
        """The rule a CRC-valid packet of this model must pass to be taken (see :class:`Plausibility`)."""
        return Plausibility(max_speed=round(2 * 360 * self.scan_hz[1]), samples_per_second=self.samples_per_second)

    @property
    def packets_per_second(self) -> float:
        """Measurement packets per second at the nominal ranging rate."""
        return self.samples_per_second / POINTS_PER_PACKET

    @property
    def link_load(self) -> float | None:
        """Fraction of the UART's capacity the packet stream uses (10 bits per byte on 8N1), if the baud is known."""
        if self.baud is None:
            return None
        return self.packets_per_second * PACKET_LEN * 10 / self.baud

    @property
    def takes_commands(self) -> bool:
        """Whether the sensor accepts the command frames of ``ld19.commands`` (start, stop, set the scan rate)."""
        return self.speed_control == "command"


@dataclass(frozen=True, slots=True)
class Plausibility:
    """What a CRC-valid measurement packet must hold to be taken: the fields a real sensor can send.

    CRC-8 lets one false frame in 256 through, and line noise holds many candidates; such a frame carries random
    fields. A packet is rejected (counted, and slid over like a CRC failure) unless:

    - ``start_angle`` and ``end_angle`` are below 36000 (0.01 degree) and ``timestamp`` below 30000 (ms);
    - ``speed`` is at most ``max_speed`` (deg/s): twice the model's fastest rated rotation;
    - its span ``(end - start) mod 36000`` is at most 3 times what the sensor turns at ``speed`` in the 11 sample
      periods between its first and last point, plus 2 degrees: ``span * sps <= 3 * 1100 * speed + 200 * sps``
      (integers, 0.01 degree). The LD06 manual's own packet (10.43 degrees at 2152 deg/s, about 2 times the
      nominal span) passes; the vendor's 1.5-times check rejects it.

    The rule is written once per backend: :meth:`accepts` here, ``ld_plausible_fields`` in ``_c/frames.c``.
    """

    max_speed: int
    samples_per_second: int

    def accepts(self, speed: Any, start_angle: Any, end_angle: Any, timestamp: Any) -> Any:
        """True when a packet with these raw header fields is possible for the model.

        Takes ints (returns a bool) or int64 numpy arrays of many packets (returns a bool array).
        """
        sps = self.samples_per_second
        span = (end_angle - start_angle) % ANGLE_MODULO
        return (
            (start_angle < ANGLE_MODULO)
            & (end_angle < ANGLE_MODULO)
            & (timestamp < TIMESTAMP_MODULO)
            & (speed <= self.max_speed)
            & (span * sps <= 3 * 1100 * speed + 200 * sps)
        )


# Sources, model by model (facts only; no vendor code is used). "SDK" = LDROBOT's ldlidar_sdk v3.3.1
# (``LdLidarDataProcess::SetProductType`` for samples/s, the demo's model table for baud rates).
# - LD06: SDK (4500 samples/s, 230400 baud); LD06 development manual (packet, no UART commands, speed by PWM);
#   rotation 5-13 Hz, typ. 10, and 0.02-12 m: the LD19's figures, which the LD06 shares (LD06 product docs as
#   tabulated by kaiaai/awesome-2d-lidars; no LD06 datasheet was readable here).
# - LD19: LD19 datasheet (as reproduced in the Autolabor navigation-kit docs): UART 230400, ranging 4500 Hz fixed,
#   0.02-12 m at 70 % reflectivity, scan 5-13 Hz (typ. 10) "set by external PWM", PWM 20-50 kHz, 40 % duty = 10 Hz.
# - STL-27L: SDK (21600 samples/s); ldlidar_stl_ros2 launch file (921600 baud); DFRobot SEN0589 datasheet (PWM
#   speed control); 0.03-25 m from the product page as tabulated by awesome-2d-lidars. Rotation range: NOT
#   verified (only "10 Hz" is published where this project could read); the LD19's 5-13 Hz is assumed.
# - STL-19P: youyeetoo STL-19P wiki (DTOF, 5000 measurements/s, motor speed by PWM input); 230400 baud: the
#   Waveshare D500 kit and the lds2d driver (not an LDROBOT document); 0.03-12 m: the product page as tabulated by
#   awesome-2d-lidars. Rotation range: NOT verified (10 Hz typical); 5-13 Hz assumed.
# - STL-06P, STL-26: SDK (5000 samples/s); baud not published in any source read here; ranges as tabulated by
#   awesome-2d-lidars (STL-06P 0.02-12 m; STL-26 0.1-12 m, typ. 6 Hz). Rotation range and speed control: NOT
#   verified; 5-13 Hz and PWM (like their siblings) assumed.
# - LD14P: LD14P datasheet as reproduced on the Waveshare D200 kit wiki: triangulation, 0.1-8.0 m, 4000 Hz,
#   UART 230400, "6 Hz by default, 2-8 Hz external control", "controlled through serial communication"; the SDK
#   (4000 samples/s, 230400 baud, command ids 0xA0/0xA1/0xA2; see ``ld19.commands``).
# - LD14: SDK (2300 samples/s, 115200 baud); rotation 2-8 Hz, typ. 6, from the LD14 datasheet as tabulated by
#   awesome-2d-lidars (which gives 0.15-8 m; 0.1-8 m is kept here, unverified). How its speed is set: unknown.
#: Every known model by its name (the sources of each fact are listed above).
MODELS: Final = MappingProxyType(
    {
        m.name: m
        for m in (
            # name, ranging, baud, samples/s, scan_hz (Hz), range_m (m), default_hz, speed_control
            Model("LD06", "DTOF", 230400, 4500),
            Model("LD19", "DTOF", 230400, 4500),
            Model("STL-19P", "DTOF", 230400, 5000, range_m=(0.03, 12.0)),
            Model("STL-27L", "DTOF", 921600, 21600, range_m=(0.03, 25.0)),
            Model("STL-06P", "DTOF", None, 5000),
            Model("STL-26", "DTOF", None, 5000, range_m=(0.1, 12.0), default_hz=6.0),
            Model("LD14P", "triangulation", 230400, 4000, (2.0, 8.0), (0.1, 8.0), 6.0, "command"),
            Model("LD14", "triangulation", 115200, 2300, (2.0, 8.0), (0.1, 8.0), 6.0, "unknown"),
        )
    }
)

#: Vendor prefixes a model name may carry ("LDROBOT-LD19", "LDLiDAR LD14P"); they are ignored when looking it up.
_VENDOR_PREFIXES: Final = ("LDROBOT", "LDLIDAR")


def _name_key(name: str) -> str:
    """The lookup key of a model name: upper case, letters and digits only, without a vendor prefix."""
    key = "".join(c for c in name.upper() if c.isascii() and c.isalnum())
    for prefix in _VENDOR_PREFIXES:
        if key.startswith(prefix) and len(key) > len(prefix):
            return key[len(prefix) :]
    return key


_BY_KEY: Final = MappingProxyType({_name_key(name): m for name, m in MODELS.items()})
assert len(_BY_KEY) == len(MODELS), "two model names share a lookup key"


def get_model(model: str | Model) -> Model:
    """Return the :class:`Model` named ``model``, or ``model`` itself if it is one.

    Names are matched ignoring case, ``-``, ``_``, spaces and a vendor prefix: ``"LD19"``, ``"ld19"``,
    ``"LDROBOT-LD19"``, ``"ldrobot_ld19"``, ``"STL19P"`` and ``"stl-19p"`` all resolve.
    """
    if isinstance(model, Model):
        return model
    if not isinstance(model, str):
        raise LD19TypeError(f"model must be a model name (str) or an ld19.Model, got {type(model).__name__}")
    found = _BY_KEY.get(_name_key(model))
    if found is None:
        raise LD19ValueError(
            f"unknown lidar model {model!r}: expected one of {', '.join(MODELS)} (any case; '-', '_', spaces and "
            "a vendor prefix such as 'LDROBOT-' are optional), or an ld19.Model"
        )
    return found


_check_int = integer  # the one rule (ld19.validation): a TypeError for a non-integer, a ValueError out of range


def _check_points(name: str, values: Sequence[int] | np.ndarray, hi: int, what: str) -> list[int]:
    seq = list(values)
    if len(seq) != POINTS_PER_PACKET:
        raise LD19ValueError(f"{name} must hold exactly {POINTS_PER_PACKET} values, got {len(seq)}")
    if all(type(v) is int and 0 <= v <= hi for v in seq):  # the common case, without a name made for each value
        return seq
    return [_check_int(f"{name}[{i}]", v, 0, hi, what) for i, v in enumerate(seq)]


def encode_packet(
    *,
    speed: int,
    start_angle: int,
    end_angle: int,
    timestamp: int,
    distances: Sequence[int] | np.ndarray,
    intensities: Sequence[int] | np.ndarray,
) -> bytes:
    """Encode one 47-byte measurement packet, CRC included, from raw units.

    ``speed`` in degrees per second (0..65535), ``start_angle``/``end_angle`` in 0.01 degree (0..35999, native
    clockwise frame), ``timestamp`` in milliseconds (0..29999), 12 ``distances`` in mm (0..65535, 0 = no return)
    and 12 ``intensities`` (0..255). Out-of-range values raise ``ValueError`` naming the field.
    """
    header = [
        HEADER,
        VER_LEN,
        *_le16(_check_int("speed", speed, 0, 0xFFFF, "degrees per second")),
        *_le16(_check_int("start_angle", start_angle, 0, ANGLE_MODULO - 1, "0.01 degree")),
    ]
    dist = _check_points("distances", distances, 0xFFFF, "millimetres")
    inten = _check_points("intensities", intensities, 0xFF, "intensity")
    body = bytearray(header)
    for d, i in zip(dist, inten, strict=True):
        body += bytes((d & 0xFF, d >> 8, i))
    body += bytes(_le16(_check_int("end_angle", end_angle, 0, ANGLE_MODULO - 1, "0.01 degree")))
    body += bytes(_le16(_check_int("timestamp", timestamp, 0, TIMESTAMP_MODULO - 1, "milliseconds")))
    body.append(crc8(body))
    return bytes(body)


def _le16(value: int) -> tuple[int, int]:
    return value & 0xFF, value >> 8


@dataclass(frozen=True, slots=True)
class Health:
    """A health frame of newer firmware (``54 E0 code crc``). ``code`` bit 0: motor stall; bit 1: window occluded."""

    code: int

    @property
    def motor_stall(self) -> bool:
        return bool(self.code & 0x01)

    @property
    def window_occluded(self) -> bool:
        return bool(self.code & 0x02)

    @classmethod
    def from_bytes(cls, frame: bytes) -> Health:
        """Parse a 4-byte health frame whose CRC has already been checked."""
        return cls(code=frame[2])


@dataclass(frozen=True, slots=True)
class DeviceInfo:
    """A device-info frame of newer firmware (23 bytes: ``54 0F`` speed, versions, serial number, CRC)."""

    speed: int
    product_version: int
    serial_number: int
    hw_version: int
    fw_version: int

    @classmethod
    def from_bytes(cls, frame: bytes) -> DeviceInfo:
        """Parse a 23-byte device-info frame whose CRC has already been checked."""
        speed = int.from_bytes(frame[2:4], "little")
        product = int.from_bytes(frame[4:6], "little")
        sn_high = int.from_bytes(frame[6:10], "little")
        sn_low = int.from_bytes(frame[10:14], "little")
        hw = int.from_bytes(frame[14:18], "little")
        fw = int.from_bytes(frame[18:22], "little")
        return cls(speed, product, (sn_high << 32) | sn_low, hw, fw)


def encode_health(code: int) -> bytes:
    """Encode a 4-byte health frame (``code`` 0..255)."""
    body = bytes((HEADER, HEALTH_TYPE, _check_int("code", code, 0, 0xFF, "health code")))
    return body + bytes((crc8(body),))


def encode_device_info(info: DeviceInfo) -> bytes:
    """Encode a 23-byte device-info frame."""
    body = bytearray((HEADER, DEVICE_INFO_TYPE))
    body += _check_int("speed", info.speed, 0, 0xFFFF, "degrees per second").to_bytes(2, "little")
    body += _check_int("product_version", info.product_version, 0, 0xFFFF, "u16").to_bytes(2, "little")
    sn = _check_int("serial_number", info.serial_number, 0, (1 << 64) - 1, "u64")
    body += (sn >> 32).to_bytes(4, "little") + (sn & 0xFFFFFFFF).to_bytes(4, "little")
    body += _check_int("hw_version", info.hw_version, 0, 0xFFFFFFFF, "u32").to_bytes(4, "little")
    body += _check_int("fw_version", info.fw_version, 0, 0xFFFFFFFF, "u32").to_bytes(4, "little")
    body.append(crc8(body))
    return bytes(body)
