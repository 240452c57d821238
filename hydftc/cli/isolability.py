"""The ``hydftc isolability`` command: which faults the sensors can tell apart, per robot.

Prints (or writes) the structural isolability table of `hydftc.diagnosers.isolability` for a
robot: per actuator and fault type, whether it is detectable, which faults it cannot be told
apart from with today's sensors (q, P1, P2 per valve) and with a supply-pressure sensor, and
why. The valve directions come from a scenario's reference (``--config``: a joint with a
non-zero amplitude moves both ways), else every joint moves both ways.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from hydftc.core.atomic import write_atomic
from hydftc.core.errors import ConfigError
from hydftc.core.resources import CONFIGS, ROBOTS, resolve
from hydftc.diagnosers.isolability import markdown, motion_of_config
from hydftc.model import load_robot
from hydftc.simulation.config import load_config

HELP = "structural fault isolability table of a robot"


def add_isolability_command(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``isolability ROBOT [--config CONFIG] [--unknown-load] [--out FILE]``."""
    parser = subparsers.add_parser("isolability", help=HELP, description=__doc__.splitlines()[0])
    parser.add_argument("robot", metavar="ROBOT", help="URDF path or shipped robot name")
    parser.add_argument("--config", metavar="CONFIG",
                        help="scenario whose reference gives the valve directions")
    parser.add_argument("--unknown-load", action="store_true",
                        help="no force balance r_F (contact, digging: the load is unknown)")
    parser.add_argument("--out", metavar="FILE", help="write the table to FILE (markdown)")
    parser.set_defaults(handler=run_isolability)
    return parser


def run_isolability(args: argparse.Namespace) -> int:
    """Print or write the table; 0 on success."""
    robot = load_robot(resolve(ROBOTS, args.robot, ConfigError))
    if args.config:
        config = load_config(resolve(CONFIGS, args.config, ConfigError))
        urdf = Path(config["robot"]["urdf"])
        if urdf.name != robot.path.name:
            raise ConfigError(f"{args.config}: its robot is {urdf.name}, not {robot.path.name}")
        moving = motion_of_config(robot, config)
    else:
        moving = tuple(True for _ in robot.valve_actuators)
    text = markdown(robot, moving, load_known=not args.unknown_load) + "\n"
    if args.out:
        write_atomic(args.out, text)
    else:
        sys.stdout.write(text)
    return 0
