"""``hopper bag record|play|info|repair``: rosbag2 bags of the contract topics (rosbags, no ROS CLI)."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from . import UserError
from .common import add_param_args, add_param_option, config_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bag", help="record, play, inspect and repair rosbag2 bags")
    verbs = p.add_subparsers(dest="bag_verb", required=True, metavar="ACTION")

    rec = verbs.add_parser("record", help="run the recorder node until Ctrl-C")
    add_param_option(rec, "--output", "bag.output", help="bag directory to create (default: bags/hopper_<UTC>)")
    add_param_option(rec, "--storage", "bag.storage")
    rec.add_argument("--topics", nargs="+", metavar="T", help="contract topics (e.g. toe/force); default all")
    add_param_option(rec, "--regex", "bag.topics_regex", help="record only resolved names matching this regex")
    add_param_args(rec)
    rec.add_argument("--ros-args", nargs=argparse.REMAINDER, default=[], help="passed to the node (remaps, -p)")
    rec.set_defaults(func=_record)

    from ..nodes.player import add_play_args

    play = verbs.add_parser("play", help="publish a bag's messages again (the player node)")
    add_play_args(play)
    play.add_argument("--ros-args", nargs=argparse.REMAINDER, default=[], help="passed to the node (remaps)")
    play.set_defaults(func=_play)

    info = verbs.add_parser("info", help="topics, types, counts, duration, storage (as ros2 bag info)")
    info.add_argument("bag")
    info.set_defaults(func=_info)

    rep = verbs.add_parser("repair", help="recover a bag whose recorder was killed (up to its last flush)")
    rep.add_argument("bag")
    rep.set_defaults(func=_repair)


def _bag_errors(fn):
    def wrapped(args: argparse.Namespace) -> int:
        from ..bag.errors import BagError

        try:
            return fn(args)
        except BagError as exc:
            raise UserError(str(exc)) from None

    return wrapped


def _record(args: argparse.Namespace) -> int:
    from ..nodes import recorder
    from ..system.node_table import ros_args, write_params_file

    if args.output and Path(args.output).exists():
        raise UserError(f"{args.output} exists already (a bag is never overwritten)")
    cfg = config_from_args(args, {"bag.topics": ",".join(args.topics)} if args.topics else {})
    with tempfile.TemporaryDirectory(prefix="hopper-bag-") as tmp:
        params = write_params_file(cfg, Path(tmp) / "params.yaml")
        ros = [*ros_args(params), *_ros_tail(args.ros_args)]
        return recorder.main(["recorder", *ros])


def _ros_tail(extra: list[str]) -> list[str]:
    return [a for a in extra if a != "--ros-args"]


def _play(args: argparse.Namespace) -> int:
    from ..nodes import player

    return player.play(args, ["player", "--ros-args", *_ros_tail(args.ros_args)] if args.ros_args else ["player"])


@_bag_errors
def _info(args: argparse.Namespace) -> int:
    from ..bag.info import bag_info

    print(bag_info(args.bag))
    return 0


@_bag_errors
def _repair(args: argparse.Namespace) -> int:
    from ..bag.repair import repair

    done = repair(args.bag)
    if done.backup is None:
        print(f"{args.bag} is healthy ({done.kept} messages, metadata complete): left untouched")
        return 0
    print(f"repaired {args.bag}: {done.kept} messages kept, {done.dropped_bytes} bytes of unflushed tail dropped;"
          f" the original is kept as {done.backup}")
    return 0
