"""``hopper bag record|play|info|repair``: rosbag2 bags of the contract topics (rosbags, no ROS CLI)."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from . import UserError
from .common import add_param_args, config_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bag", help="record, play, inspect and repair rosbag2 bags")
    verbs = p.add_subparsers(dest="bag_verb", required=True, metavar="ACTION")

    rec = verbs.add_parser("record", help="run the recorder node until Ctrl-C")
    rec.add_argument("-o", "--output", help="bag directory to create (default: bags/hopper_<UTC timestamp>)")
    rec.add_argument("-s", "--storage", choices=("mcap", "sqlite3"), help="bag.storage (default mcap)")
    rec.add_argument("--topics", nargs="+", metavar="T", help="contract topics (e.g. toe/force); default all")
    rec.add_argument("--regex", help="record only resolved names matching this regex")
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
        from ..bag.repair import BagError

        try:
            return fn(args)
        except BagError as exc:
            raise UserError(str(exc)) from None

    return wrapped


def _record(args: argparse.Namespace) -> int:
    from ..cli.launch import resolved_params
    from ..nodes import recorder

    extra = []
    if args.output:
        if Path(args.output).exists():
            raise UserError(f"{args.output} exists already (a bag is never overwritten)")
        extra.append(f"bag.output={args.output}")
    if args.storage:
        extra.append(f"bag.storage={args.storage}")
    if args.topics:
        extra.append(f"bag.topics={','.join(args.topics)}")
    if args.regex:
        extra.append(f"bag.topics_regex={args.regex}")
    cfg = config_from_args(args, extra)
    with tempfile.TemporaryDirectory(prefix="hopper-bag-") as tmp:
        params = resolved_params(cfg, Path(tmp) / "params.yaml")
        ros = ["--ros-args", "--params-file", str(params), *_ros_tail(args.ros_args)]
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

    kept, dropped = repair(args.bag)
    print(f"repaired {args.bag}: {kept} messages kept, {dropped} bytes of unflushed tail dropped")
    return 0
