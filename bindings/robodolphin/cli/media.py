"""``animate``: the swimming robot as an MP4 or GIF."""

from __future__ import annotations

import os

from .. import animate as _animate
from .. import config as _config
from .common import HelpFormatter, Interrupted, emit, k_psi, load, prepare_file


def cmd_animate(args, argv) -> int:
    if args.from_dir is not None:
        given = [opt for opt, v in (("--k-amp", args.k_amp), ("--psi-deg", args.psi_deg), ("--config", args.config),
                                    ("--set", args.set or None), ("--steady", args.steady or None)) if v is not None]
        if given:
            raise _config.ConfigError(f"--from DIR animates a saved run; it takes no {', '.join(given)}")
    out = args.out
    kind = os.path.splitext(out)[1].lower().lstrip(".")
    if kind not in _animate.FORMATS:
        raise _config.ConfigError(f"--out must end in .mp4 or .gif, got {out!r}")
    size = _animate.parse_size(args.size)
    _animate.check_timing(args.fps, args.speed, args.frame_every, args.periods)
    prepare_file(out)  # a bad --out (under a file, read-only) is refused before the simulation
    existed = os.path.exists(out)
    try:
        if args.from_dir is not None:
            clip = _animate.clip_from_dir(args.from_dir, args.periods, args.fps, args.speed, args.frame_every)
        else:
            cfg = load(args)
            k, p = k_psi(args, cfg)
            clip = _animate.simulate_clip(cfg, k, p, args.periods, args.fps, args.speed, args.frame_every,
                                          steady=args.steady)
        s = _animate.write(clip, out, fps=args.fps, frame_every=args.frame_every, size=size,
                           progress=not args.no_progress)
    except KeyboardInterrupt:
        left = "the file that was there is left as it was" if existed else "it was not created"
        raise Interrupted(f"interrupted; nothing was written to {out} ({left})") from None
    emit(args, s, [
        f"animate: {s['frames']} frames, {s['size'][0]}x{s['size'][1]} px at {s['fps']:g} fps "
        f"({s['duration_s']:.2f} s of playback for {s['simulated_s']:.2f} s simulated) in {s['wall_time_s']:.1f} s",
        f"  wrote {out}",
    ])
    return 0


def add_parsers(sub) -> None:
    p = sub.add_parser(
        "animate", help="the swimming robot as an MP4 or GIF",
        formatter_class=HelpFormatter,  # the defaults shown, none where there is none
        description="Draw the robot to scale (body outline from robot.length and robot.height, the fluke as a "
        "foil), the head track, the fluke force as an arrow coloured by regime (lift, flat plate, sliding "
        "on the stall boundary) and a time / speed / period overlay, and write the frames as MP4 "
        "(H.264 through imageio-ffmpeg) or GIF (Pillow). Either simulate a gait (the configuration's, "
        "or --k-amp/--psi-deg; from rest, or --steady) or animate a saved run (--from DIR, as "
        "`robodolphin simulate --out DIR` writes it: its last --periods periods).",
        epilog="Writes: FILE (--out, .mp4 or .gif). Frames: round(periods x T x fps / (speed x frame-every)).",
    )
    p.add_argument("--config", metavar="F", help="TOML configuration (default: the paper preset)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                   help="override a value, e.g. hydro.alpha_stall_deg=12 (repeatable)")
    p.add_argument("--k-amp", metavar="K", type=float, default=None,
                   help="fluke amplitude factor (default: gait.k_amp)")
    p.add_argument("--psi-deg", metavar="P", type=float, default=None,
                   help="fluke phase advance, degrees (default: gait.psi_deg)")
    p.add_argument("--from", dest="from_dir", metavar="DIR", default=None,
                   help="animate a saved run directory (series.npz, config.json) instead of simulating")
    p.add_argument("--steady", action="store_true",
                   help="start on the periodic steady cycle instead of from rest")
    p.add_argument("--out", metavar="FILE", required=True, help="output file, .mp4 or .gif")
    p.add_argument("--periods", type=float, default=5.0, help="gait periods shown")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second of playback")
    p.add_argument("--speed", type=float, default=1.0, help="playback rate: simulated seconds per second (1 = real time)")
    p.add_argument("--frame-every", type=int, default=1,
                   help="draw every n-th frame, each shown n times as long (smaller files, same playback rate)")
    p.add_argument("--size", metavar="WxH", default="960x540", help="frame size in pixels (even numbers)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    p.set_defaults(func=cmd_animate)
