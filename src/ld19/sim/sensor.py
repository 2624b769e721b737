"""The virtual LD19: a sans-I/O generator of the exact byte stream an LD19-family lidar sends in a simulated world.

Timing (device time, seconds since power-on; never the wall clock): the sensor ranges ``model.samples_per_second``
points per second (4500 for the LD19), 12 per packet; packet ``p`` holds samples ``12p .. 12p + 11``, its first
point is measured at ``12p / fs`` and its bytes are emitted once its 12th sample is done, at ``12(p + 1) / fs``.
Time is kept as an exact fraction, so ``advance(0.1)`` called 10 times yields the same packets as ``advance(1.0)``
(up to the binary rounding of 0.1) and the long-run rate is exact.

Geometry: the robot pose is (x m, y m, yaw rad; REP-103 world frame, CCW); the sensor sits at ``mount`` (x m
forward, y m left, yaw rad) in the robot frame, by default at its origin facing forward. The native angle ``a``
(degrees, 0 = sensor front, increasing clockwise seen from above) points along the world angle
``sensor_yaw - radians(a)``: an object on the robot's left (+y) appears at native ~270 deg. The pose is held during
a call, or moves linearly (per point, yaw the short way round) to ``advance(dt, to_pose=...)``'s pose over the call,
which skews a revolution as a real moving lidar does.

Rotation: the motor turns at ``360 * scan_hz`` deg/s with per-packet jitter (relative ``speed_jitter``) and follows
a change of :meth:`VirtualLD19.set_scan_hz` with a first-order lag (``motor_tau_s``). The packet's speed field is the
rounded rate in deg/s; its start/end angles are the rounded native angles (0.01 deg) of its first and 12th points;
the timestamp is the device millisecond clock of its first point, modulo 30000.

Measurement: true ranges come from ray casting (:mod:`ld19.sim.raycast`). Noise is Gaussian, sigma ``noise_sigma_m``
(10 mm, datasheet) from 0.3 m and ``near_noise_sigma_m`` below. Ranges below ``model.range_m[0]`` (0.02 m) or
beyond the reflectivity-scaled maximum (``model.range_m[1]`` = 12 m at 70 % reflectivity or more, shorter for
darker surfaces), grazing hits and a random fraction ``dropout`` of points give distance 0 and intensity 0 (no
return). Intensity is about 200 for white surfaces head-on within 6 m and falls with distance and incidence.

Link faults: ``bit_error_rate`` flips random bits of packets (per bit), ``packet_loss`` drops whole packets; both
are decided per packet, after the true values (see :class:`Truth`). Optional health frames (newer firmware) every
``1 / health_hz`` s carry :attr:`VirtualLD19.health_code`.

Determinism: every random draw comes from a generator seeded by (``seed``, block number) for fixed blocks of
packets, so the bytes depend only on the seed, the calls' total time and the poses, not on how time is chunked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Final

import numpy as np

from ..errors import LD19ValueError
from ..protocol import (
    ANGLE_MODULO,
    PACKET_LEN,
    POINTS_PER_PACKET,
    TIMESTAMP_MODULO,
    Model,
    encode_device_info,
    encode_health,
    get_model,
)
from ..validation import options_config
from .encode import encode_packets
from .raycast import Hits, cast_rays
from .sensor_config import SensorConfig, check_scan_hz
from .truth import Truth
from .world import Pose, World

__all__ = ["SensorConfig", "Truth", "VirtualLD19"]

#: (start time s, end time s, start pose, end pose) of a call that moves the robot
_Motion = tuple[float, float, Pose, Pose]

_BLOCK: Final = 256  # packets per block of random draws
_PACKET_BITS: Final = PACKET_LEN * 8
_CHUNK: Final = 8192  # packets generated per internal step (bounds memory for long advances)
_REFERENCE_REFLECTIVITY: Final = 0.7  # the datasheet's range figures hold at 70 % reflectivity
_GRAZING_COS: Final = 0.02  # hits at more than ~88.9 deg incidence return nothing


@dataclass(frozen=True, slots=True)
class _Randoms:
    speed_z: np.ndarray  # (B,)
    noise_z: np.ndarray  # (B, 12)
    dropout_u: np.ndarray  # (B, 12)
    intensity_z: np.ndarray  # (B, 12)
    loss_u: np.ndarray  # (B,)
    flip_bits: np.ndarray  # bit positions within the block's B * 47 * 8 bits


class VirtualLD19:
    """A simulated LD19-family lidar in a :class:`~ld19.sim.world.World` (see the module docstring).

    >>> from ld19.sim import VirtualLD19, room
    >>> sensor = VirtualLD19(room("default"))
    >>> data = sensor.advance(0.1)          # the bytes of the next 0.1 s of device time
    >>> sensor.set_pose(0.5, 0.0, 0.0)      # the robot moved
    >>> data += sensor.packets(10)          # exactly 10 more packets
    >>> sensor.last_truth.range_m.shape     # ground truth of the last call
    (10, 12)

    ``pose`` (x m, y m, yaw rad; world frame) defaults to ``world.start_pose``; ``mount`` is the sensor's pose in
    the robot frame (x m forward, y m left, yaw rad CCW). ``config`` (a :class:`~ld19.sim.SensorConfig`: model,
    seed, rotation rate in Hz, noise in m, link faults...) says how the sensor behaves; instead of ``config`` its
    fields may be given as keywords (a convenience: ``VirtualLD19(world, seed=3)`` is ``VirtualLD19(world,
    config=SensorConfig(seed=3))``; both at once is a ``TypeError``).
    """

    def __init__(
        self,
        world: World,
        pose: Pose | None = None,
        *,
        mount: Pose = (0.0, 0.0, 0.0),
        config: SensorConfig | None = None,
        **options: Any,
    ) -> None:
        cfg = options_config(SensorConfig, config, options, "config")
        self.config: SensorConfig = cfg
        self.world = world
        self.model: Model = get_model(cfg.model)
        self.health_code = cfg.health_code  #: the code the next health frames carry (0..255; may be changed)
        hz = self.model.default_hz if cfg.scan_hz is None else cfg.scan_hz
        omega = 360.0 * float(hz)
        self._motor = (omega, omega, 0.0)  # (target deg/s, rate at the last change deg/s, time of change s)
        self._theta = float(cfg.start_angle_deg) % 360.0  # native angle of the next packet's first point, deg
        self._ts0 = int(cfg.start_timestamp_ms) % TIMESTAMP_MODULO
        self._health_hz = Fraction(cfg.health_hz)
        self._time = Fraction(0)
        self._next_packet = 0
        self._next_health = 0
        self._info_sent = False
        self._block_cache: tuple[int, _Randoms] | None = None
        self.pose: Pose = world.start_pose if pose is None else _pose(pose)
        self.mount: Pose = _pose(mount)
        self.last_truth: Truth = Truth.concatenate([])
        self.packets_sent = 0  #: packets put on the link (not dropped) since power-on
        self.packets_dropped = 0  #: packets lost on the link since power-on

    # -- controls -------------------------------------------------------------------------------------------------
    def set_pose(self, x: float, y: float, yaw: float) -> None:
        """Move the robot to (``x``, ``y``) m, heading ``yaw`` rad (world frame); applies to the next packets."""
        self.pose = _pose((x, y, yaw))

    @property
    def sensor_pose(self) -> Pose:
        """The sensor's own pose in the world frame (the robot pose composed with ``mount``): m, m, rad."""
        x, y, yaw = self.pose
        mx, my, myaw = self.mount
        c, s = math.cos(yaw), math.sin(yaw)
        return (x + c * mx - s * my, y + s * mx + c * my, yaw + myaw)

    def set_scan_hz(self, hz: float) -> None:
        """Set the motor's target rotation rate in Hz (the PWM input); the rate follows with lag ``motor_tau_s``."""
        hz = check_scan_hz(self.model, hz)
        now = float(self._time)
        self._motor = (360.0 * float(hz), float(self._omega(np.array([now]))[0]), now)

    @property
    def scan_hz(self) -> float:
        """The motor's target rotation rate, Hz."""
        return self._motor[0] / 360.0

    @property
    def time(self) -> float:
        """Device time in seconds since power-on."""
        return float(self._time)

    @property
    def packet_index(self) -> int:
        """Number of packets generated so far (sent or dropped): the index of the next packet."""
        return self._next_packet

    # -- the stream -----------------------------------------------------------------------------------------------
    def advance(self, dt: float | Fraction, *, to_pose: Pose | None = None) -> bytes:
        """Advance device time by ``dt`` seconds and return the bytes the sensor sent in that interval.

        With ``to_pose`` (x m, y m, yaw rad) the robot moves linearly from :attr:`pose` to it over the interval (each
        point is measured from where the robot is at its time) and ends there; otherwise the pose is held.
        The ground truth of the packets generated is in :attr:`last_truth`.
        """
        step = dt if isinstance(dt, Fraction | int) else Fraction(float(dt))
        if step < 0:
            raise LD19ValueError(f"dt={dt!r} must be >= 0 (seconds of device time)")
        end = self.pose if to_pose is None else _pose(to_pose)
        motion = (float(self._time), float(self._time + step), self.pose, end) if end != self.pose else None
        self._time += step
        fs = self.model.samples_per_second
        ready = (self._time.numerator * fs) // (self._time.denominator * POINTS_PER_PACKET)
        data = self._emit(int(ready), motion)
        self.pose = end
        return data

    def packets(self, n: int, *, to_pose: Pose | None = None) -> bytes:
        """Advance device time to the emission of exactly ``n`` more packets and return the bytes sent."""
        if n < 0:
            raise LD19ValueError(f"n={n!r} must be >= 0 (packets)")
        target = Fraction(POINTS_PER_PACKET * (self._next_packet + n), self.model.samples_per_second)
        return self.advance(max(target - self._time, Fraction(0)), to_pose=to_pose)

    def _emit(self, p_end: int, motion: _Motion | None) -> bytes:
        # pieces of output: (emission time s, order, bytes); the order puts a packet before a frame at the same time
        pieces: list[tuple[float, int, bytes]] = []
        if self.config.device_info is not None and not self._info_sent:
            pieces.append((0.0, -1, encode_device_info(self.config.device_info)))
            self._info_sent = True
        health_t: list[float] = []
        if self._health_hz:
            while (t_h := Fraction(self._next_health + 1) / self._health_hz) <= self._time:
                health_t.append(float(t_h))
                self._next_health += 1
            pieces += [(t, 1, encode_health(self.health_code & 0xFF)) for t in health_t]
        truths: list[Truth] = []
        emit_dt = POINTS_PER_PACKET / self.model.samples_per_second
        p = self._next_packet
        while p < p_end:
            q = min(p + _CHUNK, p_end)
            raw, truth = self._generate(p, q, motion)
            kept = ~truth.dropped
            rows = raw[kept]
            emit_t = (truth.packet_index[kept] + 1) * emit_dt
            cuts = np.unique(np.searchsorted(emit_t, health_t, side="right")) if health_t else np.empty(0, np.int64)
            for a, b in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [len(rows)]]), strict=True):
                if b > a:
                    pieces.append((float(emit_t[a]), 0, rows[a:b].tobytes()))
            self.packets_sent += len(rows)
            self.packets_dropped += len(kept) - len(rows)
            if self.config.keep_truth:
                truths.append(truth)
            p = q
        self._next_packet = p_end
        pieces.sort(key=lambda item: item[:2])
        self.last_truth = Truth.concatenate(truths)
        return b"".join(piece for _, _, piece in pieces)

    # -- generation -----------------------------------------------------------------------------------------------
    def _omega(self, t: np.ndarray) -> np.ndarray:
        target, start, t0 = self._motor
        if self.config.motor_tau_s <= 0 or target == start:
            return np.full(t.shape, target)
        omega: np.ndarray = target + (start - target) * np.exp(-np.maximum(t - t0, 0.0) / self.config.motor_tau_s)
        return omega

    def _block(self, b: int) -> _Randoms:
        if self._block_cache is not None and self._block_cache[0] == b:
            return self._block_cache[1]
        rng = np.random.default_rng(np.random.SeedSequence([self.config.seed, b]))
        shape = (_BLOCK, POINTS_PER_PACKET)
        speed_z = rng.standard_normal(_BLOCK)
        noise_z = rng.standard_normal(shape)
        dropout_u = rng.random(shape)
        intensity_z = rng.standard_normal(shape)
        loss_u = rng.random(_BLOCK)
        nbits = _BLOCK * _PACKET_BITS
        nflip = int(rng.binomial(nbits, self.config.bit_error_rate)) if self.config.bit_error_rate > 0 else 0
        flips = rng.integers(0, nbits, nflip)
        r = _Randoms(speed_z, noise_z, dropout_u, intensity_z, loss_u, flips)
        self._block_cache = (b, r)
        return r

    def _randoms(self, p0: int, p1: int) -> tuple[_Randoms, np.ndarray]:
        """Random draws for packets [p0, p1), and the flipped bits as (row, byte, bit) triples."""
        blocks = [self._block(b) for b in range(p0 // _BLOCK, (p1 - 1) // _BLOCK + 1)]
        off = p0 - (p0 // _BLOCK) * _BLOCK
        n = p1 - p0

        def cat(name: str) -> np.ndarray:
            return np.concatenate([getattr(r, name) for r in blocks])[off : off + n]

        flips = []
        for k, r in enumerate(blocks):
            rows = r.flip_bits // _PACKET_BITS + k * _BLOCK - off
            keep = (rows >= 0) & (rows < n)
            bits = r.flip_bits[keep] % _PACKET_BITS
            flips.append(np.stack([rows[keep], bits // 8, bits % 8], axis=1))
        none = np.empty(0, dtype=np.int64)
        rnd = _Randoms(cat("speed_z"), cat("noise_z"), cat("dropout_u"), cat("intensity_z"), cat("loss_u"), none)
        return rnd, np.concatenate(flips)

    def _poses(self, t: np.ndarray, motion: _Motion | None) -> np.ndarray:
        """Robot poses (..., 3) at device times ``t`` (s): held, or interpolated along ``motion``."""
        if motion is None:
            return np.broadcast_to(np.array(self.pose), (*t.shape, 3)).copy()
        t0, t1, (x0, y0, a0), (x1, y1, a1) = motion
        f = np.clip((t - t0) / (t1 - t0), 0.0, 1.0) if t1 > t0 else np.ones(t.shape)
        turn = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi
        return np.stack([x0 + f * (x1 - x0), y0 + f * (y1 - y0), a0 + f * turn], axis=-1)

    def _generate(self, p0: int, p1: int, motion: _Motion | None) -> tuple[np.ndarray, Truth]:
        """Wire bytes ((n, 47) uint8, damage applied) and ground truth of packets [p0, p1)."""
        n = p1 - p0
        fs = self.model.samples_per_second
        rnd, flips = self._randoms(p0, p1)
        index = np.arange(p0, p1, dtype=np.int64)
        t_first = index * (POINTS_PER_PACKET / fs)

        omega = self._omega(t_first) * (1.0 + self.config.speed_jitter * np.clip(rnd.speed_z, -3.0, 3.0))
        step = omega / fs  # degrees per sample
        advance = step * POINTS_PER_PACKET
        theta0 = self._theta + np.concatenate([[0.0], np.cumsum(advance[:-1])])
        self._theta = float(theta0[-1] + advance[-1]) % 360.0
        theta = (theta0[:, None] + step[:, None] * np.arange(POINTS_PER_PACKET)) % 360.0

        pose, hits = self._cast(theta, t_first, motion)
        distance, intensity = self._measure(hits, rnd, n)

        speed = np.clip(np.rint(omega), 0, 0xFFFF).astype(np.uint16)
        start = np.rint(theta[:, 0] * 100.0).astype(np.int64) % ANGLE_MODULO
        end = np.rint(theta[:, -1] * 100.0).astype(np.int64) % ANGLE_MODULO
        stamp = (self._ts0 + (index * POINTS_PER_PACKET * 1000) // fs) % TIMESTAMP_MODULO
        raw = encode_packets(speed, start, end, stamp, distance, intensity)

        damaged = np.zeros(n, dtype=bool)
        if len(flips):
            np.bitwise_xor.at(raw, (flips[:, 0], flips[:, 1]), (1 << flips[:, 2]).astype(np.uint8))
            damaged[flips[:, 0]] = True
        dropped = rnd.loss_u < self.config.packet_loss
        rng_m = hits.distance.reshape(n, POINTS_PER_PACKET)
        truth = Truth(index, t_first, theta, rng_m, distance, intensity, speed, dropped, damaged, np.array(pose))
        return raw, truth

    def _cast(self, theta: np.ndarray, t_first: np.ndarray, motion: _Motion | None) -> tuple[np.ndarray, Hits]:
        """The robot pose at each packet's first point ((n, 3): m, m, rad) and the rays of every point, cast from
        where the sensor is at that point's time along native angles ``theta`` ((n, 12) deg, clockwise)."""
        n = len(theta)
        origin: tuple[float, float] | np.ndarray
        if motion is None:  # the common case: one pose for the whole call
            sx, sy, syaw = self.sensor_pose
            origin, world_angle = (sx, sy), syaw - np.radians(theta).ravel()
            pose = np.broadcast_to(np.array(self.pose), (n, 3))
        else:
            fs = self.model.samples_per_second
            robot = self._poses(t_first[:, None] + np.arange(POINTS_PER_PACKET) / fs, motion)  # (n, 12, 3)
            mx, my, myaw = self.mount
            c, s = np.cos(robot[..., 2]), np.sin(robot[..., 2])
            origin = np.stack([robot[..., 0] + c * mx - s * my, robot[..., 1] + s * mx + c * my], axis=-1)
            origin = origin.reshape(-1, 2)
            world_angle = (robot[..., 2] + myaw - np.radians(theta)).ravel()
            pose = robot[:, 0, :]
        circles, _ = self.world.all_circles()
        return pose, cast_rays(origin, world_angle, self.world.segments, circles, caster=self.config.caster)

    def _measure(self, hits: Hits, rnd: _Randoms, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The distances (mm, uint16) and intensities (0..255, uint8) of ``n`` packets' ray hits, 0 for no return:
        out of range (shorter for dark surfaces), grazing, or dropped out; noise and intensity drawn from ``rnd``."""
        rng_m = hits.distance.reshape(n, POINTS_PER_PACKET)
        cos_inc = hits.cos_incidence.reshape(n, POINTS_PER_PACKET)
        refl_all = np.concatenate([self.world.segment_reflectivity, self.world.all_circles()[1], [0.0]])
        refl = refl_all[hits.primitive.reshape(n, POINTS_PER_PACKET)]  # index -1 picks the trailing 0
        cfg = self.config
        lo, hi = self.model.range_m
        max_range = hi * np.sqrt(np.minimum(refl / _REFERENCE_REFLECTIVITY, 1.0))
        finite = np.isfinite(rng_m)
        safe = np.where(finite, rng_m, 0.0)
        ok = finite & (safe >= lo) & (safe <= max_range) & (cos_inc > _GRAZING_COS) & (rnd.dropout_u >= cfg.dropout)
        sigma = np.where(safe < 0.3, cfg.near_noise_sigma_m, cfg.noise_sigma_m)
        measured = np.rint((safe + sigma * rnd.noise_z) * 1000.0)
        distance = np.where(ok, np.clip(measured, 1, 0xFFFF), 0).astype(np.uint16)
        falloff = np.where(safe <= 6.0, 1.0, 6.0 / np.maximum(safe, 6.0))
        level = (100.0 + 120.0 * refl) * (0.6 + 0.4 * cos_inc) * falloff + 3.0 * rnd.intensity_z
        intensity = np.where(ok, np.clip(np.rint(level), 1, 255), 0).astype(np.uint8)
        return distance, intensity


def _pose(pose: Pose | tuple[float, ...]) -> Pose:
    x, y, yaw = (float(v) for v in pose)
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise LD19ValueError(f"pose={pose!r} must be finite (x m, y m, yaw rad)")
    return (x, y, yaw)
