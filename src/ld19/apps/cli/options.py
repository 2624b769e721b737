"""The ``ld19`` command's options, each defined once here and shared by the commands that take it.

The scan options are named after the vendor's ROS 2 node (``ldlidar_stl_ros2``) where it has one. The vendor
node's launch parameters and their options here (degrees where the vendor uses degrees):

=========================================  ==================================================================
vendor parameter                           ld19 option
=========================================  ==================================================================
``topic_name`` (``scan``)                  ``--topic-name`` (default ``/scan``)
``frame_id`` (``base_laser``)              ``--frame-id`` (default ``laser``)
``laser_scan_dir`` (``True``: ccw)         ``--laser-scan-dir true|false`` (or ``ccw|cw``; default ``true``)
``enable_angle_crop_func``                 ``--enable-angle-crop-func``
``angle_crop_min``, ``angle_crop_max``     ``--angle-crop-min``, ``--angle-crop-max`` (degrees)
(range limits: fixed in the node)          ``--range-min``, ``--range-max`` (m)
(none: a static transform)                 ``--yaw-offset`` (degrees, counter-clockwise), ``--mirrored``
(0..360 degrees)                           ``--angle-min`` (degrees; ld19: -180, the vendor's layout: 0)
=========================================  ==================================================================

The crop is in the published scan's frame, counted in its direction from 0 as the vendor node counts it:
counter-clockwise degrees with ``--laser-scan-dir true``, clockwise degrees with ``false``; points with
``angle_crop_min <= angle <= angle_crop_max`` become NaN.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Final

from ...errors import LD19ValueError

if TYPE_CHECKING:
    from ...protocol import Model
    from ...scan import Direction
    from ...scan_config import ScanConfig

__all__ = [
    "LIMITS",
    "Limit",
    "add_baud",
    "add_behaviour",
    "add_bins",
    "add_config_options",
    "add_force",
    "add_frame_id",
    "add_goal",
    "add_hz",
    "add_layout_options",
    "add_model",
    "add_noise_seed",
    "add_port",
    "add_port_options",
    "add_room",
    "add_seconds",
    "add_source_options",
    "add_strict",
    "epoch",
    "goal_for",
    "layout",
    "number",
    "requested_model",
    "scan_config",
    "warn_empty_bins",
]

_DIRECTIONS = {"true": "ccw", "ccw": "ccw", "false": "cw", "cw": "cw"}


def _direction(text: str) -> str:
    try:
        return _DIRECTIONS[text.lower()]
    except KeyError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected true (counter-clockwise) or false (clockwise)") from None


#: What the helpers add options to: a parser, or one of its argument groups.
Container = argparse._ActionsContainer


def _model_name(text: str) -> str:
    """``--model``: any spelling :func:`ld19.get_model` accepts, turned into the model's own name."""
    from ...protocol import get_model

    try:
        return get_model(text).name
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc


@dataclass(frozen=True, slots=True)
class Limit:
    """The values a numeric option takes: finite, ``lo <= value <= hi`` (``lo < value`` when ``open_lo``), whole
    when ``integer``; ``unit`` is said in the error. The bounds keep every value inside the format it goes into."""

    lo: float
    hi: float
    unit: str = ""
    integer: bool = False
    open_lo: bool = False

    def check(self, text: str) -> float:
        """``text`` as the option's value, or ``argparse.ArgumentTypeError`` saying what was expected."""
        kind = "a whole number" if self.integer else "a number"
        span = f"above {_fmt(self.lo)}, at most" if self.open_lo else f"from {_fmt(self.lo)} to"
        unit = f" {self.unit}" if self.unit else ""
        expected = f"{text!r}: expected {kind} {span} {_fmt(self.hi)}{unit}"
        try:
            value: float = int(text) if self.integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(expected) from None
        below = value <= self.lo if self.open_lo else value < self.lo
        if not math.isfinite(value) or below or value > self.hi:
            raise argparse.ArgumentTypeError(expected)
        return value


def _fmt(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


_U32 = 2**32 - 1
#: Every numeric option of the ``ld19`` command and the values it takes (positional ones by their ``dest``).
LIMITS: Final[dict[str, Limit]] = {
    "--seconds": Limit(0, 1e8, "s"),  # 0: stop at once
    "--hz": Limit(0, 100, "Hz", open_lo=True),  # the model's own range is checked when the sensor is made
    "value": Limit(0, 100, "Hz", open_lo=True),  # `ld19 motor hz VALUE`
    "--speed": Limit(0, 1000, "times real time", open_lo=True),
    "--seed": Limit(0, 2**63 - 1, integer=True),
    "--rooms": Limit(0, 100_000, "rooms", integer=True),
    "--baud": Limit(1, 10_000_000, "bit/s", integer=True),
    "--range-min": Limit(0, 1000, "m"),
    "--range-max": Limit(0, 1000, "m", open_lo=True),
    "--yaw-offset": Limit(-360, 360, "degrees"),
    "--angle-min": Limit(-360, 360, "degrees"),
    "--angle-crop-min": Limit(0, 360, "degrees"),
    "--angle-crop-max": Limit(0, 360, "degrees"),
    "--start-time": Limit(0, 2**31 - 1, "s since the epoch"),  # a ROS 2 stamp's int32 seconds
    "--bins": Limit(1, 1_000_000, "bins", integer=True),
    "--scan": Limit(-_U32, _U32, integer=True),
    "--port": Limit(0, 65535, "(a TCP port; 0: any free one)", integer=True),
    "--http-port": Limit(0, 65535, "(a TCP port; 0: any free one)", integer=True),
    "--max-clients": Limit(1, 10_000, "clients", integer=True),
    "--max-backlog": Limit(0.1, 4096, "MB"),  # at least the guard's 64 kB read
    "--workers": Limit(1, 1024, "workers", integer=True),
    "--jobs": Limit(1, 1024, "worker processes", integer=True),
    "--goal": Limit(-10_000, 10_000, "m"),  # each of x and y
}


def number(option: str) -> Callable[[str], Any]:
    """The ``type=`` of the numeric option ``option``: its text parsed and checked against ``LIMITS[option]``."""
    limit = LIMITS[option]

    def parse(text: str) -> float:
        return limit.check(text)

    parse.__name__ = f"number({option})"
    parse.limit = limit  # type: ignore[attr-defined]
    return parse


def epoch(text: str) -> float:
    """``--start-time``: seconds since the Unix epoch, or an ISO 8601 date and time (UTC unless it says)."""
    import datetime

    try:
        float(text)
    except ValueError:
        pass
    else:
        return LIMITS["--start-time"].check(text)
    try:
        when = datetime.datetime.fromisoformat(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected seconds since the epoch or ISO 8601") from None
    seconds = (when if when.tzinfo else when.replace(tzinfo=datetime.UTC)).timestamp()
    return LIMITS["--start-time"].check(repr(seconds))


epoch.limit = LIMITS["--start-time"]  # type: ignore[attr-defined]  # what number() marks on its own types


class _GivenModel(argparse.Action):
    """``--model`` stores the name and records that it was given, so that a log's own model wins only by default."""

    def __call__(self, parser: argparse.ArgumentParser, ns: argparse.Namespace, value: Any, opt: Any = None) -> None:
        ns.model, ns.model_given = value, True


def add_model(p: Container, default: str = "LD19") -> None:
    """``--model``: the sensor model, by any name :func:`ld19.get_model` accepts (choices: ``ld19.MODELS``)."""
    from ...protocol import MODELS

    p.add_argument(
        "--model",
        default=default,
        type=_model_name,
        action=_GivenModel,
        metavar="MODEL",
        help=f"sensor model: {', '.join(MODELS)} (any case, 'LDROBOT-' prefix allowed; default: {default})",
    )
    p.set_defaults(model_given=False)


def requested_model(args: argparse.Namespace) -> str | None:
    """``--model`` if given, else ``None``: an ld19 log is then decoded with the model it names."""
    return str(args.model) if getattr(args, "model_given", False) else None


def add_port(p: Container, note: str = "(or a path from `ld19 emulate`)", **kwargs: Any) -> None:
    """``port``: the serial port of a real sensor (``kwargs`` as for ``add_argument``, e.g. ``nargs="?"``)."""
    p.add_argument("port", help=f"serial port of the lidar, e.g. /dev/ttyUSB0 {note}", **kwargs)


def add_baud(p: Container, what: str = "") -> None:
    """``--baud``: the UART rate in bit/s, default the model's; ``what`` names the source it is for, if any."""
    p.add_argument(
        "--baud",
        type=number("--baud"),
        default=None,
        help=f"{what}baud rate, bit/s (default: the model's, 230400 for the LD19)",
    )


def add_seconds(p: Container) -> None:
    """``--seconds``: stop a long-running command after this many (wall-clock) seconds."""
    p.add_argument(
        "--seconds", type=number("--seconds"), default=None, help="stop after this many seconds (default: until Ctrl-C)"
    )


def add_port_options(p: Container) -> None:
    """A real sensor on a serial port: ``port``, ``--model``, ``--baud``, ``--seconds``."""
    add_port(p)
    add_model(p)
    add_baud(p)
    add_seconds(p)


def add_room(p: Container, what: str = "") -> None:
    """``--room``: a built-in room of the simulator (choices: ``ld19.sim.ROOMS``)."""
    from ...sim.world import ROOMS

    p.add_argument(
        "--room",
        default="default",
        choices=list(ROOMS),
        help=f"{what}built-in room: {', '.join(ROOMS)} (default: default)",
    )


def add_hz(p: Container, what: str = "") -> None:
    """``--hz``: the virtual sensor's rotation rate in Hz, default the model's own."""
    p.add_argument(
        "--hz",
        type=number("--hz"),
        default=None,
        help=f"{what}rotation rate within the model's range, Hz (default: its own, LD19: 10)",
    )


def add_noise_seed(p: Container) -> None:
    """``--seed``: the random seed of the virtual sensor's noise and dropouts."""
    p.add_argument(
        "--seed", type=number("--seed"), default=0, help="random seed of the sensor's noise and dropouts (default: 0)"
    )


def add_behaviour(p: Container, help: str, default: str | None = None) -> None:
    """``--behaviour`` (or ``--behavior``): a behaviour by name (choices: the registry's,
    :func:`ld19.sim.registry.behaviour_registry`, plug-ins included); ``help`` says what the command does with it."""
    from ...sim.registry import behaviour_registry

    p.add_argument("--behaviour", "--behavior", default=default, choices=list(behaviour_registry().names), help=help)


def _goal(text: str) -> tuple[float, float]:
    """``--goal X,Y``: two numbers separated by a comma, each checked against ``LIMITS["--goal"]`` (m)."""
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"{text!r}: expected X,Y, two numbers in m (a negative X: --goal=-1,2)")
    x, y = (LIMITS["--goal"].check(part.strip()) for part in parts)
    return (x, y)


_goal.limit = LIMITS["--goal"]  # type: ignore[attr-defined]  # what number() marks on its own types
_goal.pair = True  # type: ignore[attr-defined]  # two values of that limit, X,Y


def add_goal(p: Container, frame: str) -> None:
    """``--goal X,Y``: the goal of a behaviour that steers to one (goto), x and y in m in ``frame`` (said in the
    help); :func:`goal_for` checks it against ``--behaviour``."""
    p.add_argument(
        "--goal",
        type=_goal,
        default=None,
        metavar="X,Y",
        help=f"the goal of a behaviour that steers to one (goto: required with it, refused with the others): x and y "
        f"in m, {frame} (a negative X: --goal=-1,2)",
    )


def goal_for(
    behaviour: str | None, goal: tuple[float, float] | None, option: str = "--behaviour"
) -> tuple[float, float] | None:
    """``goal`` (``--goal``) when ``behaviour`` (the value of ``option``) steers to a goal and it is given, ``None``
    when neither; otherwise :class:`~ld19.errors.LD19ValueError`, one line naming both options."""
    from ...sim.registry import behaviour_registry, resolve

    steers = behaviour in behaviour_registry().names and resolve(behaviour).goal
    if steers and goal is None:
        raise LD19ValueError(f"{option} {behaviour} steers to a goal: give --goal X,Y (m)")
    if goal is not None and not steers:
        what = f"{option} {behaviour} takes no goal" if behaviour is not None else f"it needs {option} goto"
        raise LD19ValueError(f"--goal {goal[0]:g},{goal[1]:g}: {what}")
    return goal


def add_source_options(p: Container, serial: str) -> None:
    """The options of the live scan sources (``serve``, ``view``); ``serial`` names the serial port's argument."""
    add_seconds(p)
    add_room(p, "--virtual: ")
    add_hz(p, "--virtual: ")
    p.add_argument("--speed", type=number("--speed"), default=1.0, help="--log: replay speed factor (default: 1)")
    add_baud(p, f"{serial}: ")
    add_model(p)


def add_frame_id(p: Container, field: str = "frame_id") -> None:
    """``--frame-id``: the vendor node's ``frame_id``, written to the scans' ``field``."""
    p.add_argument("--frame-id", default="laser", help=f"vendor frame_id: {field} of the scans (default: laser)")


def add_bins(p: Container) -> None:
    """``--bins``: fixed bins per turn of a LaserScan."""
    p.add_argument(
        "--bins",
        type=number("--bins"),
        default=360,
        help="fixed bins per turn (default: 360, 1 degree each; an LD19 at 10 Hz measures 450 points a turn)",
    )


def add_force(p: Container) -> None:
    """``--force``: overwrite an existing output."""
    p.add_argument("--force", action="store_true", help="overwrite the output if it exists (default: refuse)")


def add_strict(p: Container) -> None:
    """``--strict``: a damaged log is an error (exit status 2) instead of a warning."""
    p.add_argument(
        "--strict",
        action="store_true",
        help="a damaged log (cut short, impossible record) is an error: exit 2 (default: use the good part, warn)",
    )


def add_config_options(p: Container) -> None:
    """Mounting and range limits: ``--range-min``/``--range-max`` (m), ``--yaw-offset`` (deg), ``--mirrored``."""
    g = p.add_argument_group("scan options (the robot frame: REP-103, x forward, y left)")
    g.add_argument(
        "--range-min",
        type=number("--range-min"),
        default=None,
        metavar="M",
        help="shortest valid range, m (default: the model's, LD19: 0.02)",
    )
    g.add_argument(
        "--range-max",
        type=number("--range-max"),
        default=None,
        metavar="M",
        help="longest valid range, m (default: the model's, LD19: 12)",
    )
    g.add_argument(
        "--yaw-offset",
        type=number("--yaw-offset"),
        default=0.0,
        metavar="DEG",
        help="mounting yaw: the sensor's 0 degrees from the robot's x axis, degrees counter-clockwise (default: 0)",
    )
    g.add_argument(
        "--mirrored",
        action="store_true",
        help="the sensor is mounted upside down (it then turns counter-clockwise seen from above)",
    )
    g.add_argument(
        "--enable-angle-crop-func",
        action="store_true",
        help="vendor enable_angle_crop_func: blank (NaN) the points from --angle-crop-min to --angle-crop-max",
    )
    g.add_argument(
        "--angle-crop-min",
        type=number("--angle-crop-min"),
        default=135.0,
        metavar="DEG",
        help="vendor angle_crop_min: degrees in the scan's direction from 0 (default: 135)",
    )
    g.add_argument(
        "--angle-crop-max",
        type=number("--angle-crop-max"),
        default=225.0,
        metavar="DEG",
        help="vendor angle_crop_max: degrees, at least --angle-crop-min (default: 225)",
    )


def add_layout_options(p: Container, topic: bool = True) -> None:
    """The LaserScan layout: ``--bins``, ``--angle-min`` (deg), ``--laser-scan-dir``, and ``--topic-name``."""
    g = p.add_argument_group("LaserScan layout (sensor_msgs/LaserScan fields)")
    if topic:
        g.add_argument("--topic-name", default="/scan", help="vendor topic_name: the LaserScan topic (default: /scan)")
    add_bins(g)
    g.add_argument(
        "--angle-min",
        type=number("--angle-min"),
        default=-180.0,
        metavar="DEG",
        help="angle_min: where bin 0 starts, degrees (default: -180, REP-103 [-180, 180); the vendor node: 0). "
        "stamp + i*time_increment is bin i's time for every bin when this equals --yaw-offset; otherwise the bins "
        "past the sensor's 0 degrees were swept one scan_time later",
    )
    g.add_argument(
        "--laser-scan-dir",
        type=_direction,
        default="ccw",
        metavar="true|false",
        help="vendor "
        "laser_scan_dir: true = bins counter-clockwise (REP-103, the default), false = clockwise, the "
        "sensor's own order (angle_increment < 0)",
    )


def scan_config(args: argparse.Namespace) -> ScanConfig:
    """The :class:`ld19.ScanConfig` the options give (SI units: radians, metres)."""
    from ...scan_config import ScanConfig

    config: dict[str, Any] = {
        "range_min": args.range_min,
        "range_max": args.range_max,
        "yaw_offset": math.radians(args.yaw_offset),
        "mirrored": args.mirrored,
    }
    if args.enable_angle_crop_func:
        lo, hi = args.angle_crop_min, args.angle_crop_max
        if not (0.0 <= lo < hi <= 360.0):
            raise LD19ValueError(
                f"--angle-crop-min {lo:g} and --angle-crop-max {hi:g} must be 0 <= min < max <= 360 deg"
            )
        ccw = getattr(args, "laser_scan_dir", "ccw") == "ccw"
        config["masked_sectors"] = [
            (math.radians(lo), math.radians(hi)) if ccw else (-math.radians(hi), -math.radians(lo))
        ]
    return ScanConfig(**config)


def layout(args: argparse.Namespace) -> tuple[int, float, Direction]:
    """``(bins, angle_min in radians, direction)`` from the layout options."""
    direction: Direction = "ccw" if args.laser_scan_dir == "ccw" else "cw"
    return args.bins, math.radians(args.angle_min), direction


def warn_empty_bins(bins: int, model: str | Model, hz: float | None = None) -> None:
    """One line on stderr when ``bins`` exceeds the points a turn of ``model`` holds at ``hz`` (Hz; default: the
    model's rate)."""
    from ...protocol import get_model

    model = get_model(model)
    rate = model.default_hz if hz is None else hz
    points = int(model.samples_per_second / rate)
    if bins > points:
        print(
            f"ld19: warning: --bins {bins} is more than the {points} points a {rate:g} Hz {model.name} measures per "
            f"turn: at least {bins - points} bins stay empty (NaN) in every scan",
            file=sys.stderr,
        )
